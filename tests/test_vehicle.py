"""Vehicle model: matrices, modes, masking, statics, quarter-car response, bad input.

Oracles are written here from the energies, independently of csrc/vehicle.c: point
kinematics D = t + ω × d with numpy.cross, energies summed over the springs, and the
Hessians of those quadratic forms obtained by polarisation (exact for a quadratic).
"""

from dataclasses import replace

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

import monoslip as ms
from monoslip import _core
from monoslip.model.vehicle import AirSpring, Body, Car, Coupler, Train, Tyre

DOF = ("surge", "sway", "bounce", "roll", "pitch", "yaw")


# ---- independent oracle -----------------------------------------------------------------------


def body_motion(q6):
    """Translation (x, y, z) and rotation vector (x, y, z) of one body from its 6 DOFs."""
    surge, sway, bounce, roll, pitch, yaw = q6
    return np.array([sway, bounce, surge]), np.array([pitch, yaw, roll])


def point_disp(q, body, cg, p):
    t, w = body_motion(q[6 * body : 6 * body + 6])
    return t + np.cross(w, np.asarray(p) - np.asarray(cg))


def potential(car, q, tyres=True):
    """U = sum 1/2 k (n . relative displacement)^2 over air springs (3 directions) and tyres."""
    cg = [b.cg for b in car.bodies]
    u = 0.0
    for s in car.air_springs:
        d = point_disp(q, s.upper, cg[s.upper], s.position) - point_disp(
            q, s.lower, cg[s.lower], s.position
        )
        u += 0.5 * (
            s.k_lateral * d[0] ** 2 + s.k_vertical * d[1] ** 2 + s.k_longitudinal * d[2] ** 2
        )
    if tyres:
        for t in car.tyres:
            d = point_disp(q, t.body, cg[t.body], t.position)
            n = (
                np.array([0.0, 1.0, 0.0])
                if t.kind == "running"
                else np.array([np.sign(t.position[0]), 0, 0])
            )
            u += 0.5 * t.k * (n @ d) ** 2
    return u


def kinetic(car, qd):
    T = 0.0
    for i, b in enumerate(car.bodies):
        t, w = body_motion(qd[6 * i : 6 * i + 6])
        inertia = np.array(
            [
                [b.pitch_inertia, b.products[0], b.products[2]],
                [b.products[0], b.yaw_inertia, b.products[1]],
                [b.products[2], b.products[1], b.roll_inertia],
            ]
        )
        T += 0.5 * b.mass * t @ t + 0.5 * w @ inertia @ w
    return T


def hessian(f, n, keep=None):
    """Hessian of a quadratic form f by polarisation: H_ij = f(e_i + e_j) - f(e_i) - f(e_j)."""
    idx = np.arange(n) if keep is None else np.flatnonzero(keep)
    E = np.eye(n)
    fi = [f(E[i]) for i in idx]
    H = np.empty((len(idx), len(idx)))
    for a, i in enumerate(idx):
        for b, j in enumerate(idx):
            H[a, b] = fi[a] if i == j else f(E[i] + E[j]) - fi[a] - fi[b]
    for a in range(len(idx)):
        H[a, a] = 2.0 * fi[a]
    return H


def oracle_matrices(car, tyres=True, keep=None):
    n = 6 * len(car.bodies)
    K = hessian(lambda q: potential(car, q, tyres), n, keep)
    M = hessian(lambda v: kinetic(car, v), n, keep)
    return K, M


# ---- natural frequencies and modes ------------------------------------------------------------


@pytest.mark.parametrize("load", ["AW0", "AW2", "AW3"])
def test_modes_equal_independent_eigen_analysis(load):
    car = Car.hitachi_large(load)
    K, M = oracle_matrices(car)
    lam = scipy.linalg.eigh(K, M, eigvals_only=True)
    f_oracle = np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi)
    modes = car.modes()
    # Both sides are symmetric eigenproblems of the same 18 x 18 pencil in double precision:
    # 1e-9 relative (plus 1e-6 Hz absolute for the three zero surge modes) is far above
    # rounding (~1e-13) and far below any modelling difference.
    np.testing.assert_allclose(modes.frequencies, f_oracle, rtol=1e-9, atol=1e-6)
    # Mode shapes: each package mode satisfies the oracle's eigen-equation.
    for f, phi in zip(modes.frequencies, modes.shapes):
        lam_i = (2 * np.pi * f) ** 2
        res = K @ phi - lam_i * (M @ phi)
        scale = (np.linalg.norm(K, 2) + lam_i * np.linalg.norm(M, 2)) * np.linalg.norm(phi)
        assert np.linalg.norm(res) / scale < 1e-10  # backward error of eigh is ~1e-15
    # mass normalisation
    np.testing.assert_allclose(modes.shapes @ M @ modes.shapes.T, np.eye(18), atol=1e-9)


def test_preset_frequencies_near_design_estimates(capsys):
    car = Car.hitachi_large("AW2")
    m = car.modes()
    fb, fp, fw = m.find("body.bounce"), m.find("body.pitch"), m.find("bogie_front.bounce")
    with capsys.disabled():
        print(
            f"\n  hitachi_large AW2 on a rigid track: body bounce {fb:.3f} Hz, "
            f"body pitch {fp:.3f} Hz, bogie bounce {fw:.3f} Hz"
        )
    # The preset's single-DOF estimates are 1.1, 1.25 and 5.5 Hz (rounded); the coupled model
    # has the tyres in series with the air springs, which lowers body modes by a few percent.
    assert abs(fb - 1.1) / 1.1 < 0.10
    assert abs(fp - 1.25) / 1.25 < 0.10
    assert abs(fw - 5.5) / 5.5 < 0.10
    # The single-DOF estimates themselves are recovered in the limit they assume: rigid
    # tyres, surges removed.  Body bounce sqrt(4 k_s / m), pitch sqrt(4 k_s a^2 / I_pitch).
    stiff = replace(car, tyres=tuple(replace(t, k=t.k * 1e6) for t in car.tyres)).without("surge")
    ms_ = stiff.modes()
    ks, m_b, a, Ip = 4.0e5, 31800.0, 4.8, 6.0e5
    # 1e-4 relative: residual tyre compliance 1e-6 of the springs' squared and rounding.
    assert abs(ms_.find("body.bounce") - np.sqrt(4 * ks / m_b) / (2 * np.pi)) < 1e-4
    assert abs(ms_.find("body.pitch") - np.sqrt(4 * ks * a**2 / Ip) / (2 * np.pi)) < 1e-4


def test_surges_masked_give_the_15_dof_model():
    car = Car.hitachi_large("AW2")
    car15 = car.without("surge")
    assert car15.n_dof == 15 and not any("surge" in n for n in car15.dof_names())
    keep = np.array(car15.keep)
    full, red = car.matrices(), car15.matrices()
    # exactly the submatrices (same floating-point operations on the kept DOFs)
    for a, b in ((full.M, red.M), (full.K, red.K), (full.C, red.C), (full.Kt, red.Kt)):
        np.testing.assert_array_equal(a[np.ix_(keep, keep)], b)
    np.testing.assert_array_equal(full.rows[:, keep], red.rows)
    # and the 15-DOF model assembled from its own energies (surge absent)
    Ko, Mo = oracle_matrices(car, tyres=False, keep=keep)
    Kto = oracle_matrices(car, tyres=True, keep=keep)[0] - Ko
    # 1e-12 relative to the largest entry: polarisation differences of O(1e6) numbers.
    np.testing.assert_allclose(red.K, Ko, atol=1e-12 * np.abs(Ko).max())
    np.testing.assert_allclose(red.Kt, Kto, atol=1e-12 * np.abs(Kto).max())
    np.testing.assert_allclose(red.M, Mo, atol=1e-12 * np.abs(Mo).max())


def test_damping_matrix_from_dissipation():
    """C has the same structure as K with c in place of k: compare with the oracle built on a
    car whose stiffnesses are replaced by the dampings."""
    car = Car.hitachi_large("AW2")
    swapped = replace(
        car,
        air_springs=tuple(
            replace(
                s, k_vertical=s.c_vertical, k_lateral=s.c_lateral, k_longitudinal=s.c_longitudinal
            )
            for s in car.air_springs
        ),
        tyres=tuple(replace(t, k=t.c) for t in car.tyres),
    )
    Co = oracle_matrices(swapped, tyres=False)[0]
    Cto = oracle_matrices(swapped, tyres=True)[0] - Co
    mat = car.matrices()
    np.testing.assert_allclose(mat.C, Co, atol=1e-12 * np.abs(Co).max())
    np.testing.assert_allclose(mat.Ct, Cto, atol=1e-12 * np.abs(Cto).max())


# ---- train ------------------------------------------------------------------------------------


def test_train_contract_and_couplers():
    tr = Train.hitachi_large(cars=4, load="AW2")
    car = Car.hitachi_large("AW2")
    assert tr.n_dof == 72
    assert tr.total_mass == pytest.approx(4 * (31800 + 2 * 5500), rel=1e-15)
    for name in ("mass_matrix", "stiffness_matrix", "damping_matrix"):
        A = getattr(tr, name)()
        assert A.shape == (72, 72) and A.dtype == np.float64
        np.testing.assert_array_equal(A, A.T)
    g = tr.gravity_force(9.81)
    assert g.sum() == pytest.approx(-9.81 * tr.total_mass, rel=1e-14)
    tt = tr.tyres(y_top=0.8, half_width=0.425, x_ref=0.0, y_ref=-0.1)
    n_per_car = len(car.tyres)
    assert len(tt) == 4 * n_per_car and tt.vehicle_row.shape == (4 * n_per_car, 72)
    # car i's tyres are car 0's shifted back by i pitches; vehicle rows are block copies
    for i in range(4):
        sl = slice(i * n_per_car, (i + 1) * n_per_car)
        np.testing.assert_allclose(tt.z_offset[sl], tt.z_offset[:n_per_car] - 15.0 * i, atol=1e-12)
        # same rows up to the rounding of the shifted stations (1e-12 m)
        np.testing.assert_allclose(
            tt.vehicle_row[sl, 18 * i : 18 * i + 18], car.matrices().rows, atol=1e-12
        )
        assert np.all(tt.car[sl] == i)
    assert tt.z_offset.max() < 0.0 and tt.z_offset[:n_per_car].max() == pytest.approx(
        -7.5 + 4.8 + 1.25
    )
    run = tt.kind == 0
    np.testing.assert_allclose(tt.y_beam[run], 0.8)
    np.testing.assert_allclose(np.abs(tt.x_beam[~run]), 0.425)
    assert np.all(tt.profile[run] == 0)
    assert np.all((tt.profile[~run] == 1) == (tt.nx[~run] > 0))
    assert np.all(tt.unilateral == ~run)
    # couplers: the added stiffness is the coupler energy's Hessian, built here
    cp = Coupler(k_longitudinal=3e6, k_lateral=2e5, k_vertical=1e5, height=1.0)
    tr2 = Train([car, car], couplers=cp)
    tr0 = Train([car, car])
    dK = tr2.stiffness_matrix() - tr0.stiffness_matrix()
    P = np.array([0.0, 1.0, -15.0])  # midway between the cars' ends, train coordinates
    cg = [np.array(car.bodies[0].cg) + [0, 0, -7.5], np.array(car.bodies[0].cg) + [0, 0, -22.5]]

    def u(q):
        d = point_disp(q, 0, cg[0], P) - point_disp(q, 3, cg[1], P)
        return 0.5 * (2e5 * d[0] ** 2 + 1e5 * d[1] ** 2 + 3e6 * d[2] ** 2)

    np.testing.assert_allclose(dK, hessian(u, 36), atol=1e-12 * 3e6 * 20)


# ---- static equilibrium -----------------------------------------------------------------------


def moment_residual(tr, st, g=9.81):
    """Sum of forces and moments about the origin on the whole train (undeformed geometry)."""
    tt = tr.tyres()
    F = np.zeros(3)
    Mo = np.zeros(3)
    pos = np.column_stack([tt.x_beam, tt.y_beam, tt.z_offset])
    n = np.column_stack([tt.nx, tt.ny, np.zeros(len(tt))])
    for p, ni, f in zip(pos, n, st.tyre_force):
        F += f * ni
        Mo += np.cross(p, f * ni)
    for car, z0 in zip(tr.cars, tr.car_origins):
        for b in car.bodies:
            w = np.array([0.0, -b.mass * g, 0.0])
            F += w
            Mo += np.cross(np.array(b.cg) + [0, 0, z0], w)
    return F, Mo


def test_static_symmetric_train():
    tr = Train.hitachi_large(cars=4, load="AW2")
    st = tr.static(9.81)
    tt = tr.tyres()
    run = tt.kind == 0
    W = 9.81 * tr.total_mass
    # tyre loads carry the weight; 1e-12 relative is rounding of a 72 x 72 solve
    assert st.tyre_force[run].sum() == pytest.approx(W, rel=1e-12)
    assert st.weight == pytest.approx(W, rel=1e-15)
    F, Mo = moment_residual(tr, st)
    assert np.abs(F).max() < 1e-9 * W
    assert np.abs(Mo).max() < 1e-9 * W * 60.0
    # symmetric layout: no lateral motion, equal left/right loads, side tyres at pre-load
    names = tr.dof_names()
    lat = [i for i, n in enumerate(names) if n.split(".")[-1] in ("sway", "roll", "yaw")]
    assert np.abs(st.q[lat]).max() < 1e-12
    left = tt.x_beam > 0
    for kind in (0, 1, 2):
        fl = np.sort(st.tyre_force[(tt.kind == kind) & left])
        fr = np.sort(st.tyre_force[(tt.kind == kind) & ~left])
        np.testing.assert_allclose(fl, fr, rtol=1e-12)
    np.testing.assert_allclose(st.tyre_force[~run], 1.0e4, rtol=1e-10)
    # each running tyre: (half the body + the bogie) / 4, hand-worked: 52 483.5 N
    np.testing.assert_allclose(st.tyre_force[run], (31800 / 2 + 5500) * 9.81 / 4, rtol=1e-12)
    # air springs (vertical elements) carry the body weight: deflection k x = m g
    vert = np.arange(len(st.spring_force)) % 3 == 0
    assert st.spring_force[vert].sum() == pytest.approx(4 * 31800 * 9.81, rel=1e-12)
    assert not st.contact_lost.any()


def test_static_asymmetric_car_balances_moments():
    """A car body whose CG sits 0.1 m to the left and 1 m forward: loads shift, but forces and
    moments still balance and the running tyres still carry the whole weight."""
    base = Car.hitachi_large("AW2")
    body = replace(base.bodies[0], cg=(0.1, 2.0, 1.0))
    car = replace(base, bodies=(body, *base.bodies[1:]))
    tr = Train([car])
    st = tr.static()
    tt = tr.tyres()
    W = 9.81 * tr.total_mass
    assert st.tyre_force[tt.kind == 0].sum() == pytest.approx(W, rel=1e-12)
    F, Mo = moment_residual(tr, st)
    assert np.abs(F).max() < 1e-9 * W and np.abs(Mo).max() < 1e-9 * W * 15
    left = (tt.kind == 0) & (tt.x_beam > 0)
    assert st.tyre_force[left].sum() > st.tyre_force[(tt.kind == 0) & ~left].sum()


# ---- quarter car on a harmonic running surface --------------------------------------------------


def quarter_car():
    mb, mw = 31800.0 / 2, 5500.0
    body = Body("body", mb, (0.0, 2.0, 0.0), 2e4, 3e5, 3e5)
    bogie = Body("bogie", mw, (0.0, 0.2, 0.0), 3e3, 5e3, 6e3)
    springs = [AirSpring(1, (s * 0.9, 0.9, 0.0), 4e5, 2e4, 1.5e5, 1.5e4) for s in (1, -1)]
    tyres = [
        Tyre(1, "running", (s * 0.2, 0.0, dz), 1.5e6, 3e3) for s in (1, -1) for dz in (0.75, -0.75)
    ]
    car = Car((body, bogie), springs, tyres, length=4.0)
    drop = [n for n in car.dof_names() if not n.endswith(".bounce")]
    return car.without(*drop)


def test_quarter_car_frequency_response():
    car = quarter_car()
    tr = Train([car])
    assert tr.n_dof == 2
    M, K, C = tr.mass_matrix(), tr.stiffness_matrix(), tr.damping_matrix()
    tt = tr.tyres()
    V, lam, a = 10.0, 8.0, 5e-3
    irr = ms.Irregularity.sine(a, lam)
    grid = irr.grid(-20.0, 300.0)
    uni = tt.unilateral.astype(np.int64)
    Minv = np.linalg.inv(M)

    def rhs(t, y):
        q, qd = y[:2], y[2:]
        z = tt.z_offset + 20.0 + V * t
        r, dr = grid.evaluate(z)
        delta = r[0] - tt.vehicle_row @ q
        ddelta = V * dr[0] - tt.vehicle_row @ qd
        # dynamic increments about the static state (gravity left out of this linear
        # problem), so negative values are fine; running tyres are bilateral by default
        f, _ = _core.tyre_forces(tt.k, tt.c, tt.preload, uni, delta, ddelta)
        qdd = Minv @ (tt.vehicle_row.T @ f - C @ qd - K @ q)
        return np.concatenate([qd, qdd])

    w = 2 * np.pi * V / lam
    T_end = 24.0
    t_eval = np.linspace(T_end - 4 * 2 * np.pi / w, T_end, 400)
    sol = scipy.integrate.solve_ivp(
        rhs, (0, T_end), np.zeros(4), method="DOP853", rtol=1e-10, atol=1e-13, t_eval=t_eval
    )
    assert sol.success
    acc = np.array([rhs(t, y)[2] for t, y in zip(sol.t, sol.y.T)])
    A = np.column_stack([np.cos(w * sol.t), np.sin(w * sol.t)])
    coef = np.linalg.lstsq(A, acc, rcond=None)[0]
    amp_sim = np.hypot(*coef)
    # closed-form 2-DOF response, written from the parameters: body x_b, bogie x_w
    mb, mw, ks, cs = 15900.0, 5500.0, 2 * 4e5, 2 * 2e4
    kt, ct = 1.5e6, 3e3
    stations = np.array([0.75, 0.75, -0.75, -0.75])  # tyre z relative to the bogie centre
    F = np.sum((kt + 1j * w * ct) * a * np.exp(1j * 2 * np.pi * stations / lam))
    s = ks + 1j * w * cs
    D = np.array([[s - w**2 * mb, -s], [-s, s + 4 * kt + 4j * w * ct - w**2 * mw]])
    X = np.linalg.solve(D, np.array([0.0, F]))
    amp_exact = w**2 * abs(X[0])
    print(
        f"\n  quarter car: body acceleration {amp_sim:.6e} m/s^2 (time integration), "
        f"{amp_exact:.6e} m/s^2 (closed form)"
    )
    # Error budget: transient decays as exp(-zeta w t) ~ e^-20 by the window; grid
    # interpolation of a 8 m wave at dz = 0.01 m ~ 1e-8; DOP853 at rtol 1e-10.
    assert amp_sim == pytest.approx(amp_exact, rel=1e-6)


# ---- bad input --------------------------------------------------------------------------------


def test_bad_input_names_the_field():
    car = Car.hitachi_large("AW2")
    b = car.bodies[0]
    with pytest.raises(ValueError, match="mass"):
        Body("x", -1.0, (0, 0, 0), 1, 1, 1)
    with pytest.raises(ValueError, match="pitch_inertia"):
        Body("x", 1.0, (0, 0, 0), 1, -1, 1)
    with pytest.raises(ValueError, match="positive definite"):
        replace(b, products=(1e6, 0.0, 0.0))
    with pytest.raises(ValueError, match="k_vertical"):
        replace(car.air_springs[0], k_vertical=-1.0)
    with pytest.raises(ValueError, match=r"Tyre\.k"):
        replace(car.tyres[0], k=-5.0)
    with pytest.raises(ValueError, match="Tyre.kind"):
        replace(car.tyres[0], kind="flying")
    # a guide tyre 2 cm off the face, a running tyre in the air
    off = replace(car.tyres[8], position=(0.445, -0.35, 6.05))
    with pytest.raises(ValueError, match=r"tyres\[8\].*does not touch the beam envelope"):
        replace(car, tyres=car.tyres[:8] + (off,) + car.tyres[9:])
    air = replace(car.tyres[0], position=(0.2, 0.05, 5.55))
    with pytest.raises(ValueError, match=r"tyres\[0\].*does not touch"):
        replace(car, tyres=(air,) + car.tyres[1:])
    with pytest.raises(ValueError, match="half_width"):
        Train([car]).tyres(half_width=0.40)
    with pytest.raises(ValueError, match="load"):
        Car.hitachi_large("AW9")
    with pytest.raises(ValueError, match="cars"):
        Train.hitachi_large(cars=0)
    with pytest.raises(ValueError, match="pitch"):
        Train([car, car], pitch=-3.0)
    with pytest.raises(TypeError, match="mass"):
        Body("x", "heavy", (0, 0, 0), 1, 1, 1)


def test_c_core_rechecks_the_flat_description():
    car = Car.hitachi_large("AW2")
    f = car._flat()
    args = [f.body, f.spring, f.spring_bodies, f.tyre, f.tyre_body, f.keep]
    bad = f.body.copy()
    bad[1, 0] = -5.0
    with pytest.raises(ValueError, match="body 1: mass"):
        _core.vehicle_matrices(bad, *args[1:])
    bad = f.body.copy()
    bad[0, 7] = 1e7
    with pytest.raises(ValueError, match="body 0: inertia"):
        _core.vehicle_matrices(bad, *args[1:])
    bad = f.spring_bodies.copy()
    bad[0, 1] = 7
    with pytest.raises(ValueError, match="body index"):
        _core.vehicle_matrices(f.body, f.spring, bad, *args[3:])
    with pytest.raises(TypeError, match="spring_bodies"):
        _core.vehicle_matrices(f.body, f.spring, f.spring_bodies.astype(float), *args[3:])
    with pytest.raises(ValueError, match="keep"):
        _core.vehicle_matrices(*args[:5], f.keep[:5])
    bad = f.tyre.copy()
    bad[0, 6] = np.nan
    with pytest.raises(ValueError, match="tyre"):
        _core.vehicle_matrices(*args[:3], bad, *args[4:])


def single_axle_car():
    """A user car: lighter body, single-axle bogies 8 m apart with 2 running, 2 guide and no
    stabilizing tyres each, a body CG off the centreline and a product of inertia."""
    body = Body("body", 12000.0, (0.05, 1.8, 0.3), 3e4, 2.5e5, 2.6e5, products=(0.0, 0.0, 2e3))
    bogies = [
        Body(f"axle{i}", 2500.0, (0.0, 0.25, zc), 1e3, 1.5e3, 2e3)
        for i, zc in ((1, 4.0), (2, -4.0))
    ]
    springs, tyres = [], []
    for bi, zc in ((1, 4.0), (2, -4.0)):
        springs += [
            AirSpring(bi, (s * 0.8, 0.85, zc), 3e5, 1.5e4, 1e5, 1e4, 5e4, 5e3) for s in (1, -1)
        ]
        tyres += [Tyre(bi, "running", (s * 0.22, 0.0, zc), 1.2e6, 2e3) for s in (1, -1)]
        tyres += [Tyre(bi, "guide", (s * 0.35, -0.3, zc), 8e5, 1e3, preload=5e3) for s in (1, -1)]
    return Car(
        (body, *bogies), springs, tyres, length=11.0, envelope_half_width=0.35, envelope_depth=1.2
    )


def test_user_car_single_axle_bogies():
    car = single_axle_car()
    assert car.n_dof == 18 and len(car.tyres) == 8
    K, M = oracle_matrices(car)
    f_oracle = np.sqrt(np.clip(scipy.linalg.eigh(K, M, eigvals_only=True), 0, None)) / (2 * np.pi)
    # same pencil, double precision: see test_modes_equal_independent_eigen_analysis
    np.testing.assert_allclose(car.natural_frequencies(), f_oracle, rtol=1e-9, atol=1e-6)
    tr = Train([car, car], couplers=Coupler())
    st = tr.static()
    tt = tr.tyres(y_top=1.0, half_width=0.35)
    W = 9.81 * tr.total_mass
    assert st.tyre_force[tt.kind == 0].sum() == pytest.approx(W, rel=1e-12)
    F, Mo = moment_residual(tr, st)
    assert np.abs(F).max() < 1e-9 * W and np.abs(Mo).max() < 1e-9 * W * 30


def test_load_cases_are_ordered_by_mass():
    """AW0 < AW2 < AW3, AW3 with 1.5 x the AW2 passengers (9 instead of 6 standing per m^2):
    hand-worked car masses 29.0 t, 42.8 t, 49.7 t (body + two 5.5 t bogies)."""
    m = {load: Car.hitachi_large(load).total_mass for load in ("AW0", "AW2", "AW3")}
    assert m == {
        "AW0": 18000.0 + 11000.0,
        "AW2": 31800.0 + 11000.0,
        "AW3": 18000.0 + 1.5 * 13800.0 + 11000.0,
    }
