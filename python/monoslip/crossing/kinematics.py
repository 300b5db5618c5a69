"""The run protocol's kinematics (docs/theory.md §10), computed once per run: where the train
(or the moving loads) starts, how long the run lasts, how many steps it takes, and the
front's travel and speed at every step.  ``Scenario.z_ref0``, ``duration``, ``n_steps`` and
``front_travel`` are these functions on the scenario's own fields; ``simulate`` builds one
:class:`Kinematics` and hands it to the stepper, the window, the reference and the result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.speed_profile import SpeedProfile
from ..model.vehicle import TyreTable

__all__ = ["Kinematics", "front_travel", "run_steps", "run_time", "start_station", "steps"]


def start_station(approach: float, offsets: np.ndarray) -> float:
    """Station of the train reference point at t = 0 [m]: the leading tyre or load (largest
    of ``offsets`` [m]) is ``approach`` [m] before the beam."""
    return -float(approach) - float(np.max(offsets)) - 1e-9


def run_time(speed: float | SpeedProfile, park: bool, tail: float, distance: float) -> float:
    """Run length [s]: the time to travel ``distance`` [m] (the last tyre clears the beam)
    plus the ``tail`` [s], or a profile's own ``duration``; a parked train: the tail."""
    if park:
        return float(tail)
    if not isinstance(speed, SpeedProfile):
        return distance / speed + tail
    if speed.duration is not None:
        return float(speed.duration)
    t_clear = speed.time_to_travel(distance)
    if not math.isfinite(t_clear):
        raise ValueError(
            f"Scenario.speed [m/s]: the SpeedProfile stops the train after "
            f"{float(speed.position(speed.t[-1])):g} m, before its last tyre clears the beam "
            f"({distance:g} m from the start); give SpeedProfile duration [s] (> 0) for a "
            "run that ends with the train standing on the beam"
        )
    return t_clear + tail


def steps(duration: float, dt: float) -> int:
    """Number of time steps of ``duration`` [s] at ``dt`` [s], ceil(duration / dt)."""
    return int(math.ceil(duration / dt - 1e-9))


def run_steps(
    offsets: np.ndarray,
    *,
    approach: float,
    beam_length: float,
    speed: float | SpeedProfile,
    park: bool,
    tail: float,
    dt: float,
) -> tuple[float, int]:
    """The start station [m] of the reference point and the number of steps of a run of
    tyres or loads at ``offsets`` [m] (as :meth:`Kinematics.of`, before any history is
    allocated: a run's size can be checked on it)."""
    z_ref0 = start_station(approach, offsets)
    last = float(np.min(offsets))
    return z_ref0, steps(run_time(speed, park, tail, beam_length - z_ref0 - last), dt)


def front_travel(
    speed: float | SpeedProfile, park: bool, dt: float, n_steps: int
) -> tuple[np.ndarray, np.ndarray]:
    """Travel [m] since t = 0 and speed [m/s] of the train's front at the stepper's times
    t_k (``dt`` [s] accumulated), k = 0 .. ``n_steps``: speed t_k at constant speed, zero
    when parked, the profile's exact integral otherwise."""
    t = np.concatenate([[0.0], np.cumsum(np.full(n_steps, float(dt)))])
    if isinstance(speed, SpeedProfile) and not park:
        return speed.sampled(t)
    v = 0.0 if park else float(speed)
    return v * t, np.full(n_steps + 1, v)


@dataclass(frozen=True)
class Kinematics:
    """One run's kinematics, computed once (:meth:`of`) and shared by everything that runs
    or reads the crossing.

    Attributes
    ----------
    offsets : ndarray
        Stations of the tyres or moving loads relative to the train reference point [m].
    z_ref0 : float
        Station of the reference point at t = 0 [m].
    n_steps : int
        Time steps of the run [-].
    travel, front_speed : ndarray
        Travel [m] and speed [m/s] of the front at every step, n_steps + 1 each.
    profiled : bool
        The speed is a :class:`SpeedProfile` (the stepper is handed travel and speed at
        every step); False: a constant speed (or parked), ``front_speed[0]`` [m/s].
    tyres : TyreTable or None
        The train's tyres on the beam (None: moving loads).
    """

    offsets: np.ndarray
    z_ref0: float
    n_steps: int
    travel: np.ndarray
    front_speed: np.ndarray
    profiled: bool
    tyres: TyreTable | None = None

    @classmethod
    def of(
        cls,
        offsets: np.ndarray,
        *,
        approach: float,
        beam_length: float,
        speed: float | SpeedProfile,
        park: bool,
        tail: float,
        dt: float,
        tyres: TyreTable | None = None,
    ) -> Kinematics:
        """The kinematics of tyres or loads at ``offsets`` [m] whose leader starts
        ``approach`` [m] before a beam of ``beam_length`` [m], at ``speed`` [m/s] (or
        parked for ``tail`` [s]), stepped at ``dt`` [s]."""
        z_ref0, n_steps = run_steps(
            offsets,
            approach=approach,
            beam_length=beam_length,
            speed=speed,
            park=park,
            tail=tail,
            dt=dt,
        )
        travel, v = front_travel(speed, park, dt, n_steps)
        profiled = isinstance(speed, SpeedProfile) and not park
        return cls(offsets, z_ref0, n_steps, travel, v, profiled, tyres)
