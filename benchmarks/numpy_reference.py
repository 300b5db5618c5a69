"""A straightforward NumPy/SciPy implementation of the coupled train-beam equations.

This is the code a researcher would write for the model of docs/theory.md §9–10, with no attention to
speed beyond using sparse matrices: at every time step it builds the tyres' contact rows,
assembles the coupled effective matrix of beam and train (scipy.sparse, or dense) and solves
it with SciPy (``spsolve`` / ``scipy.linalg.solve``).  It is the speed baseline of
``bench_crossing.py`` and an independent check of the C stepper (``_core.Stepper``), which
eliminates the same equations exactly but in a different way (a Schur complement over the
tyres on the beam).

Equations (same conventions as ``csrc/contact.h`` and ``csrc/stepper.h``).  Over all DOFs
``q = (q_b, q_v)`` (beam free DOFs, train DOFs) and the tyres i,

    gap      delta_i  = G_i q + r_i,         G_i = (b_i, -a_i)
    rate     delta_i' = G_i q' + V b_i' . q_b + V r_i'
    force    f_i = P_i + k_i delta_i + c_i delta_i'      (0 for a lost unilateral tyre)
    motion   M q'' + C q' + K q + sum_i G_i^T f_i = F    (F: gravity on the train)

with b_i the beam surface row of the contact (``_core.contact_beam_rows``; zero off the beam,
where the tyre stands on rigid ground), b_i' its z-derivative, a_i the tyre's vehicle row,
r_i the irregularity under the tyre.  Newmark (gamma, beta): ``q' = c1 q + hv``,
``q'' = c2 q + ha`` at t + dt, so each step solves

    (K^ + G^T (D G + C_t V B')) q = F - M ha - C hv - G^T kappa,
    kappa_i = P_i + k_i r_i + c_i V r_i' + c_i G_i hv,   D = diag(k_i + c1 c_i),

and f = kappa + (D G + C_t V B') q; unilateral tyres leave / rejoin the active set until it
is consistent (the rule of the C stepper).  The train starts in static equilibrium on the
rigid approach with the beam at rest.  Smooth track or any ``Irregularity``.
"""

from __future__ import annotations

import importlib

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from monoslip import _core

S = importlib.import_module(
    "monoslip.crossing.run"
)  # the module; monoslip.simulate is the function

MAX_ACTIVE_SET_ITER = 50


def band_to_sparse(ab: np.ndarray) -> sp.csc_matrix:
    """Symmetric sparse matrix from lower band storage ``ab[j, d] = A[j + d, j]``."""
    n, kd1 = ab.shape
    diags, offsets = [], []
    for d in range(kd1):
        diags.append(ab[: n - d, d])
        offsets.append(-d)
        if d:
            diags.append(ab[: n - d, d])
            offsets.append(d)
    return sp.diags(diags, offsets, shape=(n, n), format="csc")


def run(sc: S.Scenario, n_steps: int | None = None, dense: bool = False) -> dict:
    """Integrate the train crossing of ``sc`` step by step with NumPy/SciPy.

    Parameters
    ----------
    sc : Scenario
        The scenario (train mode; ``sc.reference`` is ignored).
    n_steps : int or None
        Number of time steps of ``dt`` [s]; None: ``sc.n_steps`` (the full crossing).
    dense : bool
        Solve the coupled system densely (``scipy.linalg.solve``) instead of with
        ``scipy.sparse.linalg.spsolve``.

    Returns
    -------
    dict
        ``time`` (n_out,) [s]; ``beam`` (n_out, n_beam_probes) and ``vehicle``
        (n_out, n_vehicle_probes) in the units of the channels of ``simulate``; ``forces``
        (n_out, n_tyre) [N]; ``beam_names``, ``vehicle_names``; ``loss_count``,
        ``tension_count`` (n_tyre,).
    """
    beam, train = sc.beam, sc.train
    nb = beam.n_dof
    n_steps = sc.n_steps if n_steps is None else int(n_steps)
    if n_steps < 0:
        raise ValueError(f"n_steps must be >= 0 (steps of dt), got {n_steps}")
    dt, gam, bet, V = float(sc.dt), float(sc.gamma), float(sc.beta), float(sc.speed)
    c1, c2 = gam / (bet * dt), 1.0 / (bet * dt * dt)

    # beam matrices (sparse) and Rayleigh damping
    Kb, Mb = band_to_sparse(beam.Kb), band_to_sparse(beam.Mb)
    a0, a1 = beam.rayleigh_coefficients()
    Cb = a0 * Mb + a1 * Kb
    # train matrices
    Mv = train.mass_matrix()
    Kv = train.stiffness_matrix()
    Cv = train.damping_matrix()
    Fv = train.gravity_force(sc.g)
    nv = Mv.shape[0]
    n = nb + nv
    M = sp.block_diag([Mb, sp.csc_matrix(Mv)], format="csc")
    K = sp.block_diag([Kb, sp.csc_matrix(Kv)], format="csc")
    C = sp.block_diag([Cb, sp.csc_matrix(Cv)], format="csc")
    F = np.concatenate([np.zeros(nb), Fv])
    Khat = (K + c1 * C + c2 * M).tocsc()

    # tyres
    tt = sc.tyre_table
    nt = len(tt)
    A = tt.vehicle_row  # (nt, nv)
    k, c, P = tt.k, tt.c, tt.preload
    uni = tt.unilateral.astype(bool)
    z_ref0 = sc.z_ref0
    smooth = sc.irregularity is None or sc.irregularity.is_smooth
    if not smooth:
        z_lo = z_ref0 + float(tt.z_offset.min()) - 1.0
        z_hi = z_ref0 + float(tt.z_offset.max()) + V * sc.duration + 1.0
        grid = sc.irregularity.grid(z_lo, z_hi)

    def profile(z):
        if smooth:
            return np.zeros(nt), np.zeros(nt)
        r, dr = _core.profile_eval(
            float(grid.z0),
            float(grid.dz),
            np.ascontiguousarray(grid.samples),
            np.ascontiguousarray(z),
        )
        idx = tt.profile.astype(int)
        return r[idx, np.arange(nt)], dr[idx, np.arange(nt)]

    def contact_matrices(t):
        """G (nt x n) and B' (nt x n, beam part only) at time t, as sparse matrices."""
        z = z_ref0 + tt.z_offset + V * t
        on = (z >= beam.elem_start[0]) & (z <= beam.length)
        rows_i, cols, vals, dvals = [], [], [], []
        if np.any(on):
            e, xi = beam.locate(z[on])
            row, drow = _core.contact_beam_rows_batch(
                beam.props,
                beam.lines,
                np.ascontiguousarray(beam.elem_length[e]),
                np.ascontiguousarray(xi),
                np.ascontiguousarray(tt.x_beam[on]),
                np.ascontiguousarray(tt.y_beam[on]),
                np.ascontiguousarray(tt.nx[on]),
                np.ascontiguousarray(tt.ny[on]),
            )
            dofs = beam.elem_free_dofs[e]  # (m, ELEM_NDOF); -1: no free DOF
            keep = dofs >= 0
            ii = np.broadcast_to(np.nonzero(on)[0][:, None], dofs.shape)
            rows_i, cols = ii[keep], dofs[keep]
            vals, dvals = row[keep], drow[keep]
        Bv = sp.coo_matrix((vals, (rows_i, cols)), shape=(nt, n))
        Bd = sp.coo_matrix((dvals, (rows_i, cols)), shape=(nt, n)).tocsr()
        Av = sp.hstack([sp.csr_matrix((nt, nb)), sp.csr_matrix(-A)])
        G = (Bv.tocsr() + Av).tocsr()
        r, dr = profile(z)
        return G, Bd, r, dr

    # initial state: beam at rest, train in static equilibrium on the rigid approach
    q, v, a = np.zeros(n), np.zeros(n), np.zeros(n)
    r0, _ = profile(z_ref0 + tt.z_offset)
    K0 = Kv + (A.T * k) @ A
    rhs0 = Fv + A.T @ (P + k * r0)
    rest = np.all(K0 == 0.0, axis=0) & (rhs0 == 0.0)  # e.g. a surge with no stiffness
    K0[rest, rest] = 1.0
    q[nb:] = scipy.linalg.solve(K0, rhs0)
    f = P + k * (r0 - A @ q[nb:])
    active = np.ones(nt, dtype=bool)

    beam_probes = S._beam_probes(beam, sc.stations)
    veh_probes = S._vehicle_probes(train, sc.floor_height)
    n_out = n_steps // sc.decimate + 1
    out_b = np.zeros((n_out, len(beam_probes)))
    out_v = np.zeros((n_out, len(veh_probes)))
    out_f = np.zeros((n_out, nt))
    time = np.zeros(n_out)
    loss, tension = np.zeros(nt, dtype=np.int64), np.zeros(nt, dtype=np.int64)

    def write(j, t):
        time[j] = t
        src = (q, v, a)
        for p, (_, e, row, s) in enumerate(beam_probes):
            dofs = beam.elem_free_dofs[e]
            m = dofs >= 0
            out_b[j, p] = row[m] @ src[s][:nb][dofs[m]]
        for p, (_, row, s) in enumerate(veh_probes):
            out_v[j, p] = row @ src[s][nb:]
        out_f[j] = f

    t = 0.0
    write(0, t)
    j = 1
    for step in range(1, n_steps + 1):
        t1 = t + dt
        hv = -c1 * q - (gam / bet - 1.0) * v - dt * (gam / (2.0 * bet) - 1.0) * a
        ha = -c2 * q - v / (bet * dt) - (1.0 / (2.0 * bet) - 1.0) * a
        R = F - M @ ha - C @ hv
        G, Bd, r, dr = contact_matrices(t1)
        for it in range(MAX_ACTIVE_SET_ITER + 1):
            w = active.astype(float)
            kappa = P + k * r + c * V * dr + c * (G @ hv)
            # tyre force as a function of q: f = kappa + Fq q
            Fq = sp.diags(k + c1 * c) @ G + sp.diags(c * V) @ Bd
            Keff = Khat + G.T @ sp.diags(w) @ Fq
            rhs = R - G.T @ (w * kappa)
            if dense:
                q_new = scipy.linalg.solve(Keff.toarray(), rhs)
            else:
                q_new = spla.spsolve(Keff.tocsc(), rhs)
            f_trial = kappa + Fq @ q_new
            if it == 0:
                tension += (~uni) & (f_trial < 0.0)
            lose = uni & active & (f_trial < 0.0)
            gain = uni & ~active & (f_trial > 0.0)
            loss += lose
            if not (np.any(lose) or np.any(gain)):
                break
            active = (active & ~lose) | gain
        else:
            raise RuntimeError(f"contact set did not settle at step {step}")
        f = np.where(active, f_trial, 0.0)
        q = q_new
        v = c1 * q + hv
        a = c2 * q + ha
        t = t1
        if step % sc.decimate == 0:
            write(j, t)
            j += 1
    return dict(
        time=time,
        beam=out_b,
        vehicle=out_v,
        forces=out_f,
        beam_names=[p[0] for p in beam_probes],
        vehicle_names=[p[0] for p in veh_probes],
        loss_count=loss,
        tension_count=tension,
    )
