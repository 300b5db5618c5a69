"""Every public name has a numpy-style docstring that documents each of its parameters.

Public names are ``monoslip.__all__`` (classes and functions), the names in
``monoslip.indices.__all__``, and every public method, classmethod, staticmethod and
property that the public classes define themselves. A callable that takes parameters
needs a ``Parameters`` section naming each one (a dataclass may use ``Attributes`` for
its fields, a class its class docstring for the constructor's parameters).
"""

from __future__ import annotations

import dataclasses
import inspect
import re

import pytest

import monoslip

_SECTION = re.compile(r"^(\w[\w ]*)\n-{3,}\s*$", re.M)
_ENTRY = re.compile(r"^(\*{0,2}\w+(?:\s*,\s*\*{0,2}\w+)*)\s*(?::.*)?$")


def _sections(doc: str) -> dict[str, str]:
    """Split a numpy-style docstring into ``{section title: body}``."""
    doc = inspect.cleandoc(doc)
    heads = list(_SECTION.finditer(doc))
    return {
        m.group(1).strip(): doc[m.end() : heads[i + 1].start() if i + 1 < len(heads) else len(doc)]
        for i, m in enumerate(heads)
    }


def _entries(doc: str | None, titles: tuple[str, ...]) -> dict[str, str]:
    """Name -> type and description of the entries (lines at the section's own
    indentation, with their indented description) in the given sections of ``doc``."""
    out: dict[str, str] = {}
    for title, body in _sections(doc or "").items():
        if title not in titles:
            continue
        names: list[str] = []
        for line in body.splitlines():
            if line[:1].isspace() or not line.strip():
                for n in names:
                    out[n] += " " + line.strip()
                continue
            m = _ENTRY.match(line.strip())
            names = [n.strip().lstrip("*") for n in m.group(1).split(",")] if m else []
            for n in names:
                out[n] = line.partition(":")[2]
    return out


def _documented(doc: str | None, titles: tuple[str, ...]) -> set[str]:
    """Names listed in the given sections of ``doc``."""
    return set(_entries(doc, titles))


def _params(func) -> list[str]:
    try:
        sig = inspect.signature(func)
    except (TypeError, ValueError):
        return []
    return [p.name for p in sig.parameters.values() if p.name not in ("self", "cls")]


def _public_targets():
    """(qualified name, object, kind) of every public name the checks cover."""
    out = []
    for name in monoslip.__all__:
        obj = getattr(monoslip, name)
        if inspect.ismodule(obj):
            for sub in obj.__all__:
                f = getattr(obj, sub)
                if callable(f):
                    out.append((f"{name}.{sub}", f, "function"))
        elif inspect.isclass(obj):
            out.append((name, obj, "class"))
            for attr, raw in vars(obj).items():
                if attr.startswith("_"):
                    continue
                if isinstance(raw, property):
                    out.append((f"{name}.{attr}", raw, "property"))
                elif isinstance(raw, (classmethod, staticmethod)):
                    out.append((f"{name}.{attr}", getattr(obj, attr), "function"))
                elif inspect.isfunction(raw):
                    out.append((f"{name}.{attr}", raw, "function"))
        elif callable(obj):
            out.append((name, obj, "function"))
    return out


TARGETS = _public_targets()


def _gaps(qual: str, obj, kind: str) -> list[str]:
    doc = inspect.getdoc(obj) if kind != "property" else obj.__doc__
    if kind == "class":
        doc = obj.__doc__  # getdoc would inherit a base class's docstring
    if not doc or not doc.strip():
        return [f"{qual}: no docstring"]
    if kind == "property":
        return []
    if kind == "class":
        if dataclasses.is_dataclass(obj):
            wanted = [f.name for f in dataclasses.fields(obj) if f.init]
        elif "__init__" in vars(obj):
            wanted = _params(obj.__init__)
        else:
            return []
        have = _documented(doc, ("Parameters", "Attributes", "Other Parameters"))
    else:
        wanted = _params(obj)
        have = _documented(doc, ("Parameters", "Other Parameters"))
    missing = [p for p in wanted if p not in have]
    return [f"{qual}: parameter {p!r} not in its Parameters section" for p in missing]


# Parameter names that always denote a physical quantity: their description must state a
# unit in brackets, e.g. ``[m]``, ``[N/m^2]`` or ``[-]`` (dimensionless).
PHYSICAL = {
    "z",
    "dt",
    "speed",
    "g",
    "height",
    "ramp",
    "z_joint",
    "x_ref",
    "y_ref",
    "amplitude",
    "wavelength",
    "phase",
    "z0",
    "z1",
    "dz",
    "stiffness",
    "k",
    "F",
    "aL",
    "fs",
    "f",
    "skip",
    "tail",
    "approach",
    "distributed_load",
    "nonstructural_mass",
    "spans",
    "damping_ratio",
    "damping_frequency",
    "g0",
    "tol",
    "acc",
    "mass",
    "preload",
    "y_top",
    "half_width",
    "x_centre",
    "width",
    "slab_thickness",
    "box_depth",
    "top_flange",
    "bottom_flange",
    "web",
}
_UNIT = re.compile(r"\[[^\]]+\]")


def _unit_gaps(qual: str, obj, kind: str) -> list[str]:
    if kind == "property":
        return []
    doc = obj.__doc__ if kind == "class" else inspect.getdoc(obj)
    entries = _entries(doc, ("Parameters", "Attributes", "Other Parameters"))
    return [
        f"{qual}: parameter {p!r} states no unit in brackets"
        for p, text in entries.items()
        if p in PHYSICAL and not _UNIT.search(text)
    ]


def test_targets_cover_the_public_api():
    """The collection itself finds the names the issue lists (guards the walker)."""
    names = {q for q, _, _ in TARGETS}
    for expected in (
        "TrackBeam.static",
        "BeamResponse.deflection",
        "Irregularity.step",
        "Result.save",
        "SweepResult.to_pandas",
        "slip_study",
        "SlipRegions.alpha_L_of",
        "Scenario.n_steps",
        "Irregularity.is_smooth",
        "indices.sperling",
        "simulate",
        "verify",
    ):
        assert expected in names, expected


def test_parser_reads_numpy_sections():
    def f(a, b, *args, c=1, **kw):
        """Summary.

        Parameters
        ----------
        a, b : float
            Two lengths [m].
        *args
            More.
        c : int
            A count.
        **kw
            Options.

        Returns
        -------
        x : float
            Not a parameter.
        """

    assert _documented(f.__doc__, ("Parameters",)) == {"a", "b", "args", "c", "kw"}
    assert _gaps("f", f, "function") == []

    def g(z, dt):
        """Summary.

        Parameters
        ----------
        z : float
            A station, no unit.
        """

    assert _gaps("g", g, "function") == ["g: parameter 'dt' not in its Parameters section"]
    assert _unit_gaps("g", g, "function") == ["g: parameter 'z' states no unit in brackets"]


@pytest.mark.parametrize("qual,obj,kind", TARGETS, ids=[t[0] for t in TARGETS])
def test_docstring_documents_every_parameter(qual, obj, kind):
    gaps = _gaps(qual, obj, kind)
    assert not gaps, "\n".join(gaps)


@pytest.mark.parametrize("qual,obj,kind", TARGETS, ids=[t[0] for t in TARGETS])
def test_physical_parameters_state_their_unit(qual, obj, kind):
    gaps = _unit_gaps(qual, obj, kind)
    assert not gaps, "\n".join(gaps)
