"""The finished steps of a reproduction, kept so that a rerun skips them.

The sweeps of ``reproduce`` keep their chunks in stores of their own; the
steps that compute in-process (sections, spectra, wavelets, dimensions,
probes, work-precision, folds, the analysis of the curves and of the real
gear) keep their results here: one chunk per step
in a :class:`~gearsun.store.ChunkStore`, holding the step's results as JSON.
The report is always made from what the store holds, after the JSON round
trip, on the first run as on a resume, so the two cannot differ.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gearsun.store import ChunkStore


def to_json(o: Any) -> Any:
    """``json.dumps``' fallback for what the results hold besides plain Python."""
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    return str(o)


class StepStore:
    """The results of a run's in-process steps, one chunk per step.

    ``meta`` names everything that determines the results (the resolution,
    the parameters, the steps' names); opening the store with another is an
    error, as for a sweep's store. With ``progress``, a step taken from the
    store says so, as a sweep's reused chunks do.
    """

    def __init__(self, path: str | Path, meta: dict[str, Any], progress: bool = False) -> None:
        self._store = ChunkStore(path, {"kind": "reproduce-steps", **meta})
        self.progress = progress
        #: The steps whose results this run took from the store, and the
        #: seconds the runs that computed them took over them.
        self.kept: list[int] = []
        self.kept_seconds = 0.0

    def run(
        self, index: int, compute: Callable[[], dict[str, Any]], files: Sequence[Path] = ()
    ) -> dict[str, Any]:
        """Step ``index``'s results: those kept, when they and every one of
        ``files`` (the figures the step draws) are there, else ``compute()``'s,
        kept before they are returned."""
        if all(Path(f).exists() for f in files):
            kept = self._store.load(index)
            if kept is not None:
                self.kept.append(index)
                self.kept_seconds += float(kept["seconds"])
                if self.progress:
                    print(f"step {index}: results reused from the store {self._store.path}", file=sys.stderr)
                return json.loads(str(kept["json"]))
        t0 = time.perf_counter()
        text = json.dumps(compute(), default=to_json)
        seconds = time.perf_counter() - t0
        self._store.save(index, {"json": np.array(text), "seconds": np.array(seconds)})
        return json.loads(text)

    def done(self) -> list[int]:
        """The indices of the steps kept."""
        return self._store.done()
