"""Resumable on-disk results of a sweep: one file per finished chunk.

A store is a directory holding ``store.json`` (everything that determines the
result: model, grid, settings, chunk layout) and ``chunk_NNNNNN.npz`` files,
each written to a temporary name and renamed, so a run killed at any moment
leaves only whole chunks.  Opening a store made with other parameters is an
error, never a silent mix.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import tempfile
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from gearsun.errors import InputError
from gearsun.results import honour_umask, load_npz, save_npz

_CHUNK_NAME = re.compile(r"chunk_(\d{6})\.npz")


def swept_base(base: Any, swept: tuple[str, ...] = ("omega", "f_e")) -> dict[str, float]:
    """A map's base parameters without those its grid sets (omega and F_e by
    default), so that the store's identity does not depend on values no
    point uses."""
    return {k: v for k, v in base.to_dict().items() if k not in swept}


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
        # Every chunk carries the store's fingerprint and its own index, so a
        # chunk copied from another store or under another name is recognised.
        self.fingerprint = hashlib.sha256(json.dumps(self.meta, sort_keys=True).encode()).hexdigest()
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
            honour_umask(tmp)
            os.replace(tmp, meta_file)

    def _chunk_path(self, index: int) -> Path:
        return self.path / f"chunk_{index:06d}.npz"

    def load(self, index: int) -> dict[str, np.ndarray] | None:
        """The arrays of a finished chunk, or None when it is not there or
        cannot be trusted (unreadable, truncated, from another store or saved
        under another index): such a chunk is reported and computed again."""
        path = self._chunk_path(index)
        if not path.exists():
            return None
        try:
            meta, arrays = load_npz(path, "chunk")
        except Exception as exc:  # a damaged zip fails in many ways (BadZipFile, EOFError, zlib.error)
            return self._distrust(path, f"unreadable ({exc.__class__.__name__}: {exc})")
        if meta.get("store") != self.fingerprint:
            return self._distrust(path, "it belongs to another store")
        if meta.get("index") != index:
            return self._distrust(path, f"it holds chunk {meta.get('index')}")
        return arrays

    def _distrust(self, path: Path, why: str) -> None:
        warnings.warn(f"store {self.path}: {path.name} is not used, {why}; computed again", stacklevel=3)
        return None

    def save(self, index: int, arrays: dict[str, np.ndarray]) -> None:
        """Write a finished chunk atomically."""
        save_npz(self._chunk_path(index), "chunk", {"index": index, "store": self.fingerprint}, arrays)

    def done(self) -> list[int]:
        """Indices of the chunks on disk (other files named chunk_* are reported and ignored)."""
        found = []
        for p in self.path.glob("chunk_*.npz"):
            m = _CHUNK_NAME.fullmatch(p.name)
            if m is None:
                warnings.warn(f"store {self.path}: ignoring {p.name}, not a chunk name", stacklevel=2)
            else:
                found.append(int(m.group(1)))
        return sorted(found)


def count_chunks(root: str | Path, skip: str | Path | None = None) -> int:
    """How many chunks the stores under ``root`` hold, at any depth, those under
    ``skip`` apart; a file counts when :meth:`ChunkStore.done` would take its name."""
    root = Path(root)
    if not root.is_dir():
        return 0
    skip = None if skip is None else Path(skip)
    return sum(
        1
        for p in root.rglob("chunk_*.npz")
        if _CHUNK_NAME.fullmatch(p.name) and (skip is None or not p.is_relative_to(skip))
    )


class StoreSubset:
    """Some chunks of a store, seen as a store of their own (local index i is
    the store's ``indices[i]``): a computation that runs a store's chunks in
    several passes, each deciding the next (the curves' waves of seeds)."""

    def __init__(self, store: ChunkStore, indices: list[int]) -> None:
        self.store, self.indices = store, list(indices)
        self.path = store.path

    def load(self, index: int) -> dict[str, np.ndarray] | None:
        """The store's chunk ``indices[index]``."""
        return self.store.load(self.indices[index])

    def save(self, index: int, arrays: dict[str, np.ndarray]) -> None:
        """Write the store's chunk ``indices[index]``."""
        self.store.save(self.indices[index], arrays)

    def done(self) -> list[int]:
        """The local indices of the chunks on disk."""
        on_disk = set(self.store.done())
        return [i for i, g in enumerate(self.indices) if g in on_disk]


def open_store(path: str | Path | None, meta: dict[str, Any]) -> ChunkStore | None:
    """The sweep's store at ``path`` identified by ``meta``, or None when there is none."""
    return None if path is None else ChunkStore(path, meta)
