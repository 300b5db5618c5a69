"""What a run records: the probes of the beam and vehicle channels, and the unit of every
channel and summary key."""

from __future__ import annotations

import numpy as np

from .. import _core
from ..assessment.fatigue import CHANNEL_UNITS as FATIGUE_CHANNEL_UNITS
from ..assessment.fatigue import SUMMARY_UNITS as FATIGUE_SUMMARY_UNITS
from ..model.beam import F_DU1, F_DU2, F_SLIP0, F_TZ, F_V, F_W, TrackBeam
from ..model.substructure import channel_probes
from ..model.vehicle import Train
from .scenario import Scenario, _station

SRC_DISP, SRC_VEL, SRC_ACC = 0, 1, 2
RUNNING, GUIDE, STABILIZING = 0, 1, 2


# -- channels ------------------------------------------------------------------------------


def _station_rows(beam: TrackBeam, z: float, prefer_span: int | None = None):
    """Element index and field rows at station z, inside span ``prefer_span`` when z is a
    support shared by two spans."""
    e, xi = beam._locate_in_span([z], prefer_span)
    e, xi = int(e[0]), float(xi[0])
    return e, _core.field_rows(beam.props, beam.lines, float(beam.elem_length[e]), xi)


def _beam_probes(beam: TrackBeam, stations: dict):
    """Probe definitions: list of (channel name, element, row, source)."""
    probes = []
    n_lines = beam.lines.shape[0]
    k_lines = beam.lines[:, 0]
    EA = (beam.section.concrete.EA, beam.section.steel.EA)
    for name, where in stations.items():
        z, span = _station(where)
        e, R = _station_rows(beam, float(z), None if span is None else int(span))
        slip = R[F_SLIP0 : F_SLIP0 + n_lines]
        rows = {
            "v": (R[F_V], SRC_DISP),
            "w": (R[F_W], SRC_DISP),
            "twist": (R[F_TZ], SRC_DISP),
            "v_acc": (R[F_V], SRC_ACC),
            "w_acc": (R[F_W], SRC_ACC),
            "slip": (slip.mean(axis=0), SRC_DISP),
            "connector_force": (k_lines @ slip, SRC_DISP),
            "N_concrete": (EA[0] * R[F_DU1], SRC_DISP),
            "N_steel": (EA[1] * R[F_DU2], SRC_DISP),
        }
        for q, (row, src) in rows.items():
            probes.append((f"beam.{name}.{q}", e, row, src))
    return probes + channel_probes(beam)  # pier tops and bearing forces of a Viaduct


COUPLER_DELTA, COUPLER_RATE = ".elongation", ".elongation_rate"  # internal probe suffixes


def _vehicle_probes(train: Train, floor_height: float, dofs: bool = True):
    """Vehicle channels: every DOF's displacement, velocity and acceleration
    '<dof name>.<q|v|a>' ([m, rad], [m/s, rad/s], [m/s^2, rad/s^2]; DOF names of
    :meth:`Train.dof_names`), floor-point accelerations of every car body above each bogie
    (the outermost bodies other than the car body) and at mid-car
    'car<i>.floor.<front|mid|rear>.<ay|ax>' (vertical, lateral) [m/s^2], and each coupler's
    longitudinal elongation and its rate (combined into 'coupler<i>.force' by the result)."""
    names = train.dof_names()
    index = {n: i for i, n in enumerate(names)}
    probes = []
    for i, name in enumerate(names if dofs else ()):
        row = np.zeros(train.n_dof)
        row[i] = 1.0
        for suffix, src in ((".q", SRC_DISP), (".v", SRC_VEL), (".a", SRC_ACC)):
            probes.append((name + suffix, row, src))
    for ci, car in enumerate(train.cars):
        body = car.bodies[0]
        pre = f"car{ci}."
        bogie_z = [b.cg[2] for b in car.bodies[1:]] or [body.cg[2]]
        points = {"front": max(bogie_z) - body.cg[2], "mid": 0.0, "rear": min(bogie_z) - body.cg[2]}
        dy = floor_height - body.cg[1]
        for where, dz in points.items():
            vert = np.zeros(train.n_dof)
            lat = np.zeros(train.n_dof)
            # displacement of a body point: t + w x d, w = (pitch, yaw, roll), d = (0, dy, dz)
            for dof, coef, row in (
                ("bounce", 1.0, vert),
                ("pitch", -dz, vert),
                ("sway", 1.0, lat),
                ("yaw", dz, lat),
                ("roll", -dy, lat),
            ):
                key = f"{pre}{body.name}.{dof}"
                if key in index:
                    row[index[key]] += coef
            probes.append((f"car{ci}.floor.{where}.ay", vert, SRC_ACC))
            probes.append((f"car{ci}.floor.{where}.ax", lat, SRC_ACC))
    for j, row in enumerate(train._coupler_rows()):
        probes.append((f"coupler{j}{COUPLER_DELTA}", row, SRC_DISP))
        probes.append((f"coupler{j}{COUPLER_RATE}", row, SRC_VEL))
    return probes


def _channel_kind(name: str) -> str | None:
    """Quantity group of a main channel, or None."""
    if name.startswith("beam.") and name.endswith((".v", ".w")):
        return "displacement"
    if name.startswith("beam.") and name.endswith(".slip"):
        return "slip"
    if name.startswith("car") and ".floor.mid." in name:
        return "acceleration"
    if name == "tyres.force":
        return "force"
    return None


def _fatigue_probes(sc: Scenario) -> tuple[list, dict | None]:
    """The fatigue channels' probes and inputs (none unless the connection has a stud
    layout or the scenario a FatigueCheck)."""
    if sc.beam.connection.studs is None and sc.fatigue is None:
        return [], None
    from ..assessment.fatigue import along_probes

    return along_probes(sc.beam, lambda b, z, sp: _station_rows(b, z, sp), SRC_DISP)


COMFORT_KEYS = (
    "sperling_v",
    "sperling_l",
    "aw_v",
    "aw_l",
    "av",
    "vdv_v",
    "vdv_l",
    "mtvv_v",
    "mtvv_l",
)

_CHANNEL_UNITS = {
    "v": "m",
    "w": "m",
    "twist": "rad",
    "v_acc": "m/s^2",
    "w_acc": "m/s^2",
    "slip": "m",
    "connector_force": "N/m",
    "N_concrete": "N",
    "N_steel": "N",
    "ay": "m/s^2",
    "ax": "m/s^2",
    "force": "N",
    "position": "m",
    "speed": "m/s",
    # a Viaduct's pier caps and bearings (docs/theory.md section 11.1)
    "ux": "m",
    "uy": "m",
    "uz": "m",
    "rz": "rad",
    "ux_acc": "m/s^2",
    "uy_acc": "m/s^2",
    "uz_acc": "m/s^2",
    "vertical": "N",
    "lateral": "N",
    "longitudinal": "N",
    "torsion": "N m",
    "rotation_x": "N m",
    "rotation_y": "N m",
    "vertical_dashpot": "N",
    "lateral_dashpot": "N",
    "longitudinal_dashpot": "N",
    "torsion_dashpot": "N m",
    "rotation_x_dashpot": "N m",
    "rotation_y_dashpot": "N m",
}
_DOF_UNITS = {"surge": "m", "sway": "m", "bounce": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}
_SUMMARY_UNITS = {
    "alpha_L": "-",
    "error_vs_exact": "-",
    "impact_factor": "-",
    "sperling_v": "-",
    "sperling_l": "-",
    "aw_v": "m/s^2",
    "aw_l": "m/s^2",
    "av": "m/s^2",
    "mtvv_v": "m/s^2",
    "mtvv_l": "m/s^2",
    "vdv_v": "m/s^1.75",
    "vdv_l": "m/s^1.75",
    "unloading_margin": "-",
    "side_tyre_unloading_margin": "-",
    "min_force": "N",
    "max_force": "N",
    "contact_losses": "-",
    "running_liftoff_steps": "-",
}


def channel_unit(name: str) -> str:
    """SI unit of a channel, e.g. 'm' for 'beam.midspan.v', 'rad/s^2' for
    'car0.body.pitch.a'."""
    parts = name.split(".")
    if len(parts) >= 2 and parts[-2] in _DOF_UNITS and parts[-1] in ("q", "v", "a"):
        base = _DOF_UNITS[parts[-2]]
        return {"q": base, "v": f"{base}/s", "a": f"{base}/s^2"}[parts[-1]]
    if parts[0] == "along":  # the fatigue channels along the beam
        return FATIGUE_CHANNEL_UNITS[parts[-1]]
    if parts[-1] in _CHANNEL_UNITS:
        return _CHANNEL_UNITS[parts[-1]]
    raise KeyError(f"no unit known for channel {name!r}")


def summary_unit(key: str) -> str:
    """SI unit of a summary entry ('-' for ratios and counts), e.g. 'm' for
    'beam.midspan.v.peak'."""
    last = key.rsplit(".", 1)[-1]
    if key.startswith("fatigue.") and last in FATIGUE_SUMMARY_UNITS:
        return FATIGUE_SUMMARY_UNITS[last]
    if last in _SUMMARY_UNITS:
        return _SUMMARY_UNITS[last]
    if last in ("peak", "dynamic"):
        return channel_unit(key.rsplit(".", 1)[0])
    raise KeyError(f"no unit known for summary key {key!r}")
