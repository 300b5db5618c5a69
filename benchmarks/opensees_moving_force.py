"""The moving-force problem in OpenSeesPy, for the side-by-side comparison of bench_crossing.

A simply supported beam of span L in 2-D (``elasticBeamColumn`` Euler-Bernoulli elements,
consistent mass ``-cMass``) with the full-interaction bending stiffness EI_inf of the
composite section and its mass per length; Rayleigh damping with the same (a0, a1) as the
monoslip beam; Newmark (gamma, beta) with the same dt.  A train of constant vertical forces
moves at speed V: each force is turned into consistent nodal loads (the cubic Hermite shape
functions of the element it stands on: a force and a moment at each end node), sampled at
every time step into one ``timeSeries Path`` per node DOF, each driving its own ``pattern
Plain`` with a unit load.  The midspan deflection history is read back every step.

``run`` returns the history and the wall times of model building and of the analysis.
"""

from __future__ import annotations

import os
import tempfile
import time as _time
from dataclasses import dataclass

import numpy as np


def _clock() -> np.ndarray:
    return np.array([_time.perf_counter(), _time.process_time()])


@dataclass
class MovingForceProblem:
    """The moving-force problem on a simply supported beam (all SI).

    Parameters
    ----------
    length : float
        Span [m], > 0.
    n_elements : int
        Number of beam elements, >= 2 and even (midspan on a node).
    EI : float
        Bending stiffness [N m^2], > 0.
    mass_per_length : float
        [kg/m], > 0.
    a0, a1 : float
        Rayleigh damping C = a0 M + a1 K [1/s, s], >= 0.
    offsets, forces : ndarray
        Force stations relative to the train reference point [m] and vertical forces
        [N, positive up].
    speed : float
        [m/s], > 0.
    z_ref0 : float
        Station of the train reference point at t = 0 [m].
    dt : float
        Time step [s], > 0.
    n_steps : int
        Number of steps, >= 1.
    gamma, beta : float
        Newmark parameters (default 1/2, 1/4).
    """

    length: float
    n_elements: int
    EI: float
    mass_per_length: float
    a0: float
    a1: float
    offsets: np.ndarray
    forces: np.ndarray
    speed: float
    z_ref0: float
    dt: float
    n_steps: int
    gamma: float = 0.5
    beta: float = 0.25

    def __post_init__(self):
        for name, unit in (
            ("length", "m"),
            ("EI", "N m^2"),
            ("mass_per_length", "kg/m"),
            ("speed", "m/s"),
            ("dt", "s"),
        ):
            v = float(getattr(self, name))
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"MovingForceProblem.{name} must be > 0 {unit}, got {v}")
        for name, unit in (("a0", "1/s"), ("a1", "s")):
            v = float(getattr(self, name))
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"MovingForceProblem.{name} must be >= 0 {unit}, got {v}")
        if int(self.n_elements) < 2 or int(self.n_elements) % 2:
            raise ValueError(
                f"MovingForceProblem.n_elements must be an even integer >= 2, got {self.n_elements}"
            )
        if int(self.n_steps) < 1:
            raise ValueError(f"MovingForceProblem.n_steps must be >= 1, got {self.n_steps}")
        self.offsets = np.asarray(self.offsets, dtype=float).ravel()
        self.forces = np.asarray(self.forces, dtype=float).ravel()
        if self.offsets.shape != self.forces.shape or self.offsets.size == 0:
            raise ValueError(
                "MovingForceProblem.offsets (m) and forces (N) must be non-empty "
                "and of equal length"
            )

    def nodal_loads(self) -> np.ndarray:
        """Consistent nodal loads (n_steps + 1, n_nodes, 2): (Fy [N], Mz [N m]) per node at
        every step time k dt."""
        ne, L = int(self.n_elements), float(self.length)
        le = L / ne
        t = np.arange(self.n_steps + 1) * self.dt
        z = self.z_ref0 + self.offsets[None, :] + self.speed * t[:, None]  # (nt, nl)
        P = np.broadcast_to(self.forces[None, :], z.shape)
        on = (z >= 0.0) & (z <= L)
        k_idx, _ = np.nonzero(on)
        zz = z[on]
        e = np.minimum((zz / le).astype(int), ne - 1)
        s = zz / le - e
        p = P[on]
        N1 = 1 - 3 * s**2 + 2 * s**3
        N2 = le * (s - 2 * s**2 + s**3)
        N3 = 3 * s**2 - 2 * s**3
        N4 = le * (-(s**2) + s**3)
        out = np.zeros((self.n_steps + 1, ne + 1, 2))
        np.add.at(out, (k_idx, e, 0), p * N1)
        np.add.at(out, (k_idx, e, 1), p * N2)
        np.add.at(out, (k_idx, e + 1, 0), p * N3)
        np.add.at(out, (k_idx, e + 1, 1), p * N4)
        return out


def run(prob: MovingForceProblem, factor_once: bool = True, loop: bool = False) -> dict:
    """Solve the problem with OpenSeesPy.

    Parameters
    ----------
    prob : MovingForceProblem
    factor_once : bool
        ``algorithm Linear -factorOnce`` (the effective matrix is factored once: the fastest
        correct choice for this linear problem); False: ``algorithm Linear``, which forms and
        factors it at every step.
    loop : bool
        Advance with ``analyze(1, dt)`` and ``nodeDisp`` in a Python loop; False: a single
        ``analyze(n_steps, dt)`` with a Node recorder to a temporary file.

    Returns
    -------
    dict
        ``time`` (n_steps + 1,) [s], ``v_mid`` (n_steps + 1,) midspan deflection [m],
        ``build`` and ``analysis``: (wall, process CPU) times [s] of building the model
        and of the analysis.
    """
    import openseespy.opensees as ops

    ne, L = int(prob.n_elements), float(prob.length)
    le = L / ne
    mid = ne // 2 + 1
    t0 = _clock()
    loads = prob.nodal_loads()
    ops.wipe()
    ops.model("basic", "-ndm", 2, "-ndf", 3)
    for i in range(ne + 1):
        ops.node(i + 1, i * le, 0.0)
    ops.fix(1, 1, 1, 0)
    ops.fix(ne + 1, 0, 1, 0)
    ops.geomTransf("Linear", 1)
    # a large EA: axial motion is decoupled from bending in this linear 2-D model
    EA = 1e3 * prob.EI
    for e in range(ne):
        ops.element(
            "elasticBeamColumn",
            e + 1,
            e + 1,
            e + 2,
            EA,
            1.0,
            prob.EI,
            1,
            "-mass",
            prob.mass_per_length,
            "-cMass",
        )
    tag = 0
    for i in range(ne + 1):
        for dof in range(2):
            vals = loads[:, i, dof]
            if not np.any(vals):
                continue
            tag += 1
            ops.timeSeries("Path", tag, "-dt", prob.dt, "-values", *vals.tolist())
            ops.pattern("Plain", tag, tag)
            ops.load(i + 1, 0.0, 1.0 if dof == 0 else 0.0, 1.0 if dof == 1 else 0.0)
    ops.rayleigh(prob.a0, prob.a1, 0.0, 0.0)
    ops.constraints("Plain")
    ops.numberer("RCM")
    ops.system("BandSPD")
    ops.integrator("Newmark", prob.gamma, prob.beta)
    if factor_once:
        ops.algorithm("Linear", "-factorOnce")
    else:
        ops.algorithm("Linear")
    ops.analysis("Transient")
    t1 = _clock()
    n = int(prob.n_steps)
    v = np.zeros(n + 1)
    if loop:
        for k in range(1, n + 1):
            if ops.analyze(1, prob.dt) != 0:
                raise RuntimeError(f"OpenSees analysis failed at step {k}")
            v[k] = ops.nodeDisp(mid, 2)
        t2 = _clock()
    else:
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "mid.out")
            ops.recorder("Node", "-file", path, "-precision", 17, "-node", mid, "-dof", 2, "disp")
            if ops.analyze(n, prob.dt) != 0:
                raise RuntimeError("OpenSees analysis failed")
            t2 = _clock()
            ops.remove("recorders")
            v[1:] = np.loadtxt(path).reshape(-1)[-n:]
    ops.wipe()
    return dict(time=np.arange(n + 1) * prob.dt, v_mid=v, build=t1 - t0, analysis=t2 - t1)
