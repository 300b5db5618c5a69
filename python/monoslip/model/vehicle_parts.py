"""The parts a straddle monorail car is built of: rigid bodies, air springs, tyres and the
couplers between cars (docs/theory.md §6).  Axes and DOF order as in
:mod:`monoslip.model.vehicle`, which assembles them into cars and trains."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..foundation import validate as check

DOF_NAMES = ("surge", "sway", "bounce", "roll", "pitch", "yaw")
KIND_CODES = {"running": 0, "guide": 1, "stabilizing": 2}
KIND_NAMES = {v: k for k, v in KIND_CODES.items()}


def _body_index(name: str, value, unit: str) -> int:
    """An index into ``Car.bodies`` (range against the car is checked by :class:`Car`)."""
    return check.integer(name, value, low=0)


def _spring_dashpots(obj) -> None:
    """The three stiffnesses [N/m] and dampings [N s/m] of an AirSpring or a Coupler, >= 0."""
    axes = ("vertical", "lateral", "longitudinal")
    check.fields(obj, [f"k_{a}" for a in axes], "N/m", check.nonnegative)
    check.fields(obj, [f"c_{a}" for a in axes], "N s/m", check.nonnegative)


# ---- building blocks ------------------------------------------------------------------------


@dataclass(frozen=True)
class Body:
    """A rigid body of the vehicle.

    Parameters
    ----------
    name : str
        Label used in DOF names (``"body"``, ``"bogie_front"``, ...).
    mass : float
        Mass [kg], > 0.
    cg : tuple of 3 floats
        Centre of gravity (x, y, z) [m] in car coordinates (y above the running surface).
    roll_inertia, pitch_inertia, yaw_inertia : float
        Moments of inertia about the centre of gravity [kg·m²] about z, x and y, >= 0
        (default 0).  Only the rotations kept need one: a rotation with zero inertia is
        left out of the car's DOFs by default (see :class:`Car` ``keep``).
    products : tuple of 3 floats
        Off-diagonal entries (xy, yz, xz) of the inertia tensor [kg·m²] (tensor entries, i.e.
        minus the products of inertia); default 0.  The tensor on the axes with a positive
        moment must be positive definite; an axis with zero moment has no products.
    """

    name: str
    mass: float
    cg: tuple[float, float, float]
    roll_inertia: float = 0.0
    pitch_inertia: float = 0.0
    yaw_inertia: float = 0.0
    products: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        check.instance("Body.name", self.name, str, "a str")
        p = f"Body {self.name!r}"
        object.__setattr__(self, "mass", check.positive(f"{p}.mass", self.mass, "kg"))
        object.__setattr__(self, "cg", check.vector(f"{p}.cg", self.cg, 3, "m"))
        check.fields(
            self,
            ("roll_inertia", "pitch_inertia", "yaw_inertia"),
            "kg m^2",
            check.nonnegative,
            prefix=p,
        )
        object.__setattr__(
            self, "products", check.vector(f"{p}.products", self.products, 3, "kg m^2")
        )
        J = self.inertia_tensor()
        on = np.diag(J) > 0.0
        if np.any(J[~on, :] != 0.0) or (
            np.any(on) and np.linalg.eigvalsh(J[np.ix_(on, on)]).min() <= 0.0
        ):
            raise ValueError(
                f"{p}: inertia tensor (roll_inertia, pitch_inertia, yaw_inertia, products) "
                "must be positive definite on the axes with a positive moment, with no "
                "products on an axis of zero moment (kg m^2)"
            )

    def rotation_inertia(self, dof: str) -> float:
        """Inertia of one of the body's DOFs.

        Parameters
        ----------
        dof : str
            A DOF kind of ``DOF_NAMES`` ('surge' ... 'yaw').

        Returns
        -------
        float
            The moment of inertia [kg·m²] of a rotation; the mass [kg] of a translation.
        """
        return {
            "roll": self.roll_inertia,
            "pitch": self.pitch_inertia,
            "yaw": self.yaw_inertia,
        }.get(dof, self.mass)

    def inertia_tensor(self) -> np.ndarray:
        """Inertia tensor about the centre of gravity in (x, y, z) [kg·m²]."""
        ixy, iyz, ixz = self.products
        return np.array(
            [
                [self.pitch_inertia, ixy, ixz],
                [ixy, self.yaw_inertia, iyz],
                [ixz, iyz, self.roll_inertia],
            ]
        )


@dataclass(frozen=True)
class AirSpring:
    """Secondary suspension: spring–dashpots in three directions at one point.

    Parameters
    ----------
    lower : int
        Index of the body below (a bogie) in ``Car.bodies``.
    position : tuple of 3 floats
        Point (x, y, z) [m] in car coordinates where both bodies' displacements are taken.
    k_vertical, k_lateral, k_longitudinal : float
        Stiffness [N/m] along y, x and z, >= 0 (lateral and longitudinal default 0).
    c_vertical, c_lateral, c_longitudinal : float
        Damping [N·s/m] along y, x and z, >= 0 (lateral and longitudinal default 0).
    upper : int
        Index of the body above (default 0, the car body).
    """

    lower: int
    position: tuple[float, float, float]
    k_vertical: float
    c_vertical: float
    k_lateral: float = 0.0
    c_lateral: float = 0.0
    k_longitudinal: float = 0.0
    c_longitudinal: float = 0.0
    upper: int = 0

    def __post_init__(self) -> None:
        check.fields(self, ("lower", "upper"), "-", _body_index)
        object.__setattr__(
            self, "position", check.vector("AirSpring.position", self.position, 3, "m")
        )
        _spring_dashpots(self)

    def elements(self) -> list[tuple[tuple[float, ...], float, float]]:
        """(direction, k, c) of the three directional spring–dashpots."""
        return [
            ((0.0, 1.0, 0.0), self.k_vertical, self.c_vertical),
            ((1.0, 0.0, 0.0), self.k_lateral, self.c_lateral),
            ((0.0, 0.0, 1.0), self.k_longitudinal, self.c_longitudinal),
        ]


@dataclass(frozen=True)
class Tyre:
    """A pneumatic tyre: massless linear spring–dashpot along the beam surface normal.

    Parameters
    ----------
    body : int
        Index of the body (a bogie) carrying the tyre in ``Car.bodies``.
    kind : {"running", "guide", "stabilizing"}
        Running tyres roll on the beam top (normal (0, 1)); guide tyres on the upper side
        faces, stabilizing tyres on the lower side faces (normal (±1, 0): +1 on the left
        face x > 0, −1 on the right face).
    position : tuple of 3 floats
        Contact point (x, y, z) [m] in car coordinates: y = 0 on the running surface,
        |x| = half-width of the beam envelope on a side face.
    k : float
        Radial stiffness [N/m], >= 0.
    c : float
        Radial damping [N·s/m], >= 0.
    preload : float
        Force in the static, undeformed position [N], >= 0 (guide and stabilizing tyres are
        pressed against the beam; running tyres carry their load by deflection, preload 0).
    unilateral : bool or None
        Contact is lost (force 0) when the force would become tensile.  Default: True for
        guide and stabilizing tyres, False for running tyres (a running-tyre lift-off is still
        flagged).
    """

    body: int
    kind: str
    position: tuple[float, float, float]
    k: float
    c: float
    preload: float = 0.0
    unilateral: bool | None = None

    def __post_init__(self) -> None:
        check.choice("Tyre.kind", self.kind, KIND_CODES)
        check.fields(self, ("body",), "-", _body_index)
        object.__setattr__(self, "position", check.vector("Tyre.position", self.position, 3, "m"))
        check.fields(self, ("k",), "N/m", check.nonnegative)
        check.fields(self, ("c",), "N s/m", check.nonnegative)
        check.fields(self, ("preload",), "N", check.nonnegative)
        if self.unilateral is None:
            object.__setattr__(self, "unilateral", self.kind != "running")
        object.__setattr__(self, "unilateral", check.boolean("Tyre.unilateral", self.unilateral))

    @property
    def normal(self) -> tuple[float, float, float]:
        """Unit outward normal of the beam surface at the contact (x, y, z)."""
        if self.kind == "running":
            return (0.0, 1.0, 0.0)
        return (math.copysign(1.0, self.position[0]), 0.0, 0.0)

    @property
    def profile(self) -> int:
        """Irregularity followed: 0 running surface, 1 left face, 2 right face."""
        if self.kind == "running":
            return 0
        return 1 if self.position[0] > 0 else 2


@dataclass(frozen=True)
class Coupler:
    """Spring–dashpot between the bodies of consecutive cars.

    Parameters
    ----------
    k_longitudinal, k_lateral, k_vertical : float
        Stiffness [N/m] along z, x, y, >= 0.
    c_longitudinal, c_lateral, c_vertical : float
        Damping [N·s/m] along z, x, y, >= 0.
    height : float
        Height of the coupling point above the running surface [m].
    """

    k_longitudinal: float = 5.0e6
    c_longitudinal: float = 5.0e4
    k_lateral: float = 1.0e5
    c_lateral: float = 1.0e4
    k_vertical: float = 1.0e5
    c_vertical: float = 1.0e4
    height: float = 1.0

    def __post_init__(self) -> None:
        _spring_dashpots(self)
        object.__setattr__(self, "height", check.real("Coupler.height", self.height, "m"))

    def elements(self) -> list[tuple[tuple[float, ...], float, float]]:
        """(direction, k, c) of the three directional spring–dashpots.

        Returns
        -------
        list of (tuple of float, float, float)
            Unit direction (x, y, z), stiffness k [N/m] and damping c [N·s/m]: longitudinal
            (along z), lateral (x) and vertical (y), in that order.
        """
        return [
            ((0.0, 0.0, 1.0), self.k_longitudinal, self.c_longitudinal),
            ((1.0, 0.0, 0.0), self.k_lateral, self.c_lateral),
            ((0.0, 1.0, 0.0), self.k_vertical, self.c_vertical),
        ]
