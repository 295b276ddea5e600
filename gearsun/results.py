"""Saving results: numpy arrays plus a JSON header with everything that made them.

Every result class stores itself as one ``.npz`` file whose ``_meta`` entry is
JSON (kind, parameters, settings, gearsun version), so a figure can be
regenerated from the file alone.
"""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from gearsun import _validate
from gearsun.errors import InputError


def honour_umask(path: str | Path) -> None:
    """Give a file made by ``tempfile.mkstemp`` (always 0600) the permissions
    the user's umask asks for, as an ordinary ``open`` would."""
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(path, 0o666 & ~mask)


def _atomic_write(path: Path, write: Any) -> Path:
    """Call ``write(fh)`` on a temporary file beside ``path``, then rename it
    over ``path``: a reader never sees half a file, an interrupted write
    leaves the old one (or none) and no temporary behind."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        honour_umask(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _header(kind: str, meta: dict[str, Any]) -> dict[str, Any]:
    from gearsun import __version__

    return {"kind": kind, "gearsun": __version__, **meta}


def save_npz(path: str | Path, kind: str, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> Path:
    """Write ``arrays`` and ``meta`` to ``path`` atomically (rename of a temporary file)."""
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_suffix(path.suffix + ".npz") if path.suffix else path.with_suffix(".npz")
    header = json.dumps(_header(kind, meta))
    return _atomic_write(path, lambda fh: np.savez(fh, _meta=np.array(header), **arrays))


def save_json(path: str | Path, kind: str, data: dict[str, Any]) -> Path:
    """Write ``data`` as one JSON table headed by ``kind`` and the gearsun
    version, atomically like :func:`save_npz` (for results that are lists of
    unequal pieces, such as bifurcation curves)."""
    text = json.dumps(_header(kind, data), allow_nan=True).encode()
    return _atomic_write(Path(path), lambda fh: fh.write(text))


def load_json(path: str | Path, kind: str, max_bytes: int = 1 << 30) -> dict[str, Any]:
    """Read a file written by :func:`save_json`, checking that it holds a
    ``kind``; anything else (missing, not JSON, another kind, larger than
    ``max_bytes``) is an InputError naming the file."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > max_bytes:
            raise InputError(f"{path} is {size} bytes, more than a gearsun {kind} result may be")
        data = json.loads(path.read_text())
    except InputError:
        raise
    except FileNotFoundError:
        raise InputError(f"cannot read {path}: no such file") from None
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read {path}: {exc}") from None
    if not isinstance(data, dict):
        raise InputError(f"{path} is not a gearsun result: it is not a JSON table")
    if data.get("kind") != kind:
        raise InputError(f"{path} holds a {data.get('kind')!r} result, not a {kind!r}")
    return data


def load_npz(path: str | Path, kind: str) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Read a file written by :func:`save_npz`, checking that it holds a ``kind``.

    Anything else (not a zip, truncated, empty, a header that is not ours,
    arrays that declare more bytes than this process may have) is an
    InputError naming the file; nothing is unpickled."""
    path = Path(path)
    try:
        if not zipfile.is_zipfile(path):
            raise InputError(f"{path} is not a gearsun result (.npz): not a zip archive")
        with zipfile.ZipFile(path) as z:
            declared = sum(info.file_size for info in z.infolist())
        # a zip bomb declares gigabytes in a few kB: refused before reading
        _validate.memory(f"the arrays of {path}", declared)
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["_meta"]))
            arrays = {k: data[k] for k in data.files if k != "_meta"}
    except InputError:
        raise
    except FileNotFoundError:
        raise InputError(f"cannot read {path}: no such file") from None
    except (OSError, ValueError, KeyError, EOFError, TypeError, zipfile.BadZipFile) as exc:
        raise InputError(f"cannot read {path}: {exc}") from None
    if not isinstance(meta, dict):
        raise InputError(f"{path} is not a gearsun result: its header is not a table")
    if meta.get("kind") != kind:
        raise InputError(f"{path} holds a {meta.get('kind')!r} result, not a {kind!r}")
    return meta, arrays


def _brief(value: Any) -> str:
    if isinstance(value, np.ndarray):
        if value.size <= 4:
            return np.array2string(value, precision=6, separator=", ")
        return f"<array {'x'.join(map(str, value.shape))} {value.dtype}>"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        if len(value) <= 4 and all(isinstance(v, (int, float, str)) for v in value):
            return repr(value)
        return f"<{len(value)} items>"
    text = repr(value)
    if isinstance(value, dict) and len(text) > 100:
        return f"<dict of {len(value)} keys>"
    return text if len(text) <= 160 else f"<{type(value).__name__}>"


def short_repr(obj: Any) -> str:
    """``Class(field=value, ...)`` of a result, a line or two: arrays by their
    shape, long lists by their length, big tables by their size (the full
    data is in ``to_dict()`` or the saved file)."""
    parts = [f"{f.name}={_brief(getattr(obj, f.name))}" for f in dataclasses.fields(obj) if f.repr]
    return f"{type(obj).__name__}({', '.join(parts)})"
