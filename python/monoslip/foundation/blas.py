"""BLAS/LAPACK thread control.

The band solves of a time step and the eigenproblems of a beam are small; OpenBLAS's thread
hand-off costs more than the work (measured: half the instructions of a step were thread
waits, and a 692 x 692 eigenproblem took 5.7 s on 2 busy threads against 0.05 s on one).

The limit is process-wide (it is OpenBLAS's setting), so concurrent runs share one
reference-counted hold: the first run to enter sets one thread, the last to leave restores
the previous setting.  A per-call limit would let one thread restore the default while
another is still stepping (measured: two threads then ran no faster than one).

Take the hold in the thread that starts worker threads (``ms.sweep`` does): a limit first
taken inside a worker thread did not always reach OpenBLAS here (the worker then ran on
two BLAS threads, and its eigenvalues differed from the main thread's in the last bits).
"""

from __future__ import annotations

import contextlib
import threading

_LOCK = threading.Lock()
_STATE = {"count": 0, "limiter": None}


@contextlib.contextmanager
def one_thread():
    """Context in which BLAS/LAPACK run on one thread (a no-op without threadpoolctl)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl is an install requirement
        yield
        return
    with _LOCK:
        if _STATE["count"] == 0:
            _STATE["limiter"] = threadpool_limits(limits=1, user_api="blas")
        _STATE["count"] += 1
    try:
        yield
    finally:
        with _LOCK:
            _STATE["count"] -= 1
            if _STATE["count"] == 0:
                _STATE["limiter"].restore_original_limits()
                _STATE["limiter"] = None
