"""The recipe of a scenario (:class:`ScenarioSpec`): plain, picklable parameters that
build a :class:`~monoslip.crossing.run.Scenario`, with a canonical description and key, and the
seeds of replicate runs (see :mod:`monoslip.studies.sweep`)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from numbers import Real
from typing import Any

import numpy as np

from .. import _core
from ..crossing.run import simulate
from ..crossing.scenario import Scenario, default_stations
from ..foundation import validate as check
from ..foundation.identity import canonical, content_hash, plain
from ..model.beam import Connection, Studs, TrackBeam
from ..model.irregularity import Irregularity
from ..model.speed_profile import SpeedProfile
from ..model.substructure import Viaduct
from ..model.vehicle import Car, Train

__all__ = ["ScenarioSpec", "derive_seeds"]

_LOADS = ("AW0", "AW2", "AW3")
#: sweep-axis aliases: ``span`` sets every span
AXIS_ALIASES = {"span": "spans"}


@dataclass(frozen=True)
class ScenarioSpec:
    """Plain parameters of a scenario; :meth:`build` makes the :class:`Scenario`.

    The defaults are the embedded default scenario: reference section, one 30 m
    span of 30 elements, two stud lines of 1.3e9 N/m^2 in total, 2 % damping, a 4-car
    ``hitachi_large`` train at AW2, 60 km/h, ISO 8608 roughness with seed 1, dt = 1 ms.

    Parameters
    ----------
    spans : tuple of float
        Span lengths [m], each > 0.  The sweep axis ``span`` sets every span.
    elements_per_span : int
        Elements per span, >= 1.
    connection_stiffness : float
        Connection stiffness per unit length, summed over stud lines [N/m^2], >= 0.
    connection_lines : int
        1 (one smeared line) or 2 (the section's stud lines).
    damping_ratio : float
        Rayleigh damping ratio [-] in [0, 1).
    damping_frequency : float
        Second Rayleigh anchor frequency [Hz], > 0.
    continuous : bool
        One beam continuous over the spans (True) or simply supported spans (False).
    nonstructural_mass : float
        Equipment mass on the beam axis [kg/m], >= 0.
    axial_inertia, rotary_inertia : bool
        Inertia terms of the beam (see ``TrackBeam``).
    element : {'conforming', 'paper'}
        Beam element layout (see ``TrackBeam``; default 'conforming').
    substructure : dict or None
        None: the spans on rigid fork supports (a ``TrackBeam``); else the keyword arguments
        ``piers`` and ``bearings`` of a ``Viaduct`` (docs/viaduct.md).
    section : CompositeSection or None
        Cross-section; None is ``CompositeSection.reference()``.
    cars : int
        Number of ``hitachi_large`` cars, >= 1 (ignored when ``train`` is given).
    load : str
        Load case of the ``hitachi_large`` cars: 'AW0', 'AW2' or 'AW3'.
    train : Train or None
        A custom train; None builds ``Train.hitachi_large(cars, load)``.
    moving_forces : tuple of (offset [m], Fy [N]) or None
        Run constant moving forces (``simulate(..., moving_forces=...)``) instead of the train.
    speed : float or None
        Train speed [m/s], finite, > 0; a tyre may cross at most half the shortest element
        per time step (speed dt <= shortest element length / 2).  None with a
        ``speed_profile`` (the two are exclusive).
    speed_profile : tuple of (t [s], v [m/s]) pairs or None
        A piecewise-linear speed table (``SpeedProfile.table``) instead of ``speed``: t
        from 0, non-decreasing, v finite, >= 0.  None (default): the constant ``speed``.
    speed_profile_duration : float or None
        Run length [s], > 0, of the ``speed_profile`` (``SpeedProfile.duration``); None:
        clearing time plus tail.
    irregularity : {'iso8608', 'none'} or Irregularity
        'iso8608': ``Irregularity.iso8608(g0, seed, wavelengths, alignment_g0, n_harmonics)``;
        'none': smooth track; an Irregularity object is used as it is (then ``seed`` is not
        a sweep axis).
    g0 : float
        ISO 8608 G0 of the running surface [m^3], >= 0.
    alignment_g0 : float
        ISO 8608 G0 of the side faces [m^3], >= 0 (0: smooth faces).
    seed : int
        Seed of the roughness, a non-negative integer.
    wavelengths : (float, float)
        Roughness band (shortest, longest) [m].
    n_harmonics : int
        Harmonics per roughness profile, >= 1.
    dt, approach, tail, gamma, beta, decimate, g, floor_height, reference, stations
        As in ``Scenario``: time step [s], approach length [m] (None: one car length),
        free-vibration tail [s], Newmark parameters [-], output decimation [-], gravity
        [m/s^2], floor height [m], quasi-static reference run, stations {name: z [m]}.
    method, n_modes, modal_cutoff, static_correction, tol, max_iter, integrator, rho_inf, park
        Solution options as in ``Scenario``: 'exact' | 'modal' | 'partitioned' | 'window',
        modes kept [-] or cut-off [Hz], static correction, partitioned tolerance [-] and
        iterations, 'newmark' | 'generalized-alpha', spectral radius [-], parked train.
    window_span_modes, window_pier_modes, window_margin, window_far_cutoff
        Method 'window' as in ``Scenario``: fixed-interface modes kept per reduced span [-]
        and per pier column [-] (defaults 12 and 8), the distance [m], >= 0, the last tyre
        must be past a span before it is reduced again (default 5 m), and, optionally, the
        frequency [Hz], >= 0, up to which a span more than one span from every full span
        keeps its modes (default None: all of them); the mode counts are integers in
        [0, 1000].  In :meth:`describe` (and so the key) only with
        method 'window' or off their defaults.
    studs : Studs or None
        The stud (diameter [m], per_row, lines, k_sc [N/m], fu [Pa]) behind the connection;
        its row spacing is the one that gives ``connection_stiffness``
        (``Studs.spacing_for``), so a stiffness sweep varies the studs per metre of a fixed
        stud.  None: a plain connection (no fatigue of the studs).
    fatigue : FatigueCheck or None
        Settings of the fatigue check (``Scenario.fatigue``).
    """

    spans: tuple = (30.0,)
    elements_per_span: int = 30
    connection_stiffness: float = 1.3e9
    connection_lines: int = 2
    damping_ratio: float = 0.02
    damping_frequency: float = 20.0
    continuous: bool = False
    nonstructural_mass: float = 0.0
    axial_inertia: bool = True
    rotary_inertia: bool = False
    element: str = "conforming"
    substructure: Any = None
    section: Any = None
    cars: int = 4
    load: str = "AW2"
    train: Any = None
    moving_forces: tuple | None = None
    speed: float | None = 60.0 / 3.6
    speed_profile: tuple | None = None
    speed_profile_duration: float | None = None
    irregularity: Any = "iso8608"
    g0: float = 16e-6
    alignment_g0: float = 4e-6
    seed: int = 1
    wavelengths: tuple = (0.5, 80.0)
    n_harmonics: int = 2048
    dt: float = 1e-3
    approach: float | None = None
    tail: float = 2.0
    gamma: float = 0.5
    beta: float = 0.25
    decimate: int = 1
    g: float = 9.81
    floor_height: float = 1.1
    reference: bool = True
    stations: Any = None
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
    studs: Any = None
    fatigue: Any = None

    def __post_init__(self):
        # numbers to their declared kind, so 1e9 and 10**9 give the same recipe and key
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if (
                f.type in ("float", "float | None")
                and isinstance(v, (int, float, np.number))
                and not isinstance(v, bool)
            ):
                object.__setattr__(self, f.name, float(v))
            elif f.type == "int" and isinstance(v, (int, np.integer)) and not isinstance(v, bool):
                object.__setattr__(self, f.name, int(v))
        # cheap checks of the plain parameters; the model objects check the rest in build()
        one = isinstance(self.spans, (Real, np.number))  # a single span length
        spans = check.real_array(
            "spans",
            (self.spans,) if one else self.spans,
            "m",
            ndim=1,
            low=0.0,
            low_open=True,
            min_len=1,
        )
        object.__setattr__(self, "spans", tuple(float(s) for s in spans))
        for key in (
            "elements_per_span",
            "connection_stiffness",
            "connection_lines",
            "damping_ratio",
            "damping_frequency",
            "nonstructural_mass",
            "cars",
            "g0",
            "alignment_g0",
            "seed",
            "n_harmonics",
            "dt",
            "tail",
            "decimate",
            "g",
            "floor_height",
            "gamma",
            "method",
            "integrator",
            "tol",
            "max_iter",
            "window_span_modes",
            "window_pier_modes",
            "window_margin",
            "rho_inf",
            "element",
        ):
            check.param(key, getattr(self, key), f"ScenarioSpec.{key}")
        if self.window_far_cutoff is not None:
            check.param(
                "window_far_cutoff", self.window_far_cutoff, "ScenarioSpec.window_far_cutoff"
            )
        if self.substructure is not None:
            check.instance(
                "ScenarioSpec.substructure",
                self.substructure,
                Mapping,
                "None or a dict of Viaduct arguments (piers, bearings)",
            )
            bad = set(self.substructure) - {"piers", "bearings"}
            if bad:
                raise ValueError(
                    f"ScenarioSpec.substructure: unknown keys {sorted(bad)} "
                    "(allowed: 'piers', 'bearings')"
                )
        self._check_speed()
        if self.train is None:
            check.choice("ScenarioSpec.load", self.load, _LOADS)
        if isinstance(self.irregularity, str):
            check.choice("ScenarioSpec.irregularity", self.irregularity, ("iso8608", "none"))
        if self.moving_forces is not None:
            mf = check.pairs("moving_forces", self.moving_forces, "offset [m], Fy [N]", "m")
            object.__setattr__(self, "moving_forces", tuple((float(a), float(b)) for a, b in mf))
        object.__setattr__(
            self, "wavelengths", check.band("ScenarioSpec.wavelengths", self.wavelengths, "m")
        )
        for key in (
            "continuous",
            "axial_inertia",
            "rotary_inertia",
            "reference",
            "static_correction",
            "park",
        ):
            check.boolean(f"ScenarioSpec.{key}", getattr(self, key))

    def _check_speed(self) -> None:
        """One of a constant speed and a speed table, the table as plain float pairs."""
        if self.speed_profile_duration is not None:
            check.real(
                "speed_profile_duration", self.speed_profile_duration, "s", low=0.0, low_open=True
            )
        if self.speed_profile is None:
            if self.speed_profile_duration is not None:
                raise ValueError(
                    "ScenarioSpec.speed_profile_duration [s] needs a speed_profile "
                    "(a constant speed runs for the clearing time plus tail)"
                )
            check.param("speed", self.speed, "ScenarioSpec.speed")
            return
        pts = check.pairs("speed_profile", self.speed_profile, "t [s], v [m/s]", "s")
        table = tuple((float(t), float(v)) for t, v in pts)
        object.__setattr__(self, "speed_profile", table)
        try:  # the SpeedProfile checks (t from 0, non-decreasing, v >= 0)
            self._profile()
        except ValueError as exc:
            raise ValueError(f"speed_profile [(t [s], v [m/s]) pairs]: {exc}") from None
        if self.speed is not None:
            raise ValueError(
                "ScenarioSpec: give speed [m/s] or speed_profile [(t [s], v [m/s]) pairs], "
                f"not both (speed = {self.speed!r}; set speed=None with a profile)"
            )

    def _profile(self) -> SpeedProfile:
        t, v = zip(*self.speed_profile)
        return SpeedProfile.table(t, v, duration=self.speed_profile_duration)

    # -- building --------------------------------------------------------------------------
    def build(self):
        """The :class:`~monoslip.crossing.run.Scenario` of this recipe."""
        sub = self.substructure
        kind, extra = (TrackBeam, {}) if sub is None else (Viaduct, dict(sub))
        beam = kind(
            spans=list(self.spans),
            section=self.section,
            **extra,
            connection=self._connection(),
            elements_per_span=int(self.elements_per_span),
            damping_ratio=float(self.damping_ratio),
            damping_frequency=float(self.damping_frequency),
            continuous=bool(self.continuous),
            nonstructural_mass=float(self.nonstructural_mass),
            axial_inertia=bool(self.axial_inertia),
            rotary_inertia=bool(self.rotary_inertia),
            element=self.element,
        )
        train = (
            self.train
            if self.train is not None
            else Train.hitachi_large(cars=int(self.cars), load=self.load)
        )
        if isinstance(self.irregularity, str):
            irr = (
                None
                if self.irregularity == "none"
                else Irregularity.iso8608(
                    g0=float(self.g0),
                    seed=int(self.seed),
                    wavelengths=self.wavelengths,
                    alignment_g0=float(self.alignment_g0),
                    n_harmonics=int(self.n_harmonics),
                )
            )
        else:
            irr = self.irregularity
        return Scenario(
            beam=beam,
            train=train,
            speed=float(self.speed) if self.speed_profile is None else self._profile(),
            irregularity=irr,
            dt=float(self.dt),
            approach=self.approach,
            tail=float(self.tail),
            stations=None if self.stations is None else dict(self.stations),
            gamma=float(self.gamma),
            beta=float(self.beta),
            decimate=int(self.decimate),
            g=float(self.g),
            floor_height=float(self.floor_height),
            reference=bool(self.reference),
            method=self.method,
            n_modes=self.n_modes,
            modal_cutoff=self.modal_cutoff,
            static_correction=bool(self.static_correction),
            tol=float(self.tol),
            max_iter=int(self.max_iter),
            window_span_modes=int(self.window_span_modes),
            window_pier_modes=int(self.window_pier_modes),
            window_margin=float(self.window_margin),
            window_far_cutoff=(
                None if self.window_far_cutoff is None else float(self.window_far_cutoff)
            ),
            integrator=self.integrator,
            rho_inf=float(self.rho_inf),
            park=bool(self.park),
            fatigue=self.fatigue,
        )

    def _connection(self) -> Connection:
        """The connection: from the stud type at the spacing that gives the stiffness."""
        k, lines = float(self.connection_stiffness), int(self.connection_lines)
        if self.studs is None or k == 0.0:
            return Connection(k, lines)
        check.instance("ScenarioSpec.studs", self.studs, Studs, "a Studs")
        if self.studs.lines != lines:
            raise ValueError(
                f"ScenarioSpec.studs: {self.studs.lines} stud line(s) but "
                f"connection_lines = {lines}"
            )
        st = dataclasses.replace(self.studs, spacing=self.studs.spacing_for(k))
        return Connection(k, lines, studs=st)

    def run(self) -> dict:
        """Build, simulate and return ``Result.summary()`` (the run records no vehicle DOF
        channels: the summary does not use them)."""
        sc = self.build()
        sc.vehicle_dofs = False
        res = simulate(sc, moving_forces=self.moving_forces)
        return res.summary()

    def with_values(self, **values) -> ScenarioSpec:
        """A copy with some fields replaced.

        Parameters
        ----------
        **values
            Field name -> new value, in the field's unit (e.g. ``speed`` [m/s],
            ``connection_stiffness`` [N/m^2]); the alias ``span`` [m] sets every span.

        Returns
        -------
        ScenarioSpec

        Raises
        ------
        ValueError
            A name is neither a field nor ``span``, ``span`` is not > 0, or the new
            values fail the field checks.
        """
        return dataclasses.replace(self, **_field_values(values, len(self.spans)))

    @classmethod
    def from_scenario(cls, sc, moving_forces=None) -> ScenarioSpec:
        """The recipe of an existing Scenario: its beam parameters, its train (as the
        ``hitachi_large`` preset when it is one, so ``load`` and ``cars`` stay sweepable),
        its irregularity object (so ``seed`` is not sweepable) and its run parameters.

        Parameters
        ----------
        sc : Scenario
            The scenario to describe.
        moving_forces : sequence of (offset [m], Fy [N]) or None
            Run these constant moving forces instead of the train (as in
            :func:`simulate`); None (default): the train.

        Returns
        -------
        ScenarioSpec

        Raises
        ------
        TypeError
            ``sc`` is not a Scenario.
        """
        check.instance("sc", sc, Scenario, "a Scenario")
        if isinstance(sc.speed, SpeedProfile):  # braking/from_function ones are tables too
            speed = dict(
                speed=None,
                speed_profile=tuple(zip(sc.speed.t.tolist(), sc.speed.v.tolist())),
                speed_profile_duration=sc.speed.duration,
            )
        else:
            speed = dict(speed=float(sc.speed))
        b = sc.beam
        kw: dict = dict(
            spans=tuple(float(s) for s in b.spans),
            elements_per_span=b.elements_per_span,
            connection_stiffness=float(b.connection.stiffness),
            connection_lines=b.connection.lines,
            damping_ratio=b.damping_ratio,
            damping_frequency=b.damping_frequency,
            continuous=b.continuous,
            nonstructural_mass=b.nonstructural_mass,
            axial_inertia=bool(b.inertia & _core.INERTIA_AXIAL),
            rotary_inertia=bool(b.inertia & _core.INERTIA_ROTARY),
            element=b.element,
            section=b.section,
            **speed,
            substructure=(
                dict(piers=tuple(b.piers), bearings=tuple(b.bearings))
                if isinstance(b, Viaduct)
                else None
            ),
            dt=float(sc.dt),
            approach=float(sc.approach),
            tail=float(sc.tail),
            gamma=sc.gamma,
            beta=sc.beta,
            decimate=sc.decimate,
            g=sc.g,
            floor_height=sc.floor_height,
            reference=sc.reference,
            moving_forces=moving_forces,
            method=sc.method,
            n_modes=sc.n_modes,
            modal_cutoff=sc.modal_cutoff,
            static_correction=sc.static_correction,
            tol=sc.tol,
            max_iter=sc.max_iter,
            window_span_modes=sc.window_span_modes,
            window_pier_modes=sc.window_pier_modes,
            window_margin=sc.window_margin,
            window_far_cutoff=sc.window_far_cutoff,
            integrator=sc.integrator,
            rho_inf=sc.rho_inf,
            park=sc.park,
            studs=b.connection.studs,
            fatigue=sc.fatigue,
        )
        if sc.stations != default_stations(b):
            kw["stations"] = tuple(sorted(sc.stations.items()))
        tr = sc.train
        preset = None
        for load in _LOADS:
            car = Car.hitachi_large(load)
            if (
                tr.couplers is None
                and all(c == car for c in tr.cars)
                and all(abs(p - car.length) < 1e-12 for p in tr.pitch)
            ):
                preset = load
                break
        if preset is not None:
            kw.update(cars=len(tr.cars), load=preset)
        else:
            kw["train"] = tr
        kw["irregularity"] = "none" if sc.irregularity is None else sc.irregularity
        return cls(**kw)

    # -- identity --------------------------------------------------------------------------
    def describe(self) -> dict:
        """A canonical JSON-able description (arrays by shape, dtype and SHA-256).  The
        speed-profile fields appear only when set, and the window options only with method
        'window' or off their defaults, so a recipe that uses neither keeps the key it had
        before they existed."""
        return {
            f.name: canonical(getattr(self, f.name))
            for f in dataclasses.fields(self)
            if self._described(f)
        }

    def _described(self, f: dataclasses.Field) -> bool:
        v = getattr(self, f.name)
        if f.name in _NEW_OPTIONAL:
            return v is not None
        if f.name in _WINDOW_OPTIONS:
            return self.method == "window" or v != f.default
        return True

    def key(self) -> str:
        """SHA-256 of :meth:`describe` (hex)."""
        return content_hash(self.describe())


#: fields added after recipes were first stored: left out of the description when None
_NEW_OPTIONAL = ("speed_profile", "speed_profile_duration")
#: options of method 'window' (added later too): described with that method or off default
_WINDOW_OPTIONS = ("window_span_modes", "window_pier_modes", "window_margin", "window_far_cutoff")


def _field_values(values: Mapping, n_spans: int) -> dict:
    names = {f.name for f in dataclasses.fields(ScenarioSpec)}
    out = {}
    for k, v in values.items():
        name = AXIS_ALIASES.get(k, k)
        if name not in names:
            raise ValueError(
                f"unknown sweep axis {k!r}; an axis is a ScenarioSpec field "
                f"({', '.join(sorted(names))}) or 'span'"
            )
        if k == "span":
            v = (check.positive("span", v, "m"),) * n_spans
        out[name] = plain(v)
    return out


def derive_seeds(seed: int, n: int) -> np.ndarray:
    """``n`` roughness seeds derived deterministically from ``seed``
    (``SeedSequence(seed).spawn(n)``, the first 32-bit word of each child's state)."""
    seed = check.param("seed", seed)
    n = check.integer("replicates", n, low=1)
    kids = np.random.SeedSequence(seed).spawn(n)
    return np.array([int(k.generate_state(1, dtype=np.uint32)[0]) for k in kids], dtype=np.int64)
