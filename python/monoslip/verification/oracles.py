"""Independent oracles of the verification cases and of the tests (written once, here).

Every function here is a closed form, a series or a second method written from the
theory, without the finite elements or the stepper of the package: the verification cases
(``monoslip verify``) and the test suite compare the package against them.
"""
from __future__ import annotations

import numpy as np

# =============================================================================================
# dynamic oracles
# =============================================================================================
#
# A simply supported composite beam of span L with connection stiffness k [N/m^2] is, for
# vertical bending, an Euler-Bernoulli beam whose modes are exactly sin(n pi z / L), with the
# partial-interaction frequencies of DESIGN 6 (no axial or rotary inertia).  A point force P
# (up +) entering at z = 0 at speed V drives each mode as
#     q_n'' + 2 zeta_n omega_n q_n' + omega_n^2 q_n = 2 P / (m L) sin(n pi V t / L)
# while it is on the span and the mode vibrates freely after (Fryba, Vibration of Solids and
# Structures under Moving Loads, ch. 1).  Rayleigh damping C = a0 M + a1 K is classical, so
# zeta_n = a0 / (2 omega_n) + a1 omega_n / 2 is exact for it.


def ss_bending_omega(sec, k: float, L: float, n) -> np.ndarray:
    """Angular frequencies of the vertical bending modes of a simply supported span.

    Parameters
    ----------
    sec : Section
        The composite section (its layers' ``EA``, ``EI_x``, the lever arm ``h`` [m] and
        ``mass_per_length`` [kg/m] are used).
    k : float
        Connection stiffness [N/m^2], > 0.
    L : float
        Span [m], > 0.
    n : array_like
        Mode numbers (1, 2, ...).

    Returns
    -------
    ndarray
        omega_n [rad/s], the shape of ``n``:
        ``(n pi / L)^2 sqrt(EI_eff,n / m)`` with
        ``EI_eff,n = EI0 + (EI_inf - EI0) / (1 + (1 + beta)(n pi)^2 / (alpha L)^2)``.
    """
    n = np.asarray(n, dtype=float)
    EA = 1.0 / (1.0 / sec.concrete.EA + 1.0 / sec.steel.EA)
    EI0 = sec.concrete.EI_x + sec.steel.EI_x
    EIinf = EI0 + EA * sec.h**2
    beta = EA * sec.h**2 / EI0
    aL = np.sqrt(k * (1.0 / EA + sec.h**2 / EI0)) * L
    EI_n = EI0 + (EIinf - EI0) / (1.0 + (1.0 + beta) * (n * np.pi) ** 2 / aL**2)
    return (n * np.pi / L) ** 2 * np.sqrt(EI_n / sec.mass_per_length)


def modal_damping(omega, rayleigh) -> np.ndarray:
    """Modal damping ratios ``a0 / (2 w) + a1 w / 2`` of Rayleigh damping.

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s].
    rayleigh : (float, float) or None
        ``(a0 [1/s], a1 [s])``; None for no damping (zeros).
    """
    omega = np.asarray(omega, dtype=float)
    if rayleigh is None:
        return np.zeros_like(omega)
    a0, a1 = rayleigh
    return a0 / (2 * omega) + a1 * omega / 2


def sdof_harmonic(t, w, zeta, Om, F0, T) -> np.ndarray:
    """Response of ``q'' + 2 zeta w q' + w^2 q = F0 sin(Om t)`` on [0, T], then free.

    Zero initial state at t = 0; q = 0 for t < 0.  Vectorised over oscillators: ``w`` [rad/s],
    ``zeta`` [-], ``Om`` [rad/s] and ``F0`` [1/s^2 times the unit of q] of shape (n, 1), times
    ``t`` [s] of shape (m,); ``T`` [s] the end of the forcing.  Exact undamped resonance
    (w = Om) uses the limit form ``F0 / (2 w^2) (sin w t - w t cos w t)``.

    Returns
    -------
    ndarray
        q, shape (n, m).
    """
    t = np.asarray(t, dtype=float)[None, :]
    wd = w * np.sqrt(1.0 - zeta**2)
    D = (w**2 - Om**2) ** 2 + (2 * zeta * w * Om) ** 2
    res = np.abs(D) < 1e-20 * w**4  # exact undamped resonance: the limit form
    Dsafe = np.where(res, 1.0, D)
    A = np.where(res, 0.0, F0 * (w**2 - Om**2) / Dsafe)
    B = np.where(res, 0.0, -F0 * 2 * zeta * w * Om / Dsafe)
    C1 = -B
    C2 = (zeta * w * C1 - A * Om) / wd

    def forced(tt):
        e = np.exp(-zeta * w * tt)
        q = A * np.sin(Om * tt) + B * np.cos(Om * tt) + e * (
            C1 * np.cos(wd * tt) + C2 * np.sin(wd * tt))
        dq = A * Om * np.cos(Om * tt) - B * Om * np.sin(Om * tt) + e * (
            (-zeta * w * C1 + wd * C2) * np.cos(wd * tt) + (-zeta * w * C2 - wd * C1)
            * np.sin(wd * tt))
        qr = F0 / (2 * w**2) * (np.sin(w * tt) - w * tt * np.cos(w * tt))
        dqr = F0 / 2 * tt * np.sin(w * tt)
        return np.where(res, qr, q), np.where(res, dqr, dq)

    q_in, _ = forced(np.clip(t, 0.0, T))
    qT, vT = forced(np.full((1, 1), T))
    tau = np.clip(t - T, 0.0, None)
    q_free = np.exp(-zeta * w * tau) * (qT * np.cos(wd * tau)
                                        + (vT + zeta * w * qT) / wd * np.sin(wd * tau))
    return np.where(t <= T, np.where(t >= 0.0, q_in, 0.0), q_free)


def fryba_midspan(sec, k: float, L: float, P: float, speed: float, t, t_enter: float = 0.0,
                  rayleigh=None, n_max: int = 199) -> np.ndarray:
    """Midspan deflection under a constant force crossing a simply supported span (Fryba).

    Parameters
    ----------
    sec : Section
        Composite section (see :func:`ss_bending_omega`).
    k : float
        Connection stiffness [N/m^2].
    L : float
        Span [m].
    P : float
        Force [N], up positive (a weight is negative).
    speed : float
        Speed [m/s], > 0.
    t : array_like
        Times [s].
    t_enter : float
        Time [s] the force passes z = 0.
    rayleigh : (float, float) or None
        Rayleigh coefficients ``(a0 [1/s], a1 [s])``; None undamped.
    n_max : int
        Highest (odd) mode of the series; its tail is ~ 1/(6 n_max^3) of the static value.

    Returns
    -------
    ndarray
        v(L/2, t) [m], up positive.
    """
    n = np.arange(1, n_max + 1, 2, dtype=float)[:, None]  # even modes vanish at midspan
    w = ss_bending_omega(sec, k, L, n)
    zeta = np.minimum(modal_damping(w, rayleigh), 0.999)  # overdamped high terms are ~1e-8
    Om = n * np.pi * speed / L
    F0 = 2.0 * P / (sec.mass_per_length * L) * np.ones_like(w)
    q = sdof_harmonic(np.asarray(t, dtype=float) - t_enter, w, zeta, Om, F0, L / speed)
    return (np.sin(n * np.pi / 2) * q).sum(axis=0)


def modal_vehicle_ode(sec, k_conn: float, L: float, rayleigh, Mv, Kv, Cv, Fv, A, z_start,
                      k, c, speed: float, t_out, n_modes: int = 12, method: str = "LSODA"):
    """A vehicle crossing a simply supported span: modal beam coupled to the vehicle ODE.

    Beam modes ``phi_n = sqrt(2 / (m L)) sin(n pi z / L)`` with the frequencies of
    :func:`ss_bending_omega` and Rayleigh modal damping; vehicle ``Mv u'' + Cv u' + Kv u = Fv
    + A^T f``; beam ``q_n'' + 2 zeta w q_n' + w^2 q_n = -sum_i phi_n(z_i) f_i``; tyre i at
    ``z_i = z_start_i + V t`` transmits ``f_i = k_i d_i + c_i d_i'`` with ``d_i = v(z_i) - A_i
    u`` and the convective rate ``d/dt v(z_i(t), t) = v_t + V v_z`` while on the span, and
    runs on rigid ground (v = 0) otherwise.  The vehicle starts in static equilibrium on the
    ground, the beam at rest.  Integrated with ``scipy.integrate.solve_ivp`` (rtol 1e-10,
    atol 1e-14) piecewise between the tyres' entry and exit times, where the law has kinks.

    Parameters
    ----------
    sec : Section
        Composite section.
    k_conn : float
        Connection stiffness [N/m^2].
    L : float
        Span [m].
    rayleigh : (float, float) or None
        Beam Rayleigh coefficients ``(a0 [1/s], a1 [s])``.
    Mv, Kv, Cv : ndarray (nv, nv)
        Vehicle mass [kg], stiffness [N/m], damping [N s/m] (translational DOFs).
    Fv : ndarray (nv,)
        Vehicle external (gravity) forces [N], up positive.
    A : ndarray (nt, nv)
        Tyre i's vehicle-side displacement is ``A[i] @ u``.
    z_start : ndarray (nt,)
        Tyre stations [m] at t = 0.
    k, c : ndarray (nt,)
        Tyre stiffness [N/m] and damping [N s/m].
    speed : float
        Speed [m/s].
    t_out : ndarray
        Output times [s], increasing, starting at or after 0.
    n_modes : int
        Beam modes kept (12 -> 16 moves a 30 m span's peak deflection by 4e-5).
    method : str
        The ``solve_ivp`` method: ``"LSODA"`` (Adams at these tolerances: a fifth of the
        right-hand-side calls of ``"DOP853"``, the same solution to ~1e-9 of its peak).

    Returns
    -------
    v_mid : ndarray (n_t,)
        Midspan deflection [m].
    acc : ndarray (n_t, nv)
        Vehicle accelerations [m/s^2].
    f : ndarray (n_t, nt)
        Tyre forces [N] (compression positive).
    """
    import scipy.integrate

    Mv, Kv, Cv, A = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (Mv, Kv, Cv, A))
    Fv, z_start, k, c = (np.asarray(x, dtype=float) for x in (Fv, z_start, k, c))
    t_out = np.asarray(t_out, dtype=float)
    nm, nv = n_modes, Mv.shape[0]
    n = np.arange(1, nm + 1, dtype=float)
    w = ss_bending_omega(sec, k_conn, L, n)
    zeta = modal_damping(w, rayleigh)
    s = np.sqrt(2.0 / (sec.mass_per_length * L))
    kn = n * np.pi / L
    Minv = np.linalg.inv(Mv)
    MCv, MKv, MFv = Minv @ Cv, Minv @ Kv, Minv @ Fv

    def split(y):
        return y[:nm], y[nm:nm + nv], y[nm + nv:2 * nm + nv], y[2 * nm + nv:]

    MA = Minv @ A.T

    def make_rhs(on):
        """The right-hand side on a piece where the tyres ``on`` are on the span (the
        others run on rigid ground: their beam rows are zero)."""
        msk = on.astype(float)[:, None]

        def rhs(t, y):
            q, u, dq, du = split(y)
            arg = np.multiply.outer(z_start + speed * t, kn)
            ph, dph = msk * s * np.sin(arg), msk * ((s * speed) * kn) * np.cos(arg)
            f = k * (ph @ q - A @ u) + c * (ph @ dq + dph @ q - A @ du)
            return np.concatenate([dq, du, -2 * zeta * w * dq - w**2 * q - ph.T @ f,
                                   MFv - MCv @ du - MKv @ u + MA @ f])

        return rhs

    u0 = np.linalg.solve(Kv + A.T @ (k[:, None] * A), Fv)
    y = np.concatenate([np.zeros(nm), u0, np.zeros(nm + nv)])
    t_end = t_out[-1]
    cuts = np.concatenate([(0.0 - z_start) / speed, (L - z_start) / speed])
    cuts = np.unique(np.clip(np.concatenate([[0.0, t_end], cuts]), 0.0, t_end))
    Y = np.zeros((y.size, t_out.size))
    for ta, tb in zip(cuts[:-1], cuts[1:]):
        if tb - ta < 1e-12:
            continue
        zm = z_start + speed * 0.5 * (ta + tb)
        on = (zm >= 0.0) & (zm <= L)
        sol = scipy.integrate.solve_ivp(make_rhs(on), (ta, tb), y, method=method,
                                        rtol=1e-10, atol=1e-14, dense_output=True)
        if not sol.success:
            raise RuntimeError(f"modal_vehicle_ode: solve_ivp failed: {sol.message}")
        sel = (t_out >= ta) & (t_out <= tb)
        Y[:, sel] = sol.sol(t_out[sel])
        y = sol.y[:, -1]
    # outputs at t_out (tyres on the span inclusive of its ends)
    q, u, dq, du = split(Y)
    z = z_start[None, :] + speed * t_out[:, None]
    on = ((z >= 0.0) & (z <= L))[..., None]
    arg = kn * z[..., None]  # (n_t, nt, nm)
    ph, dph = np.where(on, s * np.sin(arg), 0.0), np.where(on, s * kn * np.cos(arg), 0.0)
    f = k * (np.einsum("tim,mt->ti", ph, q) - u.T @ A.T) + c * (
        np.einsum("tim,mt->ti", ph, dq) + speed * np.einsum("tim,mt->ti", dph, q)
        - du.T @ A.T)
    acc = (MFv[:, None] - MCv @ du - MKv @ u + MA @ f.T).T
    v_mid = (s * np.sin(kn * L / 2)) @ q
    return v_mid, acc, f
