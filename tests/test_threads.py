"""Concurrency: the C stepper releases the GIL, runs in parallel threads with results equal
to serial runs, and one Stepper used from two threads at once is refused."""

from __future__ import annotations

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import monoslip as ms
from monoslip import _core
from monoslip.crossing import stepper as sa
from monoslip.foundation.blas import one_thread


def _case(k):
    beam = ms.TrackBeam(spans=[12.0], elements_per_span=12, connection=ms.Connection(k))
    sc = ms.Scenario(
        beam=beam,
        train=ms.Train.hitachi_large(cars=1, load="AW2"),
        speed=15.0,
        tail=0.3,
        dt=2e-3,
        irregularity=ms.Irregularity.iso8608(g0=16e-6, seed=3),
    )
    res = ms.simulate(sc)
    return np.concatenate(
        [
            res.channel("beam.midspan.v"),
            res.channel("car0.floor.mid.ay"),
            res.channel("tyres.force").ravel(),
        ]
    )


def test_threads_give_the_serial_results_bit_for_bit():
    # The BLAS thread limit is taken in the thread that starts the pool (as ms.sweep does):
    # a limit taken first inside a worker thread did not always reach OpenBLAS here.
    ks = [1e7, 1e8, 1e9, 1e10, 1e11, 1e12]
    serial = [_case(k) for k in ks]
    with one_thread(), ThreadPoolExecutor(3) as ex:
        threaded = list(ex.map(_case, ks))
    for a, b in zip(serial, threaded):
        np.testing.assert_array_equal(a, b)


def test_one_stepper_from_two_threads_is_refused():
    beam = ms.TrackBeam(spans=[30.0], elements_per_span=30)
    st = sa.build(beam, sa.Integration(dt=1e-3), sa.Motion(-10.0, speed=1.0))
    e = np.zeros(0, dtype=np.int64)
    args = (e, np.zeros((0, _core.ELEM_NDOF)), e, np.zeros((0, 0)), e, False)
    started = threading.Event()

    def long_run():
        started.set()
        st.run(100_000, 1000, *args)

    t = threading.Thread(target=long_run)
    t.start()
    started.wait()
    refused = []
    deadline = time.monotonic() + 5.0
    while t.is_alive() and time.monotonic() < deadline and not refused:
        try:
            st.run(1, 1, *args)
        except RuntimeError as exc:
            refused.append(str(exc))
        time.sleep(0.001)
    t.join()
    assert refused and "already running" in refused[0]
    # after the other thread has finished the same stepper runs again
    out = st.run(10, 1, *args)
    assert out["time"].shape == (11,)
