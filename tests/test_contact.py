"""Tyre–beam contact rows and tyre forces (csrc/contact.c).

Oracle: the element's interpolation written here from its definition (docs/theory.md §2.2, §7 and the
DOF layout documented in element.h): v, w quintic Hermite with value and slope at ξ = −1, 0,
1; θz quintic Hermite too in the conforming element, cubic (value at −1, 0, 1 and slope at
0) in the paper's.  The shape polynomials are obtained by solving the interpolation
conditions with numpy, not copied from the C tables.
"""

import numpy as np
import pytest

from monoslip import _core

# DOF layout of element.h
NODE_I = ["u1", "u2", "v", "w", "tx", "ty", "tz", "b1", "b2"]
NODE_K = ["u1", "u1'", "u2", "u2'", "v", "w", "tx", "ty", "tz", "tz'", "b1", "b1'", "b2", "b2'"]
LAYOUT = (
    [f"{n}_i" for n in NODE_I]
    + [f"{n}_k" for n in NODE_K]
    + [f"{n}_j" for n in NODE_I]
    + ["tz'_i", "tz'_j"]
)
KINDS = {"conforming": _core.ELEM_CONFORMING, "paper": _core.ELEM_PAPER}
IDX = {n: i for i, n in enumerate(LAYOUT)}


def quintic_basis():
    """Coefficients (power 0..5) of the 6 shapes for conditions value/slope at -1, 0, 1."""
    A = []
    for x0 in (-1.0, 0.0, 1.0):
        A.append([x0**p for p in range(6)])
        A.append([p * x0 ** (p - 1) if p else 0.0 for p in range(6)])
    return np.linalg.solve(np.array(A), np.eye(6))  # column a: shape a


def cubic_basis():
    """value at -1, value at 0, slope at 0, value at 1."""
    A = [[(-1.0) ** p for p in range(4)], [1, 0, 0, 0], [0, 1, 0, 0], [1, 1, 1, 1]]
    return np.linalg.solve(np.array(A, dtype=float), np.eye(4))


Q5, C3 = quintic_basis(), cubic_basis()


def field(qe, names, slope_flags, basis, xi, le, deriv=0):
    """Field (or its z-derivative) at xi from nodal values; slopes given in d/dz."""
    val = 0.0
    for a, (name, is_slope) in enumerate(zip(names, slope_flags)):
        c = np.polynomial.polynomial.Polynomial(basis[:, a])
        if deriv:
            c = c.deriv()
        dof = qe[IDX[name]] * (0.5 * le if is_slope else 1.0)  # d/dxi = (le/2) d/dz
        val += dof * c(xi) * (2.0 / le) ** deriv
    return val


def surface_disp(qe, xi, le, xp, yp, nx, ny, x_ref, y_ref, deriv=0, element="conforming"):
    v = field(qe, ["v_i", "tx_i", "v_k", "tx_k", "v_j", "tx_j"], [0, 1] * 3, Q5, xi, le, deriv)
    w = field(qe, ["w_i", "ty_i", "w_k", "ty_k", "w_j", "ty_j"], [0, 1] * 3, Q5, xi, le, deriv)
    if element == "conforming":
        tz = field(
            qe, ["tz_i", "tz'_i", "tz_k", "tz'_k", "tz_j", "tz'_j"], [0, 1] * 3, Q5, xi, le, deriv
        )
    else:
        tz = field(qe, ["tz_i", "tz_k", "tz'_k", "tz_j"], [0, 0, 1, 0], C3, xi, le, deriv)
    ux = w - (yp - y_ref) * tz  # lateral at the point (rotation tz takes x to y)
    uy = v + (xp - x_ref) * tz
    return nx * ux + ny * uy


def section(x_ref, y_ref, element="conforming"):
    props = np.zeros(_core.SECTION_NPROP)
    props[: 2 * _core.LAYER_NPROP] = 1.0  # layer properties are not used by the contact rows
    props[2 * _core.LAYER_NPROP] = x_ref
    props[2 * _core.LAYER_NPROP + 1] = y_ref
    props[-1] = KINDS[element]
    return props, np.zeros((0, _core.LINE_NPROP))


@pytest.mark.parametrize("element", list(KINDS))
@pytest.mark.parametrize("seed", range(4))
def test_beam_row_equals_surface_point_displacement(seed, element):
    rng = np.random.default_rng(seed)
    x_ref, y_ref = rng.uniform(-0.1, 0.1), rng.uniform(-0.8, 0.2)
    props, lines = section(x_ref, y_ref, element)
    le = rng.uniform(0.5, 2.0)
    qe = rng.normal(size=_core.ELEM_NDOF)
    points = [  # (x_p, y_p, nx, ny): running surface, left and right faces, an oblique normal
        (0.2, 0.8, 0.0, 1.0),
        (0.425, 0.45, 1.0, 0.0),
        (-0.425, -0.3, -1.0, 0.0),
        (0.3, 0.1, 0.6, 0.8),
    ]
    for xi in np.concatenate([[-1.0, 0.0, 1.0], rng.uniform(-1, 1, 5)]):
        for xp, yp, nx, ny in points:
            row, drow = _core.contact_beam_rows(props, lines, le, xi, xp, yp, nx, ny)
            ref = surface_disp(qe, xi, le, xp, yp, nx, ny, x_ref, y_ref, 0, element)
            dref = surface_disp(qe, xi, le, xp, yp, nx, ny, x_ref, y_ref, 1, element)
            # polynomials of degree 5 in xi with O(1) coefficients: rounding ~1e-14
            assert row @ qe == pytest.approx(ref, abs=1e-12)
            assert drow @ qe == pytest.approx(dref, abs=1e-11)
    # the batched version gives the same rows
    xi = rng.uniform(-1, 1, 7)
    pts = np.array([points[i % 4] for i in range(7)])
    rows, drows = _core.contact_beam_rows_batch(
        props, lines, np.full(7, le), xi, *(np.ascontiguousarray(pts[:, c]) for c in range(4))
    )
    for i in range(7):
        r, d = _core.contact_beam_rows(props, lines, le, xi[i], *pts[i])
        np.testing.assert_array_equal(rows[i], r)
        np.testing.assert_array_equal(drows[i], d)


@pytest.mark.parametrize("element", list(KINDS))
def test_pure_twist_loads_pairs_in_opposite_senses(element):
    """Hand-worked: constant twist θ = 1e-3 rad about a twist centre at y_ref = 0.  Guide
    tyres at y = +0.5 m, stabilizing at y = −0.25 m on the faces x = ±0.425 m; k = 1e6 N/m,
    pre-load 10 kN.  Face points above the centre move by −0.5 θ in x (to the right), below
    by +0.25 θ (to the left).  n·u: left guide −0.5e-3 m, right guide +0.5e-3 m, left
    stabilizing +0.25e-3 m, right stabilizing −0.25e-3 m; forces 9500, 10500, 10250, 9750 N."""
    props, lines = section(0.0, 0.0, element)
    qe = np.zeros(_core.ELEM_NDOF)
    theta = 1e-3
    qe[[IDX["tz_i"], IDX["tz_k"], IDX["tz_j"]]] = theta  # tz' = 0: uniform twist
    tyres = [(0.425, 0.5, 1.0), (-0.425, 0.5, -1.0), (0.425, -0.25, 1.0), (-0.425, -0.25, -1.0)]
    disp = []
    for xp, yp, nx in tyres:
        along = []
        for xi in (-0.7, 0.0, 0.4):  # the same anywhere along the element
            row, drow = _core.contact_beam_rows(props, lines, 1.0, xi, xp, yp, nx, 0.0)
            along.append(row @ qe)
            assert drow @ qe == pytest.approx(0.0, abs=1e-15)  # uniform twist: no slope
        np.testing.assert_allclose(along, along[0], rtol=1e-12)
        disp.append(along[0])
    np.testing.assert_allclose(disp, [-0.5e-3, 0.5e-3, 0.25e-3, -0.25e-3], rtol=1e-12)
    n = len(disp)
    f, lost = _core.tyre_forces(
        np.full(n, 1e6),
        np.full(n, 2e3),
        np.full(n, 1e4),
        np.ones(n, dtype=np.int64),
        np.array(disp),
        np.zeros(n),
    )
    np.testing.assert_allclose(f, [9500.0, 10500.0, 10250.0, 9750.0], rtol=1e-12)
    assert not lost.any()
    # running tyres at x = ±0.2 m on the top: v + (x - x_ref) θ = ±0.2e-3 m
    for xp in (0.2, -0.2):
        row, _ = _core.contact_beam_rows(props, lines, 1.0, 0.3, xp, 0.8, 0.0, 1.0)
        assert row @ qe == pytest.approx(xp * theta, rel=1e-12)


def test_tyre_forces_unilateral_and_loss_flag():
    k = np.array([1e6, 1e6, 1.5e6, 1.5e6])
    c = np.array([2e3, 2e3, 3e3, 3e3])
    pre = np.array([1e4, 1e4, 0.0, 0.0])
    uni = np.array([1, 1, 0, 0], dtype=np.int64)
    delta = np.array([-0.02, 0.001, -0.001, 0.002])
    ddelta = np.array([0.0, 0.5, 0.0, -0.1])
    f, lost = _core.tyre_forces(k, c, pre, uni, delta, ddelta)
    # hand-worked: 1e4 - 2e4 < 0 -> lost, 0; 1e4 + 1e3 + 1e3; -1500 (bilateral, flagged); 3000 - 300
    np.testing.assert_allclose(f, [0.0, 12000.0, -1500.0, 2700.0], rtol=1e-14)
    np.testing.assert_array_equal(lost, [1, 0, 1, 0])


def test_contact_bad_arrays():
    props, lines = section(0.0, 0.0)
    with pytest.raises(ValueError, match="unit vector"):
        _core.contact_beam_rows(props, lines, 1.0, 0.0, 0.0, 0.8, 0.5, 0.5)
    with pytest.raises(ValueError, match="xi"):
        _core.contact_beam_rows(props, lines, 1.0, 1.5, 0.0, 0.8, 0.0, 1.0)
    with pytest.raises(ValueError, match="props"):
        _core.contact_beam_rows(props[:5], lines, 1.0, 0.0, 0.0, 0.8, 0.0, 1.0)
    one = np.ones(3)
    with pytest.raises(ValueError, match="ny"):
        _core.contact_beam_rows_batch(props, lines, one, 0 * one, one, one, 0 * one, np.ones(2))
    with pytest.raises(TypeError, match="unilateral"):
        _core.tyre_forces(one, one, one, one, one, one)
    with pytest.raises(ValueError, match="delta"):
        _core.tyre_forces(one, one, one, np.ones(3, dtype=np.int64), one * np.nan, one)
