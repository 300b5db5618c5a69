"""Arguments of the C stepper (``_core.Stepper``) built from the model objects: the one
place that turns a TrackBeam, a Train and its tyre table, a smooth track or a list of moving
loads into the arrays the C core takes.  Used by ``simulate``, the verification cases, the
benchmarks and the tests that drive the stepper directly.
"""
from __future__ import annotations

import numpy as np

from .beam import TrackBeam
from .vehicle import Train

__all__ = ["beam_args", "vehicle_args", "empty_vehicle", "no_profiles", "moving_load_table"]


def beam_args(beam: TrackBeam) -> dict:
    """The beam's stepper arguments: band matrices, Rayleigh coefficients, element tables and
    the DOF range of each beam segment (``TrackBeam.stepper_segments``)."""
    seg_of_elem, seg_range = beam.stepper_segments()
    a0, a1 = beam.rayleigh_coefficients()
    return dict(Kb=beam.Kb, Mb=beam.Mb, a0=float(a0), a1=float(a1),
                elem_start=np.ascontiguousarray(beam.elem_start),
                elem_length=np.ascontiguousarray(beam.elem_length),
                elem_dofs=beam.elem_free_dofs, elem_seg=seg_of_elem,
                seg_range=seg_range, props=beam.props, lines=beam.lines)


def empty_vehicle() -> dict:
    """Vehicle arguments of a run without a train (moving forces, quasi-static reference)."""
    z = np.zeros((0, 0))
    return dict(Mv=z, Kv=z, Cv=z, Fv=np.zeros(0), tyre=np.zeros((0, 10)),
                tyre_row=np.zeros((0, 0)))


def vehicle_args(train: Train, tt, g: float, profiled: bool) -> dict:
    """The train's stepper arguments: M, K, C, the gravity load for ``g`` [m/s^2] and the tyre
    table ``tt`` with each tyre's profile index (-1, no profile, unless ``profiled``)."""
    profile = tt.profile.astype(float) if profiled else -np.ones(len(tt))
    tyre = np.column_stack([tt.z_offset, tt.x_beam, tt.y_beam, tt.nx, tt.ny, tt.k, tt.c,
                            tt.preload, tt.unilateral.astype(float), profile])
    return dict(Mv=np.ascontiguousarray(train.mass_matrix()),
                Kv=np.ascontiguousarray(train.stiffness_matrix()),
                Cv=np.ascontiguousarray(train.damping_matrix()),
                Fv=np.ascontiguousarray(train.gravity_force(g)),
                tyre=np.ascontiguousarray(tyre), tyre_row=np.ascontiguousarray(tt.vehicle_row))


def no_profiles() -> dict:
    """Profile arguments of a smooth track (no irregularity profile)."""
    return dict(prof_z0=0.0, prof_dz=1.0, prof=np.zeros((0, 4)))


def moving_load_table(offsets, forces, x, y, nx, ny) -> np.ndarray:
    """Rows (offset, x, y, nx, ny, force) of the stepper's moving loads; scalars broadcast."""
    cols = np.broadcast_arrays(*(np.asarray(c, dtype=np.float64)
                                 for c in (offsets, x, y, nx, ny, forces)))
    return np.ascontiguousarray(np.column_stack(cols)).reshape(-1, 6)
