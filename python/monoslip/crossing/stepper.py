"""Arguments of the C stepper (``_core.Stepper``) built from the model objects: the one
place that turns a TrackBeam, a Train and its tyre table, a smooth track or a list of moving
loads into the arrays the C core takes.  Used by ``simulate``, the verification cases, the
benchmarks and the tests that drive the stepper directly.
"""

from __future__ import annotations

import numpy as np

from .. import _core
from ..model.beam import TrackBeam
from ..model.vehicle import Train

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
