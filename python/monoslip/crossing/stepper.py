"""Arguments of the C stepper (``_core.Stepper``) built from the model objects: the one
place that turns a TrackBeam, a Train and its tyre table, a smooth track or a list of moving
loads into the arrays the C core takes.  Used by ``simulate``, the verification cases, the
benchmarks and the tests that drive the stepper directly.
"""

from __future__ import annotations

import weakref

import numpy as np

from .. import _core
from ..foundation import validate as check
from ..foundation.blas import one_thread
from ..model.beam import ELEM_NDOF, TrackBeam
from ..model.speed_profile import SpeedProfile
from ..model.substructure import stepper_probes
from ..model.vehicle import Train
from .scenario import Scenario

__all__ = ["beam_args", "vehicle_args", "empty_vehicle", "no_profiles", "moving_load_table"]


def beam_args(beam: TrackBeam) -> dict:
    """The beam's stepper arguments: band matrices, Rayleigh coefficients, element tables,
    the DOF range of each beam segment (``TrackBeam.stepper_segments``) and the bearing
    dashpots (``TrackBeam.dashpot_entries``, none on a TrackBeam)."""
    seg_of_elem, seg_range = beam.stepper_segments()
    a0, a1 = beam.rayleigh_coefficients()
    cd_index, cd_val = beam.dashpot_entries()
    return dict(
        Kb=beam.Kb,
        Mb=beam.Mb,
        a0=float(a0),
        a1=float(a1),
        elem_start=np.ascontiguousarray(beam.elem_start),
        elem_length=np.ascontiguousarray(beam.elem_length),
        elem_dofs=beam.elem_free_dofs,
        elem_seg=seg_of_elem,
        seg_range=seg_range,
        props=beam.props,
        lines=beam.lines,
        cd_index=cd_index,
        cd_val=cd_val,
    )


def empty_vehicle() -> dict:
    """Vehicle arguments of a run without a train (moving forces, quasi-static reference)."""
    z = np.zeros((0, 0))
    return dict(Mv=z, Kv=z, Cv=z, Fv=np.zeros(0), tyre=np.zeros((0, 10)), tyre_row=np.zeros((0, 0)))


def vehicle_args(train: Train, tt, g: float, profiled: bool) -> dict:
    """The train's stepper arguments: M, K, C, the gravity load for ``g`` [m/s^2] and the tyre
    table ``tt`` with each tyre's profile index (-1, no profile, unless ``profiled``)."""
    profile = tt.profile.astype(float) if profiled else -np.ones(len(tt))
    tyre = np.column_stack(
        [
            tt.z_offset,
            tt.x_beam,
            tt.y_beam,
            tt.nx,
            tt.ny,
            tt.k,
            tt.c,
            tt.preload,
            tt.unilateral.astype(float),
            profile,
        ]
    )
    M, K, C = train.mass_matrix(), train.stiffness_matrix(), train.damping_matrix()
    F, rows = train.gravity_force(g), tt.vehicle_row
    T = train._rigid_surge_transform()
    if T is not None:  # the stepper's DOFs are p, q = T p (see Train._rigid_surge_transform)
        M, K, C, F, rows = T.T @ M @ T, T.T @ K @ T, T.T @ C @ T, T.T @ F, rows @ T
        rigid = np.count_nonzero(T, axis=0) > 1
        scale = max(float(np.abs(K).max()), 1.0)
        if np.abs(K[:, rigid]).max() > 1e-9 * scale:  # a tie the grouping did not see
            raise RuntimeError("rigid surge transform: the grouped surges are not free")
        # zero in exact arithmetic (no spring is stretched); round-off must not make the
        # static start see a tiny stiffness on a free motion
        K[:, rigid] = K[rigid, :] = 0.0
        F[rigid] = 0.0
        rows[:, rigid] = 0.0
    _check_static_stiffness(train, K, F, rows, tt.k)
    return dict(
        Mv=np.ascontiguousarray(M),
        Kv=np.ascontiguousarray(K),
        Cv=np.ascontiguousarray(C),
        Fv=np.ascontiguousarray(F),
        tyre=np.ascontiguousarray(tyre),
        tyre_row=np.ascontiguousarray(rows),
    )


def _check_static_stiffness(train: Train, K, F, rows, k_tyre) -> None:
    """Raise SingularMatrixError naming the vehicle's static stiffness on the rigid track
    (suspension plus tyres, the matrix of the static start) and its unrestrained DOF when
    a motion other than a free, unloaded one (held at rest by the stepper) has no stiffness."""
    A = K + (rows.T * k_tyre) @ rows
    held = np.all(A == 0.0, axis=0) & (F == 0.0)
    sub = A[np.ix_(~held, ~held)]
    if sub.size == 0:
        return
    lam, vec = np.linalg.eigh(sub)
    if lam[0] > 1e-12 * max(float(np.abs(lam).max()), 1.0):
        return
    worst = int(np.argmax(np.abs(vec[:, 0])))
    dof = np.array(train.dof_names())[~held][worst]
    err = _core.SingularMatrixError(
        f"vehicle static stiffness (suspension + tyres on the rigid approach) matrix is "
        f"singular: the train is a mechanism on a rigid track, {dof} has no stiffness "
        f"against the load (give it a spring or tyre, or remove it with Car.without)"
    )
    err.matrix = "vehicle static stiffness"
    err.pivot = int(np.flatnonzero(~held)[worst]) + 1
    raise err


def no_profiles() -> dict:
    """Profile arguments of a smooth track (no irregularity profile)."""
    return dict(prof_z0=0.0, prof_dz=1.0, prof=np.zeros((0, 4)))


def moving_load_table(offsets, forces, x, y, nx, ny) -> np.ndarray:
    """Rows (offset, x, y, nx, ny, force) of the stepper's moving loads; scalars broadcast."""
    cols = np.broadcast_arrays(
        *(np.asarray(c, dtype=np.float64) for c in (offsets, x, y, nx, ny, forces))
    )
    return np.ascontiguousarray(np.column_stack(cols)).reshape(-1, 6)


def _run(stepper, n_steps, decimate, beam_probes, veh_probes, tyre_forces, nv=0):
    nv_cols = veh_probes[0][1].size if veh_probes else nv
    with one_thread():
        return _run_probes(
            stepper, n_steps, decimate, beam_probes, veh_probes, tyre_forces, nv_cols
        )


def _vehicle_probe_arrays(veh_probes, nv: int):
    """The stepper's vehicle probe rows (n, nv) and sources (n,) of ``veh_probes``."""
    rows = np.ascontiguousarray(np.array([p[1] for p in veh_probes]).reshape(len(veh_probes), nv))
    return rows, np.array([p[2] for p in veh_probes], dtype=np.int64)


def _run_probes(stepper, n_steps, decimate, beam_probes, veh_probes, tyre_forces, nv_cols):
    combined = any(p[1] is None for p in beam_probes)
    if combined:  # substructure channels: sums of single-DOF probes
        beam_arrays, fold = stepper_probes(beam_probes)
    else:
        beam_arrays = (
            np.array([p[1] for p in beam_probes], dtype=np.int64),
            np.ascontiguousarray(np.array([p[2] for p in beam_probes]).reshape(-1, ELEM_NDOF)),
            np.array([p[3] for p in beam_probes], dtype=np.int64),
        )
    out = stepper.run(
        n_steps, decimate, *beam_arrays, *_vehicle_probe_arrays(veh_probes, nv_cols), tyre_forces
    )
    if combined:
        out["beam"] = fold(out["beam"])
    return out


def _speed_args(sc: Scenario, n_steps: int | None) -> dict:
    """Stepper keywords of the train's motion: a constant ``speed`` [m/s] (the old path, bit
    for bit), or the profile's front travel and speed at every step (none while the run's
    ``n_steps`` is not known)."""
    if sc.park or not isinstance(sc.speed, SpeedProfile):
        return dict(speed=0.0 if sc.park else float(sc.speed))
    if n_steps is None:
        return {}
    front, front_speed = sc.front_travel(n_steps)
    return dict(speed=float(front_speed[0]), front=front, front_speed=front_speed)


# -- stepper options: method, integrator, start on the beam, error against exact ----------
#
# method='modal': q_b = Phi eta + R F_b, Phi the mass-normalised beam modes kept (n_modes,
# or all up to modal_cutoff [Hz]), Rayleigh damping a0 + a1 w^2 per mode (the full model's),
# and the static correction R = K^-1 - Phi W^-2 Phi^T of the truncated modes applied to the
# current beam load (mode-acceleration: displacements, slip and axial forces include it,
# accelerations are modal).  The contact is solved exactly in every step with the modal
# compliance plus R.  method='partitioned': beam and train alternate inside each step
# (Aitken-relaxed fixed point on the forces of the tyres on the beam) until the force change
# is below tol; Result.meta['partitioned'] holds the iterations used and the final residual.
# integrator='generalized-alpha': Chung-Hulbert, alpha_m = (2 rho - 1)/(rho + 1),
# alpha_f = rho/(rho + 1), gamma = 1/2 - alpha_m + alpha_f, beta = (1 - alpha_m + alpha_f)^2/4,
# tyre forces and loads at t_{n+1-alpha_f} (exact monolithic coupling kept).
# simulate(..., compare_exact=True) also runs the exact monolithic Newmark scenario and puts
# error_vs_exact (max over the main channels of max|x - x_exact| / max|x_exact|) into
# Result.meta and the summary, per channel in meta['error_vs_exact_channels'].

METHOD_CODES = {"exact": 0, "modal": 1, "partitioned": 2, "window": 0}


def genalpha_parameters(rho_inf: float) -> tuple[float, float, float, float]:
    """Chung-Hulbert generalised-alpha parameters (alpha_m, alpha_f, gamma, beta) for the
    spectral radius ``rho_inf`` [-] in [0, 1] at infinite frequency."""
    rho = check.param("rho_inf", rho_inf)
    am = (2.0 * rho - 1.0) / (rho + 1.0)
    af = rho / (rho + 1.0)
    return am, af, 0.5 - am + af, 0.25 * (1.0 - am + af) ** 2


def beam_modes_for(
    beam: TrackBeam, n_modes: int | None = None, cutoff: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Mass-normalised shapes (n, n_dof) and squared circular frequencies [rad^2/s^2] of the
    lowest ``n_modes`` modes, or of every mode up to ``cutoff`` [Hz].  Cached per beam."""
    cache = _MODE_CACHE.setdefault(beam, {})
    key = (n_modes, cutoff)
    if key not in cache:
        cache[key] = _beam_modes_uncached(beam, n_modes, cutoff)
    return cache[key]


_MODE_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _beam_modes_uncached(beam, n_modes, cutoff):
    if n_modes is not None:
        m = beam.modes(n_modes)
    else:
        n = min(10, beam.n_dof)
        while True:
            m = beam.modes(n)
            if m.frequencies[-1] > cutoff or n == beam.n_dof:
                break
            n = min(2 * n, beam.n_dof)
        keep = m.frequencies <= cutoff
        if not np.any(keep):
            raise ValueError(
                f"Scenario.modal_cutoff = {cutoff} Hz is below the first beam mode "
                f"({m.frequencies[0]:.4g} Hz)"
            )
        m = type(m)(
            frequencies=m.frequencies[keep],
            shapes=m.shapes[keep],
            kind=[k for k, s in zip(m.kind, keep) if s],
            energy_fractions=m.energy_fractions[keep],
            beam=beam,
        )
    return np.ascontiguousarray(m.shapes), np.ascontiguousarray(m.omega**2)


def _option_args(sc: Scenario, with_method: bool = True) -> dict:
    """Stepper keywords of the integrator and the solution method."""
    kw = dict(gamma=float(sc.gamma), beta=float(sc.beta), **_speed_args(sc, None))
    if sc.integrator == "generalized-alpha":
        am, af, g, b = genalpha_parameters(sc.rho_inf)
        kw.update(gamma=g, beta=b, alpha_m=am, alpha_f=af)
    if not with_method:
        return kw
    kw.update(
        method=METHOD_CODES[sc.method],
        allow_on_beam=True,
        tol=float(sc.tol),
        max_iter=int(sc.max_iter),
        static_correction=bool(sc.static_correction),
    )
    if sc.method == "modal":
        shapes, w2 = beam_modes_for(sc.beam, sc.n_modes, sc.modal_cutoff)
        kw.update(modes=shapes, omega2=w2)
    return kw
