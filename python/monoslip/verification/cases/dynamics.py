"""Verification cases of the dynamics: moving force, sprung mass, time step, modal vs exact.

The oracles (Fryba's series, the SDOF harmonic response, the modal ODE of a vehicle on a
simply supported span) are in :mod:`monoslip.verification.oracles`; the test suite
(``tests/test_stepper_*.py``) checks the same things against the same functions.  The small
harness pieces the tests share with these cases (a direct C stepper with a train, the tyres'
contact rows, the bounce-only quarter car) are public here.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

import monoslip as ms
from monoslip import _core
from monoslip.crossing import stepper as door
from monoslip.crossing.run import simulate
from monoslip.crossing.scenario import Scenario
from monoslip.model.vehicle import AirSpring, Body, Car, Train, Tyre

from .. import oracles
from .._framework import Check, Convergence, case, observed_order

L = 30.0  # span of the simply supported beams [m]
P = -100e3  # moving / parked force [N], a weight (up +)
K_FULL = 1e12  # connection stiffness [N/m^2] of the full-interaction beam
G = 9.81  # [m/s^2]


def ss_beam(
    damping_ratio: float,
    k: float = K_FULL,
    elements: int = 10,
    axial_inertia: bool = False,
    span: float = L,
    lines: int = 1,
) -> ms.TrackBeam:
    """A one-span simply supported reference-section beam.

    Parameters
    ----------
    damping_ratio : float
        Rayleigh damping ratio [-] at the beam's anchors.
    k : float
        Connection stiffness [N/m^2] per line.
    elements : int
        Elements on the span.
    axial_inertia : bool
        Keep the axial (and slip) inertia; Fryba's series has transverse inertia only.
    span : float
        Span [m].
    lines : int
        Stud lines.
    """
    return ms.TrackBeam(
        spans=[span],
        connection=ms.Connection(k, lines=lines),
        elements_per_span=elements,
        damping_ratio=damping_ratio,
        axial_inertia=axial_inertia,
    )


def quarter_car(damped: bool = True) -> Car:
    """Body share (15.9 t) on two air springs (4e5 N/m each) over a 5.5 t bogie on four
    running tyres (1.5e6 N/m each) at x = +-0.2 m, axles at +-0.75 m, bounce DOFs only.

    Parameters
    ----------
    damped : bool
        Air-spring (2e4 N s/m each) and tyre (3e3 N s/m each) damping, or none.
    """
    cs, ct = (2e4, 3e3) if damped else (0.0, 0.0)
    body = Body("body", 15_900.0, (0.0, 2.0, 0.0), 2e4, 3e5, 3e5)
    bogie = Body("bogie", 5_500.0, (0.0, 0.2, 0.0), 3e3, 5e3, 6e3)
    springs = [AirSpring(1, (s * 0.9, 0.9, 0.0), 4e5, cs, 1.5e5, 0.0) for s in (1, -1)]
    tyres = [
        Tyre(1, "running", (s * 0.2, 0.0, dz), 1.5e6, ct) for s in (1, -1) for dz in (0.75, -0.75)
    ]
    car = Car((body, bogie), springs, tyres, length=4.0)
    return car.without(*[n for n in car.dof_names() if not n.endswith(".bounce")])


def sprung_mass_car(mass: float = 10_000.0, k: float = 3.55e6, c: float = 1.2e4) -> Car:
    """One mass [kg] on one running tyre (stiffness k [N/m], damping c [N s/m]) on the
    centreline; the car body is present (Car needs one) but masked, with no suspension."""
    body = Body("body", 1000.0, (0.0, 2.0, 0.0), 1e3, 1e3, 1e3)
    m = Body("mass", mass, (0.0, 0.2, 0.0), 1e3, 1e3, 1e3)
    car = Car((body, m), (), (Tyre(1, "running", (0.0, 0.0, 0.0), k, c),), length=2.0)
    return car.without(*[n for n in car.dof_names() if n != "mass.bounce"])


def train_stepper(beam, train, speed, dt, z_ref0, gamma=0.5, beta=0.25, **override):
    """A C stepper (exact method) for ``train`` on ``beam`` at ``speed`` [m/s], time step
    ``dt`` [s], reference point at ``z_ref0`` [m] at t = 0, Newmark ``gamma``, ``beta``;
    ``override`` replaces fields of its ``BeamTables`` or ``VehicleTables``, or gives its
    moving loads (``load``).  Returns (stepper, tyre table)."""
    s = beam.section
    tt = train.tyres(y_top=s.y_top, x_ref=s.x_ref, y_ref=s.y_ref)
    loads = override.pop("load", None)
    tables = door.BeamTables.of(beam), door.VehicleTables.of(train, tt, G, profiled=False)
    tables = [
        replace(t, **{k: override.pop(k) for k in list(override) if k in t.__dataclass_fields__})
        for t in tables
    ]
    if override:
        raise TypeError(f"train_stepper: no stepper table has {sorted(override)}")
    st = door.build(
        tables[0],
        door.Integration(dt=dt, gamma=gamma, beta=beta),
        door.Motion(z_ref0, speed=speed),
        vehicle=tables[1],
        loads=loads,
    )
    return st, tt


def run_quiet(st, n, nv):
    """Advance ``st`` by ``n`` steps recording nothing (``nv`` vehicle DOFs)."""
    return st.run(
        n,
        n,
        np.zeros(0, np.int64),
        np.zeros((0, _core.ELEM_NDOF)),
        np.zeros(0, np.int64),
        np.zeros((0, nv)),
        np.zeros(0, np.int64),
        False,
    )


def midspan_probe(beam, z=None):
    """(element, row of v) of the beam probe at ``z`` [m] (default midspan)."""
    e, xi = beam.locate([beam.length / 2 if z is None else z])
    row = _core.field_rows(beam.props, beam.lines, float(beam.elem_length[e[0]]), float(xi[0]))
    return int(e[0]), np.ascontiguousarray(row[0])  # field 0: v


def contact_rows(beam, tt, z, nb):
    """Rows b_i (n_tyre, nb) of each tyre's beam-side normal displacement at stations z [m];
    zero for a tyre off the beam (rigid ground)."""
    B = np.zeros((len(tt), nb))
    on = (z >= 0.0) & (z <= beam.length)
    if np.any(on):
        e, xi = beam.locate(np.clip(z, 0.0, beam.length))
        for i in np.nonzero(on)[0]:
            row, _ = _core.contact_beam_rows(
                beam.props,
                beam.lines,
                float(beam.elem_length[e[i]]),
                float(xi[i]),
                float(tt.x_beam[i]),
                float(tt.y_beam[i]),
                float(tt.nx[i]),
                float(tt.ny[i]),
            )
            d = beam.elem_free_dofs[e[i]]
            np.add.at(B[i], d[d >= 0], row[d >= 0])
    return B


def _rel(x, ref) -> float:
    """max |x - ref| / max |ref|."""
    return float(np.max(np.abs(x - ref)) / np.max(np.abs(ref)))


# -- moving_force ------------------------------------------------------------------------------

_MF_NOTE = (
    "Newmark period error (w1 dt)^2/12 = 2e-5 per radian at dt = T1/400 over up to "
    "45 rad, on a vibrating part up to 1.6 x static: ~1e-3 (measured <= 1.9e-3 "
    "undamped, 3e-4 damped); series tail 2e-8; FE frequencies within 1e-8 (the "
    "test's tolerance)"
)


def _fryba_runs(damped: bool, quick: bool) -> list:
    ks = (1e9, K_FULL) if quick else (1e8, 1e9, 1e10, K_FULL)
    alphas = (0.3, 1.0) if quick else (0.1, 0.2, 0.3, 0.5, 0.7, 1.0)
    out = []
    for k in ks:
        beam = ss_beam(0.02 if damped else 0.0, k=k)
        ray = beam.rayleigh_coefficients() if damped else None
        f1 = float(oracles.ss_bending_omega(beam.section, k, L, [1.0])[0]) / (2 * np.pi)
        for alpha in alphas:
            speed, T1 = alpha * 2 * f1 * L, 1.0 / f1
            sc = Scenario(
                beam,
                speed=speed,
                approach=0.0,
                tail=1.5 * T1,
                dt=T1 / 400,
                stations={"mid": L / 2},
                reference=False,
            )
            res = simulate(sc, moving_forces=[(0.0, P)])
            v = res.channel("beam.mid.v")
            # simulate() starts the leading force 1e-9 m before the support
            v_ref = oracles.fryba_midspan(
                beam.section, k, L, P, speed, res.time, t_enter=1e-9 / speed, rayleigh=ray
            )
            name = f"{'damped 2 %' if damped else 'undamped'}, alpha {alpha:g}, k {k:.0e} N/m^2"
            out += [
                Check(
                    "moving_force",
                    name,
                    "peak midspan deflection [m]",
                    np.max(np.abs(v)),
                    np.max(np.abs(v_ref)),
                    2e-3,
                    note=_MF_NOTE,
                ),
                Check(
                    "moving_force",
                    name,
                    "midspan history max|v - v_ref| / peak [-]",
                    _rel(v, v_ref),
                    0.0,
                    2e-3,
                    mode="abs",
                    note=_MF_NOTE,
                ),
            ]
    return out


@case("moving_force", "Fryba series, undamped")
def fryba_undamped(quick: bool) -> list:
    """Constant force crossing a simply supported span, no damping, against Fryba's series
    over speed parameters alpha = V / (2 f1 L) and connection stiffnesses."""
    return _fryba_runs(False, quick)


@case("moving_force", "Fryba series, Rayleigh damped")
def fryba_damped(quick: bool) -> list:
    """As :func:`fryba_undamped` with 2 % Rayleigh damping (exact modal ratios)."""
    return _fryba_runs(True, quick)


def parked_stepper(beam, z, x, dt, gamma=0.5, beta=0.25):
    """A C stepper with the constant vertical force P at station z [m], lateral position x
    [m], speed 0, applied from rest at t = 0."""
    load = np.array([[0.0, x, beam.section.y_ref, 0.0, 1.0, P]])
    return door.build(
        beam, door.Integration(dt=dt, gamma=gamma, beta=beta), door.Motion(z), loads=load
    )


@case("moving_force", "parked force: energy conserved, damped settles to static")
def parked_force(quick: bool) -> list:
    """A force applied suddenly at rest at an off-centre, off-axis station (bending,
    torsion and slip all move): undamped, E = 1/2 v'Mv + 1/2 q'Kq - F'q stays at its initial
    0; heavily damped, the state settles to ``beam.static``."""
    z, x = 11.3, 0.1
    beam = ss_beam(0.0, axial_inertia=True)  # M regular: M a(0) = F(0) is solvable
    M, K, _ = beam.matrices()
    F = beam.load_vector(point_loads=[(z, P, x)])
    scale = 0.5 * abs(F @ beam.solve(F))  # |total potential| at the static state [J]
    st = parked_stepper(beam, z, x, dt=2e-3)
    drift = 0.0
    for _ in range(10 if quick else 40):
        q, v = st.state()[:2]
        drift = max(drift, abs(0.5 * v @ M @ v + 0.5 * q @ K @ q - F @ q) / scale)
        run_quiet(st, 250, 0)
    out = [
        Check(
            "moving_force",
            f"parked force, undamped, {st.time:.0f} s",
            "max |E(t) - E(0)| / |E_static| [-]",
            drift,
            0.0,
            1e-9,
            mode="abs",
            note="average acceleration conserves this quadratic energy exactly; "
            "round-off of v = c1 q + h leaves ~1e-10 (measured 3.6e-10 in 40 s)",
        )
    ]
    beam = ss_beam(0.3, axial_inertia=True)
    st = parked_stepper(beam, z, x, dt=2e-3)
    run_quiet(st, 4000, 0)
    q = st.state()[0]
    stat = beam.static(point_loads=[(z, P, x)])
    out.append(
        Check(
            "moving_force",
            "parked force, damping 0.3, after 8 s",
            "max DOF |q - q_static| / max |q_static| [-]",
            np.max(np.abs(q - stat.q)) / np.max(np.abs(stat.q)),
            0.0,
            1e-8,
            mode="abs",
            note="slowest damped mode decayed to < 1e-12; 1e-8 leaves "
            "room for the lateral mode's lower Rayleigh ratio",
        )
    )
    return out


# -- sprung_mass -------------------------------------------------------------------------------

_SM_NOTE = (
    "Newmark at dt = 0.5 ms: (w dt)^2/12 = 7e-6 per radian over ~40 rad -> ~3e-4 of "
    "the vibrating part; oracle truncation at 12 modes ~5e-5 (test tolerances: 1e-3 "
    "deflection, 2e-3 acceleration, a difference of large tyre terms, 2e-4 force)"
)


def _vehicle_checks(name, v, v_ref, a, a_ref, f, f_ref, f_scale) -> list:
    def chk(q, c, r, tol, **kw):
        return Check("sprung_mass", name, q, c, r, tol, note=_SM_NOTE, **kw)

    return [
        chk("peak midspan deflection [m]", np.max(np.abs(v)), np.max(np.abs(v_ref)), 1e-3),
        chk("midspan history max|v - v_ref| / peak [-]", _rel(v, v_ref), 0.0, 1e-3, mode="abs"),
        chk("peak vehicle acceleration [m/s^2]", np.max(np.abs(a)), np.max(np.abs(a_ref)), 2e-3),
        chk(
            "acceleration history max|a - a_ref| / peak [-]", _rel(a, a_ref), 0.0, 2e-3, mode="abs"
        ),
        chk(
            "tyre force history max|f - f_ref| / static load [-]",
            np.max(np.abs(f - f_ref)) / f_scale,
            0.0,
            2e-4,
            mode="abs",
        ),
    ]


@case("sprung_mass", "moving sprung mass against the modal ODE")
def sprung_mass(quick: bool) -> list:
    """A 10 t mass on one tyre (3 Hz, 10 % damped on rigid ground) crossing a 30 m span
    (2 % damped, 20 elements) against the modal ODE oracle (12 modes, solve_ivp)."""
    beam = ss_beam(0.02, elements=20)
    dt, z_ref0 = 5e-4, -2.0
    e, row = midspan_probe(beam)
    base = (10_000.0, 3.55e6, 1.2e4)  # mass [kg], tyre k [N/m], c [N s/m]: 3 Hz, 10 %
    runs = [(base, 25.0)]
    if not quick:
        # below ~20 m/s the acceleration's peak falls while the tyre-force error floor
        # (3e-5 mg, independent of dt and speed: mesh and truncation) stays; at 15 m/s the
        # history error is 2.5e-3 of the peak, beyond the test's 2e-3, so speeds stay at
        # 25-40 m/s; 5 t and 20 t at 3 Hz, and a stiff 10 t (5 Hz)
        runs += [
            (base, 32.0),
            (base, 40.0),
            ((5_000.0, 1.8e6, 6e3), 25.0),
            ((20_000.0, 7.1e6, 2.4e4), 25.0),
            ((10_000.0, 1e7, 2e4), 25.0),
        ]
    out = []
    for (m, k, c), speed in runs:
        train = Train([sprung_mass_car(m, k, c)])
        st, tt = train_stepper(beam, train, speed, dt, z_ref0)
        n = int(round(((L - z_ref0 - tt.z_offset.min()) / speed + 0.5) / dt))
        r = st.run(
            n,
            1,
            np.array([e], np.int64),
            row[None, :],
            np.array([0], np.int64),
            np.ones((1, 1)),
            np.array([2], np.int64),
            True,
        )
        v_ref, a_ref, f_ref = oracles.modal_vehicle_ode(
            beam.section,
            K_FULL,
            L,
            beam.rayleigh_coefficients(),
            [[m]],
            [[0.0]],
            [[0.0]],
            [-m * G],
            [[1.0]],
            z_ref0 + tt.z_offset,
            [k],
            [c],
            speed,
            r["time"],
        )
        out += _vehicle_checks(
            f"sprung mass {m / 1e3:g} t, {k:.3g} N/m at {speed:g} m/s",
            r["beam"][:, 0],
            v_ref,
            r["vehicle"][:, 0],
            a_ref[:, 0],
            r["forces"][:, 0],
            f_ref[:, 0],
            m * G,
        )
    return out


@case("sprung_mass", "quarter car against the modal ODE")
def quarter_car_ode(quick: bool) -> list:
    """Body share on two air springs over a bogie on four running tyres (bounce only),
    through ``simulate``, against the hand-written 2-DOF vehicle in the modal ODE oracle."""
    train = Train([quarter_car()])
    mb, mg, ks, cs, kt, ct = 15_900.0, 5_500.0, 8e5, 4e4, 1.5e6, 3e3  # springs: two summed
    Mv = np.diag([mb, mg])
    Kv = np.array([[ks, -ks], [-ks, ks]])
    Cv = np.array([[cs, -cs], [-cs, cs]])
    A = np.array([[0.0, 1.0]] * 4)  # every tyre moves with the bogie bounce
    out = []
    runs = [(K_FULL, 25.0)]
    if not quick:
        runs += [(K_FULL, 15.0), (K_FULL, 40.0), (1e8, 25.0), (1e9, 25.0), (1e10, 25.0)]
    for kc, speed in runs:
        # partial interaction: the span's vertical modes are still sin(n pi z / L), with
        # EI_eff,n (no axial inertia), so the oracle holds for any connection stiffness
        beam = ss_beam(0.02, k=kc, elements=20)
        sc = Scenario(
            beam,
            train=train,
            speed=speed,
            dt=5e-4,
            tail=0.5,
            stations={"mid": L / 2},
            reference=False,
        )
        res = simulate(sc)
        v_ref, a_ref, f_ref = oracles.modal_vehicle_ode(
            beam.section,
            kc,
            L,
            beam.rayleigh_coefficients(),
            Mv,
            Kv,
            Cv,
            -G * np.array([mb, mg]),
            A,
            sc.z_ref0 + sc.tyre_table.z_offset,
            np.full(4, kt),
            np.full(4, ct),
            speed,
            res.time,
        )
        out += _vehicle_checks(
            f"quarter car at {speed:g} m/s, k {kc:.0e} N/m^2",
            res.channel("beam.mid.v"),
            v_ref,
            res.channel("car0.floor.mid.ay"),
            a_ref[:, 0],
            res.channel("tyres.force"),
            f_ref,
            (mb + mg) * G / 4,
        )
    return out


@case("sprung_mass", "slow crossing is static at every instant")
def slow_crossing(quick: bool) -> list:
    """The quarter car at 0.1 m/s: the beam state equals ``beam.static`` under the current
    tyre forces, and the forces carry the weight."""
    beam = ss_beam(0.02)
    train = Train([quarter_car()])
    speed, dt, z_ref0 = 0.1, 0.02, -1.0
    st, tt = train_stepper(beam, train, speed, dt, z_ref0)
    W = train.total_mass * G
    note = (
        "dynamic residue at 0.1 m/s: damping force a1 K q' ~ 3e-6 of K q, inertia ~1e-7, "
        "entry transient decayed (t > 80 s)"
    )
    out = []
    for z_front in (15.0,) if quick else (9.0, 15.0, 22.4):
        n = int(round(((z_front - z_ref0 - tt.z_offset.max()) / speed - st.time) / dt))
        run_quiet(st, n, train.n_dof)
        qb, f = st.state()[0], st.state()[6]
        z = z_ref0 + tt.z_offset + speed * st.time
        stat = beam.static(point_loads=[(zi, -fi, xi) for zi, fi, xi in zip(z, f, tt.x_beam)])
        name = f"quarter car at 0.1 m/s, front axle at {z_front:g} m"
        out += [
            Check(
                "sprung_mass",
                name,
                "max DOF |q - q_static| / max |q_static| [-]",
                np.max(np.abs(qb - stat.q)) / np.max(np.abs(stat.q)),
                0.0,
                3e-5,
                mode="abs",
                note=note,
            ),
            Check("sprung_mass", name, "sum of tyre forces [N]", f.sum(), W, 1e-5, note=note),
        ]
    return out


# -- time_step ---------------------------------------------------------------------------------


def _order_checks(family, name, title, dts, err, expected, tol, note) -> list:
    """A Convergence record, its least-squares order and the worst pairwise order."""
    pair = np.log(np.array(err[:-1]) / np.array(err[1:])) / np.log(
        np.array(dts[:-1]) / np.array(dts[1:])
    )
    worst = float(pair[np.argmax(np.abs(pair - expected))])
    title = f"{title}, dt {dts[0]:.3g}..{dts[-1]:.3g} s ({len(dts)} steps)"
    return [
        Convergence(
            family, name, title, dts, err, "time step dt [s]", expected, ylabel="rms error / peak"
        ),
        Check(
            family,
            title,
            "observed order (least squares) [-]",
            observed_order(dts, err),
            expected,
            tol,
            mode="abs",
            note=note,
        ),
        Check(
            family,
            title,
            "observed order (worst halving) [-]",
            worst,
            expected,
            tol,
            mode="abs",
            note=note,
        ),
    ]


def _moving_force_history(beam, alpha, div, base, **kw):
    """Midspan history under P crossing at alpha, dt = T1 / div, output every T1 / base."""
    f1 = beam.first_vertical_frequency()
    T1 = 1.0 / f1
    sc = Scenario(
        beam,
        speed=alpha * 2 * f1 * beam.length,
        approach=0.0,
        tail=T1,
        dt=T1 / div,
        stations={"mid": beam.length / 2},
        decimate=div // base,
        reference=False,
        **kw,
    )
    return T1 / div, simulate(sc, moving_forces=[(0.0, P)]).channel("beam.mid.v")


def _dt_study(beam, alpha, divs, ref_div, **kw):
    """(dts, rms error / peak) against a run at T1 / ref_div."""
    base = divs[0]
    _, ref = _moving_force_history(beam, alpha, ref_div, base, **kw)
    dts, err = [], []
    for d in divs:
        dt, h = _moving_force_history(beam, alpha, d, base, **kw)
        n = min(h.size, ref.size)
        dts.append(dt)
        err.append(np.sqrt(np.mean((h[:n] - ref[:n]) ** 2)) / np.max(np.abs(ref)))
    return dts, err


@case("time_step", "Newmark order, moving force")
def newmark_order_moving_force(quick: bool) -> list:
    """Average-acceleration Newmark, moving force on the damped 30 m span: rms midspan error
    against a run at T1/3200 for dt = T1/50 ... T1/400 (quick: alpha 0.5, full interaction,
    the test; full: also alpha 0.25 and 1 and k = 1e9 N/m^2)."""
    runs = [(0.5, K_FULL)] + ([] if quick else [(0.25, K_FULL), (1.0, K_FULL), (0.5, 1e9)])
    out = []
    for alpha, k in runs:
        dts, err = _dt_study(ss_beam(0.02, k=k), alpha, (50, 100, 200, 400), 3200)
        out += _order_checks(
            "time_step",
            f"dt_newmark_moving_force_a{int(round(100 * alpha)):03d}_k1e{int(round(np.log10(k)))}",
            f"Newmark, moving force (alpha {alpha:g}, k {k:.0e} N/m^2, 2 % damping)",
            dts,
            err,
            2.0,
            0.1,
            "second order; reference error 1/64 of the finest; measured "
            "1.95-2.02 (the test's tolerance 0.1)",
        )
    return out


@case("time_step", "Newmark order, quarter car crossing")
def newmark_order_quarter_car(quick: bool) -> list:
    """The coupled solve: quarter car crossing the damped span at 25 m/s, rms errors of the
    midspan deflection and body acceleration against dt = 62.5 us."""
    beam = ss_beam(0.02)
    train = Train([quarter_car()])
    speed, z_ref0, T = 25.0, -2.0, 1.4
    e, row = midspan_probe(beam)
    out = {}
    for dt in (4e-3, 2e-3, 1e-3, 5e-4, 6.25e-5):
        st, _ = train_stepper(beam, train, speed, dt, z_ref0)
        r = st.run(
            int(round(T / dt)),
            int(round(4e-3 / dt)),
            np.array([e], np.int64),
            row[None, :],
            np.array([0], np.int64),
            np.array([[1.0, 0.0]]),
            np.array([2], np.int64),
            False,
        )
        out[dt] = (r["beam"][:, 0], r["vehicle"][:, 0])
    dts = [4e-3, 2e-3, 1e-3, 5e-4]
    note = (
        "second order; the tyres' entry and exit (kinks of the contact law off the time "
        "grid) and the reference's own error allow +-0.25 (the test's tolerance)"
    )
    res = []
    for i, (what, tag) in enumerate((("midspan deflection", "v"), ("body acceleration", "a"))):
        ref = out[6.25e-5][i]
        err = [np.sqrt(np.mean((out[d][i] - ref) ** 2)) / np.max(np.abs(ref)) for d in dts]
        res += _order_checks(
            "time_step",
            f"dt_newmark_quarter_car_{tag}",
            f"Newmark, quarter car at 25 m/s, {what}",
            dts,
            err,
            2.0,
            0.25,
            note,
        )
    return res


@case("time_step", "generalised-alpha order, moving force")
def genalpha_order(quick: bool) -> list:
    """Chung-Hulbert generalised-alpha on a 12 m span, moving force at alpha = 0.3: second
    order for any rho_inf.  Quick: rho_inf 0.7, dt = T1/25 ... T1/200 against T1/1600 (the
    test); full: rho_inf 0 ... 0.9 on T1/50 ... T1/400 against T1/3200 (strong numerical
    dissipation delays the asymptotic range: rho 0 gives 1.82 for the first halving from
    T1/25)."""
    beam = ss_beam(0.02, k=1e9, elements=6, span=12.0, lines=2)
    grid = ((25, 50, 100, 200), 1600) if quick else ((50, 100, 200, 400), 3200)
    out = []
    for rho in (0.7,) if quick else (0.0, 0.3, 0.5, 0.7, 0.9):
        dts, err = _dt_study(beam, 0.3, *grid, integrator="generalized-alpha", rho_inf=rho)
        out += _order_checks(
            "time_step",
            f"dt_genalpha_rho{int(round(10 * rho)):02d}",
            f"generalised-alpha rho_inf {rho:g}, moving force",
            dts,
            err,
            2.0,
            0.15,
            "second order for any rho_inf (Chung & Hulbert "
            "1993); reference error 1/64 of the finest; measured 1.95-2.02 "
            "(the test's tolerance 0.15)",
        )
    return out


@case("time_step", "generalised-alpha with rho_inf = 1 is Newmark")
def genalpha_rho_one(quick: bool) -> list:
    """rho_inf = 1 gives alpha_m = alpha_f = 1/2: each alpha-point equation is the mean of
    two consecutive Newmark equilibria, so the trajectories coincide."""
    beam = ss_beam(0.02, k=1e9, elements=6, span=12.0, lines=2)
    kw = dict(
        train=Train.hitachi_large(cars=1, load="AW2"),
        speed=20.0,
        dt=2e-3,
        tail=0.3,
        reference=False,
    )
    nm = simulate(Scenario(beam, **kw))
    ga = simulate(Scenario(beam, integrator="generalized-alpha", rho_inf=1.0, **kw))
    # The same recurrence up to floating-point order, so the difference is rounding, and its
    # size depends on the BLAS kernel: measured 5e-13 for deflection, slip and forces, and
    # 4.8e-8 .. 1.1e-7 for the floor acceleration (a small difference of large terms) under
    # OpenBLAS SkylakeX, Haswell and Sandybridge kernels. The bounds keep a 10x margin over
    # that; a wrong coefficient of either integrator differs at O(dt^2), > 1e-4.
    tols = {
        "beam.midspan.v": 1e-9,
        "beam.left_support.slip": 1e-9,
        "car0.floor.mid.ay": 1e-6,
        "tyres.force": 1e-9,
    }
    return [
        Check(
            "time_step",
            "Hitachi car, 20 m/s: generalised-alpha rho 1 vs Newmark",
            f"{c} max|diff| / peak [-]",
            _rel(ga.channel(c), nm.channel(c)),
            0.0,
            tol,
            mode="abs",
            note="the same recurrence up to floating-point order: measured "
            "5e-13 (deflection, slip, forces), 5e-8 .. 1.1e-7 across "
            "BLAS kernels (floor acceleration, a small difference of "
            "large terms; 1.0e-7 with the conforming element here); "
            "10x margin over rounding",
        )
        for c, tol in tols.items()
    ]


def crossing_energy_balance(beam, train, speed, dt, z_ref0, n_steps) -> dict:
    """Step an undamped crossing one step at a time and evaluate its discrete energy balance.

    E = 1/2 v'Mv + 1/2 q'Kq (beam and vehicle) + 1/2 sum k d^2 (tyres) - Fv'q_v; for average
    acceleration with equilibrium met every step, E_{n+1} - E_n = 1/2 q_n'(K_{n+1} - K_n)
    q_{n+1}, the discrete work of the moving contacts (zero with the train off the beam).
    Everything is evaluated from the stepper's states, ``beam.matrices()``, the train's
    matrices and the contact rows, independently of the stepper's Schur-complement solve.

    Parameters
    ----------
    beam : TrackBeam
        Undamped beam.
    train : Train
        Train with undamped, preload-free tyres.
    speed, dt, z_ref0 : float
        Speed [m/s], time step [s], reference point at t = 0 [m].
    n_steps : int
        Steps.

    Returns
    -------
    dict
        ``residual`` per step [J], ``E`` (n_steps + 1,) [J], ``work`` total moving-contact
        work [J], ``beam_energy`` largest beam strain energy [J], ``force_err`` largest
        |stepper tyre force - k d| [N].
    """
    Mb, Kb, _ = beam.matrices()
    Mv, Kv, Fv = train.mass_matrix(), train.stiffness_matrix(), train.gravity_force(G)
    st, tt = train_stepper(beam, train, speed, dt, z_ref0)
    if np.any(tt.c != 0) or np.any(tt.preload != 0):
        raise ValueError("train: the energy balance needs undamped, preload-free tyres")
    nb, nv = beam.n_dof, train.n_dof

    def tyre_bt(t):  # rows of the tyre deflections over (q_b, q_v)
        return np.hstack(
            [contact_rows(beam, tt, z_ref0 + tt.z_offset + speed * t, nb), -tt.vehicle_row]
        )

    def energy(state, Bt):
        qb, vb, _, qv, vv, _, _ = state
        q = np.concatenate([qb, qv])
        d = Bt @ q
        return (
            0.5 * vb @ Mb @ vb
            + 0.5 * qb @ Kb @ qb
            + 0.5 * vv @ Mv @ vv
            + 0.5 * qv @ Kv @ qv
            + 0.5 * np.sum(tt.k * d**2)
            - Fv @ qv
        ), q

    Bt = tyre_bt(st.time)
    E0, q = energy(st.state(), Bt)
    residual, E, work, beam_energy, force_err = [], [E0], 0.0, 0.0, 0.0
    for _ in range(n_steps):
        run_quiet(st, 1, nv)
        Bt1 = tyre_bt(st.time)
        state = st.state()
        E1, q1 = energy(state, Bt1)
        w = 0.5 * np.sum(tt.k * ((Bt1 @ q) * (Bt1 @ q1) - (Bt @ q) * (Bt @ q1)))
        residual.append(E1 - E[-1] - w)
        work += w
        E.append(E1)
        beam_energy = max(beam_energy, 0.5 * state[0] @ Kb @ state[0])
        force_err = max(force_err, float(np.max(np.abs(state[6] - tt.k * (Bt1 @ q1)))))
        Bt, q = Bt1, q1
    return dict(
        residual=np.array(residual),
        E=np.array(E),
        work=work,
        beam_energy=beam_energy,
        force_err=force_err,
    )


@case("time_step", "undamped crossing: discrete energy balance")
def energy_balance(quick: bool) -> list:
    """Undamped quarter car crossing the undamped span at 25 m/s (1 ms steps, 1.7 s: entry
    at 0.05 s, exit by 1.37 s, then free vibration): see :func:`crossing_energy_balance`."""
    train = Train([quarter_car(damped=False)])
    r = crossing_energy_balance(ss_beam(0.0), train, 25.0, 1e-3, -2.0, 1700)
    scale = 0.5 * train.total_mass * G * 1e-2  # weight x ~1 cm: the energies in play [J]
    note = (
        "round-off: E sums terms up to |Fv q_v| ~ 1e4 J from states whose velocities "
        "come from c1 q + h cancellations (the test's 1e-8)"
    )
    name = "undamped quarter car at 25 m/s, 1.7 s"
    return [
        Check(
            "time_step",
            name,
            "max accumulated balance residual / scale [-]",
            np.abs(np.cumsum(r["residual"])).max() / scale,
            0.0,
            1e-8,
            mode="abs",
            note=note,
        ),
        Check(
            "time_step",
            name,
            "E_end - E_0 [J]",
            r["E"][-1] - r["E"][0],
            r["work"],
            1e-8,
            scale=scale,
            note=note + "; scale = weight x 1 cm; the reference is "
            "the moving-contact work, far above the residual",
        ),
        Check(
            "time_step",
            name,
            "energy variation after exit / scale [-]",
            np.ptp(r["E"][-300:]) / scale,
            0.0,
            1e-8,
            mode="abs",
            note="every tyre on rigid ground, beam free: E conserved to round-off",
        ),
    ]


# -- modal_vs_exact ----------------------------------------------------------------------------


def _small(k=1e9, elements=6, span=12.0, damping_ratio=0.02):
    return ss_beam(damping_ratio, k=k, elements=elements, span=span, lines=2, axial_inertia=True)


@case("modal_vs_exact", "modal with every mode equals exact")
def modal_all_modes(quick: bool) -> list:
    """With every mode, R = K^-1 - Phi W^-2 Phi' vanishes: the modal stepper is the exact
    model in another basis (Hitachi car at 20 m/s on a 10 m span, 4 elements)."""
    out = []
    for k in (1e9,) if quick else (1e8, 1e9, 1e11):
        beam = _small(k=k, elements=4, span=10.0)
        kw = dict(
            train=Train.hitachi_large(cars=1, load="AW2"),
            speed=20.0,
            dt=2e-3,
            tail=0.3,
            reference=False,
        )
        exact = simulate(Scenario(beam, **kw))
        modal = simulate(Scenario(beam, method="modal", n_modes=beam.n_dof, **kw))
        for c in (
            "beam.midspan.v",
            "beam.left_support.slip",
            "beam.midspan.v_acc",
            "car0.floor.mid.ay",
            "tyres.force",
        ):
            out.append(
                Check(
                    "modal_vs_exact",
                    f"all {beam.n_dof} modes, k {k:.0e} N/m^2",
                    f"{c} max|diff| / peak [-]",
                    _rel(modal.channel(c), exact.channel(c)),
                    0.0,
                    1e-7,
                    mode="abs",
                    note="same equations in another basis: measured 1e-12 "
                    "(displacements, forces) to 6e-9 (floor acceleration); "
                    "any truncation errs by 1e-4 and more",
                )
            )
    return out


@case("modal_vs_exact", "modal truncation error falls; static correction helps")
def modal_truncation(quick: bool) -> list:
    """Modal error against exact (max over midspan deflection and support slip) for 4 ... 32
    modes, with and without the static correction of the truncated modes (quick: k = 1e9
    N/m^2, the test; full: also 1e8 and 1e10 N/m^2)."""
    kw = dict(
        train=Train.hitachi_large(cars=1, load="AW2"),
        speed=20.0,
        dt=2e-3,
        tail=0.2,
        reference=False,
    )
    fam, ns = "modal_vs_exact", (4, 8, 16, 32)
    out = []
    for k in (1e9,) if quick else (1e8, 1e9, 1e10):
        beam = _small(k=k, elements=8, span=16.0)
        exact = simulate(Scenario(beam, **kw))
        errs = {}
        for corr in (True, False):
            for n in ns:
                res = simulate(
                    Scenario(beam, method="modal", n_modes=n, static_correction=corr, **kw)
                )
                errs[corr, n] = max(
                    _rel(res.channel(c), exact.channel(c))
                    for c in ("beam.midspan.v", "beam.left_support.slip")
                )
        tag = f"k {k:.0e} N/m^2"
        out += [
            Check(
                fam,
                f"{n1} vs {n0} modes, corrected, {tag}",
                "error ratio e(n1) / e(n0) [-]",
                errs[True, n1] / errs[True, n0],
                0.0,
                1.0,
                mode="abs",
                note="more modes, smaller error (< 1: the error "
                "falls); a stiffer connection converges more slowly in the modes (the "
                "support slip's boundary layer): at 1e11 N/m^2 16 -> 32 modes stalls",
            )
            for n0, n1 in zip(ns[:-1], ns[1:])
        ]
        out += [
            Check(
                fam,
                f"{n} modes, {tag}",
                "error ratio corrected / plain [-]",
                errs[True, n] / errs[False, n],
                0.0,
                1 / 3,
                mode="abs",
                note="the truncated modes' static flexibility dominates plain "
                "truncation; measured factors 45-105, 3 required (the test's)",
            )
            for n in ns
        ]
        if k == 1e9:
            out.append(
                Check(
                    fam,
                    f"32 modes, corrected, {tag}",
                    "max|diff| / peak [-]",
                    errs[True, 32],
                    0.0,
                    1e-3,
                    mode="abs",
                    note="measured 4.3e-4 (the test's bound; at 1e10 N/m^2 it is "
                    "2.8e-3: slower modal convergence of the slip)",
                )
            )
    return out


@case("modal_vs_exact", "partitioned iteration converges to exact")
def partitioned(quick: bool) -> list:
    """The partitioned iteration's fixed point is the monolithic step: error against the
    exact stepper within 30 x its tolerance, falling with it; and the modal (every mode) and
    partitioned options under generalised-alpha equal the exact generalised-alpha run."""
    kw = dict(
        train=Train.hitachi_large(cars=1, load="AW2"),
        speed=20.0,
        dt=2e-3,
        tail=0.2,
        reference=False,
    )
    chans = ("beam.midspan.v", "car0.floor.mid.ay", "tyres.force")
    out = []
    runs = [(1e9, 1e-4), (1e9, 1e-10)]
    if not quick:
        runs += [(1e9, 1e-6), (1e9, 1e-7), (1e9, 1e-8)] + [
            (k, t) for k in (1e8, 1e10) for t in (1e-4, 1e-7, 1e-10)
        ]
    exact = {}
    for k, tol in runs:
        beam = _small(k=k, elements=8, span=16.0)
        if k not in exact:
            exact[k] = simulate(Scenario(beam, **kw))
        res = simulate(Scenario(beam, method="partitioned", tol=tol, **kw))
        for c in chans:
            # the floor acceleration (a small difference of large terms) has a round-off
            # floor of 3e-9 to 6e-9 (the every-mode modal run): 1e-8 is added for it
            floor = 1e-8 if c.endswith(".ay") else 0.0
            out.append(
                Check(
                    "modal_vs_exact",
                    f"partitioned, tol {tol:.0e}, k {k:.0e} N/m^2",
                    f"{c} max|diff| / peak [-]",
                    _rel(res.channel(c), exact[k].channel(c)),
                    0.0,
                    30 * tol + floor,
                    mode="abs",
                    note="the step residual maps onto the response "
                    "with a gain of order one and does not accumulate: measured "
                    "error/tol 0.01-8, 30 allowed (the test's), plus 1e-8 of "
                    "round-off floor for the floor acceleration",
                )
            )
    beam = _small(elements=4, span=10.0)
    base = dict(kw, tail=0.3, integrator="generalized-alpha", rho_inf=0.6)
    ex = simulate(Scenario(beam, **base))
    for opt in (dict(method="modal", n_modes=beam.n_dof), dict(method="partitioned", tol=1e-11)):
        res = simulate(Scenario(beam, **opt, **base))
        out.append(
            Check(
                "modal_vs_exact",
                f"{opt['method']}, generalised-alpha rho 0.6",
                "max|diff| / peak (deflection, floor acc., forces) [-]",
                max(_rel(res.channel(c), ex.channel(c)) for c in chans),
                0.0,
                1e-7,
                mode="abs",
                note="the exact generalised-alpha step in another basis "
                "/ converged iteration: measured 4.5e-9",
            )
        )
    return out


__all__ = [
    "ss_beam",
    "quarter_car",
    "sprung_mass_car",
    "train_stepper",
    "run_quiet",
    "midspan_probe",
    "contact_rows",
    "parked_stepper",
    "crossing_energy_balance",
]
