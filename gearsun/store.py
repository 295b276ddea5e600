"""Resumable on-disk results of a sweep: one file per finished chunk.

A store is a directory holding ``store.json`` (everything that determines the
result: model, grid, settings, chunk layout) and ``chunk_NNNNNN.npz`` files,
each written to a temporary name and renamed, so a run killed at any moment
leaves only whole chunks.  Opening a store made with other parameters is an
error, never a silent mix.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from gearsun.errors import InputError
from gearsun.results import load_npz, save_npz


def _canonical(meta: dict[str, Any]) -> dict[str, Any]:
    return json.loads(json.dumps(meta, sort_keys=True))


def _differences(a: dict[str, Any], b: dict[str, Any], prefix: str = "") -> list[str]:
    keys = sorted(set(a) | set(b))
    out = []
    for k in keys:
        if isinstance(a.get(k), dict) and isinstance(b.get(k), dict):
            out += _differences(a[k], b[k], f"{prefix}{k}.")
        elif a.get(k) != b.get(k):
            out.append(prefix + k)
    return out


class ChunkStore:
    """A directory of finished chunks for one sweep, identified by ``meta``."""

    META = "store.json"

    def __init__(self, path: str | Path, meta: dict[str, Any]) -> None:
        self.path = Path(path)
        self.meta = _canonical(meta)
        if self.path.exists() and not self.path.is_dir():
            raise InputError(f"store {self.path} exists and is not a directory")
        self.path.mkdir(parents=True, exist_ok=True)
        meta_file = self.path / self.META
        if meta_file.exists():
            try:
                existing = json.loads(meta_file.read_text())
            except (OSError, ValueError) as exc:
                raise InputError(f"store {self.path}: unreadable {self.META}: {exc}") from None
            if existing != self.meta:
                diff = ", ".join(_differences(existing, self.meta)) or "layout"
                raise InputError(
                    f"store {self.path} was made with other parameters (differs in: {diff}); "
                    "use another directory or delete it"
                )
        else:
            fd, tmp = tempfile.mkstemp(dir=self.path, prefix=self.META, suffix=".tmp")
            with os.fdopen(fd, "w") as fh:
                json.dump(self.meta, fh, indent=1, sort_keys=True)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, meta_file)

    def _chunk_path(self, index: int) -> Path:
        return self.path / f"chunk_{index:06d}.npz"

    def load(self, index: int) -> dict[str, np.ndarray] | None:
        """The arrays of a finished chunk, or None when it is not there."""
        path = self._chunk_path(index)
        if not path.exists():
            return None
        try:
            _, arrays = load_npz(path, "chunk")
        except InputError:
            return None  # not ours to trust: it will be computed again
        return arrays

    def save(self, index: int, arrays: dict[str, np.ndarray]) -> None:
        """Write a finished chunk atomically."""
        save_npz(self._chunk_path(index), "chunk", {"index": index}, arrays)

    def done(self) -> list[int]:
        """Indices of the chunks on disk."""
        return sorted(int(p.stem.split("_")[1]) for p in self.path.glob("chunk_*.npz"))


def open_store(path: str | Path | None, meta: dict[str, Any]) -> ChunkStore | None:
    """The sweep's store at ``path`` identified by ``meta``, or None when there is none."""
    return None if path is None else ChunkStore(path, meta)
