"""Straddle monorail cars and trains as rigid multi-body systems (docs/theory.md §6, §7).

Axes (docs/theory.md §1): ``z`` forward (direction of travel), ``y`` up, ``x`` lateral to the
left.  A car's own coordinates have their origin on the beam centreline, on the running
surface, midway along the car; a train's ``z`` origin is the front of its first car.

Every body has 6 DOFs at its centre of gravity, in this order: surge (+z), sway (+x),
bounce (+y), roll (about +z), pitch (about +x), yaw (about +y).  The small-rotation
displacement of a point at offset ``d`` from the centre of gravity is ``t + ω × d`` with
``ω = (pitch, yaw, roll)`` in (x, y, z) components.  A car's DOFs are its bodies' DOFs in
order (car body 0..5, front bogie 6..11, rear bogie 12..17 for the usual car); a train
stacks its cars.

Mass, suspension stiffness and damping are built in C (``csrc/vehicle.c``) by Lagrange's
equations from the kinetic energy, the spring energies and the dissipation function of the
flat description this module produces.  Tyres are not part of the suspension matrices: they
couple the vehicle to the beam and are returned as a :class:`TyreTable` of contacts.

The parts are :mod:`~monoslip.model.vehicle_parts`'s, the preset car
:mod:`~monoslip.model.vehicle_presets`'s, the car's JSON file
:mod:`~monoslip.model.vehicle_io`'s; :class:`Car` and :class:`Train` are the entry points.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import scipy.linalg

from .. import _core
from ..foundation import parameters
from ..foundation import validate as check
from . import vehicle_io, vehicle_presets
from .vehicle_parts import (
    DOF_NAMES,
    KIND_CODES,
    AirSpring,
    Body,
    Coupler,
    Tyre,
)

#: the recipe parameters' defaults (foundation/parameters.py), which the presets take too
_DEFAULT = parameters.defaults("recipe")
#: gravity [m/s^2]: the g row of the same table
_G = parameters.by_name("g").default

_TOL = 1e-6  # m; how close a tyre's contact point must be to the beam envelope


# ---- outputs --------------------------------------------------------------------------------


@dataclass(frozen=True)
class VehicleMatrices:
    """Matrices of a car or train on its kept DOFs (dense float64, SI).

    ``M`` mass [kg, kg·m²], ``K``/``C`` suspension stiffness [N/m] / damping [N·s/m] (air
    springs and couplers), ``Kt``/``Ct`` the tyres against a rigid track, ``g`` gravity force
    per unit acceleration [kg] (``-m`` on bounce), ``rows`` tyre rows (n_tyre, n_dof),
    ``spring_rows`` (n_spring, n_dof): relative displacement of each directional spring.
    """

    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    Kt: np.ndarray
    Ct: np.ndarray
    g: np.ndarray
    rows: np.ndarray
    spring_rows: np.ndarray


@dataclass(frozen=True)
class VehicleModes:
    """Undamped modes on a rigid track.

    ``frequencies`` [Hz] ascending; ``shapes`` (n_modes, n_dof), mass-normalised, row i is
    mode i; ``dof_names``; ``labels``: the DOF with the largest kinetic-energy share of each
    mode; ``energy`` (n_modes, n_dof) kinetic-energy fractions (rows sum to 1).
    """

    frequencies: np.ndarray
    shapes: np.ndarray
    dof_names: tuple[str, ...]
    labels: tuple[str, ...]
    energy: np.ndarray

    def find(self, dof: str) -> float:
        """Frequency [Hz] of the mode with the largest energy share in DOF ``dof`` (e.g.
        ``"body.bounce"``)."""
        i = self.dof_names.index(check.choice("dof", dof, self.dof_names))
        return float(self.frequencies[int(np.argmax(self.energy[:, i]))])


@dataclass(frozen=True)
class TyreTable:
    """Every tyre of a train as arrays (one entry per tyre), the stepper's contact input.

    Attributes
    ----------
    car : int array
        Index of the car.
    body : int array
        Index of the carrying body in the train.
    kind : int array
        0 running, 1 guide, 2 stabilizing.
    z_offset : float array
        Station of the tyre relative to the train's reference point (front of the first
        car) [m]; negative behind it.
    x_beam, y_beam : float array
        Contact point in the beam's section coordinates [m].
    nx, ny : float array
        Unit outward normal of the beam surface at the contact.
    k, c, preload : float array
        Stiffness [N/m], damping [N·s/m], pre-load [N].
    unilateral : bool array
        Contact lost (force 0) when the force would become tensile.
    vehicle_row : float array (n_tyre, n_dof)
        Displacement of the tyre's vehicle-side end along the normal per train DOF.
    profile : int array
        Irregularity followed: 0 running surface, 1 left face, 2 right face.

    Sign convention: deformation (compression positive)
    ``δ = n·u_beam(contact) − vehicle_row·q_v + r(z_tyre)``;
    force ``f = preload + k δ + c δ̇``;
    on the beam ``−f n`` at the contact point, on the vehicle ``+f`` along n.
    """

    car: np.ndarray
    body: np.ndarray
    kind: np.ndarray
    z_offset: np.ndarray
    x_beam: np.ndarray
    y_beam: np.ndarray
    nx: np.ndarray
    ny: np.ndarray
    k: np.ndarray
    c: np.ndarray
    preload: np.ndarray
    unilateral: np.ndarray
    vehicle_row: np.ndarray
    profile: np.ndarray

    def __len__(self) -> int:
        return int(self.kind.shape[0])


@dataclass(frozen=True)
class StaticState:
    """Static equilibrium on a rigid, smooth track under gravity.

    ``q`` DOFs [m, rad]; ``tyre_force`` [N] (compression positive); ``tyre_deflection`` [m]
    (compression positive, pre-load deflection excluded); ``spring_force`` [N] per directional
    suspension element (compression positive, i.e. ``-k n·(D_upper − D_lower)``);
    ``weight`` [N]; ``contact_lost``: tyres whose force came out tensile.
    """

    q: np.ndarray
    tyre_force: np.ndarray
    tyre_deflection: np.ndarray
    spring_force: np.ndarray
    weight: float
    contact_lost: np.ndarray


# ---- flat description -----------------------------------------------------------------------


@dataclass
class _Flat:
    body: np.ndarray
    spring: np.ndarray
    spring_bodies: np.ndarray
    tyre: np.ndarray
    tyre_body: np.ndarray
    keep: np.ndarray
    tyres: list[Tyre]
    tyre_car: np.ndarray
    tyre_z: np.ndarray  # z of the contact in train (or car) coordinates
    dof_names: list[str]

    def matrices(self) -> VehicleMatrices:
        out = _core.vehicle_matrices(
            self.body, self.spring, self.spring_bodies, self.tyre, self.tyre_body, self.keep
        )
        return VehicleMatrices(*out)


def _flatten(
    cars: Sequence[Car], origins: Sequence[float], couplers: Coupler | None, prefixed: bool = True
) -> _Flat:
    bodies, springs, pairs, tyres, tyre_rows, tyre_body, keep = [], [], [], [], [], [], []
    tyre_car, tyre_z, names = [], [], []
    first_body = []
    for ci, (car, z0) in enumerate(zip(cars, origins)):
        b0 = len(bodies)
        first_body.append(b0)
        for b in car.bodies:
            x, y, z = b.cg
            ixy, iyz, ixz = b.products
            # a zero moment belongs to a rotation the car does not keep (Car checks it): the
            # C core wants a positive definite tensor, and a placeholder 1 kg m^2 on that
            # axis (no products there) reaches no kept DOF, since M is block-diagonal at G
            inertia = [b.pitch_inertia, b.yaw_inertia, b.roll_inertia]
            bodies.append(
                [b.mass, x, y, z + z0] + [j if j > 0.0 else 1.0 for j in inertia] + [ixy, iyz, ixz]
            )
            prefix = f"car{ci}." if prefixed else ""
            names.extend(f"{prefix}{b.name}.{d}" for d in DOF_NAMES)
        keep.extend(car.keep)
        for s in car.air_springs:
            x, y, z = s.position
            for n, k, c in s.elements():
                springs.append([x, y, z + z0, *n, k, c])
                pairs.append([b0 + s.upper, b0 + s.lower])
        for t in car.tyres:
            x, y, z = t.position
            tyre_rows.append([x, y, z + z0, *t.normal, t.k, t.c, t.preload])
            tyre_body.append(b0 + t.body)
            tyres.append(t)
            tyre_car.append(ci)
            tyre_z.append(z + z0)
    if couplers is not None:
        for ci in range(len(cars) - 1):
            a, b = cars[ci], cars[ci + 1]
            z_rear_a = origins[ci] - 0.5 * a.length
            z_front_b = origins[ci + 1] + 0.5 * b.length
            zc = 0.5 * (z_rear_a + z_front_b)
            for n, k, c in couplers.elements():
                springs.append([0.0, couplers.height, zc, *n, k, c])
                pairs.append([first_body[ci], first_body[ci + 1]])
    return _Flat(
        body=np.array(bodies, dtype=np.float64).reshape(-1, _core.BODY_NPROP),
        spring=np.array(springs, dtype=np.float64).reshape(-1, _core.SPRING_NPROP),
        spring_bodies=np.array(pairs, dtype=np.int64).reshape(-1, 2),
        tyre=np.array(tyre_rows, dtype=np.float64).reshape(-1, _core.TYRE_NPROP),
        tyre_body=np.array(tyre_body, dtype=np.int64),
        keep=np.array(keep, dtype=np.int64),
        tyres=tyres,
        tyre_car=np.array(tyre_car, dtype=np.int64),
        tyre_z=np.array(tyre_z, dtype=np.float64),
        dof_names=names,
    )


def _modes(mat: VehicleMatrices, names: Sequence[str]) -> VehicleModes:
    lam, phi = scipy.linalg.eigh(mat.K + mat.Kt, mat.M)
    f = np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * np.pi)
    shapes = phi.T.copy()
    energy = shapes * (shapes @ mat.M)  # phi_i (M phi)_i, rows sum to phi^T M phi = 1
    energy = np.abs(energy) / np.abs(energy).sum(axis=1, keepdims=True)
    labels = tuple(names[int(i)] for i in np.argmax(energy, axis=1))
    return VehicleModes(f, shapes, tuple(names), labels, energy)


def _static(mat: VehicleMatrices, flat: _Flat, g: float) -> StaticState:
    g = check.real("g", g, "m/s^2")
    k = flat.tyre[:, 6]
    pre = flat.tyre[:, 8]
    A = mat.K + mat.Kt
    F = g * mat.g + mat.rows.T @ pre
    # A is singular when some motion is unrestrained on a rigid track (surge without
    # longitudinal tyre stiffness); gravity and symmetric pre-loads do no work on it, so the
    # minimum-norm solution is the equilibrium.  Check that the load is orthogonal to it.
    lam, vec = scipy.linalg.eigh(A, mat.M)
    null = vec[:, lam < 1e-9 * max(lam.max(), 1.0)]
    if null.size and np.abs(null.T @ F).max() > 1e-9 * max(np.abs(F).max(), 1.0):
        raise ValueError("the vehicle is a mechanism on a rigid track and the load moves it")
    q = scipy.linalg.lstsq(A, F, cond=1e-12)[0]
    defl = -(mat.rows @ q)
    force = pre + k * defl
    spring_force = -flat.spring[:, 6] * (mat.spring_rows @ q)
    weight = g * float(flat.body[:, 0].sum())
    return StaticState(q, force, defl, spring_force, weight, force < 0.0)


# ---- car ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Car:
    """A car: rigid bodies, air springs and tyres (docs/theory.md §6).

    Parameters
    ----------
    bodies : sequence of Body
        Body 0 is the car body (couplers attach to it; floor points are on it); the others
        are bogies (any number, >= 0: a single body may stand on its tyres).
    air_springs : sequence of AirSpring
        Suspension between the car body and the bogies.
    tyres : sequence of Tyre
        Every tyre, attached to any body (a bogie, or the car body itself).
    length : float or None
        Length of the car over couplers [m], > 0; None: twice the largest |z| of a body
        centre, air spring or tyre, at least 1 m.
    envelope_half_width : float
        Half-width of the beam envelope the tyres run on [m].
    envelope_depth : float
        Depth of the beam's side faces below the running surface [m].
    keep : tuple of bool or None
        DOFs kept (6 per body, in body order); None keeps every translation and every
        rotation with a positive moment of inertia.  A kept rotation needs one.  See
        :meth:`without`.
    name : str
        Label.
    provenance : dict
        Source of each preset value: parameter path -> (value, unit, provenance).
    """

    bodies: tuple[Body, ...]
    air_springs: tuple[AirSpring, ...]
    tyres: tuple[Tyre, ...]
    length: float | None = None
    envelope_half_width: float = 0.425
    envelope_depth: float = 1.6
    keep: tuple[bool, ...] | None = None
    name: str = "car"
    provenance: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "bodies", tuple(self.bodies))
        object.__setattr__(self, "air_springs", tuple(self.air_springs))
        object.__setattr__(self, "tyres", tuple(self.tyres))
        if len(self.bodies) < 1:
            raise ValueError("Car.bodies must hold at least the car body")
        for i, b in enumerate(self.bodies):
            check.instance(f"Car.bodies[{i}]", b, Body, "a Body")
        check.instance("Car.name", self.name, str, "a str")
        if self.length is None:
            z = [b.cg[2] for b in self.bodies] + [
                t.position[2] for t in self.tyres if isinstance(t, Tyre)
            ]
            z += [s.position[2] for s in self.air_springs if isinstance(s, AirSpring)]
            object.__setattr__(self, "length", max(2.0 * max(abs(v) for v in z), 1.0))
        object.__setattr__(self, "length", check.positive("Car.length", self.length, "m"))
        hw = check.positive("Car.envelope_half_width", self.envelope_half_width, "m")
        depth = check.positive("Car.envelope_depth", self.envelope_depth, "m")
        object.__setattr__(self, "envelope_half_width", hw)
        object.__setattr__(self, "envelope_depth", depth)
        nb = len(self.bodies)
        _check_size("Car", 6 * nb, len(self.tyres), "bodies x 6 DOFs")
        for i, s in enumerate(self.air_springs):
            check.instance(f"Car.air_springs[{i}]", s, AirSpring, "an AirSpring")
            if not (0 <= s.upper < nb and 0 <= s.lower < nb and s.upper != s.lower):
                raise ValueError(
                    f"Car.air_springs[{i}]: upper/lower must be distinct body indices in [0, {nb})"
                )
        for i, t in enumerate(self.tyres):
            check.instance(f"Car.tyres[{i}]", t, Tyre, "a Tyre")
            check.integer(f"Car.tyres[{i}].body (a body index)", t.body, low=0, high=nb - 1)
            self._check_envelope(i, t)
        if self.keep is None:
            object.__setattr__(
                self,
                "keep",
                tuple(b.rotation_inertia(d) > 0.0 for b in self.bodies for d in DOF_NAMES),
            )
        else:
            keep = tuple(bool(k) for k in self.keep)
            if len(keep) != 6 * nb:
                raise ValueError(
                    f"Car.keep must have 6 entries per body ({6 * nb}), got {len(keep)}"
                )
            if not any(keep):
                raise ValueError("Car.keep removes every DOF")
            object.__setattr__(self, "keep", keep)
        for b, flags in zip(self.bodies, np.reshape(self.keep, (nb, 6))):
            for d, kept in zip(DOF_NAMES, flags):
                if kept and b.rotation_inertia(d) <= 0.0:
                    raise ValueError(
                        f"Body {b.name!r}: {d}_inertia [kg m^2] must be > 0 while its {d} is "
                        f"kept (give it, or do not keep the DOF: keep=None keeps only the "
                        f"rotations that have a moment of inertia)"
                    )

    def _check_envelope(self, i: int, t: Tyre) -> None:
        x, y, _ = t.position
        hw, depth = self.envelope_half_width, self.envelope_depth
        where = f"Car.tyres[{i}].position {t.position} m"
        if t.kind == "running":
            if abs(y) > _TOL or abs(x) > hw:
                raise ValueError(
                    f"{where}: a running tyre must touch the running surface (y = 0 m, "
                    f"|x| <= {hw} m): it does not touch the beam envelope"
                )
        elif abs(abs(x) - hw) > _TOL or not (-depth <= y < 0.0):
            raise ValueError(
                f"{where}: a {t.kind} tyre must touch a side face (|x| = {hw} m, "
                f"-{depth} m <= y < 0 m): it does not touch the beam envelope"
            )

    # -- DOFs and matrices --

    @property
    def n_dof(self) -> int:
        """Number of kept DOFs."""
        return int(sum(self.keep))

    @property
    def total_mass(self) -> float:
        """Sum of body masses [kg]."""
        return float(sum(b.mass for b in self.bodies))

    def dof_names(self) -> list[str]:
        """Names of the kept DOFs, ``"<body>.<dof>"``."""
        names = [f"{b.name}.{d}" for b in self.bodies for d in DOF_NAMES]
        return [n for n, k in zip(names, self.keep) if k]

    def without(self, *dofs: str) -> Car:
        """A copy of the car with DOFs removed (held at zero).

        Parameters
        ----------
        *dofs : str
            A DOF kind from ``DOF_NAMES`` removes it on every body (``"surge"`` gives the
            15-DOF model of Lee, Kim & Kawatani 2005); a full name ``"<body>.<dof>"`` such
            as ``"bogie_front.yaw"`` removes one DOF.

        Returns
        -------
        Car
            The copy; ``dof_names()`` lists what is kept.

        Raises
        ------
        ValueError
            A name is neither a DOF kind nor one of the car's DOF names.
        """
        names = [f"{b.name}.{d}" for b in self.bodies for d in DOF_NAMES]
        keep = list(self.keep)
        for d in dofs:
            if d in DOF_NAMES:
                hit = [i for i, n in enumerate(names) if n.endswith("." + d)]
            elif d in names:
                hit = [names.index(d)]
            else:
                raise ValueError(f"dofs: {d!r} is neither one of {DOF_NAMES} nor a DOF name")
            for i in hit:
                keep[i] = False
        return replace(self, keep=tuple(keep))

    def _flat(self) -> _Flat:
        return _flatten([self], [0.0], None, prefixed=False)

    def matrices(self) -> VehicleMatrices:
        """All matrices of the car alone (see :class:`VehicleMatrices`)."""
        return self._flat().matrices()

    def mass_matrix(self) -> np.ndarray:
        """Mass matrix (n_dof, n_dof) [kg, kg·m²]."""
        return self.matrices().M

    def stiffness_matrix(self) -> np.ndarray:
        """Suspension stiffness (n_dof, n_dof) [N/m, N·m/rad], tyres excluded."""
        return self.matrices().K

    def damping_matrix(self) -> np.ndarray:
        """Suspension damping (n_dof, n_dof) [N·s/m], tyres excluded."""
        return self.matrices().C

    def modes(self) -> VehicleModes:
        """Undamped modes of the car on a rigid track (tyres as springs to ground)."""
        return _modes(self.matrices(), self.dof_names())

    def natural_frequencies(self) -> np.ndarray:
        """Undamped natural frequencies on a rigid track [Hz], ascending."""
        return self.modes().frequencies

    def static(self, g: float = _G) -> StaticState:
        """Static equilibrium of the car alone on a rigid, smooth track under gravity.

        Parameters
        ----------
        g : float
            Gravitational acceleration [m/s²] acting along -y (default 9.81).

        Returns
        -------
        StaticState
            DOFs [m, rad], tyre forces [N] and deflections [m], suspension forces [N].

        Raises
        ------
        ValueError
            ``g`` is not finite, or the car is a mechanism on a rigid track that the load
            moves.
        """
        flat = self._flat()
        return _static(flat.matrices(), flat, g)

    # -- files --

    def save(self, path) -> Path:
        """Write the car (bodies, air springs, tyres, every field) as JSON, read back by
        :meth:`load` to the same car.

        Parameters
        ----------
        path : str or os.PathLike
            File to write (suffix kept as given, e.g. ``car.json``).

        Returns
        -------
        pathlib.Path
        """
        return vehicle_io.save(self, path)

    @classmethod
    def load(cls, path) -> Car:
        """A car written by :meth:`save` (or written by hand in the same form: ``{"type":
        "Car", "bodies": [{"type": "Body", "name": ..., "mass": ..., ...}], ...}``).

        Parameters
        ----------
        path : str or os.PathLike
            The JSON file.

        Returns
        -------
        Car

        Raises
        ------
        ValueError
            The file does not exist or does not describe a Car.
        """
        return vehicle_io.load(path, cls)

    # -- presets --

    @classmethod
    def hitachi_large(cls, load: str = _DEFAULT["load"]) -> Car:
        """Hitachi large-type straddle monorail car (Chongqing lines 2 and 3), docs/theory.md §6.3.

        Parameters
        ----------
        load : {"AW0", "AW2", "AW3"}
            Tare (18.0 t body), 230 passengers of 60 kg (31.8 t body), or crush load with
            1.5 times the AW2 passengers (9 instead of 6 standing per m²; 38.7 t body).

        Every value and its provenance is in the returned car's ``provenance``.
        """
        return cls(**vehicle_presets.hitachi_large(load))


def _check_size(what: str, n_dof: int, n_tyres: int, dof_words: str) -> None:
    """Refuse a vehicle larger than the stepper accepts (``_core.STEP_MAX_VEHICLE_DOF``
    DOFs, ``_core.STEP_MAX_TYRES`` tyres) before any of its matrices is allocated."""
    if n_dof > _core.STEP_MAX_VEHICLE_DOF or n_tyres > _core.STEP_MAX_TYRES:
        raise ValueError(
            f"{what}: {n_dof} DOFs ({dof_words}) and {n_tyres} tyres; the stepper takes at "
            f"most {_core.STEP_MAX_VEHICLE_DOF} vehicle DOFs and {_core.STEP_MAX_TYRES} tyres"
        )


# ---- train ----------------------------------------------------------------------------------


class Train:
    """Cars in a row at a fixed pitch, optionally coupled.

    Parameters
    ----------
    cars : Car or sequence of Car
        Front to rear (one Car: a one-car train).
    pitch : float or sequence of float or None
        Distance between consecutive car centres [m]; a sequence gives one per gap; None uses
        the mean of the two cars' lengths.
    couplers : Coupler or None
        Spring–dashpot between consecutive car bodies; None: uncoupled cars.
    """

    def __init__(
        self,
        cars: Sequence[Car],
        pitch: float | Sequence[float] | None = None,
        couplers: Coupler | None = None,
    ) -> None:
        if isinstance(cars, Car):  # one car: Train(car) is Train([car])
            cars = [cars]
        if not isinstance(cars, (list, tuple)):
            raise TypeError(f"cars must be a Car or a sequence of Car, not {type(cars).__name__}")
        cars = tuple(cars)
        if not cars:
            raise ValueError("cars must hold at least one Car")
        for i, c in enumerate(cars):
            check.instance(f"cars[{i}]", c, Car, "a Car")
        # before the dense (n_dof, n_dof) matrices are built: 300 cars took a minute and
        # 3.6 GB to reach the stepper's own refusal
        _check_size(
            f"Train of {len(cars)} cars",
            sum(c.n_dof for c in cars),
            sum(len(c.tyres) for c in cars),
            "kept DOFs",
        )
        n_gap = len(cars) - 1
        if pitch is None:
            gaps = [0.5 * (cars[i].length + cars[i + 1].length) for i in range(n_gap)]
        elif np.ndim(pitch) == 0:
            gaps = [check.positive("pitch", pitch, "m")] * n_gap
        else:
            gaps = [
                check.positive(f"pitch[{i}]", p, "m")
                for i, p in enumerate(check.vector("pitch", pitch, n_gap, "m"))
            ]
        check.instance("couplers", couplers, Coupler, "a Coupler", optional=True)
        origins = [-0.5 * cars[0].length]
        for gp in gaps:
            origins.append(origins[-1] - gp)
        self.cars = cars
        self.pitch = tuple(gaps)
        self.couplers = couplers
        self.car_origins = np.array(origins)  # z of each car's centre [m]
        self._flat_cache = _flatten(cars, origins, couplers)
        self._mat_cache = self._flat_cache.matrices()

    @classmethod
    def hitachi_large(
        cls,
        cars: int = _DEFAULT["cars"],
        load: str = _DEFAULT["load"],
        couplers: Coupler | None = None,
    ) -> Train:
        """A train of identical Hitachi large-type cars at the 15.0 m pitch (docs/theory.md §6.3).

        Parameters
        ----------
        cars : int
            Number of cars, >= 1 (default 4).
        load : {"AW0", "AW2", "AW3"}
            Passenger load of every car, see :meth:`Car.hitachi_large`.
        couplers : Coupler or None
            Spring–dashpot between consecutive car bodies; None (default): uncoupled.

        Returns
        -------
        Train

        Raises
        ------
        TypeError
            ``cars`` is not an integer.
        ValueError
            ``cars`` is not in [1, 100] or ``load`` is not one of the three.
        """
        car = Car.hitachi_large(load)
        return cls.repeated(car, cars, pitch=car.length, couplers=couplers)

    @classmethod
    def repeated(
        cls,
        car: Car,
        cars: int,
        pitch: float | Sequence[float] | None = None,
        couplers: Coupler | None = None,
    ) -> Train:
        """``cars`` copies of one car, the count checked before the list is made.

        Parameters
        ----------
        car : Car
            The car repeated.
        cars : int
            Number of cars, in [1, 100] (the ``cars`` run parameter).
        pitch, couplers
            As for :class:`Train`.

        Returns
        -------
        Train (a TypeError if ``cars`` is not an integer, a ValueError outside [1, 100])
        """
        # checked first: [car] * 1e9 is an 8 GB list before any Train check could run
        n = int(check.param("cars", cars))
        check.instance("car", car, Car, "a Car")
        return cls([car] * n, pitch=pitch, couplers=couplers)

    # -- the stepper's contract --

    @property
    def n_dof(self) -> int:
        """Number of (kept) DOFs of the train."""
        return int(self._mat_cache.M.shape[0])

    @property
    def total_mass(self) -> float:
        """Sum of all body masses [kg]."""
        return float(sum(c.total_mass for c in self.cars))

    def dof_names(self) -> list[str]:
        """Names of the kept DOFs, ``"car<i>.<body>.<dof>"``."""
        f = self._flat_cache
        return [n for n, k in zip(f.dof_names, f.keep) if k]

    def _rigid_surge_transform(self) -> np.ndarray | None:
        """Coordinates p with q = T p in which each rigid surge of bodies tied together by
        longitudinal springs (couplers, longitudinal air springs) is one coordinate.

        Such a translation stretches no spring and no tyre (tyre normals have no z part),
        so it is a zero-stiffness, unloaded motion: a static start on q alone is singular.
        In p the group's first surge is the common translation (a zero column of the
        stiffness, held at rest by the static start like an unsprung surge) and the other
        surges are measured relative to it.  None when no two surges are tied (T = I).
        """
        f = self._flat_cache
        n_body = f.body.shape[0]
        parent = list(range(n_body))

        def root(i):
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        tied = (f.spring[:, 5] != 0.0) & (f.spring[:, 6] != 0.0)
        for a, b in f.spring_bodies[tied]:
            parent[root(int(a))] = root(int(b))
        kept = np.cumsum(f.keep) - 1  # kept index of each full DOF
        groups: dict[int, list[int]] = {}
        for b in range(n_body):
            dof = 6 * b  # surge
            if f.keep[dof]:
                groups.setdefault(root(b), []).append(int(kept[dof]))
        T = np.eye(self.n_dof)
        for g in groups.values():
            for j in g[1:]:
                T[j, g[0]] = 1.0
        return None if all(len(g) < 2 for g in groups.values()) else T

    def _coupler_rows(self) -> np.ndarray:
        """Elongation rows (n_gap, n_dof) of the couplers' longitudinal elements: the front
        car's coupling point minus the rear car's along z [m] (tension positive)."""
        if self.couplers is None:
            return np.zeros((0, self.n_dof))
        n_gap = len(self.cars) - 1
        first = self._mat_cache.spring_rows.shape[0] - 3 * n_gap  # couplers come last
        return self._mat_cache.spring_rows[first::3].copy()

    def matrices(self) -> VehicleMatrices:
        """All matrices (see :class:`VehicleMatrices`); copies."""
        m = self._mat_cache
        parts = (m.M, m.K, m.C, m.Kt, m.Ct, m.g, m.rows, m.spring_rows)
        return VehicleMatrices(*(np.array(a) for a in parts))

    def mass_matrix(self) -> np.ndarray:
        """Mass matrix (n_dof, n_dof) [kg, kg·m²]."""
        return self._mat_cache.M.copy()

    def stiffness_matrix(self) -> np.ndarray:
        """Suspension stiffness (air springs, couplers; tyres excluded), (n_dof, n_dof)."""
        return self._mat_cache.K.copy()

    def damping_matrix(self) -> np.ndarray:
        """Suspension damping [N·s/m] (air springs, couplers; tyres excluded)."""
        return self._mat_cache.C.copy()

    def gravity_force(self, g: float = _G) -> np.ndarray:
        """Generalised gravity force on the train's DOFs.

        Parameters
        ----------
        g : float
            Gravitational acceleration [m/s²] acting along -y (default 9.81).

        Returns
        -------
        ndarray
            (n_dof,) forces [N] and moments [N·m] conjugate to the DOFs.

        Raises
        ------
        ValueError
            ``g`` is not finite.
        """
        return check.real("g", g, "m/s^2") * self._mat_cache.g

    def tyres(
        self,
        y_top: float = 0.0,
        half_width: float | None = None,
        x_ref: float = 0.0,
        y_ref: float = 0.0,
        x_centre: float | None = None,
    ) -> TyreTable:
        """Every tyre as a contact with the beam.

        Parameters
        ----------
        y_top : float
            y of the beam's running surface in section coordinates [m].
        half_width : float or None
            Half-width of the beam envelope [m]; must match each car's
            ``envelope_half_width`` (the side tyres must touch the faces).  None: the cars'.
        x_ref, y_ref : float
            Reference (twist) axis of the section [m]; the beam centreline is at
            ``x_centre`` (default ``x_ref``).
        x_centre : float or None
            x of the beam centreline in section coordinates [m].
        """
        y_top = check.real("y_top", y_top, "m")
        x_ref = check.real("x_ref", x_ref, "m")
        check.real("y_ref", y_ref, "m")
        xc = x_ref if x_centre is None else check.real("x_centre", x_centre, "m")
        if half_width is not None:
            hw = check.positive("half_width", half_width, "m")
            for i, c in enumerate(self.cars):
                if abs(c.envelope_half_width - hw) > _TOL:
                    raise ValueError(
                        f"half_width = {hw} m: car {i}'s side tyres touch an envelope of "
                        f"half-width {c.envelope_half_width} m, so they would not touch the beam"
                    )
        f = self._flat_cache
        t = f.tyres
        n = len(t)
        pos = np.array([x.position for x in t]).reshape(n, 3)
        nrm = np.array([x.normal for x in t]).reshape(n, 3)
        return TyreTable(
            car=f.tyre_car.copy(),
            body=f.tyre_body.copy(),
            kind=np.array([KIND_CODES[x.kind] for x in t], dtype=np.int64),
            z_offset=f.tyre_z.copy(),
            x_beam=xc + pos[:, 0],
            y_beam=y_top + pos[:, 1],
            nx=nrm[:, 0].copy(),
            ny=nrm[:, 1].copy(),
            k=np.array([x.k for x in t], dtype=np.float64),
            c=np.array([x.c for x in t], dtype=np.float64),
            preload=np.array([x.preload for x in t], dtype=np.float64),
            unilateral=np.array([bool(x.unilateral) for x in t], dtype=bool),
            vehicle_row=self._mat_cache.rows.copy(),
            profile=np.array([x.profile for x in t], dtype=np.int64),
        )

    # -- analyses on a rigid track --

    def modes(self) -> VehicleModes:
        """Undamped modes of the whole train on a rigid track."""
        return _modes(self._mat_cache, self.dof_names())

    def static(self, g: float = _G) -> StaticState:
        """Static equilibrium on a rigid, smooth track under gravity: tyre and air-spring
        pre-deflections with the side-tyre pre-loads.

        Parameters
        ----------
        g : float
            Gravitational acceleration [m/s²] acting along -y (default 9.81).

        Returns
        -------
        StaticState
            DOFs [m, rad], tyre forces [N] and deflections [m], suspension forces [N].

        Raises
        ------
        ValueError
            ``g`` is not finite, or the train is a mechanism on a rigid track that the load
            moves.
        """
        return _static(self._mat_cache, self._flat_cache, g)

    def __repr__(self) -> str:
        return f"Train({len(self.cars)} cars, n_dof={self.n_dof}, mass={self.total_mass:.0f} kg)"
