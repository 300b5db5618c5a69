"""The identity of a sweep recipe: a canonical JSON description and its SHA-256 key.

Two recipes that describe the same computation (``1e9`` and ``10**9``, a NumPy scalar and a
Python one) have the same description, so a store finds a finished case by its key.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping

import numpy as np


def plain(v):
    """NumPy scalars to Python scalars (so recipes hash and print the same)."""
    if isinstance(v, np.generic):
        return v.item()
    return v


def canonical(obj):
    """A JSON-able description of ``obj``: arrays by dtype, shape and SHA-256, dataclasses
    and plain objects by their public fields and class name, callables by name."""
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj)
    if isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        return {
            "__array__": str(a.dtype),
            "shape": list(a.shape),
            "sha256": hashlib.sha256(a.tobytes()).hexdigest(),
        }
    if isinstance(obj, Mapping):
        return {str(k): canonical(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)):
        return [canonical(v) for v in obj]
    if dataclasses.is_dataclass(obj):
        d = {f.name: canonical(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
        d["__class__"] = type(obj).__qualname__
        return d
    if hasattr(obj, "__dict__"):
        d = {k: canonical(v) for k, v in sorted(vars(obj).items()) if not k.startswith("_")}
        d["__class__"] = type(obj).__qualname__
        return d
    if callable(obj):
        return {"__callable__": getattr(obj, "__qualname__", repr(obj))}
    raise TypeError(f"cannot describe a {type(obj).__name__} in a sweep recipe")


def content_hash(desc) -> str:
    """SHA-256 (hex) of the JSON text of ``desc``, keys sorted."""
    text = json.dumps(desc, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()
