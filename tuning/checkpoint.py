"""Atomic checkpoints of a tuning run: arrays plus a JSON header, in one ``.npz``.

A checkpoint is written to a temporary file of a unique name in the same folder,
flushed to disk and then renamed over the old one (``os.replace``), so a run killed
at any moment leaves either the previous checkpoint or the new one, never half a
file, and two runs writing to one folder never write into each other's file.
Arrays are stored bit for bit, so a resumed run continues from exactly the state it
stopped in.

Anything that cannot be read back (not a zip file, a missing entry, a bad header,
an array of another shape or dtype than the state it restores) raises
``CheckpointError`` with the file's name and what is wrong.
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from fuzzyjax.io.common import writable

HEADER = "__header__"
FORMAT = "fuzzyjax-tuning-checkpoint"
VERSION = 1


class CheckpointError(Exception):
    """A checkpoint that is missing, corrupt or from another configuration."""


def check_path(path) -> None:
    """Refuse, before any work, a checkpoint path that ``save`` cannot write: a
    directory, or a file in a folder that does not exist (``None``: no checkpoint)."""
    if path is not None:
        writable(path, "a .npz file")


def save(path, arrays: dict, header: dict) -> None:
    """Write ``arrays`` (name -> array) and ``header`` (JSON-able) atomically.

    Args:
        path: the checkpoint file (``.npz``).
        arrays: the numbers to keep; names must not start with ``__``.
        header: metadata, e.g. the run's configuration and stage.
    """
    path = Path(path)
    record = {"format": FORMAT, "version": VERSION, **header}
    payload = {k: np.asarray(v) for k, v in arrays.items()}
    payload[HEADER] = np.frombuffer(json.dumps(record).encode("utf-8"), np.uint8)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **payload)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def load(path) -> tuple[dict, dict]:
    """Read a checkpoint written by ``save``.

    Returns:
        ``(arrays, header)``.

    Raises:
        CheckpointError: the file is missing, unreadable or not a checkpoint.
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no checkpoint at {path}")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: np.array(data[k]) for k in data.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError) as e:
        raise CheckpointError(f"checkpoint {path} is corrupt: {e}") from None
    if HEADER not in arrays:
        raise CheckpointError(f"checkpoint {path} is corrupt: it has no header")
    try:
        header = json.loads(arrays.pop(HEADER).tobytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise CheckpointError(f"checkpoint {path} has a corrupt header: {e}") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise CheckpointError(f"{path} is not a tuning checkpoint")
    if header.get("version") != VERSION:
        raise CheckpointError(
            f"checkpoint {path} has version {header.get('version')}, expected {VERSION}"
        )
    return arrays, header


def pack(prefix: str, state) -> dict:
    """A NamedTuple state as ``{prefix.field: array}``."""
    return {f"{prefix}.{k}": np.asarray(v) for k, v in state._asdict().items()}


def unpack(prefix: str, arrays: dict, cls, path="checkpoint", like=None):
    """The NamedTuple ``cls`` read back from ``pack``'s entries.

    Args:
        prefix: the prefix given to ``pack``.
        arrays: the arrays of ``load``.
        cls: the NamedTuple class.
        path: the file's name, for messages.
        like: optional state of ``cls`` (arrays or ``jax.ShapeDtypeStruct``)
            whose shapes and dtypes every entry must have.

    Raises:
        CheckpointError: an entry is missing, or differs from ``like`` in shape
            or dtype.
    """
    values = {}
    for name in cls._fields:
        key = f"{prefix}.{name}"
        if key not in arrays:
            raise CheckpointError(f"{path} is corrupt: it has no {key}")
        values[name] = arrays[key]
        if like is not None:
            expected = getattr(like, name)
            check_array(path, key, values[name], expected.shape, expected.dtype)
    return cls(**values)


def check_array(path, key: str, value, shape, dtype) -> None:
    """Refuse an entry of another shape or dtype, or with NaN where none can be.

    Raises:
        CheckpointError: naming the file, the entry and what differs.
    """
    value = np.asarray(value)
    if value.shape != tuple(shape):
        raise CheckpointError(
            f"{path} is corrupt: {key} has shape {value.shape}, expected {tuple(shape)}"
        )
    if value.dtype != np.dtype(dtype):
        raise CheckpointError(
            f"{path} is corrupt: {key} has dtype {value.dtype}, expected "
            f"{np.dtype(dtype)}"
        )
    if np.issubdtype(value.dtype, np.floating) and np.any(np.isnan(value)):
        raise CheckpointError(f"{path} is corrupt: {key} contains NaN")
