"""The exact stepper skips the update of the beam (of each span in series) while no tyre or load
has reached it and it is exactly at rest; the results are bit for bit those of a run that
updates every span at every step (second method: the same run with a zero-force moving load
on the last span from the first step, which marks the whole beam as reached and adds exactly
nothing to the load vector)."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from monoslip.studies.sweep import ScenarioSpec

channels_mod = importlib.import_module("monoslip.crossing.channels")
sa = importlib.import_module("monoslip.crossing.stepper")


def _run(sc, extra_load: bool):
    beam, train, tt = sc.beam, sc.train, sc.tyre_table
    # a zero force on the last span at t = 0 (it moves with the train)
    load = (
        sa.moving_load_table(
            [beam.length - 0.5 - sc.z_ref0], [0.0], 0.0, beam.section.y_ref, 0.0, 1.0
        )
        if extra_load
        else np.zeros((0, 6))
    )
    grid = sc.irregularity.grid(
        sc.z_ref0 + float(tt.z_offset.min()) - 1.0,
        sc.z_ref0 + float(tt.z_offset.max()) + sc.speed * sc.duration + 1,
    )
    st = sa.build(
        beam,
        sa.integration_of(sc),
        sa.Motion.of(sa.kinematics_of(sc)),
        vehicle=sa.VehicleTables.of(train, tt, sc.g, profiled=True),
        loads=load,
        profile=sa.TrackProfile.of(grid),
    )
    probes = channels_mod._beam_probes(beam, sc.stations)
    return sa.run(
        st, sc.n_steps, 1, probes, channels_mod._vehicle_probes(train, sc.floor_height), True
    )


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"spans": (20.0, 20.0)},
        {"spans": (15.0, 20.0, 15.0)},
        {"spans": (20.0, 20.0), "continuous": True},
        {"spans": (20.0, 20.0, 20.0), "approach": -8.0},
    ],
)
def test_skipping_the_idle_beam_is_bit_identical(kw):
    sc = ScenarioSpec(**{"cars": 1, "tail": 0.2, "elements_per_span": 10, **kw}).build()
    a, b = _run(sc, False), _run(sc, True)
    for key in ("time", "beam", "vehicle", "forces", "loss_count", "tension_count"):
        assert np.array_equal(a[key], b[key]), key
    if sc.approach < 0:  # started on the beam: the first span is loaded from the start
        return
    # the approach really was skipped: the beam is exactly at rest until the first tyre, and
    # a later span in series until the train reaches it
    first = np.argmax(np.any(a["beam"] != 0.0, axis=1))
    assert first > 100 and np.all(a["beam"][:first] == 0.0)
    probes = channels_mod._beam_probes(sc.beam, sc.stations)
    last = [j for j, p in enumerate(probes) if p[0].startswith(f"beam.span{len(sc.beam.spans)}_")]
    if last and not sc.beam.continuous:
        assert np.argmax(np.any(a["beam"][:, last] != 0.0, axis=1)) > first + 100
