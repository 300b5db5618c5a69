"""The scenario of one train crossing (:class:`Scenario`): its fields, their checks, the
run protocol's times (duration, steps, the front's travel) and the beam stations."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..assessment.fatigue import FatigueCheck
from ..foundation import validate as check
from ..model.beam import TrackBeam
from ..model.irregularity import Irregularity
from ..model.speed_profile import SpeedProfile
from ..model.vehicle import Train
from . import kinematics

_validate_instance = check.instance


@dataclass
class Scenario:
    """One train crossing.

    Parameters
    ----------
    beam : TrackBeam
        The composite track beam the train crosses.
    train : Train, optional
        Default ``Train.hitachi_large(cars=4, load="AW2")``.
    speed : float or SpeedProfile
        Train speed [m/s], finite, > 0 (default 60 km/h), or a :class:`SpeedProfile` v(t)
        [m/s] (accelerating or braking; kinematics only, see docs/theory.md); ``dt`` must
        resolve the passage at the highest speed: a tyre crosses the shortest element in at
        least two steps (speed dt <= shortest element length / 2, the Nyquist rule for the
        element-passing frequency).
    irregularity : Irregularity or None
        Surface irregularity; None is a smooth track.
    dt : float
        Time step [s], in (0, 0.05] (default 1 ms); it must resolve the run's content:
        speed / (shortest irregularity wavelength) and modal_cutoff [Hz] at most the
        Nyquist frequency 1 / (2 dt).
    approach : float or None
        Distance the leading tyre runs on the rigid track before the beam [m]; default one
        car length (parked: the first car centred on the first span); >= -(beam length).
        Negative: the leading tyre stands -approach metres on the beam at t = 0 (see Notes).
    tail : float
        Free-vibration time after the last tyre leaves the beam [s], >= 0 (default 2 s).
    stations : dict or None
        Named beam stations {name: z [m] or (z [m], span index)} for beam channels; default
        the midspan and both supports of every span.
    gamma, beta : float
        Newmark parameters (default average acceleration 1/2, 1/4); any unconditionally
        stable pair (gamma >= 1/2, beta >= (gamma + 1/2)^2 / 4) is accepted.
    decimate : int
        Keep every n-th step in the outputs, >= 1.
    g : float
        Gravity [m/s^2] (default 9.81).
    floor_height : float
        Height of the floor points above the running surface [m] (default 1.1).
    reference : bool
        Also run the quasi-static reference (impact factors, dynamic amplitudes).
    method : {'exact', 'modal', 'partitioned', 'window'}
        Beam-train solution (see the module section "Stepper options").  'exact' (default):
        monolithic, exact at every step.  'modal': beam in ``n_modes`` modes (or all modes up
        to ``modal_cutoff``) plus a static correction.  'partitioned': beam and train solved
        in turn within each step until the tyre forces change by less than ``tol``.
        'window' (spans in series, Newmark): the exact step on the spans the train is on or
        left less than ``window_margin`` ago; every other span and every pier column in
        fixed-interface modes plus static constraint modes (Craig-Bampton; docs/theory.md
        section 9.4), so a long viaduct costs per step about what one span does.
    n_modes : int or None
        Modal: number of beam modes kept, 1 <= n_modes <= number of beam DOFs.
    modal_cutoff : float or None
        Modal: keep every mode up to this frequency [Hz], > 0 (instead of ``n_modes``).
    static_correction : bool
        Modal: add the residual flexibility of the truncated modes (default True).
    tol : float
        Partitioned: relative tolerance on the tyre-force change [-], in (0, 0.1]
        (default 1e-9; the change is measured against max(max |f|, 1 N)).
    max_iter : int
        Partitioned: iterations per step, >= 1 (default 50).
    window_span_modes : int
        Window: fixed-interface modes kept per reduced span [-], >= 0 (default 12).
    window_pier_modes : int
        Window: fixed-interface modes kept per pier column [-], >= 0 (default 8).
    window_margin : float
        Window: a span stays in full until the last tyre is this far past it [m], >= 0
        (default 5 m; a span becomes full when the first tyre reaches it, an exact switch).
    window_far_cutoff : float or None
        Window: a span more than one span from every full span keeps only its modes up to
        this frequency [Hz], >= 0 (default None: all ``window_span_modes``; a cheaper,
        coarser far field, see docs/viaduct.md).
    integrator : {'newmark', 'generalized-alpha'}
        Time integrator: Newmark (``gamma``, ``beta``; default) or Chung-Hulbert
        generalised-alpha with spectral radius ``rho_inf`` at infinite frequency (then
        ``gamma`` and ``beta`` are derived and the values given here are ignored).
    rho_inf : float
        Generalised-alpha: spectral radius at infinite frequency [-], in [0, 1] (default
        0.8; 1 reproduces Newmark average acceleration).
    park : bool
        The train stands still (speed 0) for ``tail`` seconds.  ``speed`` is ignored.  By
        default (``approach`` None) the first car stands centred on the first span.
    fatigue : FatigueCheck or None
        Settings of the fatigue check in ``Result.summary()`` and ``Result.fatigue()``
        (traffic, detail categories, partial factors); None: ``FatigueCheck()`` defaults.
        The run records the fatigue channels (connector force, steel N and M at every
        element end) when this is given or the connection has a stud layout.
    vehicle_dofs : bool
        Record every vehicle DOF's displacement, velocity and acceleration channels
        (default True).  False leaves them out (the summary is the same, bit for bit): a
        4-car run is then about 20 % faster, as in sweeps, which keep only summaries.

    Notes
    -----
    A negative ``approach`` puts the train on the beam at t = 0: the leading tyre stands
    ``-approach`` metres onto the beam, and the run starts from the coupled static
    equilibrium of beam and train under gravity, at rest (with speed > 0 the dashpots see
    the convective rate from t = 0 on, a small start transient).
    """

    beam: TrackBeam
    train: Train | None = None
    speed: float | SpeedProfile = 60.0 / 3.6
    irregularity: Irregularity | None = None
    dt: float = 1e-3
    approach: float | None = None
    tail: float = 2.0
    stations: dict | None = None
    gamma: float = 0.5
    beta: float = 0.25
    decimate: int = 1
    g: float = 9.81
    floor_height: float = 1.1
    reference: bool = True
    method: str = "exact"
    n_modes: int | None = None
    modal_cutoff: float | None = None
    static_correction: bool = True
    tol: float = 1e-9
    max_iter: int = 50
    window_span_modes: int = 12
    window_pier_modes: int = 8
    window_margin: float = 5.0
    window_far_cutoff: float | None = None
    integrator: str = "newmark"
    rho_inf: float = 0.8
    park: bool = False
    fatigue: FatigueCheck | None = None
    vehicle_dofs: bool = True

    def __post_init__(self):
        check.instance("Scenario.beam", self.beam, TrackBeam, "a TrackBeam")
        check.instance(
            "Scenario.fatigue", self.fatigue, FatigueCheck, "a FatigueCheck", optional=True
        )
        if (
            self.fatigue is not None
            and self.fatigue.response == "quasi-static"
            and not self.reference
        ):
            raise ValueError(
                "Scenario.fatigue: response='quasi-static' needs Scenario.reference = True"
            )
        if self.train is None:
            self.train = Train.hitachi_large(cars=4, load="AW2")
        check.instance("Scenario.train", self.train, Train, "a Train")
        check.instance(
            "Scenario.irregularity",
            self.irregularity,
            Irregularity,
            "an Irregularity",
            optional=True,
        )
        if not isinstance(self.speed, SpeedProfile):
            check.param("speed", self.speed, "Scenario.speed")
        elif self.speed.max_speed <= 0.0:
            raise ValueError(
                "Scenario.speed [m/s]: the SpeedProfile never moves (all v = 0); "
                "a standing train is park=True"
            )
        check.param("dt", self.dt, "Scenario.dt")
        self._check_options()
        if self.approach is None and self.park:
            tt = self.tyre_table
            z0 = tt.z_offset[tt.car == 0]
            centre = 0.5 * (float(z0.max()) + float(z0.min()))
            self.approach = -(0.5 * float(self.beam.spans[0]) - centre + float(tt.z_offset.max()))
        if self.approach is None:
            self.approach = max(c.length for c in self.train.cars)
        check.real("Scenario.approach", self.approach, "m", low=-float(self.beam.length))
        check.param("tail", self.tail, "Scenario.tail")
        check.param("gamma", self.gamma, "Scenario.gamma")
        check.real(
            "Scenario.beta", self.beta, "-", low=0.25 * (self.gamma + 0.5) ** 2 - 1e-12, high=0.5
        )
        check.param("decimate", self.decimate, "Scenario.decimate")
        check.param("g", self.g, "Scenario.g")
        check.param("floor_height", self.floor_height, "Scenario.floor_height")
        if self.stations is None:
            self.stations = default_stations(self.beam)
        check.instance("Scenario.stations", self.stations, dict, "a dict {name: z [m]}")
        for name, where in self.stations.items():
            if not isinstance(name, str) or not name or "." in name:
                raise ValueError(
                    f"Scenario.stations: name {name!r} must be a non-empty str without '.'"
                )
            z, span = _station(where)
            zz = check.real(f"Scenario.stations[{name!r}]", z, "m")
            if zz < 0.0 or zz > self.beam.length:
                raise ValueError(
                    f"Scenario.stations[{name!r}] = {zz} m is off the beam "
                    f"[0, {self.beam.length}] m"
                )
            if span is not None:
                check.integer(
                    f"Scenario.stations[{name!r}] span", span, low=0, high=len(self.beam.spans) - 1
                )
        self._check_resolution()
        n = self.n_steps
        if n > 50_000_000:
            raise ValueError(f"Scenario: {n} time steps is too many; increase dt (s) or speed")

    def _check_resolution(self):
        """dt must resolve what the run is asked to carry: a tyre passes elements at
        speed / element length [Hz], the shortest irregularity wavelength at speed /
        wavelength [Hz], and the modal cut-off is a frequency [Hz]; all must lie below the
        Nyquist frequency 1 / (2 dt)."""
        if self.irregularity is not None:  # a measured profile must cover the beam
            self.irregularity._check_coverage(0.0, float(self.beam.length))
        nyquist = 0.5 / self.dt
        element = float(np.min(self.beam.elem_length))
        speed = self.top_speed
        if speed / element > nyquist:
            raise ValueError(
                f"Scenario.speed [m/s] = {speed:g} is too fast for Scenario.dt = "
                f"{self.dt:g} s: a tyre passes the shortest element ({element:g} m) at "
                f"speed / length = {speed / element:g} Hz, above the Nyquist frequency "
                f"1/(2 dt) = {nyquist:g} Hz; need speed <= {element / (2.0 * self.dt):g} m/s "
                f"or dt <= {element / (2.0 * speed):g} s"
            )
        if self.irregularity is not None and not self.irregularity.is_smooth:
            lam = min(p.shortest_wavelength for p in self.irregularity.surfaces if p is not None)
            f = speed / lam
            if f > nyquist:
                raise ValueError(
                    f"Scenario.dt [s] = {self.dt:g} does not resolve the irregularity: its "
                    f"shortest wavelength {lam:g} m passes at speed / wavelength = {f:g} Hz, "
                    f"above the Nyquist frequency 1/(2 dt) = {nyquist:g} Hz; need dt <= "
                    f"{lam / (2.0 * speed):g} s"
                )
        if self.method == "modal" and self.modal_cutoff is not None and self.modal_cutoff > nyquist:
            raise ValueError(
                f"Scenario.modal_cutoff [Hz] = {self.modal_cutoff:g} is above the Nyquist "
                f"frequency 1/(2 dt) = {nyquist:g} Hz of Scenario.dt = {self.dt:g} s; need "
                f"dt <= {0.5 / self.modal_cutoff:g} s or a lower cut-off"
            )

    # -- the run protocol -------------------------------------------------------------------
    @property
    def tyre_table(self):
        """Every tyre of the train as a contact with this beam (:class:`TyreTable`), placed
        on the section's running surface y_top [m] and reference axis (x_ref, y_ref) [m]."""
        s = self.beam.section
        return self.train.tyres(y_top=s.y_top, x_ref=s.x_ref, y_ref=s.y_ref)

    @property
    def z_ref0(self) -> float:
        """Station of the train reference point at t = 0 [m]: the leading tyre is
        ``approach`` metres before the beam."""
        return kinematics.start_station(self.approach, self.tyre_table.z_offset)

    def _check_options(self):
        check.param("method", self.method, "Scenario.method")
        check.param("integrator", self.integrator, "Scenario.integrator")
        for name in ("static_correction", "park", "reference", "vehicle_dofs"):
            check.boolean(f"Scenario.{name}", getattr(self, name))
        if self.n_modes is not None:
            check.integer("Scenario.n_modes", self.n_modes, low=1, high=self.beam.n_dof)
        if self.modal_cutoff is not None:
            check.param("modal_cutoff", self.modal_cutoff, "Scenario.modal_cutoff")
        if self.method == "modal":
            if (self.n_modes is None) == (self.modal_cutoff is None):
                raise ValueError(
                    "Scenario: method='modal' needs exactly one of n_modes (count, "
                    ">= 1) and modal_cutoff (frequency [Hz], > 0)"
                )
            if self.beam.dashpot_entries()[1].size:
                raise ValueError(
                    "Scenario: method='modal' does not support bearing dashpots "
                    "(Bearing.damping [N s/m, N m s/rad] > 0: not diagonal in the modes); "
                    "use method='exact' or 'partitioned', or Bearing.damping = 0"
                )
        check.param("tol", self.tol, "Scenario.tol")
        check.param("max_iter", self.max_iter, "Scenario.max_iter")
        for name in ("window_span_modes", "window_pier_modes", "window_margin"):
            check.param(name, getattr(self, name), f"Scenario.{name}")
        if self.window_far_cutoff is not None:
            check.param("window_far_cutoff", self.window_far_cutoff, "Scenario.window_far_cutoff")
        if self.method == "window":
            if self.integrator != "newmark":
                raise ValueError(
                    "Scenario: method='window' steps with Newmark only "
                    "(Scenario.integrator = 'newmark')"
                )
            if self.beam.continuous:
                raise ValueError(
                    "Scenario: method='window' needs spans in series (TrackBeam/Viaduct "
                    "continuous = False): a continuous beam's spans share support nodes"
                )
        check.param("rho_inf", self.rho_inf, "Scenario.rho_inf")

    @property
    def duration(self) -> float:
        """Time until the last tyre leaves the beam, plus the tail [s]; a parked train: the
        tail."""
        if self.park:
            return float(self.tail)
        offsets = self.tyre_table.z_offset
        z_ref0 = kinematics.start_station(self.approach, offsets)
        return self._run_time(self.beam.length - z_ref0 - float(np.min(offsets)))

    @property
    def top_speed(self) -> float:
        """Highest speed of the run [m/s]: ``speed``, or the profile's maximum."""
        if isinstance(self.speed, SpeedProfile):
            return self.speed.max_speed
        return float(self.speed)

    def _run_time(self, distance: float) -> float:
        """Run length [s]: the time to travel ``distance`` [m] (the last tyre clears the
        beam) plus the tail, or a profile's own ``duration``."""
        return kinematics.run_time(self.speed, self.park, self.tail, distance)

    def front_travel(self, n_steps: int) -> tuple[np.ndarray, np.ndarray]:
        """Travel and speed of the train's front at the stepper's times t_k (dt accumulated).

        Parameters
        ----------
        n_steps : int
            Number of steps [-]; the times are t_0 = 0 .. t_n_steps.

        Returns
        -------
        travel, speed : ndarray
            Distance run since t = 0 [m] (speed t_k at constant speed, zero when parked;
            the profile's exact integral otherwise) and the speed [m/s], n_steps + 1 each.
        """
        return kinematics.front_travel(self.speed, self.park, self.dt, n_steps)

    @property
    def n_steps(self) -> int:
        """Number of time steps, ceil(duration / dt) (before decimation)."""
        return kinematics.steps(self.duration, self.dt)


def default_stations(beam: TrackBeam) -> dict:
    """Midspan and both supports of every span: 'midspan', 'left_support', 'right_support'
    for the first span, 'span<i>_midspan' ... for the others.  Supports are given as
    (z [m], span index) so that a joint between spans in series is read in its own span."""
    out = {}
    for i, (z0, L) in enumerate(zip(beam.span_starts, beam.spans)):
        prefix = "" if i == 0 else f"span{i + 1}_"
        out[f"{prefix}midspan"] = float(z0 + 0.5 * L)
        out[f"{prefix}left_support"] = (float(z0), i)
        out[f"{prefix}right_support"] = (float(z0 + L), i)
    return out


def _station(where):
    """(z [m], span index or None) of a station given as z or (z, span)."""
    if isinstance(where, (tuple, list)):
        if len(where) != 2:
            raise ValueError(f"a station is z [m] or (z [m], span index), got {where!r}")
        return where[0], where[1]
    return where, None
