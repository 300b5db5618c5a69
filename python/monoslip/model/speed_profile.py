"""Speed profiles v(t) of a train crossing: piecewise linear in time, integrated exactly.

``Scenario(speed=...)`` takes a constant speed [m/s] or a :class:`SpeedProfile`.  The run
gives the C stepper the front's travel s(t_k) and speed v(t_k) at every step t_k = k dt;
s is the exact integral of the piecewise-linear v (a sum of trapezoids), so a table's
positions carry no time-stepping error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..foundation import validate as check

__all__ = ["SpeedProfile"]


@dataclass(frozen=True, eq=False)
class SpeedProfile:
    """Speed of the train's front against time: piecewise linear through the points (t, v),
    constant at v[-1] after t[-1]; a time given twice is a jump (the later speed holds from
    it on).  Build it with :meth:`table` or :meth:`braking`.

    Parameters
    ----------
    t : array_like
        Times of the points [s], t[0] = 0, non-decreasing (a time at most twice: a jump).
    v : array_like
        Speeds at those times [m/s], finite, >= 0, same length as ``t``.
    duration : float or None
        Run length [s] (tail included), > 0, for a profile that stops the train before its
        last tyre clears the beam; None: the run protocol's clearing time plus tail.
    """

    t: np.ndarray
    v: np.ndarray
    duration: float | None = None

    def __post_init__(self):
        t = check.real_array("SpeedProfile.t", self.t, "s", ndim=1, low=0.0, min_len=1)
        v = check.real_array("SpeedProfile.v", self.v, "m/s", ndim=1, low=0.0, min_len=1)
        if t[0] != 0.0 or t.size != v.size:
            raise ValueError(
                f"SpeedProfile: t [s] must start at 0 and v [m/s] have its length "
                f"({t.size}), got t[0] = {t[0]!r} and {v.size} speeds"
            )
        gaps = np.diff(t)
        if np.any(gaps < 0.0) or np.any((gaps[1:] == 0.0) & (gaps[:-1] == 0.0)):
            raise ValueError(
                "SpeedProfile.t [s] must be non-decreasing, a time given at most "
                "twice (a speed jump)"
            )
        if self.duration is not None:
            check.real("SpeedProfile.duration", self.duration, "s", low=0.0, low_open=True)
        t.flags.writeable = v.flags.writeable = False
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "v", v)

    @classmethod
    def table(cls, t, v, duration: float | None = None) -> SpeedProfile:
        """Piecewise-linear v(t) through the points (t, v).

        Parameters
        ----------
        t : array_like
            Times [s], t[0] = 0, non-decreasing (a time at most twice: a jump).
        v : array_like
            Speeds [m/s], finite, >= 0, as long as ``t``.
        duration : float or None
            Run length [s], > 0 (see the class); None: clearing time plus tail.
        """
        return cls(t, v, duration)

    @classmethod
    def braking(
        cls,
        v0: float,
        decel: float,
        t_start: float = 0.0,
        v_end: float = 0.0,
        duration: float | None = None,
    ) -> SpeedProfile:
        """Constant speed, then a constant deceleration to a lower speed, kept after.  An
        acceleration is a :meth:`table` ramp.

        Parameters
        ----------
        v0 : float
            Initial speed [m/s], > 0.
        decel : float
            Deceleration [m/s^2], > 0.
        t_start : float
            Time the braking starts [s], >= 0.
        v_end : float
            Final speed [m/s], in [0, v0).
        duration : float or None
            Run length [s], > 0, as in the class (needed when v_end = 0 stops the train on
            the beam).
        """
        v0 = check.real("SpeedProfile.braking v0", v0, "m/s", low=0.0, low_open=True)
        a = check.real("SpeedProfile.braking decel", decel, "m/s^2", low=0.0, low_open=True)
        t0 = check.real("SpeedProfile.braking t_start", t_start, "s", low=0.0)
        v1 = check.real(
            "SpeedProfile.braking v_end", v_end, "m/s", low=0.0, high=v0, high_open=True
        )
        ts, vs = ([0.0, t0], [v0, v0]) if t0 > 0.0 else ([0.0], [v0])
        return cls(ts + [t0 + (v0 - v1) / a], vs + [v1], duration)

    @classmethod
    def from_function(
        cls, func, t_end: float, dt: float, duration: float | None = None
    ) -> SpeedProfile:
        """A callable v(t) sampled every ``dt`` up to ``t_end`` and joined by straight lines
        (the run then follows that polyline exactly; its distance differs from the integral
        of ``func`` by the trapezoid rule's error, O(dt^2) times the curvature of v).

        Parameters
        ----------
        func : callable
            v(t) [m/s] of a time [s]; finite, >= 0 at every sample.
        t_end : float
            Last sample time [s], > 0; v stays at func(t_end) after it.
        dt : float
            Sampling interval [s], in (0, t_end].
        duration : float or None
            Run length [s], > 0, as in the class.
        """
        if not callable(func):
            raise TypeError(
                f"SpeedProfile.from_function func [m/s] must be callable, got {type(func).__name__}"
            )
        t1 = check.real("SpeedProfile.from_function t_end", t_end, "s", low=0.0, low_open=True)
        h = check.real("SpeedProfile.from_function dt", dt, "s", low=0.0, low_open=True, high=t1)
        n = int(np.ceil(t1 / h - 1e-9))
        t = np.linspace(0.0, t1, n + 1)
        return cls(t, [float(func(x)) for x in t], duration)

    def _segment(self, t):
        """Index of the segment holding each time (after a jump: the later point) and the
        time into it [s]."""
        t = np.asarray(t, dtype=float)
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, self.t.size - 1)
        return i, t - self.t[i]

    @property
    def _slopes(self) -> np.ndarray:
        """Acceleration of each segment [m/s^2] (zero on a jump and after the last point)."""
        out = np.zeros_like(self.v)
        gaps = np.diff(self.t)
        out[:-1] = np.divide(np.diff(self.v), gaps, out=np.zeros_like(gaps), where=gaps > 0.0)
        return out

    @property
    def _knots(self) -> np.ndarray:
        """Distance run at each point [m] (trapezoids)."""
        return np.concatenate(
            [[0.0], np.cumsum(0.5 * (self.v[1:] + self.v[:-1]) * np.diff(self.t))]
        )

    def speed(self, t) -> np.ndarray:
        """Speed v(t).

        Parameters
        ----------
        t : array_like
            Times [s], >= 0.

        Returns
        -------
        ndarray
            v(t) [m/s].
        """
        i, tau = self._segment(t)
        return self.v[i] + self._slopes[i] * tau

    def position(self, t) -> np.ndarray:
        """Distance run since t = 0, the exact integral of v (a constant profile gives v t
        exactly, as the constant-speed run).

        Parameters
        ----------
        t : array_like
            Times [s], >= 0.

        Returns
        -------
        ndarray
            Distance [m].
        """
        i, tau = self._segment(t)
        return self._knots[i] + self.v[i] * tau + 0.5 * self._slopes[i] * tau * tau

    @property
    def max_speed(self) -> float:
        """Highest speed of the profile [m/s]."""
        return float(self.v.max())

    def time_to_travel(self, distance: float) -> float:
        """First time at which the train has run a distance.

        Parameters
        ----------
        distance : float
            Distance from the start [m].

        Returns
        -------
        float
            Time [s]; inf if the train stops short (the speed after the last point is 0).
        """
        knots = self._knots
        if distance <= 0.0:
            return 0.0
        if distance > knots[-1]:
            if self.v[-1] <= 0.0:
                return float("inf")
            return float(self.t[-1] + (distance - knots[-1]) / self.v[-1])
        i = max(int(np.searchsorted(knots, distance, side="left")) - 1, 0)
        v0, a, d = self.v[i], self._slopes[i], distance - knots[i]
        # v0 tau + a tau^2 / 2 = d, the root reached first (no cancellation)
        return float(self.t[i] + 2.0 * d / (v0 + np.sqrt(max(v0 * v0 + 2.0 * a * d, 0.0))))

    def sampled(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Travel and speed at the step times, float64 and contiguous as the stepper takes
        them.

        Parameters
        ----------
        t : array_like
            The stepper's times t_k [s] (dt accumulated).

        Returns
        -------
        travel, speed : ndarray
            Distance run [m] and speed [m/s] at ``t``.
        """
        t = np.asarray(t, dtype=float)
        return (np.ascontiguousarray(self.position(t)), np.ascontiguousarray(self.speed(t)))
