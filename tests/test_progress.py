"""Long runs show progress (issue 25, C20): ``simulate(progress=...)`` and ``monoslip run``
show a tqdm bar of the time steps, the stepper driven in pieces between the updates.

The oracle of every result here is the same run in one ``Stepper.run`` call: the pieces must
give it bit for bit (the stepper's periodic work, the guard scan and the resync, is counted
from the start of each call, so the pieces are multiples of ``_core.STEP_CYCLE``).
"""

from __future__ import annotations

import numpy as np
import pytest

import monoslip as ms
from monoslip import _core
from monoslip.crossing import run as run_module
from monoslip.crossing import stepper as door
from monoslip.interfaces import cli
from monoslip.model.vehicle import Train
from monoslip.verification.cases.harness import quarter_car
from monoslip.verification.cases.harness import train_stepper as stepper_for
from test_stepper_numerics import make_beam


class Recorder:
    """A stand-in tqdm bar: the updates it was given."""

    def __init__(self, total, *args, **kwargs):
        self.total, self.steps = total, []
        BARS.append(self)

    def update(self, n):
        self.steps.append(n)

    def close(self):
        pass


BARS: list[Recorder] = []


@pytest.fixture
def bars(monkeypatch):
    BARS.clear()
    monkeypatch.setattr(run_module, "bar", Recorder)
    return BARS


def _same(a: ms.Result, b: ms.Result) -> None:
    assert a.channels.keys() == b.channels.keys()
    for k in a.channels:
        assert np.array_equal(a.channels[k], b.channels[k], equal_nan=True), k
    assert np.array_equal(a.time, b.time)


@pytest.mark.parametrize(
    "options",
    [
        dict(spans=(20.0,), cars=1),
        dict(spans=(20.0,), cars=1, method="modal", n_modes=12, decimate=3),
        dict(spans=(20.0,), cars=1, integrator="generalized-alpha", rho_inf=0.8),
        dict(spans=(20.0, 20.0), cars=1, method="window"),
    ],
)
def test_progress_gives_the_one_call_results_bit_for_bit(bars, monkeypatch, options):
    """progress=True drives the stepper in pieces of 64 steps (forced small here, so every
    run has many) and reports each; the channels equal the run without progress."""
    monkeypatch.setattr(door, "progress_chunk", lambda n_dof: _core.STEP_CYCLE)
    sc = ms.ScenarioSpec(elements_per_span=8, tail=0.3, **options).build()
    plain = ms.simulate(sc)
    assert not bars  # progress=False (the default) opens no bar
    shown = ms.simulate(sc, progress=True)
    _same(plain, shown)
    (bar,) = bars
    # every step reported once, in pieces of at most the cycle (lcm with decimate = 1 here;
    # decimate is applied after the run, the stepper runs at full rate)
    assert bar.total == sc.n_steps == sum(bar.steps)
    assert len(bar.steps) >= sc.n_steps // _core.STEP_CYCLE
    assert max(bar.steps) <= _core.STEP_CYCLE


def test_auto_shows_the_bar_only_for_a_long_run(bars, monkeypatch):
    """'auto' opens the bar when n_steps x DOFs x SECONDS_PER_STEP_DOF > 3 s: a short run
    opens none; with the cost per step and DOF set so that this run is expected to take
    n_steps x n_dof x (4 / (n_steps x n_dof)) = 4 s > 3 s, it opens one."""
    sc = ms.ScenarioSpec(spans=(20.0,), cars=1, elements_per_span=8, tail=0.1).build()
    ms.simulate(sc, progress="auto")
    assert not bars
    monkeypatch.setattr(door, "SECONDS_PER_STEP_DOF", 4.0 / (sc.n_steps * sc.beam.n_dof))
    ms.simulate(sc, progress="auto")
    assert len(bars) == 1 and sum(bars[0].steps) == sc.n_steps
    with pytest.raises(ValueError, match="progress must be True, False or 'auto'"):
        ms.simulate(sc, progress="yes")


def test_a_runaway_in_a_piece_names_the_step_of_the_whole_run():
    """The guard counts steps from the start of each Stepper.run call; a blow-up in a later
    piece must still report the step (and message) of the one-call run."""
    beam = make_beam(0.02)
    train = Train([quarter_car()])
    s = beam.section
    tt = train.tyres(y_top=s.y_top, x_ref=s.x_ref, y_ref=s.y_ref)
    z_ref0 = -1.0 - float(tt.z_offset.max())
    cv = np.ascontiguousarray(-2e6 * np.eye(train.n_dof))  # energy pumped in: blows up late
    nothing = (np.zeros(0, np.int64), np.zeros((0, _core.ELEM_NDOF)), np.zeros(0, np.int64))
    rows = (np.zeros((0, train.n_dof)), np.zeros(0, np.int64))

    def blow_up(progress):
        st, _ = stepper_for(beam, train, 20.0, 1e-3, z_ref0, Cv=cv)
        with pytest.raises(ms.RunawayError) as info:
            door.drive([door.Leg(st, 20_000, nothing)], *rows, False, progress=progress)
        return info.value

    whole = blow_up(None)
    pieces = blow_up(door.Progress(lambda n: None, _core.STEP_CYCLE))
    assert whole.step > _core.STEP_CYCLE  # the blow-up is past the first piece
    assert (pieces.step, str(pieces)) == (whole.step, str(whole))
    assert pieces.time == whole.time and pieces.value == whole.value


def test_a_sweep_shows_no_bar_per_case(bars):
    """A sweep's own bar counts cases; its runs open no bar of their own."""
    ms.sweep(
        ms.ScenarioSpec(spans=(20.0,), cars=1, elements_per_span=8, tail=0.1),
        connection_stiffness=[1e8, 1e9],
        progress=True,
    )
    assert not bars


def test_monoslip_run_shows_progress_unless_quiet(bars, monkeypatch, tmp_path):
    """`monoslip run` passes progress='auto' (a bar for a run expected to exceed 3 s, here
    made so by the cost per step), `--quiet` passes False."""
    monkeypatch.setattr(door, "SECONDS_PER_STEP_DOF", 1.0)
    f = tmp_path / "s.toml"
    f.write_text("[beam]\nspans = [20.0]\nelements_per_span = 8\n[run]\ntail = 0.1\n")
    assert cli.main(["run", str(f), "--out", str(tmp_path / "a")]) == 0
    assert len(bars) == 1
    assert cli.main(["run", str(f), "--out", str(tmp_path / "b"), "--quiet"]) == 0
    assert len(bars) == 1
