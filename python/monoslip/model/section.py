"""Cross-section of the composite track beam: a concrete slab (layer 1) on a steel box
(layer 2), with the stud lines that connect them.

Coordinates: x lateral (to the left), y vertical (up), origin at the bottom face of the steel
box on its axis of symmetry.  All quantities SI: m, m^2, m^4, m^6, Pa, kg/m^3.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..foundation import validate as check


def _plausible(name: str, value, low: float, high: float) -> float:
    """A box dimension [m] > 0 and inside [low, high] m, the range of track beams; outside
    it the message suggests the unit slip (millimetres for metres)."""
    v = check.positive(name, value, "m")
    if not low <= v <= high:
        hint = f"; in millimetres that is {v / 1e3:g} m" if v > high else ""
        raise ValueError(
            f"{name} = {v:g} m is outside the plausible range [{low:g}, {high:g}] "
            f"m of a track beam (the unit is metres{hint})"
        )
    return v


@dataclass(frozen=True)
class Material:
    """Linear elastic isotropic material.

    Parameters
    ----------
    E : float
        Young's modulus [Pa].
    nu : float
        Poisson's ratio [-], in [0, 0.5).
    rho : float
        Density [kg/m^3].
    """

    E: float
    nu: float
    rho: float

    def __post_init__(self):
        check.fields(self, ("E",), "Pa", check.positive)
        check.fields(
            self,
            ("nu",),
            "-",
            lambda n, v, u: check.real(n, v, u, low=0.0, high=0.5, high_open=True),
        )
        check.fields(self, ("rho",), "kg/m^3", check.positive)

    @property
    def G(self) -> float:
        """Shear modulus E / (2 (1 + nu)) [Pa]."""
        return self.E / (2.0 * (1.0 + self.nu))


C50 = Material(E=3.45e10, nu=0.2, rho=2600.0)
Q345 = Material(E=2.06e11, nu=0.3, rho=7850.0)


@dataclass(frozen=True)
class LayerProperties:
    """Geometric properties of one layer (slab or girder).

    Parameters
    ----------
    material : Material
    A : float
        Area [m^2].
    Ix : float
        Second moment about the horizontal centroidal axis (vertical bending) [m^4].
    Iy : float
        Second moment about the vertical centroidal axis (lateral bending) [m^4].
    J : float
        St Venant torsion constant [m^4].
    Iw : float
        Warping constant about the shear centre [m^6].
    Is : float
        Warping-shear constant of Benscoter's theory [m^4]; I_p(shear centre) - J for a closed
        thin-walled cell.  A large value enforces Vlasov's beta = theta_z'.
    Ip : float
        Polar second moment about the centroid, for the rotary mass [m^4].
    xc, yc : float
        Centroid [m].
    xs, ys : float
        Shear centre [m].
    """

    material: Material
    A: float
    Ix: float
    Iy: float
    J: float
    Iw: float
    Is: float
    Ip: float
    xc: float
    yc: float
    xs: float
    ys: float

    def __post_init__(self):
        check.instance("LayerProperties.material", self.material, Material, "a Material")
        check.fields(self, ("A",), "m^2", check.positive)
        check.fields(self, ("Ix", "Iy", "Ip"), "m^4", check.positive)
        check.fields(self, ("J", "Is"), "m^4", check.nonnegative)
        check.fields(self, ("Iw",), "m^6", check.nonnegative)
        check.fields(self, ("xc", "yc", "xs", "ys"), "m")

    @property
    def EA(self) -> float:
        """Axial stiffness [N]."""
        return self.material.E * self.A

    @property
    def EI_x(self) -> float:
        """Vertical bending stiffness [N m^2]."""
        return self.material.E * self.Ix

    @property
    def EI_y(self) -> float:
        """Lateral bending stiffness [N m^2]."""
        return self.material.E * self.Iy

    @property
    def GJ(self) -> float:
        """St Venant torsional stiffness [N m^2]."""
        return self.material.G * self.J

    @property
    def EI_w(self) -> float:
        """Warping stiffness [N m^4]."""
        return self.material.E * self.Iw

    @property
    def mass_per_length(self) -> float:
        """Mass per metre [kg/m]."""
        return self.material.rho * self.A

    def flat(self) -> list[float]:
        """The 15 numbers of the C layer layout (csrc/element.h, ms_layer)."""
        E, G, rho = self.material.E, self.material.G, self.material.rho
        return [
            E * self.A,
            E * self.Ix,
            E * self.Iy,
            E * self.Iw,
            G * self.J,
            G * self.Is,
            rho * self.A,
            rho * self.Ix,
            rho * self.Iy,
            rho * self.Ip,
            rho * self.Iw,
            self.xc,
            self.yc,
            self.xs,
            self.ys,
        ]


@dataclass(frozen=True)
class StudLine:
    """A line of shear studs along the beam.

    Parameters
    ----------
    x, y : float
        Position in the section [m] (y at the slab-girder interface).
    share : float
        Fraction of the connection stiffness carried by this line [-].
    omega_concrete, omega_steel : float
        Warping function of each layer at the line [m^2] (longitudinal warping displacement is
        -omega * beta).
    """

    x: float
    y: float
    share: float
    omega_concrete: float = 0.0
    omega_steel: float = 0.0

    def __post_init__(self):
        check.fields(self, ("x", "y"), "m")
        check.fields(self, ("share",), "-", lambda n, v, u: check.real(n, v, u, low=0.0, high=1.0))
        check.fields(self, ("omega_concrete", "omega_steel"), "m^2")


@dataclass(frozen=True)
class CompositeSection:
    """A concrete slab (layer 1) over a steel girder (layer 2).

    Build with :meth:`box` (properties computed from the geometry), :meth:`reference`
    (the reference section of docs/theory.md §3) or directly from two :class:`LayerProperties` (a general section).

    Parameters
    ----------
    concrete, steel : LayerProperties
        Slab (layer 1) and girder (layer 2) properties; the concrete centroid must lie
        above the steel centroid.
    stud_lines : tuple of StudLine
        The stud lines used when a connection asks for them (``Connection(lines=2)``).
    width : float
        Width of the running surface [m].
    y_top : float
        Height of the running surface [m].
    x_ref, y_ref : float
        Reference (twist) axis that carries v, w and theta_z [m].  By default the height at
        which a lateral force causes no twist in this model:
        y_ref = sum(E I_y y_s) / sum(E I_y).
    """

    concrete: LayerProperties
    steel: LayerProperties
    stud_lines: tuple[StudLine, ...] = field(default_factory=tuple)
    width: float = 0.85
    y_top: float = 1.6
    x_ref: float | None = None
    y_ref: float | None = None

    def __post_init__(self):
        check.instance(
            "CompositeSection.concrete", self.concrete, LayerProperties, "a LayerProperties"
        )
        check.instance("CompositeSection.steel", self.steel, LayerProperties, "a LayerProperties")
        object.__setattr__(self, "stud_lines", tuple(self.stud_lines))
        for i, line in enumerate(self.stud_lines):
            check.instance(f"CompositeSection.stud_lines[{i}]", line, StudLine, "a StudLine")
        check.positive("CompositeSection.width", self.width, "m")
        check.real("CompositeSection.y_top", self.y_top, "m")
        check.optional_real("CompositeSection.x_ref", self.x_ref, "m")
        check.optional_real("CompositeSection.y_ref", self.y_ref, "m")
        if self.concrete.yc <= self.steel.yc:
            raise ValueError(
                "CompositeSection: the concrete centroid must lie above the steel "
                f"centroid (yc {self.concrete.yc} m <= {self.steel.yc} m)"
            )
        layers = (self.concrete, self.steel)
        if self.y_ref is None:
            eiy = [L.EI_y for L in layers]
            object.__setattr__(self, "y_ref", sum(e * L.ys for e, L in zip(eiy, layers)) / sum(eiy))
        if self.x_ref is None:
            eix = [L.EI_x for L in layers]
            object.__setattr__(self, "x_ref", sum(e * L.xs for e, L in zip(eix, layers)) / sum(eix))
        shares = sum(s.share for s in self.stud_lines)
        if self.stud_lines and abs(shares - 1.0) > 1e-12:
            raise ValueError(f"CompositeSection.stud_lines: shares must sum to 1, got {shares}")

    # -- composite properties (Newmark's partial-interaction theory, docs/theory.md §3.3) ------------
    @property
    def h(self) -> float:
        """Distance between the layer centroids [m]."""
        return self.concrete.yc - self.steel.yc

    @property
    def EA_star(self) -> float:
        """(1/E1A1 + 1/E2A2)^-1 [N]."""
        return 1.0 / (1.0 / self.concrete.EA + 1.0 / self.steel.EA)

    @property
    def EI0(self) -> float:
        """Sum of the layers' own bending stiffnesses (no interaction) [N m^2]."""
        return self.concrete.EI_x + self.steel.EI_x

    @property
    def EI_inf(self) -> float:
        """Full-interaction bending stiffness EI0 + EA* h^2 [N m^2]."""
        return self.EI0 + self.EA_star * self.h**2

    @property
    def mass_per_length(self) -> float:
        """Structural mass per metre [kg/m]."""
        return self.concrete.mass_per_length + self.steel.mass_per_length

    def alpha(self, stiffness: float) -> float:
        """Connection parameter alpha = sqrt(k (1/EA* + h^2/EI0)) of Newmark's theory.

        Parameters
        ----------
        stiffness : float
            Connection stiffness k per unit length of beam [N/m^2], >= 0.

        Returns
        -------
        float
            alpha [1/m]; alpha L is the dimensionless degree of interaction of a span L.

        Raises
        ------
        ValueError
            ``stiffness`` is negative or not finite.
        """
        k = check.nonnegative("stiffness", stiffness, "N/m^2")
        return float(np.sqrt(k * (1.0 / self.EA_star + self.h**2 / self.EI0)))

    def flat(self, nonstructural_mass: float = 0.0, element: str = "conforming") -> np.ndarray:
        """Property vector of the C section layout (csrc/element.h, ``ms_section``).

        Parameters
        ----------
        nonstructural_mass : float
            Extra mass on the reference axis [kg/m] (guideway equipment).
        element : {'conforming', 'paper'}
            Element layout (see :class:`TrackBeam`), appended last as its kind code.

        Returns
        -------
        ndarray
            The 15 concrete-layer numbers, the 15 steel-layer numbers (see
            :meth:`LayerProperties.flat`), then x_ref [m], y_ref [m],
            ``nonstructural_mass`` [kg/m] and the element kind (1.0 conforming, 0.0 paper).
        """
        kind = {"conforming": 1.0, "paper": 0.0}[check.param("element", element)]
        return np.array(
            self.concrete.flat()
            + self.steel.flat()
            + [self.x_ref, self.y_ref, nonstructural_mass, kind],
            dtype=np.float64,
        )

    # -- constructors -----------------------------------------------------------------------
    @classmethod
    def box(
        cls,
        width: float = 0.85,
        slab_thickness: float = 0.30,
        box_depth: float = 1.30,
        top_flange: float = 0.020,
        bottom_flange: float = 0.025,
        web: float = 0.016,
        concrete: Material = C50,
        steel: Material = Q345,
    ) -> CompositeSection:
        """A rectangular slab on a single-cell steel box whose webs are flush with its sides.

        Parameters
        ----------
        width : float
            Width of slab and box [m].
        slab_thickness : float
            Slab thickness [m].
        box_depth : float
            Overall depth of the steel box [m].
        top_flange, bottom_flange, web : float
            Plate thicknesses [m].
        concrete, steel : Material
            Slab and girder materials (default C50 concrete, Q345 steel).

        Returns
        -------
        CompositeSection
            With one stud line over each web (share 0.5 each) at the steel top, y = D.

        Raises
        ------
        ValueError
            A dimension is not positive or outside its plausible range (width and
            box_depth 0.1-10 m, slab_thickness 0.01-2 m, plates 1 mm-1 m; the message
            suggests millimetres given for metres), the flanges fill the box depth, or the
            webs fill the width.

        Notes
        -----
        Areas, centroids and second moments are those of the plates as rectangles.
        Torsion of the box is thin-walled on the plate mid-lines: Bredt's
        ``J = 4 A_m^2 / oint ds/t``; the shear centre from the closed-cell shear flow; the
        warping function of Benscoter, ``omega(s) = int (rho - psi/t) ds`` with
        ``psi = 2 A_m / oint ds/t``, normalised to zero mean, ``I_w = oint omega^2 t ds`` and
        the warping-shear constant ``I_s = I_p - J`` (I_p polar about the shear centre), which
        makes the shear energy ``G [J theta'^2 + I_s (theta' - beta)^2]`` exact for the cell.
        The slab is a solid rectangle b x t: ``J = b t^3 [1/3 - 0.21 (t/b)(1 - (t/b)^4/12)]``
        (Roark), warping function ``omega = c x y`` about its centroid with
        ``c = (b^2 - t^2)/(b^2 + t^2)`` (exact for the inscribed ellipse; an assumption for
        the rectangle), ``I_w = c^2 b^3 t^3 / 144`` and ``I_s = I_p - J``.
        """
        for name, mat in (("concrete", concrete), ("steel", steel)):
            check.instance(name, mat, Material, "a Material")
        b = _plausible("width", width, 0.1, 10.0)
        ts = _plausible("slab_thickness", slab_thickness, 0.01, 2.0)
        D = _plausible("box_depth", box_depth, 0.1, 10.0)
        tf = _plausible("top_flange", top_flange, 1e-3, 1.0)
        tb = _plausible("bottom_flange", bottom_flange, 1e-3, 1.0)
        tw = _plausible("web", web, 1e-3, 1.0)
        if tf + tb >= D:
            raise ValueError(
                f"top_flange + bottom_flange ({tf + tb} m) must be < box_depth ({D} m)"
            )
        if 2 * tw >= b:
            raise ValueError(f"2 * web ({2 * tw} m) must be < width ({b} m)")
        slab = _rectangle_slab(concrete, b, ts, y0=D)
        girder, omega_at = _single_cell_box(steel, b, D, tf, tb, tw)
        x_line = 0.5 * b - 0.5 * tw
        c = (b**2 - ts**2) / (b**2 + ts**2)
        lines = tuple(
            StudLine(
                x=sx * x_line,
                y=D,
                share=0.5,
                omega_concrete=c * (sx * x_line - slab.xc) * (D - slab.yc),
                omega_steel=omega_at(sx * x_line),
            )
            for sx in (1.0, -1.0)
        )
        return cls(concrete=slab, steel=girder, stud_lines=lines, width=b, y_top=D + ts)

    @classmethod
    def reference(cls) -> CompositeSection:
        """Reference section (assumed, docs/theory.md §3): 0.85 x 0.30 m C50 slab on a 1.30 m Q345 box
        (flanges 20 / 25 mm, webs 16 mm flush with the sides), one stud line per web."""
        return cls.box()

    def with_reference_axis(self, x_ref: float, y_ref: float) -> CompositeSection:
        """The same section with another reference (twist) axis.

        Parameters
        ----------
        x_ref : float
            Lateral position of the new reference axis [m].
        y_ref : float
            Height of the new reference axis [m].

        Returns
        -------
        CompositeSection
            A copy with v, w and theta_z carried by the axis (x_ref, y_ref).
        """
        return replace(self, x_ref=x_ref, y_ref=y_ref)


def _rectangle_slab(mat: Material, b: float, t: float, y0: float) -> LayerProperties:
    A = b * t
    Ix, Iy = b * t**3 / 12.0, t * b**3 / 12.0
    r = t / b if t <= b else b / t
    long, short = max(b, t), min(b, t)
    J = long * short**3 * (1.0 / 3.0 - 0.21 * r * (1.0 - r**4 / 12.0))
    c = (b**2 - t**2) / (b**2 + t**2)
    Iw = c**2 * b**3 * t**3 / 144.0
    Ip = Ix + Iy
    yc = y0 + 0.5 * t
    return LayerProperties(
        material=mat, A=A, Ix=Ix, Iy=Iy, J=J, Iw=Iw, Is=Ip - J, Ip=Ip, xc=0.0, yc=yc, xs=0.0, ys=yc
    )


def _single_cell_box(mat, b, D, tf, tb, tw, n_per_wall=400):
    """Plate-rectangle properties plus thin-walled torsion of a single-cell box."""
    plates = [  # (width, height, x centre, y centre)
        (b, tf, 0.0, D - 0.5 * tf),
        (b, tb, 0.0, 0.5 * tb),
        (tw, D - tf - tb, 0.5 * b - 0.5 * tw, 0.5 * (D + tb - tf)),
        (tw, D - tf - tb, -(0.5 * b - 0.5 * tw), 0.5 * (D + tb - tf)),
    ]
    A = sum(w * h for w, h, _, _ in plates)
    xc = sum(w * h * x for w, h, x, _ in plates) / A
    yc = sum(w * h * y for w, h, _, y in plates) / A
    Ix = sum(w * h**3 / 12.0 + w * h * (y - yc) ** 2 for w, h, _, y in plates)
    Iy = sum(h * w**3 / 12.0 + w * h * (x - xc) ** 2 for w, h, x, _ in plates)

    # Mid-line cell, counter-clockwise in the (x, y) plane (the sense of positive theta_z):
    # along the top flange from x > 0 to x < 0, down the web at x < 0, along the bottom
    # flange, up the web at x > 0.
    xm, yb, yt = 0.5 * b - 0.5 * tw, 0.5 * tb, D - 0.5 * tf
    corners = [(xm, yt), (-xm, yt), (-xm, yb), (xm, yb), (xm, yt)]
    thick = [tf, tw, tb, tw]
    pts, ts, dss = [], [], []
    for (x0, y0), (x1, y1), t in zip(corners[:-1], corners[1:], thick):
        u = (np.arange(n_per_wall) + 0.5) / n_per_wall
        pts.append(np.column_stack([x0 + (x1 - x0) * u, y0 + (y1 - y0) * u]))
        ts.append(np.full(n_per_wall, t))
        dss.append(np.full(n_per_wall, np.hypot(x1 - x0, y1 - y0) / n_per_wall))
    P, t, ds = np.vstack(pts), np.concatenate(ts), np.concatenate(dss)
    tang = np.vstack(
        [
            np.tile([(x1 - x0), (y1 - y0)], (n_per_wall, 1)) / np.hypot(x1 - x0, y1 - y0)
            for (x0, y0), (x1, y1) in zip(corners[:-1], corners[1:])
        ]
    )
    area_m = 2.0 * xm * (yt - yb)
    oint_ds_t = np.sum(ds / t)
    J = 4.0 * area_m**2 / oint_ds_t
    psi = 2.0 * area_m / oint_ds_t

    def arm(px, py):  # rho = ((r - pole) x tangent)_z
        return (P[:, 0] - px) * tang[:, 1] - (P[:, 1] - py) * tang[:, 0]

    def lateral_shear_flow():  # closed-cell flow of a lateral (x) shear force
        coord = P[:, 0] - xc
        inertia = np.sum(t * coord**2 * ds)
        q0 = -np.cumsum(t * coord * ds) / inertia
        q0 += 0.5 * t * coord * ds / inertia  # value at the segment midpoint
        q = q0 - np.sum(q0 * ds / t) / oint_ds_t
        force = np.array([np.sum(q * tang[:, 0] * ds), np.sum(q * tang[:, 1] * ds)])
        moment = np.sum(q * arm(xc, yc) * ds)
        return force, moment

    fx, mx = lateral_shear_flow()
    ys = yc - mx / fx[0]
    xs = 0.0  # the box is symmetric about x = 0; the discrete sum gives O(1e-6) m instead

    rho_s = arm(xs, ys)
    integrand = (rho_s - psi / t) * ds
    omega = np.cumsum(integrand) - 0.5 * integrand
    omega -= np.sum(omega * t * ds) / np.sum(t * ds)
    Iw = float(np.sum(omega**2 * t * ds))
    Ip_s = float(np.sum(rho_s**2 * t * ds))

    def omega_at(x):
        """Warping function at the top flange-web junction on side x [m^2]."""
        top = slice(n_per_wall - 1, None, -1)  # the top flange, x increasing
        # the samples sit at segment midpoints; add the corner values (x = -xm and x = xm,
        # where the stud lines are) so that interp does not clamp half a segment short
        ends = (
            omega[n_per_wall - 1] + 0.5 * integrand[n_per_wall - 1],
            omega[0] - 0.5 * integrand[0],
        )
        xt = np.concatenate([[-xm], P[top, 0], [xm]])
        wt = np.concatenate([[ends[0]], omega[top], [ends[1]]])
        return 0.5 * float(np.interp(x, xt, wt) - np.interp(-x, xt, wt))  # antisymmetric

    layer = LayerProperties(
        material=mat,
        A=A,
        Ix=Ix,
        Iy=Iy,
        J=float(J),
        Iw=Iw,
        Is=float(Ip_s - J),
        Ip=Ix + Iy,
        xc=xc,
        yc=yc,
        xs=float(xs),
        ys=float(ys),
    )
    return layer, omega_at
