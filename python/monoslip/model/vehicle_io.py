"""A car in a JSON file and back, exactly (every field and its provenance; floats in their
shortest round-trip form, :mod:`monoslip.foundation.describe`): the bodies of
``Car.save`` and ``Car.load``."""

from __future__ import annotations

import json
from pathlib import Path

from ..foundation import validate as check
from ..foundation.describe import from_data, to_data


def save(car, path) -> Path:
    """Write ``car`` to ``path`` as JSON (see ``Car.save``); returns the path."""
    path = check.path("path", path)
    path.write_text(json.dumps(to_data(car), indent=1))
    return path


def load(path, cls: type):
    """The object of class ``cls`` (``Car``) described by the JSON file ``path`` (see
    ``Car.load``).

    Raises
    ------
    ValueError
        The file does not exist or describes no ``cls``.
    """
    path = check.path("path", path, exists=True)
    obj = from_data(json.loads(path.read_text()), cls)
    if not isinstance(obj, cls):
        raise ValueError(f"path: {path} describes a {type(obj).__name__}, not a {cls.__name__}")
    return obj
