"""Short fuzz campaign over every ``monoslip._core`` entry point (the C core's contract at its boundary).

Oracle: the C core's contract, not its numbers.  Any call (valid, perturbed or absurd) must
either return or raise one of TypeError / ValueError / ArithmeticError / RuntimeError /
MemoryError; it must never crash the interpreter, raise anything else (SystemError would mean
a NULL return without an exception), modify an input array (compared bytewise with a copy
taken before the call), or return a non-finite number silently.  The valid calls are the ones
monoslip.simulate builds (tests/fuzz/fuzz_cases.py); hypothesis drives the random mutator.
The long campaign is scripts/fuzz_campaign.py.
"""

from __future__ import annotations

import random

import fuzz_cases as fc
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytestmark = pytest.mark.filterwarnings(
    "ignore::RuntimeWarning", "ignore::numpy.exceptions.ComplexWarning"
)

# 100 examples per entry point: ~0.3 s each (eig_banded ~2 s: subnormal inputs slow LAPACK) on this machine; the long campaign is the script.
SETTINGS = settings(
    max_examples=100,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=list(HealthCheck),
)


def nonfinite(res) -> bool:
    if isinstance(res, np.ndarray):
        return res.dtype.kind in "fc" and not bool(np.isfinite(res).all())
    if isinstance(res, (tuple, list)):
        return any(nonfinite(x) for x in res)
    if isinstance(res, dict):
        return any(nonfinite(x) for x in res.values())
    return False


def assert_contract(name, call, args, kwargs):
    outcome, error, res = fc.check_call(call, args, kwargs)
    assert error is None, f"{name}: {error}"
    # a successful call must not return inf/NaN silently
    assert not nonfinite(res), f"{name} returned a non-finite value"
    return outcome


@pytest.mark.parametrize("name", fc.ENTRY_POINTS)
def test_valid_calls_succeed(name):
    for variant in range(4):
        call, args, kwargs = fc.base_case(name, variant)
        assert assert_contract(name, call, args, kwargs) == "ok"


@pytest.mark.parametrize("name", fc.ENTRY_POINTS)
@SETTINGS
@given(r=st.randoms(use_true_random=False))
def test_random_mutations_raise_python_errors_only(name, r: random.Random):
    _, call, args, kwargs = fc.random_case(r, name)
    assert_contract(name, call, args, kwargs)


@pytest.mark.parametrize("name,label", [(n, lab) for n, table in fc.CROSS.items() for lab in table])
def test_cross_array_inconsistency_is_refused(name, label):
    """Tables each valid but inconsistent with one another describe no model: refused with a
    ValueError (a shape that disagrees with another array's) for every stepper variant it
    applies to, never handed to the kernels."""
    applied = 0
    for variant in range(4):
        case = fc.cross_case(name, label, variant)
        if case is None:
            continue
        applied += 1
        call, args, kwargs = case
        assert assert_contract(f"{name} {label}", call, args, kwargs) == "ValueError", (
            f"{name} [{label}], variant {variant}: accepted"
        )
    assert applied, f"{label} applies to no variant"


SYSTEMATIC = {
    "float32": lambda a: a.astype(np.float32),
    "int64": lambda a: a.astype(np.int64),
    "float64": lambda a: a.astype(np.float64),
    "object": lambda a: a.astype(object),
    "complex": lambda a: a.astype(np.complex128),
    "noncontig": fc._noncontig,
    "fortran": np.asfortranarray,
    "misaligned": fc._misaligned,
    "byteswap": lambda a: a.byteswap().view(a.dtype.newbyteorder()),
    "empty": lambda a: np.zeros((0,) + a.shape[1:], dtype=a.dtype),
    "nan": lambda a: np.full_like(a, np.nan) if a.dtype.kind == "f" else a,
    "inf": lambda a: np.full_like(a, -np.inf) if a.dtype.kind == "f" else a,
    "huge": lambda a: np.full_like(a, 1e308 if a.dtype.kind == "f" else 2**62),
    "tiny": lambda a: np.full_like(a, 5e-324 if a.dtype.kind == "f" else -(2**62)),
    "zeros": np.zeros_like,
}


@pytest.mark.parametrize("name", fc.ENTRY_POINTS)
def test_every_array_argument_every_perturbation(name):
    """Each array argument in turn gets each perturbation (the rest stay valid); a read-only
    copy of every argument must still be accepted."""
    call, args, kwargs = fc.base_case(name)
    keys = [("a", i) for i, v in enumerate(args) if isinstance(v, np.ndarray)]
    keys += [("k", k) for k, v in kwargs.items() if isinstance(v, np.ndarray)]
    for where, key in keys:
        for label, fn in SYSTEMATIC.items():
            call, args, kwargs = fc.base_case(name)
            holder = args if where == "a" else kwargs
            with np.errstate(all="ignore"):
                holder[key] = fn(holder[key])
            assert_contract(f"{name}[{key}] {label}", call, args, kwargs)
    call, args, kwargs = fc.base_case(name)
    for v in list(args) + list(kwargs.values()):
        if isinstance(v, np.ndarray):
            v.setflags(write=False)
    assert assert_contract(name, call, args, kwargs) == "ok", "read-only inputs rejected"


def test_every_core_function_is_in_the_harness():
    """Every function of ``monoslip._core`` is fuzzed (issue 25 C19: pier_matrices was not)."""
    import types

    from monoslip import _core

    functions = {
        n
        for n in dir(_core)
        if not n.startswith("_") and isinstance(getattr(_core, n), types.BuiltinFunctionType)
    }
    assert functions <= set(fc.ENTRY_POINTS), sorted(functions - set(fc.ENTRY_POINTS))


@pytest.mark.parametrize("length", [1e-300, 1e300])
def test_pier_matrices_checks_its_result(length):
    """Finite inputs whose matrices overflow (EA / L with L = 1e-300 m; the consistent mass's
    rhoA L^3 with L = 1e300 m) are an ArithmeticError, as from every other entry point,
    instead of a matrix of inf returned silently."""
    import monoslip as ms
    from monoslip import _core

    props = ms.PierSection("circle", 1.5).flat()
    with pytest.raises(ArithmeticError, match="pier_matrices: the result is not finite"):
        _core.pier_matrices(props, length)
