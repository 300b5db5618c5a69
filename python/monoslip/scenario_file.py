"""Scenario files (TOML): sections ``[beam]``, ``[train]``, ``[run]``, ``[irregularity]``,
``[fatigue]``, ``[sweep]``.  Every key has a unit and a default (the embedded default
scenario, docs/scenario_file.md); an unknown section or key, or an out-of-range value, is an
error that names the key.

The table :data:`KEYS` is the reference: ``docs/scenario_file.md`` and the shipped
``monoslip/data/default_scenario.toml`` (``monoslip run --print-scenario``) are generated
from it.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np

from . import _validate as check
from .recipe import ScenarioSpec
from .regions import DEFAULT_SLIP_METRICS

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


@dataclass(frozen=True)
class Key:
    """One scenario-file key: where it goes, its unit, default and meaning."""

    field: str
    unit: str
    default: object
    help: str


KEYS = {
    "beam": {
        "spans": Key("spans", "m", [30.0], "span lengths, each > 0"),
        "elements_per_span": Key("elements_per_span", "-", 30, "elements per span, 1..2000"),
        "connection_stiffness": Key("connection_stiffness", "N/m^2", 1.3e9,
                                    "connection stiffness per unit length (all stud lines), >= 0"),
        "stud_lines": Key("connection_lines", "-", 2, "1 (smeared line) or 2 (over the webs)"),
        "damping_ratio": Key("damping_ratio", "-", 0.02, "Rayleigh damping ratio, [0, 1)"),
        "damping_frequency": Key("damping_frequency", "Hz", 20.0,
                                 "second Rayleigh anchor frequency, > 0"),
        "continuous": Key("continuous", "-", False, "one beam continuous over the spans"),
        "nonstructural_mass": Key("nonstructural_mass", "kg/m", 0.0, "equipment mass, >= 0"),
        "axial_inertia": Key("axial_inertia", "-", True, "include the layers' axial inertia"),
        "rotary_inertia": Key("rotary_inertia", "-", False, "include rotary inertia"),
        "element": Key("element", "-", "conforming",
                       "'conforming' (34 DOFs, C1 twist) or 'paper' (the seed's 32 DOFs)"),
    },
    "train": {
        "preset": Key("", "-", "hitachi_large", "car preset (only 'hitachi_large')"),
        "cars": Key("cars", "-", 4, "number of cars, 1..100"),
        "load": Key("load", "-", "AW2", "load case: 'AW0', 'AW2' or 'AW3'"),
    },
    "run": {
        "speed": Key("speed", "m/s", 60.0 / 3.6,
                     "train speed, > 0; speed dt <= shortest element / 2"),
        "speed_kmh": Key("speed", "km/h", 60.0,
                         "train speed in km/h (instead of speed), > 0"),
        "dt": Key("dt", "s", 1e-3, "time step, (0, 0.05]"),
        "approach": Key("approach", "m", None, "rigid approach run (default: one car length); "
                        "negative: the train starts that far onto the beam; >= -beam length"),
        "tail": Key("tail", "s", 2.0, "free-vibration time after the train has left, >= 0"),
        "gamma": Key("gamma", "-", 0.5, "Newmark gamma, [0.5, 1]"),
        "beta": Key("beta", "-", 0.25, "Newmark beta, [(gamma + 1/2)^2 / 4, 1/2]"),
        "decimate": Key("decimate", "-", 1, "keep every n-th step in the outputs, >= 1"),
        "g": Key("g", "m/s^2", 9.81, "gravity, >= 0"),
        "floor_height": Key("floor_height", "m", 1.1, "floor points above the running surface, [0, 5]"),
        "reference": Key("reference", "-", True, "also run the quasi-static reference"),
        "method": Key("method", "-", "exact", "'exact', 'modal' or 'partitioned'"),
        "n_modes": Key("n_modes", "-", None, "modal: beam modes kept, >= 1"),
        "modal_cutoff": Key("modal_cutoff", "Hz", None, "modal: keep modes up to this, > 0"),
        "static_correction": Key("static_correction", "-", True,
                                 "modal: static correction of the truncated modes"),
        "tol": Key("tol", "-", 1e-9, "partitioned: tyre-force tolerance, > 0"),
        "max_iter": Key("max_iter", "-", 50, "partitioned: iterations per step, >= 1"),
        "integrator": Key("integrator", "-", "newmark", "'newmark' or 'generalized-alpha'"),
        "rho_inf": Key("rho_inf", "-", 0.8, "generalised-alpha spectral radius, [0, 1]"),
        "park": Key("park", "-", False, "a train parked on the beam (no crossing)"),
    },
    "irregularity": {
        "kind": Key("irregularity", "-", "iso8608", "'iso8608' or 'none'"),
        "g0": Key("g0", "m^3", 16e-6, "ISO 8608 G0 of the running surface, >= 0"),
        "alignment_g0": Key("alignment_g0", "m^3", 4e-6, "ISO 8608 G0 of the side faces, >= 0"),
        "seed": Key("seed", "-", 1, "random seed, integer >= 0"),
        "wavelengths": Key("wavelengths", "m", [0.5, 80.0], "band (shortest, longest), > 0"),
        "n_harmonics": Key("n_harmonics", "-", 2048, "harmonics per profile, >= 1"),
    },
    "fatigue": {
        "stud_diameter": Key("", "m", None, "stud shank diameter, [0.010, 0.030]; gives the "
                             "connection a stud layout (fatigue is then checked)"),
        "stud_spacing": Key("", "m", None, "row spacing, > 0; sets the connection stiffness "
                            "(instead of [beam] connection_stiffness)"),
        "studs_per_row": Key("", "-", 2, "studs per row in each line, 1..10"),
        "stud_stiffness": Key("", "N/m", 1e8, "slip modulus of one stud, > 0 (EN 1994-1-1 "
                              "A.3(4))"),
        "stud_fu": Key("", "Pa", 450e6, "stud steel ultimate strength, [300e6, 600e6]"),
        "trains_per_day": Key("", "1/day", 360.0, "passages per day, > 0"),
        "years": Key("", "years", 100.0, "design life, > 0"),
        "bottom_flange_category": Key("", "Pa", 80e6, "EN 1993-1-9 detail category of the "
                                      "bottom flange, [36e6, 160e6]"),
        "top_flange_category": Key("", "Pa", 80e6, "detail category of the top flange (stud "
                                   "welds), [36e6, 160e6]"),
        "stud_category": Key("", "Pa", 90e6, "stud reference strength dtau_c, > 0"),
        "gamma_Ff": Key("", "-", 1.0, "partial factor on fatigue loads, [1, 2]"),
        "gamma_Mf": Key("", "-", 1.35, "partial factor on steel details, [1, 2]"),
        "gamma_Mf_s": Key("", "-", 1.0, "partial factor on studs, [1, 2]"),
        "response": Key("", "-", "dynamic", "'dynamic' or 'quasi-static' histories"),
    },
    "sweep": {
        "stiffness_min": Key("", "N/m^2", 1e5, "smallest connection stiffness, > 0"),
        "stiffness_max": Key("", "N/m^2", 1e11, "largest connection stiffness, > min"),
        "stiffness_count": Key("", "-", 61, "log-spaced stiffnesses, 2..10000"),
        "stiffness": Key("", "N/m^2", None, "explicit stiffness list (instead of min/max/count), >= 2 values >= 0"),
        "metrics": Key("", "-", list(DEFAULT_SLIP_METRICS), "summary keys of the slip study"),
        "tol": Key("", "-", 0.01, "relative tolerance of the smooth region, (0, 1)"),
        "full_grid": Key("", "-", False, "run every grid point (true) instead of the adaptive "
                         "search for the critical stiffness (false)"),
    },
}


@dataclass
class ScenarioFile:
    """A parsed scenario file: the scenario recipe and the sweep settings."""

    spec: ScenarioSpec
    stiffness: np.ndarray
    metrics: list = field(default_factory=lambda: list(DEFAULT_SLIP_METRICS))
    tol: float = 0.01
    source: str = "<default>"
    full_grid: bool = False


def _type_check(section: str, key: str, value, default):
    where = f"[{section}] {key}"
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f"{where} must be true or false, got {value!r}")
    elif isinstance(default, (int, float)) or default is None:
        if key in ("spans", "wavelengths", "stiffness"):
            pass
        elif isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{where} must be a number, got {value!r}")
    elif isinstance(default, str) and not isinstance(value, str):
        raise ValueError(f"{where} must be a string, got {value!r}")
    elif isinstance(default, list) and not isinstance(value, list):
        raise ValueError(f"{where} must be a list, got {value!r}")


def parse(data: dict, source: str = "<dict>") -> ScenarioFile:
    """Scenario from the parsed TOML tables ``data``."""
    values: dict = {}
    sweep: dict = {}
    fat: dict = {}
    for section, table in data.items():
        if section not in KEYS:
            raise ValueError(f"{source}: unknown section [{section}] (allowed: "
                             f"{', '.join('[' + s + ']' for s in KEYS)})")
        if not isinstance(table, dict):
            raise ValueError(f"{source}: [{section}] must be a table")
        for key, value in table.items():
            if key not in KEYS[section]:
                raise ValueError(f"{source}: unknown key {key!r} in [{section}] (allowed: "
                                 f"{', '.join(KEYS[section])})")
            k = KEYS[section][key]
            _type_check(section, key, value, k.default)
            if section == "sweep":
                sweep[key] = value
            elif section == "fatigue":
                fat[key] = value
            elif section == "train" and key == "preset":
                if value != "hitachi_large":
                    raise ValueError(f"[train] preset = {value!r}: only 'hitachi_large'")
            elif section == "run" and key == "speed_kmh":
                if "speed" in table:
                    raise ValueError("[run]: give speed (m/s) or speed_kmh (km/h), not both")
                values["speed"] = float(value) / 3.6
            elif key in ("spans", "wavelengths"):
                values[k.field] = tuple(value)
            else:
                values[k.field] = value
    try:
        values.update(_fatigue_values(fat, values))
        spec = ScenarioSpec(**values)
    except (TypeError, ValueError) as exc:
        msg = str(exc).removeprefix("ScenarioSpec.")
        where = next((f"[{sec}] {name}" for sec, keys in KEYS.items()
                      for name, k in keys.items() if k.field and msg.startswith(k.field)), None)
        raise ValueError(f"{source}: {where + ': ' if where else ''}{msg}") from None
    if "stiffness" in sweep:
        if any(s in sweep for s in ("stiffness_min", "stiffness_max", "stiffness_count")):
            raise ValueError("[sweep]: give stiffness or stiffness_min/max/count, not both")
        stiff = check.real_array("[sweep] stiffness", sweep["stiffness"], "N/m^2", ndim=1,
                                 low=0.0, min_len=2)
    else:
        lo, hi = check.band("[sweep] (stiffness_min, stiffness_max)",
                            (sweep.get("stiffness_min", 1e5), sweep.get("stiffness_max", 1e11)),
                            "N/m^2")
        n = check.integer("[sweep] stiffness_count", sweep.get("stiffness_count", 61), low=2,
                          high=10000)
        stiff = np.logspace(np.log10(lo), np.log10(hi), n)
    tol = check.real("[sweep] tol", sweep.get("tol", 0.01), "-", low=0.0, high=1.0,
                     low_open=True, high_open=True)
    metrics = list(sweep.get("metrics", DEFAULT_SLIP_METRICS))
    if not metrics or not all(isinstance(m, str) for m in metrics):
        raise ValueError("[sweep] metrics must be a non-empty list of summary keys")
    return ScenarioFile(spec=spec, stiffness=stiff, metrics=metrics, tol=tol, source=source,
                        full_grid=bool(sweep.get("full_grid", False)))


_STUD_KEYS = {"stud_diameter": "diameter", "stud_spacing": "spacing",
              "studs_per_row": "per_row", "stud_stiffness": "stud_stiffness", "stud_fu": "fu"}


def _fatigue_values(fat: dict, values: dict) -> dict:
    """ScenarioSpec fields of the [fatigue] table: studs (and the stiffness they give) and a
    FatigueCheck."""
    from .beam import Studs
    from .fatigue import FatigueCheck

    out: dict = {}
    studs = {_STUD_KEYS[k]: v for k, v in fat.items() if k in _STUD_KEYS}
    if studs and "diameter" not in studs:
        changed = [k for k in fat if k in _STUD_KEYS and fat[k] != KEYS["fatigue"][k].default]
        if changed:
            raise ValueError(f"[fatigue] {', '.join(changed)}: the stud keys need "
                             "stud_diameter [m]")
        studs = {}  # the defaults of the shipped file: no stud layout
    if studs:
        if "spacing" in studs and "connection_stiffness" in values:
            raise ValueError("[fatigue] stud_spacing and [beam] connection_stiffness both set "
                             "the connection stiffness: give one")
        lines = int(values.get("connection_lines", 2))
        try:
            st = Studs(**{"spacing": 1.0, **studs}, lines=lines)
        except (TypeError, ValueError) as exc:
            name = str(exc).split(" ")[0].removeprefix("Studs.")
            key = next((k for k, f in _STUD_KEYS.items() if f == name), name)
            raise ValueError(f"[fatigue] {key}: {exc}") from None
        if "spacing" in studs:
            out["connection_stiffness"] = st.stiffness
        out["studs"] = st
    rest = {k: v for k, v in fat.items() if k not in _STUD_KEYS}
    if rest:
        try:
            fc = FatigueCheck(**rest)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"[fatigue] {str(exc).removeprefix('FatigueCheck.')}") from None
        if fc != FatigueCheck():  # the defaults are no setting (as no [fatigue] at all)
            out["fatigue"] = fc
    return out


def load(path) -> ScenarioFile:
    """Read a scenario file (TOML); None gives the embedded default scenario."""
    if path is None:
        return parse({}, "<default>")
    path = check.path("path", path, exists=True)
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None
    return parse(data, str(path))


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(value)


#: Keys the default file leaves commented out: an alternative to another key.
_ALTERNATIVES = {("run", "speed_kmh"), ("sweep", "stiffness")}


def default_toml() -> str:
    """The embedded default scenario as a TOML scenario file: every key at its default with
    its unit and meaning as a comment; keys without a default (None) and alternatives to
    another key are commented out. ``monoslip/data/default_scenario.toml`` holds this text."""
    lines = ["# monoslip default scenario: every key at its default (units SI; see",
             "# docs/scenario_file.md). Copy, edit, and pass the file to `monoslip run` or",
             "# `monoslip sweep`. Generated by monoslip.scenario_file.default_toml()."]
    for section, keys in KEYS.items():
        lines += ["", f"[{section}]"]
        for name, k in keys.items():
            lines.append(f"# {k.help} [{k.unit}]")
            if k.default is None:
                lines.append(f"# {name} = ")
            elif (section, name) in _ALTERNATIVES:
                lines.append(f"# {name} = {_toml_value(k.default)}")
            else:
                lines.append(f"{name} = {_toml_value(k.default)}")
    return "\n".join(lines) + "\n"


def default_file_text() -> str:
    """The shipped default scenario file (``monoslip/data/default_scenario.toml``)."""
    from importlib.resources import files

    return files("monoslip").joinpath("data", "default_scenario.toml").read_text()


def reference_markdown() -> str:
    """Markdown table of every key (docs/scenario_file.md)."""
    lines = ["# Scenario file reference", "",
             "TOML; every key is optional, defaults give the embedded default scenario. "
             "Units are SI.", ""]
    for section, keys in KEYS.items():
        lines += [f"## [{section}]", "", "| key | unit | default | meaning |",
                  "| --- | --- | --- | --- |"]
        for name, k in keys.items():
            lines.append(f"| `{name}` | {k.unit} | `{k.default!r}` | {k.help} |")
        lines.append("")
    return "\n".join(lines)
