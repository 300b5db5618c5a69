"""The free element (csrc/element.c), both layouts: symmetry, definiteness, exactly six
rigid-body modes, patch tests, interpolation and energies against hand-computed values.

The conforming element has 34 DOFs (the paper's 32, then theta_z' at nodes i and j); the
paper element's rows and columns 32 and 33 are zero (checked), and its tests run on the
32 x 32 block."""

from __future__ import annotations

import numpy as np
import pytest

import monoslip as ms
from monoslip import _core

SEC = ms.CompositeSection.reference()
LE = 1.3  # m, element length (not 1, so that missing Jacobians would show)
# local DOF layout (csrc/element.h)
I_NODE = dict(u1=0, u2=1, v=2, w=3, tx=4, ty=5, tz=6, b1=7, b2=8)
K_NODE = dict(
    u1=9,
    du1=10,
    u2=11,
    du2=12,
    v=13,
    w=14,
    tx=15,
    ty=16,
    tz=17,
    dtz=18,
    b1=19,
    db1=20,
    b2=21,
    db2=22,
)
J_NODE = {k: v + 23 for k, v in I_NODE.items()}
I_NODE["dtz"], J_NODE["dtz"] = 32, 33
F_V, F_DV, F_D2V, F_W, F_DW, F_D2W, F_TZ, F_DTZ, F_B1, F_B2, F_U1, F_U2, F_DU1, F_DU2 = range(14)
ELEMENTS = ("conforming", "paper")
N_LIVE = {"conforming": 34, "paper": 32}  # DOFs that carry energy


def matrices(
    k=1.3e9, lines=2, inertia=_core.INERTIA_AXIAL, length=LE, sec=SEC, element="conforming"
):
    """K, M over the element's live DOFs (the paper element's columns 32, 33 must be 0)."""
    table = ms.Connection(stiffness=k or 1.0, lines=lines).line_array(sec)
    if k == 0.0:  # the element at k = 0, which Connection refuses: this mechanism is why
        table[:, 0] = 0.0
    K, M = _core.element_matrices(sec.flat(0.0, element), table, length, inertia)
    n = N_LIVE[element]
    assert not K[n:].any() and not K[:, n:].any() and not M[n:].any() and not M[:, n:].any()
    return K[:n, :n], M[:n, :n]


def dofs(f, length=LE, element="conforming"):
    """Element DOF vector (live DOFs) from field functions f[name](z) of z in [0, length]:
    names u1, u2, v, w, tz, b1, b2 and their derivatives du1, du2, dv, dw, dtz, db1, db2
    (missing -> 0)."""
    g = lambda name, z: f[name](z) if name in f else 0.0  # noqa: E731
    q = np.zeros(_core.ELEM_NDOF)
    for node, z in ((I_NODE, 0.0), (J_NODE, length)):
        for name in ("u1", "u2", "v", "w", "tz", "b1", "b2", "dtz"):
            q[node[name]] = g(name, z)
        q[node["tx"]] = g("dv", z)
        q[node["ty"]] = g("dw", z)
    zm = 0.5 * length
    for name in ("u1", "u2", "v", "w", "tz", "b1", "b2"):
        q[K_NODE[name]] = g(name, zm)
    for name in ("du1", "du2", "dtz", "db1", "db2"):
        q[K_NODE[name]] = g(name, zm)
    q[K_NODE["tx"]] = g("dv", zm)
    q[K_NODE["ty"]] = g("dw", zm)
    return q[: N_LIVE[element]]


def full(q):
    """A live-DOF vector padded to the C core's MS_ELEM_NDOF with zeros."""
    out = np.zeros(_core.ELEM_NDOF)
    out[: q.size] = q
    return out


def rigid_modes(sec=SEC, element="conforming"):
    """The six rigid-body motions of the section (small rotations about the reference axis):
    a point at (x, y) of layer r moves along z by -(y - y_ref) phi_x - (x - x_ref) phi_y."""
    c, s = sec.concrete, sec.steel
    one = lambda z: 1.0  # noqa: E731
    modes = [
        {"u1": one, "u2": one},  # translation along z
        {"v": one},  # along y
        {"w": one},  # along x
        {
            "v": lambda z: z,
            "dv": one,  # rotation in the y-z plane
            "u1": lambda z: -(c.yc - sec.y_ref),
            "u2": lambda z: -(s.yc - sec.y_ref),
        },
        {
            "w": lambda z: z,
            "dw": one,  # rotation in the x-z plane
            "u1": lambda z: -(c.xc - sec.x_ref),
            "u2": lambda z: -(s.xc - sec.x_ref),
        },
        {"tz": one},  # twist about z
    ]
    modes = [dofs(m, element=element) for m in modes]
    return np.array(modes)


@pytest.mark.parametrize("k", [1e3, 1.3e9, 1e12])
@pytest.mark.parametrize("lines", [1, 2])
def test_symmetry_definiteness_and_six_rigid_modes(k, lines, element):
    K, M = matrices(k, lines, _core.INERTIA_AXIAL | _core.INERTIA_ROTARY, element=element)
    # symmetric to rounding of the Gauss sums (1e-14 relative)
    assert np.max(np.abs(K - K.T)) <= 1e-14 * np.max(np.abs(K))
    assert np.max(np.abs(M - M.T)) <= 1e-14 * np.max(np.abs(M))
    em = np.linalg.eigvalsh(M)
    assert em[0] > 1e-8 * em[-1]  # positive definite (measured ratio ~1e-5)
    ek, vk = np.linalg.eigh(K)
    # exactly six zero-energy modes: a gap of > 1e6 between rounding (~1e-16 |K|) and the
    # softest deformation mode (~6e-10 |K| at k = 1e3 N/m^2)
    zero = ek < 1e-13 * ek[-1]
    assert np.count_nonzero(zero) == 6, ek[:8] / ek[-1]
    assert ek[6] > 1e-11 * ek[-1]
    # ... and they are the rigid-body motions: the null space lies in their span
    R = rigid_modes(element=element)
    assert np.max(np.abs(K @ R.T)) < 1e-12 * np.max(np.abs(K))
    Qr, _ = np.linalg.qr(R.T)
    null = vk[:, zero]
    assert np.linalg.norm(null - Qr @ (Qr.T @ null)) < 1e-6


def test_rigid_rotation_has_zero_slip(element):
    lines = ms.Connection(1.3e9, 2).line_array(SEC)
    q = full(rigid_modes(element=element)[3])  # rotation in the vertical plane
    xi = np.linspace(-1, 1, 7)
    F = _core.element_fields(SEC.flat(0.0, element), lines, np.full(7, LE), np.tile(q, (7, 1)), xi)
    assert np.max(np.abs(F[:, 14:])) < 1e-15  # m, slip on both stud lines


def test_no_interaction_has_a_seventh_zero_mode(element):
    # k = 0: the slab slides freely on the girder (its axial translation is a mechanism)
    K, _ = matrices(0.0, element=element)
    ek = np.linalg.eigvalsh(K)
    assert np.count_nonzero(ek < 1e-13 * ek[-1]) == 7


def test_patch_uniform_axial_strain(element):
    # u1 = u2 = eps z: no slip, energy 1/2 (EA1 + EA2) eps^2 l; the middle node is in
    # equilibrium (zero internal force) and the end forces are -N, +N per layer.
    eps = 1e-4
    K, _ = matrices(element=element)
    q = dofs(
        {
            "u1": lambda z: eps * z,
            "u2": lambda z: eps * z,
            "du1": lambda z: eps,
            "du2": lambda z: eps,
        },
        element=element,
    )
    f = K @ q
    ea1, ea2 = SEC.concrete.EA, SEC.steel.EA
    assert 0.5 * q @ f == pytest.approx(0.5 * (ea1 + ea2) * eps**2 * LE, rel=1e-12)
    internal = list(K_NODE.values())
    assert np.max(np.abs(f[internal])) < 1e-9 * ea2 * eps
    assert f[J_NODE["u1"]] == pytest.approx(ea1 * eps, rel=1e-12)
    assert f[I_NODE["u2"]] == pytest.approx(-ea2 * eps, rel=1e-12)


@pytest.mark.parametrize("y0", [None, 0.0, 1.6])
def test_patch_constant_curvature_zero_slip(y0, element):
    """v = kappa z^2 / 2 and u_r = -(yc_r - y0) kappa z: the plane-section state of a constant
    moment about an axis at height y0, with zero slip.  Energy 1/2 l kappa^2 (EI1 + EI2 +
    EA1 (yc1 - y0)^2 + EA2 (yc2 - y0)^2); no internal forces; end rotation force = EI0 kappa,
    end axial forces = layer axial forces; zero shear."""
    y0 = SEC.y_ref if y0 is None else y0
    kap = 1e-4
    c, s = SEC.concrete, SEC.steel
    K, _ = matrices(1e12, element=element)  # stiff connection: any slip would show loudly
    q = dofs(
        {
            "v": lambda z: 0.5 * kap * z * z,
            "dv": lambda z: kap * z,
            "u1": lambda z: -(c.yc - y0) * kap * z,
            "du1": lambda z: -(c.yc - y0) * kap,
            "u2": lambda z: -(s.yc - y0) * kap * z,
            "du2": lambda z: -(s.yc - y0) * kap,
        },
        element=element,
    )
    f = K @ q
    energy = (
        0.5 * LE * kap**2 * (c.EI_x + s.EI_x + c.EA * (c.yc - y0) ** 2 + s.EA * (s.yc - y0) ** 2)
    )
    assert 0.5 * q @ f == pytest.approx(energy, rel=1e-10)
    scale = SEC.EI_inf * kap
    internal = list(K_NODE.values())
    assert np.max(np.abs(f[internal])) < 1e-8 * scale
    assert f[J_NODE["tx"]] == pytest.approx((c.EI_x + s.EI_x) * kap, rel=1e-9)
    assert f[J_NODE["u1"]] == pytest.approx(-c.EA * (c.yc - y0) * kap, rel=1e-9)
    assert abs(f[J_NODE["v"]]) < 1e-8 * scale / LE


def test_patch_lateral_curvature_and_uniform_twist(element):
    # w = kappa z^2/2: energy 1/2 l kappa^2 (EIy1 + EIy2) (centroids on x = x_ref, no slip).
    # theta = g z with beta_r = g (Benscoter's uniform twist): energy 1/2 l GJ_total g^2.
    K, _ = matrices(element=element)
    c, s = SEC.concrete, SEC.steel
    kap, g = 1e-4, 1e-4
    qw = dofs({"w": lambda z: 0.5 * kap * z * z, "dw": lambda z: kap * z}, element=element)
    assert 0.5 * qw @ K @ qw == pytest.approx(0.5 * LE * kap**2 * (c.EI_y + s.EI_y), rel=1e-10)
    qt = dofs(
        {"tz": lambda z: g * z, "dtz": lambda z: g, "b1": lambda z: g, "b2": lambda z: g},
        element=element,
    )
    # Uniform twist slips each stud line by a constant: the rotation about the reference
    # axis moves the two layers' shear centres (heights ys_r) laterally by -e_r theta, which
    # with the lateral slope term gives x_I (e_2 - e_1) g, and the warping -omega_r beta_r
    # adds (omega_1 - omega_2) g.  Energy = St Venant + 1/2 l sum k_I s_I^2.
    e1, e2 = c.ys - SEC.y_ref, s.ys - SEC.y_ref
    slip_energy = (
        0.5
        * LE
        * sum(
            (1.3e9 * ln.share * (g * (ln.x * (e2 - e1) + ln.omega_concrete - ln.omega_steel)) ** 2)
            for ln in SEC.stud_lines
        )
    )
    assert 0.5 * qt @ K @ qt == pytest.approx(
        0.5 * LE * (c.GJ + s.GJ) * g * g + slip_energy, rel=1e-10
    )


def test_interpolation_reproduces_polynomials(element):
    """v, w quintic Hermite, u, beta cubic, tz quintic (conforming) or cubic (paper): the
    element fields reproduce any polynomial of that degree and its derivatives exactly
    (1e-12 relative)."""
    rng = np.random.default_rng(4)
    pv = np.polynomial.Polynomial(rng.normal(size=6))
    pu = np.polynomial.Polynomial(rng.normal(size=4))
    pt = pv if element == "conforming" else pu
    f = {
        "v": pv,
        "dv": pv.deriv(),
        "w": pv,
        "dw": pv.deriv(),
        "u1": pu,
        "du1": pu.deriv(),
        "u2": pu,
        "du2": pu.deriv(),
        "tz": pt,
        "dtz": pt.deriv(),
        "b1": pu,
        "b2": pu,
        "db1": pu.deriv(),
        "db2": pu.deriv(),
    }
    q = full(dofs(f, element=element))
    xi = np.linspace(-1, 1, 9)
    z = 0.5 * LE * (xi + 1)
    lines = ms.Connection(1.3e9, 2).line_array(SEC)
    F = _core.element_fields(SEC.flat(0.0, element), lines, np.full(9, LE), np.tile(q, (9, 1)), xi)
    checks = [
        (F_V, pv),
        (F_DV, pv.deriv()),
        (F_D2V, pv.deriv(2)),
        (F_W, pv),
        (F_U1, pu),
        (F_DU2, pu.deriv()),
        (F_TZ, pt),
        (F_DTZ, pt.deriv()),
        (F_B1, pu),
    ]
    for col, p in checks:
        assert np.allclose(F[:, col], p(z), rtol=1e-12, atol=1e-12 * np.max(np.abs(p(z)))), col
    kind = _core.ELEM_CONFORMING if element == "conforming" else _core.ELEM_PAPER
    R = _core.shape_rows(LE, 0.3, kind)
    zz = 0.5 * LE * 1.3
    assert R[0] @ q == pytest.approx(pv(zz), rel=1e-12)
    assert R[1] @ q == pytest.approx(pv.deriv()(zz), rel=1e-12)
    assert R[4] @ q == pytest.approx(pt(zz), rel=1e-12)
    assert R[5] @ q == pytest.approx(pt.deriv()(zz), rel=1e-12)


def test_conforming_twist_is_c1_across_elements():
    """Two elements sharing node j/i: the conforming element's theta_z' at the shared node is
    one DOF, so the slope from both sides agrees exactly; the paper element's does not."""
    rng = np.random.default_rng(7)
    lines = ms.Connection(1.3e9, 2).line_array(SEC)
    slopes = {}
    for element in ELEMENTS:
        qa, qb = np.zeros(_core.ELEM_NDOF), np.zeros(_core.ELEM_NDOF)
        qa[[6, 17, 18, 29, 32, 33]] = rng.normal(size=6)
        qb[[6, 32]] = qa[[29, 33]]  # shared node: value and (conforming) slope
        qb[[17, 18, 29, 33]] = rng.normal(size=4)
        F = _core.element_fields(
            SEC.flat(0.0, element), lines, np.full(2, LE), np.array([qa, qb]), np.array([1.0, -1.0])
        )
        assert F[0, F_TZ] == pytest.approx(F[1, F_TZ], rel=1e-14)
        slopes[element] = (F[0, F_DTZ], F[1, F_DTZ])
    assert slopes["conforming"][0] == pytest.approx(slopes["conforming"][1], rel=1e-12)
    assert abs(slopes["paper"][0] - slopes["paper"][1]) > 1e-3 * abs(slopes["paper"][0])


def test_mass_of_rigid_motions(element):
    # Kinetic energy of the rigid motions against the section's mass computed by hand:
    # translation -> sum rho A l; twist about the reference axis -> sum rho (Ip + A d^2) l.
    _, M = matrices(inertia=_core.INERTIA_AXIAL, element=element)
    R = rigid_modes(element=element)
    layers = (SEC.concrete, SEC.steel)
    m = sum(L.material.rho * L.A for L in layers)
    assert R[0] @ M @ R[0] == pytest.approx(m * LE, rel=1e-12)  # axial inertia on
    assert R[1] @ M @ R[1] == pytest.approx(m * LE, rel=1e-12)
    assert R[2] @ M @ R[2] == pytest.approx(m * LE, rel=1e-12)
    polar = sum(
        L.material.rho * (L.Ip + L.A * ((L.xc - SEC.x_ref) ** 2 + (L.yc - SEC.y_ref) ** 2))
        for L in layers
    )
    assert R[5] @ M @ R[5] == pytest.approx(polar * LE, rel=1e-12)
    # without axial inertia the 8 axial DOFs (u1, u2 at i, k, j and u' at k) carry no mass
    _, M0 = matrices(inertia=0, element=element)
    em = np.linalg.eigvalsh(M0)
    assert np.count_nonzero(em < 1e-12 * em[-1]) == 8
    assert R[0] @ M0 @ R[0] == 0.0


def test_bad_arrays_are_rejected():
    props = SEC.flat()
    lines = ms.Connection(1.3e9, 2).line_array(SEC)
    with pytest.raises((ValueError, TypeError)):
        _core.element_matrices(props[:-1], lines, 1.0, 1)
    with pytest.raises((ValueError, TypeError)):
        _core.element_matrices(props, lines[:, :3], 1.0, 1)
    with pytest.raises((ValueError, TypeError)):
        _core.element_matrices(props.astype(np.float32), lines, 1.0, 1)
    with pytest.raises(ValueError, match="length"):
        _core.element_matrices(props, lines, -1.0, 1)
    with pytest.raises(ValueError, match="length"):
        _core.element_matrices(props, lines, float("nan"), 1)
    with pytest.raises(ValueError, match="inertia"):
        _core.element_matrices(props, lines, 1.0, 7)
    bad = props.copy()
    bad[0] = np.inf
    with pytest.raises(ValueError):
        _core.element_matrices(bad, lines, 1.0, 1)
    bad = props.copy()
    bad[-1] = 0.5  # the element kind must be 0 (paper) or 1 (conforming)
    with pytest.raises(ValueError, match="element kind"):
        _core.element_matrices(bad, lines, 1.0, 1)
    with pytest.raises(ValueError, match="kind"):
        _core.shape_rows(1.0, 0.0, 2)
