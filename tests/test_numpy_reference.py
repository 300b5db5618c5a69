"""The NumPy/SciPy reference of benchmarks/ (the speed baseline) solves the same equations as
the C stepper: both must give the same histories on a short crossing, so the speed
comparison in bench_crossing.py is apples to apples.

The two are independent: the reference assembles the full coupled matrix of beam and train
every step and solves it with SuperLU; the C stepper never forms it (it eliminates the train
and the beam through a Schur complement over the tyres on the beam, with a dense inverse of
the beam's effective matrix).  They share only the inputs (matrices, tyre table, contact
rows), so agreement to rounding checks the C elimination, its bookkeeping of tyres entering
and leaving the beam, the convective damping term and the active-set rule.
"""

import importlib
import sys
from pathlib import Path

import numpy as np
import pytest

import monoslip as ms

S = importlib.import_module(
    "monoslip.crossing.run"
)  # the module; monoslip.simulate is the function

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import numpy_reference as NR  # noqa: E402


def _short_scenario(irregularity=None, element="conforming"):
    """1 car over a 10 m span of 10 elements, entering 0.5 m after the start: 1357 steps of
    1 ms at 60 km/h, every tyre crosses the whole beam."""
    beam = ms.TrackBeam(spans=[10.0], elements_per_span=10, element=element)
    train = ms.Train.hitachi_large(cars=1, load="AW2")
    return S.Scenario(
        beam, train=train, approach=0.5, tail=0.0, reference=False, irregularity=irregularity
    )


def _rel(x, y):
    return np.max(np.abs(x - y)) / np.max(np.abs(x))


def _compare(sc):
    res = S.simulate(sc)
    ref = NR.run(sc)
    np.testing.assert_allclose(ref["time"], res.time, rtol=0, atol=1e-12)
    beam = dict(zip(ref["beam_names"], ref["beam"].T))
    veh = dict(zip(ref["vehicle_names"], ref["vehicle"].T))
    # Displacements, slip and forces: both are direct solves of the same well-conditioned
    # linear system each step (cond(K^) ~ 1e8 on this mesh); the measured difference is
    # ~2e-11 of the peak, so 1e-9 leaves margin for other BLAS builds yet catches any
    # modelling difference (a wrong term changes the histories at 1e-3 or more).
    for name in (
        "beam.midspan.v",
        "beam.midspan.slip",
        "beam.left_support.slip",
        "beam.midspan.N_steel",
    ):
        assert _rel(res.channel(name), beam[name]) < 1e-9, name
    assert _rel(res.channel("tyres.force"), ref["forces"]) < 1e-9
    # Accelerations come out of the Newmark update a = c2 q + ha with c2 = 4e6 s^-2: the
    # rounding of q (|q_v| ~ 0.05 m static pre-deflection, eps 2.2e-16) is amplified to
    # ~4e-11 m/s^2 per step and accumulates over 1357 steps to ~1e-9 m/s^2 against a peak
    # floor acceleration of 0.02-0.2 m/s^2; measured 2e-8 relative, so 2e-7.
    for name in ("car0.floor.mid.ay", "car0.floor.front.ay", "beam.midspan.v_acc"):
        x = res.channel(name)
        y = veh[name] if name in veh else beam[name]
        assert _rel(x, y) < 2e-7, name
    np.testing.assert_array_equal(ref["loss_count"], res.events["loss_count"])
    np.testing.assert_array_equal(ref["tension_count"], res.events["tension_count"])
    return res, ref


def test_smooth_crossing_matches_c_stepper(element):
    res, _ = _compare(_short_scenario(element=element))
    # the case is not trivial: the beam deflects under the car
    assert np.max(np.abs(res.channel("beam.midspan.v"))) > 1e-4


def test_rough_crossing_with_contact_loss_matches_c_stepper(element):
    # strong alignment roughness makes guide/stabilizing tyres lose and regain contact
    irr = ms.Irregularity.iso8608(g0=16e-6, seed=3, alignment_g0=400e-6)
    res, ref = _compare(_short_scenario(irr, element))
    assert res.events["loss_count"].sum() > 0  # the active-set path was exercised
    beam = dict(zip(ref["beam_names"], ref["beam"].T))
    assert _rel(res.channel("beam.midspan.w"), beam["beam.midspan.w"]) < 1e-9
    assert _rel(res.channel("beam.midspan.twist"), beam["beam.midspan.twist"]) < 1e-9


def test_band_to_sparse_matches_dense():
    beam = ms.TrackBeam(spans=[10.0], elements_per_span=4)
    M, K, _ = beam.matrices()
    np.testing.assert_array_equal(NR.band_to_sparse(beam.Kb).toarray(), K)
    np.testing.assert_array_equal(NR.band_to_sparse(beam.Mb).toarray(), M)


def test_bad_steps():
    with pytest.raises(ValueError, match="n_steps"):
        NR.run(_short_scenario(), n_steps=-1)
