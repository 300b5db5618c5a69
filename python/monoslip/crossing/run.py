"""Scenario, the run protocol, and results of a coupled train-beam simulation.

Run protocol (docs/theory.md §10): the train stands in static equilibrium under gravity on the rigid
approach (tyre and air-spring pre-deflections, side pre-loads), runs ``approach`` metres on
the rigid track, crosses the beam, and the run continues for a free-vibration ``tail`` after
the last tyre has left.  Beam responses are measured from the beam's equilibrium under its
own weight (the train-induced response).  A quasi-static reference (the train's static tyre
loads moved over the beam with no inertia) gives the dynamic amplitudes and impact factors.
"""

from __future__ import annotations

import json
import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import sparse

from .. import _core
from ..assessment.fatigue import CHANNEL_UNITS as FATIGUE_CHANNEL_UNITS
from ..assessment.fatigue import SUMMARY_UNITS as FATIGUE_SUMMARY_UNITS
from ..assessment.fatigue import FatigueCheck
from ..foundation import validate as check
from ..foundation.blas import one_thread
from ..model.beam import ELEM_NDOF, F_DU1, F_DU2, F_SLIP0, F_TZ, F_V, F_W, TrackBeam
from ..model.irregularity import Irregularity
from ..model.speed_profile import SpeedProfile
from ..model.substructure import channel_probes, stepper_probes
from ..model.vehicle import Train
from . import stepper as sa

SRC_DISP, SRC_VEL, SRC_ACC = 0, 1, 2
_validate_instance = check.instance
RUNNING, GUIDE, STABILIZING = 0, 1, 2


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
        return -float(self.approach) - float(np.max(self.tyre_table.z_offset)) - 1e-9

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
        last = float(np.min(self.tyre_table.z_offset))
        return self._run_time(self.beam.length - self.z_ref0 - last)

    @property
    def top_speed(self) -> float:
        """Highest speed of the run [m/s]: ``speed``, or the profile's maximum."""
        if isinstance(self.speed, SpeedProfile):
            return self.speed.max_speed
        return float(self.speed)

    def _run_time(self, distance: float) -> float:
        """Run length [s]: the time to travel ``distance`` [m] (the last tyre clears the
        beam) plus the tail, or a profile's own ``duration``."""
        prof = self.speed
        if self.park:
            return float(self.tail)
        if not isinstance(prof, SpeedProfile):
            return distance / self.speed + self.tail
        if prof.duration is not None:
            return float(prof.duration)
        t_clear = prof.time_to_travel(distance)
        if not math.isfinite(t_clear):
            raise ValueError(
                f"Scenario.speed [m/s]: the SpeedProfile stops the train after "
                f"{float(prof.position(prof.t[-1])):g} m, before its last tyre clears the beam "
                f"({distance:g} m from the start); give SpeedProfile duration [s] (> 0) for a "
                "run that ends with the train standing on the beam"
            )
        return t_clear + self.tail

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
        t = np.concatenate([[0.0], np.cumsum(np.full(n_steps, float(self.dt)))])
        if isinstance(self.speed, SpeedProfile) and not self.park:
            return self.speed.sampled(t)
        v = 0.0 if self.park else float(self.speed)
        return v * t, np.full(n_steps + 1, v)

    @property
    def n_steps(self) -> int:
        """Number of time steps, ceil(duration / dt) (before decimation)."""
        return int(math.ceil(self.duration / self.dt - 1e-9))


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


# -- channels ------------------------------------------------------------------------------


def _station_rows(beam: TrackBeam, z: float, prefer_span: int | None = None):
    """Element index and field rows at station z, inside span ``prefer_span`` when z is a
    support shared by two spans."""
    e, xi = beam._locate_in_span([z], prefer_span)
    e, xi = int(e[0]), float(xi[0])
    return e, _core.field_rows(beam.props, beam.lines, float(beam.elem_length[e]), xi)


def _beam_probes(beam: TrackBeam, stations: dict):
    """Probe definitions: list of (channel name, element, row, source)."""
    probes = []
    n_lines = beam.lines.shape[0]
    k_lines = beam.lines[:, 0]
    EA = (beam.section.concrete.EA, beam.section.steel.EA)
    for name, where in stations.items():
        z, span = _station(where)
        e, R = _station_rows(beam, float(z), None if span is None else int(span))
        slip = R[F_SLIP0 : F_SLIP0 + n_lines]
        rows = {
            "v": (R[F_V], SRC_DISP),
            "w": (R[F_W], SRC_DISP),
            "twist": (R[F_TZ], SRC_DISP),
            "v_acc": (R[F_V], SRC_ACC),
            "w_acc": (R[F_W], SRC_ACC),
            "slip": (slip.mean(axis=0), SRC_DISP),
            "connector_force": (k_lines @ slip, SRC_DISP),
            "N_concrete": (EA[0] * R[F_DU1], SRC_DISP),
            "N_steel": (EA[1] * R[F_DU2], SRC_DISP),
        }
        for q, (row, src) in rows.items():
            probes.append((f"beam.{name}.{q}", e, row, src))
    return probes + channel_probes(beam)  # pier tops and bearing forces of a Viaduct


COUPLER_DELTA, COUPLER_RATE = ".elongation", ".elongation_rate"  # internal probe suffixes


def _vehicle_probes(train: Train, floor_height: float, dofs: bool = True):
    """Vehicle channels: every DOF's displacement, velocity and acceleration
    '<dof name>.<q|v|a>' ([m, rad], [m/s, rad/s], [m/s^2, rad/s^2]; DOF names of
    :meth:`Train.dof_names`), floor-point accelerations of every car body above each bogie
    (the outermost bodies other than the car body) and at mid-car
    'car<i>.floor.<front|mid|rear>.<ay|ax>' (vertical, lateral) [m/s^2], and each coupler's
    longitudinal elongation and its rate (combined into 'coupler<i>.force' by the result)."""
    names = train.dof_names()
    index = {n: i for i, n in enumerate(names)}
    probes = []
    for i, name in enumerate(names if dofs else ()):
        row = np.zeros(train.n_dof)
        row[i] = 1.0
        for suffix, src in ((".q", SRC_DISP), (".v", SRC_VEL), (".a", SRC_ACC)):
            probes.append((name + suffix, row, src))
    for ci, car in enumerate(train.cars):
        body = car.bodies[0]
        pre = f"car{ci}."
        bogie_z = [b.cg[2] for b in car.bodies[1:]] or [body.cg[2]]
        points = {"front": max(bogie_z) - body.cg[2], "mid": 0.0, "rear": min(bogie_z) - body.cg[2]}
        dy = floor_height - body.cg[1]
        for where, dz in points.items():
            vert = np.zeros(train.n_dof)
            lat = np.zeros(train.n_dof)
            # displacement of a body point: t + w x d, w = (pitch, yaw, roll), d = (0, dy, dz)
            for dof, coef, row in (
                ("bounce", 1.0, vert),
                ("pitch", -dz, vert),
                ("sway", 1.0, lat),
                ("yaw", dz, lat),
                ("roll", -dy, lat),
            ):
                key = f"{pre}{body.name}.{dof}"
                if key in index:
                    row[index[key]] += coef
            probes.append((f"car{ci}.floor.{where}.ay", vert, SRC_ACC))
            probes.append((f"car{ci}.floor.{where}.ax", lat, SRC_ACC))
    for j, row in enumerate(train._coupler_rows()):
        probes.append((f"coupler{j}{COUPLER_DELTA}", row, SRC_DISP))
        probes.append((f"coupler{j}{COUPLER_RATE}", row, SRC_VEL))
    return probes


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


def _quasi_static(
    sc: Scenario, load_table: np.ndarray, z_ref0: float, n_steps: int, probes
) -> dict:
    """Quasi-static reference histories of the probes by influence lines (Maxwell-Betti).

    A displacement-type probe reads r_p . q = r_p . K^-1 F(t) = g_p . F(t) with the influence
    vector g_p = K^-1 r_p (K symmetric): one band solve per probe, then every output sample is
    the sum over the loads on the beam of force x (g_p on the load's element) . (the load's
    contact row at its station).  A contact row is a polynomial in the element coordinate xi
    (the element's shape functions), so per element and load kind (x, y, nx, ny) the
    influence line is a short Chebyshev series (:func:`_influence_series`), and a sample
    costs a few terms per probe and load.  Velocity and acceleration probes are zero (no
    inertia).  Times are those of the stepped run (t accumulated by dt);
    :func:`_quasi_static_stepped` is the per-step solve this replaces.
    """
    beam = sc.beam
    n_out = n_steps + 1  # full rate: simulate thins every history after the summary
    t = np.concatenate([[0.0], np.cumsum(np.full(n_steps, float(sc.dt)))])
    disp = np.array([p[3] == SRC_DISP for p in probes], dtype=bool)
    out = np.zeros((n_out, len(probes)))
    if load_table.shape[0] == 0 or not disp.any():
        return {"time": t, "beam": out}
    kinds, kind_of = np.unique(load_table[:, 1:5], axis=0, return_inverse=True)
    coef = _influence_series(
        beam, kinds, _influence_on_elements(beam, [p for p, d in zip(probes, disp) if d])
    )  # (n_elem, n_kind, terms, n_probe)
    n_terms = coef.shape[2]
    travel = sc.front_travel(n_steps)[0]  # the stepper's own stations
    z = z_ref0 + load_table[None, :, 0] + travel[:, None]  # (n_out, n_load)
    on = (z >= beam.elem_start[0]) & (z <= beam.elem_start[-1] + beam.elem_length[-1])
    z = z[on]
    if z.size == 0:
        return {"time": t, "beam": out}
    l_idx = np.broadcast_to(np.arange(load_table.shape[0], dtype=np.int32), on.shape)[on]
    e = np.clip(
        np.searchsorted(beam.elem_start, z, side="right") - 1, 0, beam.n_elements - 1
    ).astype(np.int32)  # as TrackBeam.locate
    xi = np.clip(2.0 * (z - beam.elem_start[e]) / beam.elem_length[e] - 1.0, -1.0, 1.0)
    # out = W @ C, W[k, (element, kind, term)] = force x T_term(xi) of each load on the beam at
    # sample k, row by row in sample order (np.nonzero order); repeated columns add up
    weights = _chebyshev_terms(xi, n_terms).T * load_table[l_idx, 5, None]
    base = (e * len(kinds) + kind_of.ravel().astype(np.int32)[l_idx]) * n_terms
    cols = base[:, None] + np.arange(n_terms, dtype=np.int32)
    indptr = np.zeros(n_out + 1, dtype=np.int32)
    np.cumsum(np.count_nonzero(on, axis=1) * n_terms, out=indptr[1:])
    w = sparse.csr_matrix(
        (weights.ravel(), cols.ravel(), indptr),
        shape=(n_out, coef.shape[0] * coef.shape[1] * n_terms),
    )
    out[:, disp] = w @ coef.reshape(-1, coef.shape[-1])
    return {"time": t, "beam": out}


def _chebyshev_terms(xi: np.ndarray, n: int) -> np.ndarray:
    """(n, len(xi)) Chebyshev polynomials T_0 .. T_{n-1} at xi."""
    out = np.empty((n, xi.size))
    out[0] = 1.0
    out[1] = xi
    for j in range(2, n):
        out[j] = 2.0 * xi * out[j - 1] - out[j - 2]
    return out


#: Chebyshev terms fitted to a contact row (degree <= 7); the element's shape functions are
#: quintic (v, w) and cubic (theta_z), so the series ends after 6 terms.
_IL_FIT_TERMS = 8


def _influence_on_elements(beam: TrackBeam, probes) -> np.ndarray:
    """(n_elem, ELEM_NDOF, n_probe) influence vectors g_p = K^-1 r_p gathered on each element's DOFs
    (zero on held DOFs)."""
    rhs = np.zeros((len(probes), beam.n_dof + 1))  # the extra column collects held DOFs
    for j, p in enumerate(probes):
        if p[1] is None:  # a combination of free DOFs (substructure): terms (dof, coef)
            for dof, coef in p[2]:
                rhs[j, dof] += coef
        else:
            np.add.at(rhs[j], beam.elem_free_dofs[p[1]], p[2])
    g = np.zeros((beam.n_dof + 1, len(probes)))
    g[:-1] = _core.band_solve(beam.Kb, np.ascontiguousarray(rhs[:, :-1])).T
    return g[beam.elem_free_dofs]


def _influence_series(beam: TrackBeam, kinds: np.ndarray, ge: np.ndarray) -> np.ndarray:
    """Chebyshev coefficients (n_elem, n_kind, n_terms, n_probe) of the influence lines of unit
    loads of each kind (x, y, nx, ny) on each element.  The contact rows are sampled at
    ``_IL_FIT_TERMS`` Chebyshev nodes and interpolated; trailing terms that vanish to
    round-off are dropped, and the series must reproduce the rows at other points to
    round-off (else ArithmeticError: the rows are no polynomials of that degree)."""
    m = _IL_FIT_TERMS
    nodes = np.cos(np.pi * (np.arange(m) + 0.5) / m)
    check_xi = np.array([-1.0, -0.37, 0.41, 1.0])
    xi = np.r_[nodes, check_xi]
    lengths, length_of = np.unique(beam.elem_length, return_inverse=True)
    inv = np.linalg.inv(_chebyshev_terms(nodes, m).T)
    row_series = np.empty((lengths.size, kinds.shape[0], m, _core.ELEM_NDOF))
    used = np.zeros(m, dtype=bool)
    one = np.ones(xi.size)
    for a, length in enumerate(lengths):
        for b, (x, y, nx, ny) in enumerate(kinds):
            rows = _core.contact_beam_rows_batch(
                beam.props, beam.lines, length * one, xi, x * one, y * one, nx * one, ny * one
            )[0]
            c = inv @ rows[:m]
            tol = 1e-12 * np.abs(rows).max()
            if not np.allclose(_chebyshev_terms(check_xi, m).T @ c, rows[m:], rtol=0.0, atol=tol):
                raise ArithmeticError(
                    f"contact rows are not polynomials of degree < {m} in xi: raise _IL_FIT_TERMS"
                )
            used |= np.abs(c).max(axis=1) > tol
            row_series[a, b] = c
    n_terms = max(2, int(np.flatnonzero(used)[-1]) + 1)
    # per element: series of the row (terms x 32) times the element's influence (32 x probes)
    return np.matmul(row_series[length_of][:, :, :n_terms], ge[:, None])


def _quasi_static_stepped(
    sc: Scenario, load_table: np.ndarray, z_ref0: float, n_steps: int, probes
) -> dict:
    """The quasi-static reference by a band solve K q = F(t) at every step (C stepper,
    ``quasi_static=1``): the second method against which :func:`_quasi_static` is tested."""
    beam = sc.beam
    st = _core.Stepper(
        **sa.beam_args(beam),
        **sa.empty_vehicle(),
        load=load_table,
        **sa.no_profiles(),
        dt=sc.dt,
        gamma=0.5,
        beta=0.25,
        z_ref0=z_ref0,
        quasi_static=True,
        **_speed_args(sc, n_steps),
    )
    return _run(st, n_steps, 1, probes, [], False)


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


def _channel_kind(name: str) -> str | None:
    """Quantity group of a main channel, or None."""
    if name.startswith("beam.") and name.endswith((".v", ".w")):
        return "displacement"
    if name.startswith("beam.") and name.endswith(".slip"):
        return "slip"
    if name.startswith("car") and ".floor.mid." in name:
        return "acceleration"
    if name == "tyres.force":
        return "force"
    return None


def error_vs_exact(res: Result, exact: Result) -> dict:
    """Relative differences of the main channels of ``res`` against ``exact``:
    {channel: max|x - x_exact| / scale}.  Main channels: beam deflections v and w and slip at
    every station, mid-car floor accelerations (ay, ax) and tyre forces; the scale is the
    largest exact peak of the channel's group (displacements v and w together, slips,
    accelerations, tyre forces), so that a response that is zero by symmetry (lateral ones of
    a symmetric train) is measured against the size of its kind, not against its round-off."""
    groups: dict = {}
    for name, ref in exact.channels.items():
        kind = _channel_kind(name)
        if kind is not None and ref.size:
            groups[kind] = max(groups.get(kind, 0.0), float(np.max(np.abs(ref))))
    out = {}
    for name, x in res.channels.items():
        kind = _channel_kind(name)
        if kind is None or name not in exact.channels or groups.get(kind, 0.0) <= 0.0:
            continue
        out[name] = float(np.max(np.abs(x - exact.channels[name])) / groups[kind])
    return out


def _fatigue_probes(sc: Scenario) -> tuple[list, dict | None]:
    """The fatigue channels' probes and inputs (none unless the connection has a stud
    layout or the scenario a FatigueCheck)."""
    if sc.beam.connection.studs is None and sc.fatigue is None:
        return [], None
    from ..assessment.fatigue import along_probes

    return along_probes(sc.beam, lambda b, z, sp: _station_rows(b, z, sp), SRC_DISP)


def _attach_fatigue(res: Result, sc: Scenario) -> None:
    """Stack the fatigue channels and keep what Result.fatigue needs in the meta data."""
    _, inputs = _fatigue_probes(sc)
    if inputs is None:
        return
    from dataclasses import asdict

    from ..assessment.fatigue import collect_along

    n = len(inputs["stations_m"])
    collect_along(res.channels, n, inputs["lines"])
    collect_along(res.reference, n, inputs["lines"])
    res.meta["fatigue_inputs"] = inputs
    res.meta["fatigue"] = asdict(sc.fatigue if sc.fatigue is not None else FatigueCheck())


def _attach_options(
    res: Result, sc: Scenario, st, opts: dict, compare_exact: bool, moving_forces, window=None
) -> Result:
    _attach_fatigue(res, sc)
    res.meta.update({"method": sc.method, "integrator": sc.integrator, "park": bool(sc.park)})
    if sc.integrator == "generalized-alpha":
        res.meta["rho_inf"] = float(sc.rho_inf)
    if sc.method == "modal":
        res.meta["n_modes_used"] = int(opts["modes"].shape[0])
        res.meta["highest_mode_hz"] = float(np.sqrt(opts["omega2"][-1]) / (2 * np.pi))
        res.meta["static_correction"] = bool(sc.static_correction)
    if window is not None:
        res.meta["window"] = _window_meta(sc, window)
    if sc.method == "partitioned":
        stats = st.stats()
        stats["mean_iterations"] = stats["iterations"] / max(stats["steps"], 1)
        res.meta["partitioned"] = stats
    if compare_exact:
        if sc.method == "exact" and sc.integrator == "newmark":
            res.meta["error_vs_exact"] = 0.0
            res.meta["error_vs_exact_channels"] = {}
        else:
            from dataclasses import replace

            ex = simulate(
                replace(
                    sc,
                    method="exact",
                    integrator="newmark",
                    reference=False,
                    n_modes=None,
                    modal_cutoff=None,
                    decimate=1,
                ),
                moving_forces,
            )
            errs = error_vs_exact(res, ex)
            res.meta["error_vs_exact_channels"] = errs
            res.meta["error_vs_exact"] = max(errs.values()) if errs else 0.0
    return res._decimated(int(sc.decimate))


def simulate(
    scenario: Scenario, moving_forces: Sequence | None = None, compare_exact: bool = False
) -> Result:
    """Run a scenario.

    Parameters
    ----------
    scenario : Scenario
    moving_forces : sequence of (offset [m], Fy [N][, Fx [N][, T [N m]]]) or None
        If given, the train is replaced by constant moving loads at stations ``offset``
        relative to the train reference point (negative behind): a vertical force Fy
        (positive up; a weight is negative) on the reference axis, optionally a lateral
        force Fx (positive left) at the reference height y_ref and a torque T about the
        beam axis (positive x towards y); no vehicle dynamics.  The leading load starts
        ``approach`` metres before the beam.
    compare_exact : bool
        Also run the exact monolithic Newmark solution of the same scenario and report
        ``error_vs_exact`` (see :func:`error_vs_exact`) in ``Result.meta`` and the summary.

    Returns
    -------
    Result

    Notes
    -----
    BLAS/LAPACK run on one thread during the call.  To run ``simulate`` from threads of
    your own with results equal to serial runs bit for bit, hold ``ms.one_blas_thread()``
    in the thread that starts them (``ms.sweep`` does this).
    """
    check.instance("scenario", scenario, Scenario, "a Scenario")
    check.boolean("compare_exact", compare_exact)
    # every factorisation, eigenproblem and solve of the run on one BLAS thread: the results
    # then do not depend on how many runs share the process (threads give serial results
    # bit for bit)
    try:
        with one_thread():
            return _simulate(scenario, moving_forces, compare_exact)
    except _core.RunawayError as exc:
        raise _blowup_error(exc, scenario, moving_forces) from exc


def _blowup_error(exc: RuntimeError, sc: Scenario, moving_forces) -> RuntimeError:
    """The stepper's run-guard error (step, time, quantity) with the scenario's context and,
    for a vehicle DOF, its name."""
    what = exc.quantity
    if what.startswith("vehicle") and moving_forces is None:
        names = sc.train.dof_names()
        if 0 <= exc.index < len(names):
            what = f"{what} of {names[exc.index]}"
    context = (
        f"method={sc.method!r}, integrator={sc.integrator!r}, dt={sc.dt:g} s, "
        f"speed={sc.top_speed:g} m/s (highest), gamma={sc.gamma:g}, beta={sc.beta:g}"
        + (f", rho_inf={sc.rho_inf:g}" if sc.integrator == "generalized-alpha" else "")
        + (
            f", window_span_modes={sc.window_span_modes}, window_pier_modes="
            f"{sc.window_pier_modes}, window_margin={sc.window_margin:g} m, "
            + (
                "window_far_cutoff=None"
                if sc.window_far_cutoff is None
                else f"window_far_cutoff={sc.window_far_cutoff:g} Hz"
            )
            if sc.method == "window"
            else ""
        )
        + (", moving forces" if moving_forces is not None else "")
    )
    err = _core.RunawayError(f"simulate: {exc} [{what}; scenario: {context}]")
    for a in ("step", "time", "quantity", "index", "value", "bound"):
        setattr(err, a, getattr(exc, a))
    return err


def _moving_force_rows(moving_forces) -> np.ndarray:
    """(n, 4) rows (offset [m], Fy [N], Fx [N], T [N m]) of ``moving_forces``, whose rows
    are (offset, Fy), (offset, Fy, Fx) or (offset, Fy, Fx, T)."""
    try:
        rows = [np.asarray(r, dtype=np.float64).ravel() for r in moving_forces]
    except (TypeError, ValueError) as exc:
        raise ValueError(
            "moving_forces must be a sequence of (offset [m], Fy [N][, Fx [N]"
            "[, T [N m]]]) rows of finite numbers"
        ) from exc
    if not rows or any(r.size not in (2, 3, 4) or not np.all(np.isfinite(r)) for r in rows):
        raise ValueError(
            "moving_forces must be a non-empty sequence of (offset [m], Fy [N]"
            "[, Fx [N][, T [N m]]]) rows of finite numbers"
        )
    out = np.zeros((len(rows), 4))
    for i, r in enumerate(rows):
        out[i, : r.size] = r
    return out


def _simulate(sc: Scenario, moving_forces, compare_exact: bool) -> Result:
    beam = sc.beam
    beam_probes = _beam_probes(beam, sc.stations) + _fatigue_probes(sc)[0]
    s = beam.section
    opts = _option_args(sc)
    if moving_forces is not None:
        mf = _moving_force_rows(moving_forces)
        z_ref0 = -float(sc.approach) - float(mf[:, 0].max()) - 1e-9
        duration = sc._run_time(beam.length - z_ref0 - float(mf[:, 0].min()))
        n_steps = int(math.ceil(duration / sc.dt - 1e-9))
        table = sa.moving_load_table(mf[:, 0], mf[:, 1], s.x_ref, s.y_ref, 0.0, 1.0)
        lat, tor = mf[mf[:, 2] != 0.0], mf[mf[:, 3] != 0.0]
        if lat.size or tor.size:
            # a lateral force along +x at y_ref; a torque T as the couple of two vertical
            # forces +-T / (1 m) at x_ref +- 0.5 m, whose bending rows cancel exactly
            table = np.concatenate(
                [
                    table,
                    sa.moving_load_table(lat[:, 0], lat[:, 2], s.x_ref, s.y_ref, 1.0, 0.0),
                    sa.moving_load_table(tor[:, 0], tor[:, 3], s.x_ref + 0.5, s.y_ref, 0.0, 1.0),
                    sa.moving_load_table(tor[:, 0], -tor[:, 3], s.x_ref - 0.5, s.y_ref, 0.0, 1.0),
                ]
            )
        if sc.park:
            n_steps = sc.n_steps
        opts.update(_speed_args(sc, n_steps))
        kw = dict(
            **sa.empty_vehicle(),
            load=table,
            **sa.no_profiles(),
            dt=sc.dt,
            z_ref0=z_ref0,
            quasi_static=False,
            **opts,
        )
        st, out, _, win = _run_scenario(sc, kw, table[:, 0], n_steps, beam_probes, [], False)
        ref = _quasi_static(sc, table, z_ref0, n_steps, beam_probes) if sc.reference else None
        res = Result._build(sc, out, ref, beam_probes, [], None, "moving_forces")
        _add_train_motion(res, sc, z_ref0, n_steps)
        return _attach_options(res, sc, st, opts, compare_exact, moving_forces, win)

    train = sc.train
    tt = sc.tyre_table
    z_ref0 = sc.z_ref0
    n_steps = sc.n_steps
    opts.update(_speed_args(sc, n_steps))
    smooth = sc.irregularity is None or sc.irregularity.is_smooth
    if smooth:
        prof = sa.no_profiles()
    else:
        z_lo = z_ref0 + float(tt.z_offset.min()) - 1.0
        z_hi = z_ref0 + float(tt.z_offset.max()) + float(sc.front_travel(n_steps)[0][-1]) + 1.0
        grid = sc.irregularity.grid(z_lo, z_hi)
        prof = dict(
            prof_z0=float(grid.z0), prof_dz=float(grid.dz), prof=np.ascontiguousarray(grid.samples)
        )
    veh_probes = _vehicle_probes(train, sc.floor_height, sc.vehicle_dofs)
    T = train._rigid_surge_transform()
    if T is not None:  # the stepper's vehicle DOFs are p, q = T p
        veh_probes = [(name, row @ T, src) for name, row, src in veh_probes]
    kw = dict(
        **sa.vehicle_args(train, tt, sc.g, profiled=not smooth),
        load=np.zeros((0, 6)),
        **prof,
        dt=sc.dt,
        z_ref0=z_ref0,
        quasi_static=False,
        **opts,
    )
    st, out, f0, win = _run_scenario(sc, kw, tt.z_offset, n_steps, beam_probes, veh_probes, True)
    ref = None
    if sc.reference:
        run_sel = tt.kind == RUNNING
        table = sa.moving_load_table(
            tt.z_offset[run_sel],
            -f0[run_sel],
            tt.x_beam[run_sel],
            tt.y_beam[run_sel],
            tt.nx[run_sel],
            tt.ny[run_sel],
        )
        ref = _quasi_static(sc, table, z_ref0, n_steps, beam_probes)
    res = Result._build(sc, out, ref, beam_probes, veh_probes, (tt, f0), "train")
    _add_train_motion(res, sc, z_ref0, n_steps)
    return _attach_options(res, sc, st, opts, compare_exact, None, win)


def _window_meta(sc: Scenario, info: dict) -> dict:
    """What a window run did: its options, each component's modes (count, highest kept
    frequency [Hz]) and every window (steps, full spans, reduced DOFs, half-band)."""
    comps = {}
    for c in info["components"]:
        top = float(np.sqrt(c.omega2[-1]) / (2 * np.pi)) if c.n_modes else None
        comps[f"{c.kind}{c.index}"] = {
            "modes": int(c.n_modes),
            "highest_mode_hz": top,
            "interior_dofs": int(c.interior.size),
            "boundary_dofs": int(c.boundary.size),
        }
    return {
        "span_modes": int(sc.window_span_modes),
        "pier_modes": int(sc.window_pier_modes),
        "margin_m": float(sc.window_margin),
        "far_cutoff_hz": None if sc.window_far_cutoff is None else float(sc.window_far_cutoff),
        "components": comps,
        "windows": [
            {
                "first_step": int(a),
                "last_step": int(b),
                "full_spans": list(f),
                "dofs": int(n),
                "half_band": int(kd),
            }
            for a, b, f, n, kd in info["windows"]
        ],
    }


def _run_scenario(sc: Scenario, kw: dict, offsets, n_steps: int, beam_probes, veh_probes, forces):
    """Build the stepper(s) from ``kw`` (every keyword but the beam's) and run ``n_steps``:
    one exact stepper on the whole beam, or (method 'window') the windows of
    ``_window.run_windows``.  Returns (the last stepper, the run's outputs, the tyre forces at
    t = 0 [N]) and the window run's description (None for one stepper)."""
    if sc.method != "window":
        st = _core.Stepper(**sa.beam_args(sc.beam), **kw)
        f0 = st.state()[6]
        return st, _run(st, n_steps, 1, beam_probes, veh_probes, forces), f0, None
    from . import window as _window

    veh_rows, veh_src = _vehicle_probe_arrays(veh_probes, kw["Mv"].shape[0])
    travel = sc.front_travel(n_steps)[0]
    with one_thread():
        structure = _window.Structure(sc.beam, int(sc.window_span_modes), int(sc.window_pier_modes))
        out, info = _window.run_windows(
            structure,
            kw,
            np.asarray(offsets, dtype=np.float64),
            float(kw["z_ref0"]),
            travel,
            float(sc.window_margin),
            beam_probes,
            veh_rows,
            veh_src,
            forces,
            None if sc.window_far_cutoff is None else float(sc.window_far_cutoff),
        )
    info["components"] = structure.comps
    return None, out, info["f0"], info


def _add_train_motion(res: Result, sc: Scenario, z_ref0: float, n_steps: int) -> None:
    """Channels ``train.position`` (station of the front, the train's reference point [m])
    and ``train.speed`` [m/s] at every step, as the stepper placed the train; the profile in
    meta."""
    travel, speed = sc.front_travel(n_steps)
    if isinstance(sc.speed, SpeedProfile) and not sc.park:
        res.channels["train.position"] = float(z_ref0) + travel
        res.meta["speed_profile"] = {
            "t_s": [float(x) for x in sc.speed.t],
            "v_m_per_s": [float(x) for x in sc.speed.v],
            "duration_s": sc.speed.duration,
        }
    else:  # constant speed: as before, speed x the run's own times
        v = 0.0 if sc.park else float(sc.speed)
        res.channels["train.position"] = float(z_ref0) + v * res.time
    res.channels["train.speed"] = speed


def summary_keys(scenario: Scenario, moving_forces: Sequence | None = None) -> list[str]:
    """The summary keys a run of ``scenario`` gives (without running it), sorted.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    moving_forces : sequence of (offset [m], Fy [N]) or None
        As in :func:`simulate`: moving forces instead of the train.

    Returns
    -------
    list of str
    """
    check.instance("scenario", scenario, Scenario, "a Scenario")
    sc = scenario
    beam_probes = _beam_probes(sc.beam, sc.stations)
    n = 3
    time = sc.dt * np.arange(n)
    out = {"time": time, "beam": np.zeros((n, len(beam_probes)))}
    ref = {"beam": out["beam"]} if sc.reference else None
    if moving_forces is not None:
        res = Result._build(sc, out, ref, beam_probes, [], None, "moving_forces")
    else:
        veh_probes = _vehicle_probes(sc.train, sc.floor_height, sc.vehicle_dofs)
        tt = sc.tyre_table
        nt = len(tt)
        out.update(
            vehicle=np.zeros((n, len(veh_probes))),
            forces=np.zeros((n, nt)),
            loss_count=np.zeros(nt, np.int64),
            tension_count=np.zeros(nt, np.int64),
        )
        res = Result._build(sc, out, ref, beam_probes, veh_probes, (tt, np.zeros(nt)), "train")
    return sorted(res.summary())


def unknown_name_message(what: str, name: str, known) -> str:
    """'unknown <what> <name>' with the closest known names, or all of them when few."""
    import difflib

    known = sorted(known)
    close = difflib.get_close_matches(name, known, n=8, cutoff=0.6)
    if len(known) <= 40:
        return f"unknown {what} {name!r}; the {len(known)} available: {', '.join(known)}"
    hint = f"closest: {', '.join(close)}" if close else "no close match"
    same_root = [k for k in known if k.split(".")[0] == name.split(".")[0]]
    listed = (
        f"; with the prefix {name.split('.')[0]!r}: {', '.join(same_root[:60])}"
        if same_root and len(same_root) <= 60
        else ""
    )
    return f"unknown {what} {name!r} ({len(known)} available; {hint}{listed})"


def _describe_run(sc: Scenario, mode: str) -> dict:
    """The choices behind a run, for Result.meta: package version, load case, irregularity
    recipe, section, damping, mesh, element and the whole scenario (rebuildable)."""
    from .. import __version__
    from ..foundation.describe import to_data

    beam, sec = sc.beam, sc.beam.section
    a0, a1 = beam.rayleigh_coefficients()
    irr = sc.irregularity
    out = {
        "monoslip_version": __version__,
        "irregularity": {"kind": "none"} if irr is None else dict(irr.recipe),
        "section": {
            "name": getattr(sec, "name", type(sec).__name__),
            "h_m": float(sec.h),
            "mass_per_length_kg_per_m": float(sec.mass_per_length),
            "EA_concrete_N": float(sec.concrete.EA),
            "EA_steel_N": float(sec.steel.EA),
        },
        "damping": {
            "ratio": float(beam.damping_ratio),
            "frequency_hz": float(beam.damping_frequency),
            "a0_per_s": float(a0),
            "a1_s": float(a1),
        },
        "mesh": {
            "elements_per_span": int(beam.elements_per_span),
            "n_elements": int(beam.n_elements),
            "n_dof": int(beam.n_dof),
            "continuous": bool(beam.continuous),
        },
        "element": str(getattr(beam, "element", "32-DOF composite")),
        "stations": {k: list(v) if isinstance(v, tuple) else v for k, v in sc.stations.items()},
        "scenario": to_data(sc),
    }
    if mode == "train":
        out["load_case"] = [c.name for c in sc.train.cars]
        out["couplers"] = None if sc.train.couplers is None else to_data(sc.train.couplers)
    return out


COMFORT_KEYS = (
    "sperling_v",
    "sperling_l",
    "aw_v",
    "aw_l",
    "av",
    "vdv_v",
    "vdv_l",
    "mtvv_v",
    "mtvv_l",
)

_CHANNEL_UNITS = {
    "v": "m",
    "w": "m",
    "twist": "rad",
    "v_acc": "m/s^2",
    "w_acc": "m/s^2",
    "slip": "m",
    "connector_force": "N/m",
    "N_concrete": "N",
    "N_steel": "N",
    "ay": "m/s^2",
    "ax": "m/s^2",
    "force": "N",
    "position": "m",
    "speed": "m/s",
    # a Viaduct's pier caps and bearings (docs/theory.md section 11.1)
    "ux": "m",
    "uy": "m",
    "uz": "m",
    "rz": "rad",
    "ux_acc": "m/s^2",
    "uy_acc": "m/s^2",
    "uz_acc": "m/s^2",
    "vertical": "N",
    "lateral": "N",
    "longitudinal": "N",
    "torsion": "N m",
    "rotation_x": "N m",
    "rotation_y": "N m",
    "vertical_dashpot": "N",
    "lateral_dashpot": "N",
    "longitudinal_dashpot": "N",
    "torsion_dashpot": "N m",
    "rotation_x_dashpot": "N m",
    "rotation_y_dashpot": "N m",
}
_DOF_UNITS = {"surge": "m", "sway": "m", "bounce": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}
_SUMMARY_UNITS = {
    "alpha_L": "-",
    "error_vs_exact": "-",
    "impact_factor": "-",
    "sperling_v": "-",
    "sperling_l": "-",
    "aw_v": "m/s^2",
    "aw_l": "m/s^2",
    "av": "m/s^2",
    "mtvv_v": "m/s^2",
    "mtvv_l": "m/s^2",
    "vdv_v": "m/s^1.75",
    "vdv_l": "m/s^1.75",
    "unloading_margin": "-",
    "side_tyre_unloading_margin": "-",
    "min_force": "N",
    "max_force": "N",
    "contact_losses": "-",
    "running_liftoff_steps": "-",
}


def channel_unit(name: str) -> str:
    """SI unit of a channel, e.g. 'm' for 'beam.midspan.v', 'rad/s^2' for
    'car0.body.pitch.a'."""
    parts = name.split(".")
    if len(parts) >= 2 and parts[-2] in _DOF_UNITS and parts[-1] in ("q", "v", "a"):
        base = _DOF_UNITS[parts[-2]]
        return {"q": base, "v": f"{base}/s", "a": f"{base}/s^2"}[parts[-1]]
    if parts[0] == "along":  # the fatigue channels along the beam
        return FATIGUE_CHANNEL_UNITS[parts[-1]]
    if parts[-1] in _CHANNEL_UNITS:
        return _CHANNEL_UNITS[parts[-1]]
    raise KeyError(f"no unit known for channel {name!r}")


def summary_unit(key: str) -> str:
    """SI unit of a summary entry ('-' for ratios and counts), e.g. 'm' for
    'beam.midspan.v.peak'."""
    last = key.rsplit(".", 1)[-1]
    if key.startswith("fatigue.") and last in FATIGUE_SUMMARY_UNITS:
        return FATIGUE_SUMMARY_UNITS[last]
    if last in _SUMMARY_UNITS:
        return _SUMMARY_UNITS[last]
    if last in ("peak", "dynamic"):
        return channel_unit(key.rsplit(".", 1)[0])
    raise KeyError(f"no unit known for summary key {key!r}")


@dataclass(eq=False)  # histories are arrays: equality is identity
class Result:
    """Time histories and summary of one run.

    Attributes
    ----------
    time : ndarray
        Output times [s].
    channels : dict
        Name -> ndarray of the time history, SI units: beam displacements [m], twist [rad],
        accelerations [m/s^2], slip [m], connector force [N/m], axial forces [N], tyre
        forces [N].
    reference : dict
        Quasi-static reference histories of the beam channels (same names), if run.
    events : dict
        Contact-loss counts per tyre ('loss_count'), steps with tension in a bilateral
        (running) tyre ('tension_count').
    meta : dict
        Scenario parameters that produced the result.
    """

    time: np.ndarray
    channels: dict
    reference: dict
    events: dict
    meta: dict

    def __post_init__(self):
        # the summary, computed once from the full-rate histories, and why entries are NaN
        self._summary: dict | None = None
        self._reasons: dict = {}

    def __repr__(self) -> str:
        t_end = float(self.time[-1]) if self.time.size else 0.0
        return (
            f"Result({self.time.size} times to {t_end:g} s, {len(self.channels)} channels, "
            f"mode={self.meta.get('mode')!r})"
        )

    def _with_summary(self, summary, reasons) -> Result:
        self._summary, self._reasons = summary, dict(reasons or {})
        return self

    def _decimated(self, every: int) -> Result:
        """Keep every ``every``-th output sample (the run itself is at every step); the
        summary is computed first, from the full-rate histories, and kept."""
        if every == 1:
            return self
        full = self.summary()
        ch = {k: v[::every].copy() for k, v in self.channels.items()}
        ref = {k: v[::every].copy() for k, v in self.reference.items()}
        out = Result(self.time[::every].copy(), ch, ref, self.events, self.meta)._with_summary(
            full, self._reasons
        )
        # the fatigue check of the summary counted every step's cycles: keep it, not one
        # recounted from the thinned samples
        if "_fatigue_cache" in self.__dict__:
            out.__dict__["_fatigue_cache"] = self.__dict__["_fatigue_cache"]
        return out

    def scenario(self) -> Scenario:
        """The scenario that produced this result, rebuilt from ``meta['scenario']`` (the
        same objects and numbers: running it again gives this result bit for bit).

        Raises
        ------
        ValueError
            The result carries no scenario (a file written before scenarios were saved).
        """
        from ..foundation.describe import from_data

        if "scenario" not in self.meta:
            raise ValueError("this result carries no scenario (meta['scenario'] is missing)")
        return from_data(self.meta["scenario"])

    @classmethod
    def _build(cls, sc, out, ref, beam_probes, veh_probes, tyres, mode):
        ch = {}
        for j, p in enumerate(beam_probes):
            ch[p[0]] = out["beam"][:, j].copy()
        for j, p in enumerate(veh_probes):
            ch[p[0]] = out["vehicle"][:, j].copy()
        if mode == "train" and sc.train.couplers is not None:
            cp = sc.train.couplers
            for j in range(len(sc.train.cars) - 1):
                pre = f"coupler{j}"
                ch[f"{pre}.force"] = cp.k_longitudinal * ch.pop(
                    pre + COUPLER_DELTA
                ) + cp.c_longitudinal * ch.pop(pre + COUPLER_RATE)
        events = {}
        meta = {
            "mode": mode,
            "speed_m_per_s": sc.top_speed,
            "dt_s": float(sc.dt),
            "spans_m": [float(x) for x in sc.beam.spans],
            "connection_stiffness_N_per_m2": float(sc.beam.connection.stiffness),
            "alpha_L": float(sc.beam.alpha_L),
            "decimate": int(sc.decimate),
            "beam_element": sc.beam.element,
            "substructure": getattr(sc.beam, "describe", lambda: None)(),
        }
        meta.update(_describe_run(sc, mode))
        if tyres is not None:
            tt, f0 = tyres
            ch["tyres.force"] = out["forces"].copy()
            events["loss_count"] = out["loss_count"].copy()
            events["tension_count"] = out["tension_count"].copy()
            events["tyre_kind"] = tt.kind.copy()
            events["tyre_car"] = tt.car.copy()
            events["tyre_preload"] = tt.preload.copy()
            events["static_tyre_force"] = f0.copy()
            meta["cars"] = len(sc.train.cars)
            meta["train_mass_kg"] = float(sc.train.total_mass)
        reference = {}
        if ref is not None:  # a quasi-static run has no accelerations
            for j, p in enumerate(beam_probes):
                if p[3] != SRC_ACC:
                    reference[p[0]] = ref["beam"][:, j].copy()
        return cls(out["time"].copy(), ch, reference, events, meta)

    def channel(self, name: str) -> np.ndarray:
        """Time history of a named channel.

        Parameters
        ----------
        name : str
            Channel name, e.g. ``"beam.midspan.v"`` [m], ``"beam.left_support.slip"`` [m],
            ``"car0.floor.mid.ay"`` [m/s^2] or ``"tyres.force"`` [N] (see :attr:`channels`
            for the units).

        Returns
        -------
        ndarray
            The history, one row per output time (``tyres.force``: one column per tyre).

        Raises
        ------
        KeyError
            No channel of that name.
        """
        if name not in self.channels:
            raise KeyError(unknown_name_message("channel", name, self.channels))
        return self.channels[name]

    @property
    def dt(self) -> float:
        """Output time step [s]."""
        return float(self.time[1] - self.time[0]) if self.time.size > 1 else float("nan")

    def summary(self) -> dict:
        """Named scalar metrics (SI): peaks of every beam channel ('<channel>.peak', max
        |x|), dynamic amplitudes ('<channel>.dynamic', max |x - x_quasi-static|), impact
        factors ('<channel>.impact_factor'), vehicle peak accelerations and comfort indices
        per car, tyre unloading margins and contact events, and alpha_L.

        Computed from the full-rate histories: with ``Scenario.decimate`` > 1 (and after
        :meth:`load`) it is the summary of the run, not of the thinned output samples."""
        if self._summary is None:
            self._summary, self._reasons = self._summarize()
        return dict(self._summary)

    @property
    def nan_reasons(self) -> dict:
        """Why a summary entry is NaN: {summary key: reason} (an index without meaning here,
        e.g. a peak of a channel a support holds at zero, or an impact factor over a
        quasi-static reference that is ~0 at the station)."""
        self.summary()
        return dict(self._reasons)

    @property
    def units(self) -> dict:
        """Unit of every summary entry and channel: {name: unit string} (SI; '-' for ratios
        and counts)."""
        out = {k: summary_unit(k) for k in self.summary()}
        out.update({k: channel_unit(k) for k in self.channels})
        return out

    def _summarize(self) -> tuple[dict, dict]:
        from ..assessment import indices

        why: dict = {}
        nan = float("nan")
        s = {"alpha_L": self.meta["alpha_L"]}
        if "error_vs_exact" in self.meta:
            s["error_vs_exact"] = float(self.meta["error_vs_exact"])
        # the largest quasi-static peak of each quantity over the stations: an impact factor
        # over a reference below 1e-2 of it divides discretisation noise and is NaN
        ref_scale: dict = {}
        for name, r in self.reference.items():
            q = name.rsplit(".", 1)[-1]
            ref_scale[q] = max(ref_scale.get(q, 0.0), float(np.max(np.abs(r))))
        for name, x in self.channels.items():
            if not name.startswith("beam."):
                continue
            peak = float(np.max(np.abs(x)))
            keys = [f"{name}.peak"]
            s[keys[0]] = peak
            if name in self.reference:
                r = self.reference[name]
                keys.append(f"{name}.dynamic")
                s[keys[1]] = float(np.max(np.abs(x - r)))
                if name.endswith((".v", ".slip", ".N_concrete", ".N_steel")):
                    key = f"{name}.impact_factor"
                    keys.append(key)
                    r_peak = float(np.max(np.abs(r)))
                    q = name.rsplit(".", 1)[-1]
                    if r_peak > 1e-2 * ref_scale[q]:
                        s[key] = float(indices.impact_factor(x, r))
                    else:
                        s[key] = nan
                        why[key] = (
                            f"quasi-static reference ~0 at this station (max |ref| = "
                            f"{r_peak:.3g} {channel_unit(name)}, below 1 % of the "
                            f"largest over the stations, {ref_scale[q]:.3g})"
                        )
            if peak == 0.0:  # a support holds this quantity: nothing to report
                for key in keys:
                    s[key] = nan
                    why[key] = "the channel is identically zero here (held by a support)"
        cars = sorted({n.split(".")[0] for n in self.channels if n.startswith("car")})
        rated = [
            c
            for c in cars
            if f"{c}.floor.mid.ay" in self.channels and f"{c}.floor.mid.ax" in self.channels
        ]
        comfort, reason = {}, None
        if rated and not (self.dt > 0 and self.time[-1] >= 2.5):
            reason = (
                f"the run ({self.time[-1]:.3g} s) is shorter than the 2.5 s the "
                "comfort filters need"
            )
        elif rated:
            try:  # every car's mid-floor point at once: one filter pass per direction
                comfort = indices._comfort_rows(
                    [self.channels[f"{c}.floor.mid.ay"] for c in rated],
                    [self.channels[f"{c}.floor.mid.ax"] for c in rated],
                    self.dt,
                )
            except ValueError as exc:
                reason = f"comfort indices not computable: {exc}"
        for car in cars:
            for where in ("front", "mid", "rear"):
                for axis in ("ay", "ax"):
                    key = f"{car}.floor.{where}.{axis}"
                    if key in self.channels:
                        s[f"{key}.peak"] = float(np.max(np.abs(self.channels[key])))
            if car in rated and reason is not None:
                for k in COMFORT_KEYS:
                    s[f"{car}.{k}"] = nan
                    why[f"{car}.{k}"] = reason
            elif car in rated:
                for k, v in comfort.items():
                    s[f"{car}.{k}"] = float(v[rated.index(car)])
        if (self.meta.get("fatigue_inputs") or {}).get("studs") is not None:
            s.update(self.fatigue().summary())
        if "tyres.force" in self.channels:
            f = self.channels["tyres.force"]
            kind = self.events["tyre_kind"]
            side = kind != RUNNING
            pre = self.events["tyre_preload"]
            if np.any(side):
                s["tyres.side.min_force"] = float(f[:, side].min())
                s["tyres.side.unloading_margin"] = float(
                    indices.unloading_margin(f[:, side], pre[side])
                )
                car_of = self.events["tyre_car"]
                for ci in np.unique(car_of):
                    sel = side & (car_of == ci)
                    if np.any(sel):
                        s[f"car{ci}.side_tyre_unloading_margin"] = float(
                            indices.unloading_margin(f[:, sel], pre[sel])
                        )
            run = kind == RUNNING
            s["tyres.running.min_force"] = float(f[:, run].min())
            s["tyres.running.max_force"] = float(f[:, run].max())
            s["tyres.contact_losses"] = int(self.events["loss_count"].sum())
            s["tyres.running_liftoff_steps"] = int(self.events["tension_count"][run].sum())
        return s, why

    def fatigue(self, check: FatigueCheck | None = None, studs=None):
        """Fatigue of the studs and of the steel flanges at every element end of the beam,
        for this train at the check's traffic (EN 1994-2 6.8, EN 1993-1-9).

        Parameters
        ----------
        check : FatigueCheck or None
            Traffic (trains per day, years), detail categories, partial factors and the
            response counted; None: the scenario's ``fatigue`` (or the defaults).
        studs : Studs or None
            Stud layout when the run's connection has none (a plain
            ``Connection(stiffness)``).

        Returns
        -------
        FatigueResult
            Per-station damage, life [years], damage-equivalent ranges at 2e6 cycles [Pa]
            and the governing station of each detail (``.summary()`` for the scalars,
            ``.plot()`` for the damage along the beam).

        Raises
        ------
        ValueError
            The run has no fatigue channels, or the stud geometry is unknown.
        """
        from ..assessment import fatigue as fat

        if check is None:
            saved = self.meta.get("fatigue")
            check = fat.FatigueCheck(**saved) if saved else fat.FatigueCheck()
        _validate_instance("check", check, fat.FatigueCheck, "a FatigueCheck")
        key = (repr(check), repr(studs))
        cache = self.__dict__.setdefault("_fatigue_cache", {})
        if key not in cache:
            cache[key] = fat.traffic([(self, check.trains_per_day)], check.years, check, studs)
        return cache[key]

    # -- persistence -----------------------------------------------------------------------
    def save(self, path) -> Path:
        """Write the result to two files next to each other.

        Parameters
        ----------
        path : str or os.PathLike
            Base path; its suffix is replaced: ``<path>.npz`` gets time, channels, reference
            and events (compressed), ``<path>.json`` the meta data and :meth:`summary`.
            Missing parent directories are created.

        Returns
        -------
        pathlib.Path
            The .npz path.

        Raises
        ------
        TypeError
            ``path`` is not a str or os.PathLike.
        """
        path = check.path("path", path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {"time": self.time}
        arrays.update({f"ch:{k}": v for k, v in self.channels.items()})
        arrays.update({f"ref:{k}": v for k, v in self.reference.items()})
        arrays.update({f"ev:{k}": v for k, v in self.events.items()})
        npz = path.with_suffix(".npz")
        np.savez_compressed(npz, **arrays)
        summary = self.summary()
        path.with_suffix(".json").write_text(
            json.dumps(
                {
                    "meta": self.meta,
                    "summary": summary,
                    "units": self.units,
                    "nan_reasons": self.nan_reasons,
                },
                indent=1,
                sort_keys=True,
            )
        )
        return npz

    @classmethod
    def load(cls, path) -> Result:
        """Read a result written by :meth:`save`.

        Parameters
        ----------
        path : str or os.PathLike
            The base path given to :meth:`save` (or either of its two files); both the
            .npz and the .json file must exist.

        Returns
        -------
        Result

        Raises
        ------
        TypeError
            ``path`` is not a str or os.PathLike.
        ValueError
            The .npz file does not exist.
        OSError
            A file is unreadable (or the .json file is missing).
        """
        path = check.path("path", path).with_suffix(".npz")
        check.path("path", path, exists=True)
        with np.load(path) as z:
            time = z["time"]
            ch = {k[3:]: z[k] for k in z.files if k.startswith("ch:")}
            ref = {k[4:]: z[k] for k in z.files if k.startswith("ref:")}
            ev = {k[3:]: z[k] for k in z.files if k.startswith("ev:")}
        saved = json.loads(path.with_suffix(".json").read_text())
        return cls(time, ch, ref, ev, saved["meta"])._with_summary(
            saved.get("summary"), saved.get("nan_reasons")
        )

    def plot(self, channels: Sequence[str] | None = None):
        """Figure of the chosen channels against time, one panel each, with the
        quasi-static reference where it was run.

        Parameters
        ----------
        channels : sequence of str or None
            Channel names (see :attr:`channels`); None: midspan deflection [m], slip at the
            left support [m] and the first car's mid-floor vertical and lateral
            accelerations [m/s^2], those that exist.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .figures import plot_time_histories

        if channels is None:
            channels = [
                c
                for c in (
                    "beam.midspan.v",
                    "beam.left_support.slip",
                    "car0.floor.mid.ay",
                    "car0.floor.mid.ax",
                )
                if c in self.channels
            ]
        if isinstance(channels, str):
            channels = [channels]
        for c in channels:
            if c not in self.channels:
                raise ValueError(
                    f"channels: {c!r} is not a channel of this result (see Result.channels)"
                )
        return plot_time_histories(self, list(channels))
