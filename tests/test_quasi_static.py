"""The quasi-static reference by influence lines against the per-step band solve (a second
method: the C stepper with quasi_static=1 solves K q = F(t) at every step)."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

import monoslip as ms
from monoslip.studies.sweep import ScenarioSpec

channels_mod = importlib.import_module("monoslip.crossing.channels")
reference_mod = importlib.import_module("monoslip.crossing.reference")
sa = importlib.import_module("monoslip.crossing.stepper")
kinematics = importlib.import_module("monoslip.crossing.kinematics")


def _running_table(sc, f0):
    tt = sc.tyre_table
    run = tt.kind == channels_mod.RUNNING
    return sa.moving_load_table(
        tt.z_offset[run], -f0[run], tt.x_beam[run], tt.y_beam[run], tt.nx[run], tt.ny[run]
    )


def _worst(a, b, probes):
    """Largest difference between two probe histories (n_out, n_probe), per probe relative to
    the largest |value| of the same quantity over all stations (a support's axial force is ~0
    and round-off there is relative to the midspan's)."""
    qty = np.array([p[0].rsplit(".", 1)[1] for p in probes])
    worst = 0.0
    for q in np.unique(qty):
        cols = qty == q
        scale = np.abs(b[:, cols]).max()
        if scale == 0.0:  # accelerations: zero in both (no inertia)
            assert np.abs(a[:, cols]).max() == 0.0
            continue
        worst = max(worst, np.abs(a[:, cols] - b[:, cols]).max() / scale)
    return worst


def _kinematics(sc, z_ref0, n_steps):
    """The scenario's motion from the reference station ``z_ref0`` [m] over ``n_steps``."""
    travel, speed = kinematics.front_travel(sc.speed, sc.park, sc.dt, n_steps)
    return kinematics.Kinematics(np.zeros(0), z_ref0, n_steps, travel, speed, False)


def _compare(sc, table, z_ref0, n_steps):
    probes = channels_mod._beam_probes(sc.beam, sc.stations)
    kin = _kinematics(sc, z_ref0, n_steps)
    a = reference_mod._quasi_static(sc, table, kin, probes)
    b = reference_mod._quasi_static_stepped(sc, table, kin, probes)
    assert np.array_equal(a["time"], b["time"])
    return _worst(a["beam"], b["beam"], probes)


# Bound 1e-8 relative: each method solves with K (condition number 1.2e7 for the default
# beam), so either carries round-off up to ~kappa * eps = 3e-9 relative; measured 2e-10 to
# 5e-10 on these cases.
@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"speed": 120 / 3.6},
        {"decimate": 7},
        {"spans": (30.0, 25.0, 30.0)},
        {"spans": (30.0, 30.0), "continuous": True},
        {"park": True, "approach": -20.0, "tail": 0.3},
    ],
)
def test_influence_lines_match_per_step_solve(kw):
    sc = ScenarioSpec(**{"irregularity": "none", "tail": 0.5, **kw}).build()
    tt = sc.tyre_table
    f0 = 4e4 + 1e3 * np.arange(len(tt))  # distinct forces, so a mixed-up load shows
    assert _compare(sc, _running_table(sc, f0), sc.z_ref0, sc.n_steps) < 1e-8


def test_moving_forces_and_lateral_kinds():
    # loads of several kinds (x, y, nx, ny): vertical, lateral at a side face, eccentric
    sc = ScenarioSpec(irregularity="none", tail=0.2, elements_per_span=12).build()
    table = sa.moving_load_table(
        [0.0, -3.0, -3.0, -7.5],
        [1e5, -2e4, 3e4, 5e4],
        [0.0, 0.4, -0.4, 0.3],
        [0.78, 0.5, 0.5, 1.6],
        [0.0, 1.0, -1.0, 0.0],
        [1.0, 0.0, 0.0, 1.0],
    )
    z_ref0 = -0.5
    n = int(np.ceil((sc.beam.length + 8.5) / sc.speed / sc.dt))
    assert _compare(sc, table, z_ref0, n) < 1e-8


def test_simulated_reference_is_the_influence_line_one():
    sc = ScenarioSpec(tail=0.3).build()
    res = ms.simulate(sc)
    probes = channels_mod._beam_probes(sc.beam, sc.stations)
    table = _running_table(sc, res.events["static_tyre_force"])
    b = reference_mod._quasi_static_stepped(sc, table, sa.kinematics_of(sc), probes)
    disp = [j for j, p in enumerate(probes) if p[3] == channels_mod.SRC_DISP]
    a = np.column_stack([res.reference[probes[j][0]] for j in disp])
    assert _worst(a, b["beam"][:, disp], [probes[j] for j in disp]) < 1e-8


def test_viaduct_probes_match_per_step_solve():
    # a viaduct's pier-top and bearing-force probes are combinations of substructure DOFs
    # (element None, terms); the influence lines must read them as the stepper does.  Same
    # 1e-8 bound as above (either method's kappa * eps round-off).
    sub = dict(
        piers=[None, ms.Pier(elements=2), None],
        bearings=(ms.Bearing.pot(), ms.Bearing.pot(guided=True)),
    )
    sc = ScenarioSpec(
        spans=(20.0, 20.0),
        elements_per_span=4,
        cars=1,
        tail=0.2,
        irregularity="none",
        substructure=sub,
    ).build()
    probes = channels_mod._beam_probes(sc.beam, sc.stations)
    assert any(p[1] is None for p in probes)
    tt = sc.tyre_table
    f0 = 4e4 + 1e3 * np.arange(len(tt))
    table = _running_table(sc, f0)
    a = reference_mod._quasi_static(sc, table, sa.kinematics_of(sc), probes)["beam"]
    b = reference_mod._quasi_static_stepped(sc, table, sa.kinematics_of(sc), probes)["beam"]

    # a vertical load leaves the lateral bearing forces and the pier's uz at round-off
    # (~1e-12 N, ~1e-17 m), so the bearing forces and the pier-top displacements are each
    # compared relative to their largest value over every direction; beam stations per
    # quantity, as in _worst
    def family(name):
        part = name.split(".")[1].rstrip("0123456789")
        return part if part in ("bearing", "pier") else name.rsplit(".", 1)[1]

    family = np.array([family(p[0]) for p in probes])
    disp = np.array([p[3] == channels_mod.SRC_DISP for p in probes])
    for f in np.unique(family[disp]):
        cols = (family == f) & disp
        scale = np.abs(b[:, cols]).max()
        assert np.abs(a[:, cols] - b[:, cols]).max() <= 1e-8 * scale, f
