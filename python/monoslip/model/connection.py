"""The shear connection between slab and girder: its stiffness and the stud layout behind it.

A :class:`Connection` is the fact the beam is assembled from: the connection stiffness per
unit length [N/m^2] and the number of stud lines (one smeared line, or the section's lines
over the webs).  :class:`Studs` is an optional layout of headed studs behind that stiffness
(docs/theory.md section 15.1), which the fatigue check needs for the force per stud.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass

import numpy as np

from ..foundation import parameters
from ..foundation import validate as check
from .section import CompositeSection

#: slip modulus of one headed stud when none is given [N/m]: EN 1994-1-1 Annex A.3(4),
#: k_sc = 100 kN/mm "in the absence of tests" (stated for a 19 mm stud in a solid slab)
DEFAULT_STUD_STIFFNESS = 1.0e8


@dataclass(frozen=True)
class Studs:
    """A layout of headed shear studs: rows at a constant spacing along the beam, ``per_row``
    studs in each row of each stud line.

    Parameters
    ----------
    diameter : float
        Shank diameter d [m], in [0.010, 0.030] (EN 1994-2 covers 16-25 mm studs).
    spacing : float
        Distance between rows along the beam [m], > 0.
    per_row : int
        Studs per row in each stud line [-], 1..10.
    lines : int
        Stud lines [-]: 1 (one line, the smeared model) or 2 (one over each web).
    stud_stiffness : float
        Slip modulus of one stud k_sc [N/m], > 0 (default ``DEFAULT_STUD_STIFFNESS``,
        100 kN/mm of EN 1994-1-1 Annex A.3(4)).
    fu : float
        Ultimate tensile strength of the stud steel [Pa], in [300e6, 600e6] (EN 1994-1-1
        6.6.3.1 takes fu <= 500 N/mm^2 in the resistance).
    """

    diameter: float
    spacing: float
    per_row: int = 2
    lines: int = parameters.by_name("connection_lines").default
    stud_stiffness: float = DEFAULT_STUD_STIFFNESS
    fu: float = 450e6

    def __post_init__(self):
        check.fields(
            self, ("diameter",), "m", lambda n, v, u: check.real(n, v, u, low=0.010, high=0.030)
        )
        check.fields(self, ("spacing",), "m", check.positive)
        object.__setattr__(
            self, "per_row", check.integer("Studs.per_row", self.per_row, low=1, high=10)
        )
        object.__setattr__(
            self, "lines", check.param("connection_lines", self.lines, "Studs.lines")
        )
        check.fields(self, ("stud_stiffness",), "N/m", check.positive)
        check.fields(
            self, ("fu",), "Pa", lambda n, v, u: check.real(n, v, u, low=300e6, high=600e6)
        )

    @property
    def area(self) -> float:
        """Shank area pi d^2 / 4 [m^2]."""
        return float(np.pi * self.diameter**2 / 4.0)

    @property
    def per_metre(self) -> float:
        """Studs per metre of beam in one stud line [1/m]: per_row / spacing."""
        return self.per_row / self.spacing

    @property
    def stiffness(self) -> float:
        """Connection stiffness per unit length, all lines [N/m^2]:
        lines * per_row * k_sc / spacing."""
        return self.lines * self.per_row * self.stud_stiffness / self.spacing

    @property
    def resistance(self) -> float:
        """Characteristic shear resistance of one stud by its shank [N]:
        0.8 fu pi d^2 / 4 (EN 1994-1-1 Eq. 6.18 without gamma_V)."""
        return 0.8 * min(self.fu, 500e6) * self.area

    def spacing_for(self, stiffness: float) -> float:
        """Row spacing that gives a connection stiffness with this stud, per_row and lines.

        Parameters
        ----------
        stiffness : float
            Connection stiffness per unit length, all lines [N/m^2], > 0.

        Returns
        -------
        float
            lines * per_row * k_sc / stiffness [m].
        """
        return self._spacing_of(check.positive("stiffness", stiffness, "N/m^2"))

    def _spacing_of(self, stiffness: float) -> float:
        """Row spacing [m] of a stiffness [N/m^2] > 0 that has passed its check already."""
        return self.lines * self.per_row * self.stud_stiffness / stiffness

    def _at_stiffness(self, stiffness: float) -> Studs:
        """This stud type at the row spacing that gives ``stiffness`` [N/m^2] (checked > 0
        already): the spacing is derived from the stiffness, so nothing is checked again
        (the type passed its checks when it was made, and the spacing of a finite
        stiffness > 0 is > 0)."""
        out = copy.copy(self)
        object.__setattr__(out, "spacing", self._spacing_of(stiffness))
        return out


#: the defaults of a stud layout (Studs' fields), which Connection.from_studs takes too
_STUD_DEFAULT = {
    f.name: f.default for f in dataclasses.fields(Studs) if f.default is not dataclasses.MISSING
}


@dataclass(frozen=True)
class Connection:
    """Shear connection between slab and girder.

    Parameters
    ----------
    stiffness : float
        Total connection stiffness per unit length of beam, summed over stud lines [N/m^2]
        (force per metre of slip per metre of beam), > 0.  Zero is refused: the slab is
        held along the beam only by the connection, so at k = 0 its axial translation is a
        mechanism (a singular stiffness matrix); the no-interaction limit is a tiny k (at
        1e-2 N/m^2 the reference beam's deflection sits on EI0 = E1I1 + E2I2 to 2e-9).
    lines : int
        1: one smeared line on the reference axis (Newmark's classic model); 2: the section's
        stud lines (one over each web), stiffness split by their shares.
    studs : Studs or None
        The stud layout behind ``stiffness`` (see :meth:`from_studs`); needed by the fatigue
        check (force per stud).  None: a smeared connection of unknown studs.
    """

    stiffness: float = parameters.by_name("connection_stiffness").default
    lines: int = parameters.by_name("connection_lines").default
    studs: Studs | None = None

    def __post_init__(self):
        check.param("connection_stiffness", self.stiffness, "Connection.stiffness")
        object.__setattr__(
            self, "lines", check.param("connection_lines", self.lines, "Connection.lines")
        )
        check.instance("Connection.studs", self.studs, Studs, "a Studs", optional=True)
        if self.studs is not None:
            k = self.studs.stiffness
            if abs(self.stiffness - k) > 1e-12 * k or self.lines != self.studs.lines:
                raise ValueError(
                    f"Connection.studs: the layout gives stiffness {k:.6g} N/m^2 on "
                    f"{self.studs.lines} line(s), not {self.stiffness:.6g} N/m^2 on "
                    f"{self.lines}; build it with Connection.from_studs"
                )

    @classmethod
    def _of_checked(cls, stiffness: float, lines: int, studs: Studs | None = None) -> Connection:
        """The connection of a stiffness [N/m^2] and lines that have passed their rules
        already (a ScenarioSpec checks them when it is made; :meth:`from_studs` derives the
        stiffness from a checked layout), with ``studs`` taken as they are: the stiffness is
        the fact, validated once, and reaches the assembly unchanged.  With a stud type,
        give ``studs._at_stiffness(stiffness)`` (the spacing derived from the stiffness)."""
        out = cls.__new__(cls)
        for name, value in (("stiffness", stiffness), ("lines", lines), ("studs", studs)):
            object.__setattr__(out, name, value)
        return out

    @classmethod
    def from_studs(
        cls,
        diameter: float,
        spacing: float,
        per_row: int = _STUD_DEFAULT["per_row"],
        lines: int = _STUD_DEFAULT["lines"],
        stud_stiffness: float | None = None,
        fu: float = _STUD_DEFAULT["fu"],
    ) -> Connection:
        """The connection of a stud layout: stiffness lines * per_row * k_sc / spacing.

        Parameters
        ----------
        diameter : float
            Stud shank diameter [m], in [0.010, 0.030].
        spacing : float
            Row spacing along the beam [m], > 0.
        per_row : int
            Studs per row in each line [-], 1..10.
        lines : int
            Stud lines [-], 1 or 2 (the model's lines, see ``lines`` above).
        stud_stiffness : float or None
            Slip modulus of one stud k_sc [N/m], > 0; None: ``DEFAULT_STUD_STIFFNESS``
            (100 kN/mm, EN 1994-1-1 Annex A.3(4)).
        fu : float
            Stud steel ultimate strength [Pa], in [300e6, 600e6].

        Returns
        -------
        Connection
            With ``studs`` set; e.g. 22 mm studs, 2 per row at 0.30 m on 2 lines give
            4 x 1e8 / 0.3 = 1.333e9 N/m^2 (the reference layout).

        Raises
        ------
        ValueError
            A parameter is outside its range.
        """
        studs = Studs(
            diameter=diameter,
            spacing=spacing,
            per_row=per_row,
            lines=lines,
            stud_stiffness=DEFAULT_STUD_STIFFNESS if stud_stiffness is None else stud_stiffness,
            fu=fu,
        )
        # the layout is the fact here: its stiffness is derived, checked once (a tiny spacing
        # can overflow it), and agrees with the layout by construction
        k = check.param("connection_stiffness", studs.stiffness, "Connection.from_studs stiffness")
        return cls._of_checked(k, studs.lines, studs)

    @classmethod
    def reference_studs(cls) -> Connection:
        """The reference stud layout: 22 mm studs, 2 per row on each of the 2 web lines,
        rows every 0.30 m, k_sc = 100 kN/mm: 1.333e9 N/m^2 (the default 1.3e9 within 3 %)."""
        return cls.from_studs(diameter=0.022, spacing=0.30, per_row=2, lines=2)

    def line_array(self, section: CompositeSection) -> np.ndarray:
        """Stud-line table passed to the C core, one row per line.

        Parameters
        ----------
        section : CompositeSection
            Cross-section whose stud lines (``lines == 2``) or reference axis and layer
            centroids (``lines == 1``) give the line positions.

        Returns
        -------
        ndarray
            (n_lines, 5) rows (k [N/m^2], x [m], y [m], omega_concrete [m^2],
            omega_steel [m^2]); with ``lines == 1`` one row on the reference axis x_ref,
            at the first stud line's height (or midway between the layer centroids),
            zero sectorial coordinates.

        Raises
        ------
        ValueError
            ``lines == 2`` and the section has fewer than two stud lines.
        """
        if self.lines == 2:
            if len(section.stud_lines) < 2:
                raise ValueError(
                    "Connection.lines = 2 needs a section with stud lines "
                    "(CompositeSection.stud_lines); use lines = 1"
                )
            return np.array(
                [
                    [self.stiffness * s.share, s.x, s.y, s.omega_concrete, s.omega_steel]
                    for s in section.stud_lines
                ],
                dtype=np.float64,
            )
        y = (
            section.stud_lines[0].y
            if section.stud_lines
            else 0.5 * (section.concrete.yc + section.steel.yc)
        )
        return np.array([[self.stiffness, section.x_ref, y, 0.0, 0.0]], dtype=np.float64)
