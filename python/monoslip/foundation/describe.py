"""A scenario as plain JSON data and back, exactly.

:func:`to_data` turns a :class:`~monoslip.Scenario` (and everything in it: beam, section,
connection, train, cars, bodies, springs, tyres, couplers, irregularity profiles) into
dicts, lists, strings and numbers; :func:`from_data` rebuilds the same objects from it.
Floats are written by ``json`` with ``repr`` (shortest round-trip form), so a scenario read
back from a result's ``.json`` file runs bit for bit like the original.  Each object is a
dict with its class under ``"type"`` and its constructor arguments.
"""

from __future__ import annotations

import dataclasses
import importlib

import numpy as np

_ARRAY, _TUPLE = "ndarray", "tuple"


def _classes() -> dict:
    out = {}
    for name in (
        "model.beam",
        "model.connection",
        "model.irregularity",
        "model.section",
        "crossing.scenario",
        "model.speed_profile",
        "model.substructure",
        "model.vehicle",
        "model.vehicle_parts",
    ):
        mod = importlib.import_module(f"monoslip.{name}")
        for name in dir(mod):
            obj = getattr(mod, name)
            if isinstance(obj, type) and obj.__module__ == mod.__name__:
                out[name] = obj
    return out


def _beam_args(b) -> dict:
    from .. import _core

    args = dict(
        spans=b.spans,
        section=b.section,
        connection=b.connection,
        elements_per_span=b.elements_per_span,
        damping_ratio=b.damping_ratio,
        damping_frequency=b.damping_frequency,
        continuous=b.continuous,
        nonstructural_mass=b.nonstructural_mass,
        axial_inertia=bool(b.inertia & _core.INERTIA_AXIAL),
        rotary_inertia=bool(b.inertia & _core.INERTIA_ROTARY),
    )
    if hasattr(b, "element"):  # the element choice, where the beam has one
        args["element"] = b.element
    return args


def _train_args(t) -> dict:
    return dict(cars=list(t.cars), pitch=list(t.pitch), couplers=t.couplers)


def _irregularity_args(irr) -> dict:
    run, left, right = irr.surfaces
    return dict(running=run, left=left, right=right)


#: the classes that are not dataclasses, by name: their constructor arguments.  By name, so
#: that this module imports no model module (they import it: Car.save, Result meta)
def _viaduct_args(b) -> dict:
    # the normalised lists (a pier or None per support line, a bearing per support node),
    # whatever shorthand built the viaduct
    return dict(_beam_args(b), piers=list(b.piers), bearings=list(b.bearings))


_NOT_DATACLASSES = {
    "TrackBeam": _beam_args,
    "Train": _train_args,
    "Irregularity": _irregularity_args,
    "Viaduct": _viaduct_args,
}


def _constructor_args(obj) -> dict:
    make = _NOT_DATACLASSES.get(type(obj).__name__)
    if make is not None and type(obj).__module__.startswith("monoslip."):
        return make(obj)
    if dataclasses.is_dataclass(obj):
        return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj) if f.init}
    raise TypeError(f"cannot describe a {type(obj).__name__}")


def to_data(obj):
    """Plain JSON-able data of ``obj`` (see the module docstring)."""
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return {
            "type": _ARRAY,
            "dtype": obj.dtype.str,
            "shape": list(obj.shape),
            "data": obj.ravel().tolist(),
        }
    if isinstance(obj, tuple):
        return {"type": _TUPLE, "items": [to_data(x) for x in obj]}
    if isinstance(obj, list):
        return [to_data(x) for x in obj]
    if isinstance(obj, dict):
        if not all(isinstance(k, str) for k in obj):
            raise TypeError("cannot describe a dict with non-str keys")
        return {"type": "dict", "items": {k: to_data(v) for k, v in obj.items()}}
    out = {"type": type(obj).__name__}
    out.update({k: to_data(v) for k, v in _constructor_args(obj).items()})
    if hasattr(obj, "recipe"):  # an irregularity's recipe comes back with it
        out["recipe"] = to_data(obj.recipe)
    return out


def from_data(data, _classes_cache: dict | None = None):
    """The object :func:`to_data` described."""
    classes = _classes_cache if _classes_cache is not None else _classes()
    if isinstance(data, list):
        return [from_data(x, classes) for x in data]
    if not isinstance(data, dict):
        return data
    kind = data["type"]
    if kind == _ARRAY:
        return np.array(data["data"], dtype=np.dtype(data["dtype"])).reshape(data["shape"])
    if kind == _TUPLE:
        return tuple(from_data(x, classes) for x in data["items"])
    if kind == "dict":
        return {k: from_data(v, classes) for k, v in data["items"].items()}
    if kind not in classes:
        raise ValueError(f"scenario data: unknown type {kind!r}")
    args = {k: from_data(v, classes) for k, v in data.items() if k not in ("type", "recipe")}
    obj = classes[kind](**args)
    if "recipe" in data:
        obj.recipe = from_data(data["recipe"], classes)
    return obj
