"""Verification cases of the composite track beam: static and modal partial interaction,
the two interaction limits, torsion and mesh convergence.

Oracles: :mod:`monoslip.verification.oracles`, section "beam oracles" (the same functions
``tests/test_beam_static.py`` and ``tests/test_beam_modes.py`` use). The problem is the
tests' one: a simply supported 30 m span with the reference section, 30 elements of 1 m
unless a case refines it, a 100 kN point load at midspan or a 50 kN/m uniform load.
"""

from __future__ import annotations

import numpy as np

from ...model.beam import BeamResponse, Connection, TrackBeam
from ...model.section import CompositeSection
from .._framework import Check, Convergence, case, observed_order
from ..oracles import (
    benscoter_twist,
    euler_bernoulli_frequencies,
    fork_span_twist,
    general_section,
    newmark_constants,
    newmark_frequencies,
    newmark_point,
    newmark_uniform,
    vertical_mode_indices,
)

L = 30.0  # m, span
P = 100e3  # N, downward magnitude of the point load
Q = 50e3  # N/m, downward magnitude of the uniform load
T = 1e5  # N m, midspan torque of the torsion cases
K_REF = 1.3e9  # N/m^2, the reference connection (docs/theory.md §3)
Z = np.linspace(0.0, L, 301)  # m, stations of the profile comparisons
SEC = CompositeSection.reference()

SPEC = (
    "1e-3: the element's accuracy spec at 1 m elements (no slip locking), as the tests; "
    "measured: deflections and frequencies < 1e-7, axial forces < 1e-4, slip up to 5e-4 "
    "(at the supports under a uniform load at k = 1e12, where the boundary layer "
    "1/alpha = 5 cm is finer than an element)"
)
TIGHT = (
    "1e-6: deflections and frequencies converge at order 6 (mesh family) and measure "
    "< 1e-7 at 1 m elements, so 1e-6 flags any change of the model long before the "
    "1e-3 spec would"
)


def _stiffnesses(quick: bool) -> np.ndarray:
    """Connection stiffnesses [N/m^2]: 13 log-spaced over the slip-locking range 1e3..1e12 (theory §2.6), or
    its ends and the reference connection in quick mode (the full run includes them too)."""
    return (
        np.array([1e3, K_REF, 1e12]) if quick else np.sort(np.append(np.logspace(3, 12, 13), K_REF))
    )


def _beam(k: float, lines: int = 1, n: int = 30, section=SEC, **kw) -> TrackBeam:
    return TrackBeam(
        spans=[L],
        section=section,
        connection=Connection(stiffness=k, lines=lines),
        elements_per_span=n,
        **kw,
    )


def _worst(family, case_, quantity, computed, reference, tol, note, where=None) -> Check:
    """One Check for a whole profile: the station of the largest |computed - reference|
    (among ``where``), its error taken relative to the profile's peak |reference|."""
    diff = np.abs(computed - reference)
    if where is not None:
        diff = np.where(where, diff, -1.0)
    i = int(np.argmax(diff))
    name, unit = quantity.rsplit(" [", 1)
    return Check(
        family,
        case_,
        f"{name}, worst z = {Z[i]:.1f} m [{unit}",
        computed[i],
        reference[i],
        tol,
        scale=float(np.max(np.abs(reference))),
        note=note,
    )


def _falling(family: str, label: str, ns, errs, why: str) -> list:
    """Checks that an error falls under each refinement ns[i] -> ns[i+1] (ratio < 1)."""
    return [
        Check(
            family,
            f"{label}: {n1} -> {n2} elements",
            "error ratio e(fine) / e(coarse) [-]",
            e2 / e1,
            0.0,
            1.0,
            mode="abs",
            note=f"the error must fall under refinement (ratio < 1); no order is asserted ({why})",
        )
        for n1, n2, e1, e2 in zip(ns, ns[1:], errs, errs[1:])
    ]


def _static_checks(load: str, k: float, lines: int) -> list:
    """Midspan deflection, support slip and the slip and axial-force profiles of one load
    case against Newmark's closed form."""
    c = f"{load}, k = {k:.1e} N/m^2, {lines} line{'s' if lines > 1 else ''}"
    if load == "point load":
        st = _beam(k, lines).static(point_loads=[(0.5 * L, -P)])
        v, s, N = newmark_point(SEC, k, L, P, Z)  # Z[0] = 0: s[0] is the support slip
        far = np.abs(Z - 0.5 * L) >= 3.0
        prof = (
            "1e-3 (spec) outside |z - L/2| < 3 m: under a point load the slip flips sign "
            "over a layer of width 1/alpha (5 cm at k = 1e12) that no 1 m element resolves "
            "(its convergence under refinement is the case 'point load: slip layer'); "
            "error relative to the profile's peak"
        )
    else:
        st = _beam(k, lines).static(distributed_load=-Q)
        v, s, N = newmark_uniform(SEC, k, L, Q, Z)
        far = None
        prof = "1e-3 (spec) over the whole span (no interior layer); error relative to the peak"
    return [
        Check(
            "static",
            c,
            "midspan deflection, downward [m]",
            -st.deflection(0.5 * L),
            v,
            1e-6,
            note=TIGHT,
        ),
        Check("static", c, "slip at the left support [m]", st.slip(0.0), s[0], 1e-3, note=SPEC),
        _worst("static", c, "slip [m]", st.slip(Z), s, 1e-3, prof, far),
        _worst(
            "static", c, "steel axial force [N]", st.axial_force(Z, "steel"), N, 1e-3, prof, far
        ),
        _worst(
            "static",
            c,
            "concrete axial force [N]",
            st.axial_force(Z, "concrete"),
            -N,
            1e-3,
            prof,
            far,
        ),
    ]


@case("static", "Newmark point load across connection stiffness")
def static_point(quick: bool) -> list:
    return [
        ch
        for k in _stiffnesses(quick)
        for lines in (1, 2)
        for ch in _static_checks("point load", k, lines)
    ]


@case("static", "Newmark uniform load across connection stiffness")
def static_uniform(quick: bool) -> list:
    return [
        ch
        for k in _stiffnesses(quick)
        for lines in (1, 2)
        for ch in _static_checks("uniform load", k, lines)
    ]


@case("static", "point load: slip layer under the load, refined")
def static_point_layer(quick: bool) -> list:
    """k = 1e11 N/m^2 (alpha L = 174): the slip flips sign under the load over a layer of
    width 1/alpha = 17 cm. Over the whole span, layer included, the slip error falls as the
    mesh is refined and is within spec at 120 elements (25 cm, 1.5 layer widths)."""
    k = 1e11
    _, s, _ = newmark_point(SEC, k, L, P, Z)
    ns = (30, 60, 120)
    errs, last = [], None
    for n in ns:
        st = _beam(k, n=n).static(point_loads=[(0.5 * L, -P)])
        last = _worst(
            "static",
            f"point load, k = {k:.0e} N/m^2, {n} elements",
            "slip [m]",
            st.slip(Z),
            s,
            1e-3,
            "1e-3 (spec) over the whole span, the layer under the load included, "
            "once the mesh resolves it; error relative to the peak",
        )
        errs.append(last.error)
    return [last] + _falling(
        "static",
        f"slip layer, k = {k:.0e}",
        ns,
        errs,
        "resolution of the sign-flip layer, not locking",
    )


@case("static", "self weight: signs of slip and axial forces")
def static_self_weight(quick: bool) -> list:
    """Signs of theory §1 under gravity (two stud lines, reference connection): the slab in
    compression, the steel in tension, the slip positive at the left support and negative at
    the right, all compared with their signed closed-form values."""
    b = _beam(K_REF, lines=2)
    st = BeamResponse(b, b.solve(b.self_weight_load()))
    q = 9.81 * SEC.mass_per_length
    v, s, N = newmark_uniform(SEC, K_REF, L, q, np.array([0.0, 0.5 * L, L]))
    c = f"self weight {q:.4g} N/m, k = {K_REF:.1e}, 2 lines"
    note = SPEC + "; the reference carries the sign of theory §1"
    return [
        Check(
            "static",
            c,
            "midspan deflection (v, up positive) [m]",
            st.deflection(0.5 * L),
            -v,
            1e-6,
            note=TIGHT + "; the reference carries the sign of theory §1",
        ),
        Check("static", c, "slip at the left support [m]", st.slip(0.0), s[0], 1e-3, note=note),
        Check("static", c, "slip at the right support [m]", st.slip(L), s[2], 1e-3, note=note),
        Check(
            "static",
            c,
            "steel axial force at midspan [N]",
            st.axial_force(0.5 * L, "steel"),
            N[1],
            1e-3,
            note=note,
        ),
        Check(
            "static",
            c,
            "concrete axial force at midspan [N]",
            st.axial_force(0.5 * L, "concrete"),
            -N[1],
            1e-3,
            note=note,
        ),
    ]


def _vertical_frequencies(b: TrackBeam, count: int, n_modes: int = 12) -> np.ndarray:
    """Frequencies [Hz] of the first ``count`` vertical bending modes, picked by their shape
    (MAC against sin(n pi z / L)), not by the package's classification."""
    m = b.modes(n_modes)
    return m.frequencies[vertical_mode_indices(m, L, count)]


@case("modal", "Newmark frequencies across connection stiffness")
def modal_frequencies(quick: bool) -> list:
    """First three vertical bending frequencies against EI_eff,n; no axial or rotary inertia
    (the closed form's assumptions)."""
    out = []
    for k in _stiffnesses(quick):
        f_ref = newmark_frequencies(SEC, k, L, 3, SEC.mass_per_length)
        for lines in (1, 2):
            f = _vertical_frequencies(_beam(k, lines, axial_inertia=False, rotary_inertia=False), 3)
            c = f"k = {k:.1e} N/m^2, {lines} line{'s' if lines > 1 else ''}"
            out += [
                Check(
                    "modal",
                    c,
                    f"vertical frequency {n} [Hz]",
                    f[n - 1],
                    f_ref[n - 1],
                    1e-6,
                    note=TIGHT + "; sin(n pi z/L) is the exact mode shape, and "
                    "two stud lines give the same vertical modes by "
                    "symmetry",
                )
                for n in (1, 2, 3)
            ]
    return out


# k -> 0 and k -> inf: how far the stiffness is from the limit sets the tolerance
K_ZERO, K_INF = 1e-2, 1e14  # N/m^2
NOTE_ZERO = (
    "k = 1e-2 N/m^2: the interaction term is O((alpha L)^2) ~ 1e-11, so the FE must "
    "sit on the EI0 limit; 1e-6 covers rounding of the stiff solve"
)
NOTE_INF = (
    "k = 1e14 N/m^2: the closed form is 12 beta/(alpha L)^2 ~ 1e-6 above the EI_inf "
    "limit; tolerance 1e-5"
)


@case("limits", "no interaction (k -> 0) and full interaction (k -> inf)")
def limits(quick: bool) -> list:
    _, ei0, ei_inf, _, _, _ = newmark_constants(SEC, 1.0)
    out = []
    for k, ei, tol_v, note in ((K_ZERO, ei0, 1e-6, NOTE_ZERO), (K_INF, ei_inf, 1e-5, NOTE_INF)):
        c = f"k = {k:.0e} N/m^2 vs {'EI0' if k == K_ZERO else 'EI_inf'}"
        st = _beam(k).static(point_loads=[(0.5 * L, -P)])
        out.append(
            Check(
                "limits",
                c,
                "midspan deflection under P, downward [m]",
                -st.deflection(0.5 * L),
                P * L**3 / (48 * ei),
                tol_v,
                note=note,
            )
        )
        f = _vertical_frequencies(_beam(k, axial_inertia=False), 3)
        f_ref = euler_bernoulli_frequencies(ei, L, 3, SEC.mass_per_length)
        out += [
            Check(
                "limits",
                c,
                f"vertical frequency {n} [Hz]",
                f[n - 1],
                f_ref[n - 1],
                1e-5,
                note="the closed form is within 1e-5 of its limit at this k; tol 1e-5",
            )
            for n in (1, 2, 3)
        ]
        if k == K_INF:
            out.append(
                Check(
                    "limits",
                    c,
                    "slip at the left support [m]",
                    st.slip(0.0),
                    0.0,
                    1e-9,
                    mode="abs",
                    note="full interaction: the slip vanishes (the k = 1e9 value is "
                    "~1e-4 m); 1e-9 m abs, as the test",
                )
            )
    return out


def _gj(sec) -> float:
    """Summed St Venant stiffness G J of the layers [N m^2]."""
    return sum(layer.material.G * layer.J for layer in (sec.concrete, sec.steel))


EXACT = (
    "the exact twist is linear, which the paper element's cubic twist represents exactly: "
    "agreement to rounding (1e-9)"
)
KINK = (
    "conforming element: this section has no theta'' stiffness, the exact twist has a kink "
    "at the torque that its C1 twist cannot hold (theory.md §2.2a): O(h), measured 2.7e-3 "
    "at 30 elements; tol 5e-3"
)
ELEMENTS = ("conforming", "paper")


@case("torsion", "St Venant torsion under a midspan torque and a uniform torque")
def torsion_st_venant(quick: bool) -> list:
    """Iw = 0 and a vanishing warping-shear constant (Is = 1e-12 m^4): St Venant's twist,
    theta = T z / (2 G J) on fork supports under a midspan torque, t z (L - z) / (2 G J) under
    a uniform torque t; shear centres at one height (no lateral coupling); both elements."""
    sec = general_section(Iw=0.0, ys_equal=True, Is=(1e-12, 1e-12))
    gj = _gj(sec)
    out = []
    for el in ELEMENTS:
        b = _beam(K_REF, section=sec, element=el)
        st = b.static(torques=[(0.5 * L, T)])
        uni = b.static(distributed_torque=T / L)
        c = f"St Venant: midspan torque, Iw = 0, {el}"
        zero = "no bending under a pure torque: rounding only (1e-15 m abs)"
        tol, note = (1e-9, EXACT) if el == "paper" else (5e-3, KINK)
        out += [
            Check(
                "torsion",
                c,
                "twist at midspan [rad]",
                st.twist(0.5 * L),
                T * L / (4 * gj),
                tol,
                note=note,
            ),
            Check(
                "torsion",
                c,
                "twist at quarter span [rad]",
                st.twist(0.25 * L),
                T * L / (8 * gj),
                tol,
                note=note,
            ),
            Check(
                "torsion",
                c,
                "vertical deflection at midspan [m]",
                st.deflection(0.5 * L),
                0.0,
                1e-15,
                mode="abs",
                note=zero,
            ),
            Check(
                "torsion",
                c,
                "lateral deflection at midspan [m]",
                st.lateral(0.5 * L),
                0.0,
                1e-15,
                mode="abs",
                note=zero,
            ),
            Check(
                "torsion",
                f"St Venant: uniform torque, Iw = 0, {el}",
                "twist at midspan [rad]",
                uni.twist(0.5 * L),
                T * L / (8 * gj),
                1e-9,
                note="the exact twist is a parabola, in both elements' twist spaces: "
                "rounding (1e-9)",
            ),
        ]
    return out


@case("torsion", "Benscoter warping torsion against solve_bvp")
def torsion_benscoter(quick: bool) -> list:
    """Warping torsion (Iw > 0) of a general section whose layer shear centres share one
    height: the FE midspan twist against Benscoter's ODE solved by scipy's solve_bvp, at
    30, 60 and 120 elements (30 only in quick mode), and the error falling under refinement;
    both elements."""
    sec = general_section(Iw=2.4e-4, ys_equal=True)
    ref = benscoter_twist((sec.concrete, sec.steel), T, L)
    ns = (30,) if quick else (30, 60, 120)
    out = []
    for el in ELEMENTS:
        errs = []
        for n in ns:
            th = (
                _beam(K_REF, section=sec, n=n, element=el)
                .static(torques=[(0.5 * L, T)])
                .twist(0.5 * L)
            )
            errs.append(abs(th - ref) / abs(ref))
            note = (
                "1e-3 (spec): the warping layer of width sqrt(EIw/GIs) ~ 0.5 m at the "
                "torque is only partly resolved by 1 m elements; solve_bvp runs at tol "
                "1e-10"
                if el == "paper"
                else "3e-3: no theta'' stiffness (equal shear-centre heights), theta' jumps at "
                "the torque and the conforming C1 twist converges O(h) (theory.md §2.2a); "
                "measured 2.2e-3 / 1.1e-3 / 5.5e-4 at 30 / 60 / 120 elements"
            )
            out.append(
                Check(
                    "torsion",
                    f"Benscoter: midspan torque, {n} elements, {el}",
                    "twist at midspan [rad]",
                    th,
                    ref,
                    1e-3 if el == "paper" else 3e-3,
                    note=note,
                )
            )
        out += _falling(
            "torsion", f"Benscoter, {el}", ns, errs, "pre-asymptotic near the warping layer"
        )
    return out


SECOND_BOX = dict(
    width=1.1, slab_thickness=0.25, box_depth=1.8, top_flange=0.024, bottom_flange=0.030, web=0.014
)


@case("torsion", "twist with the layers' shear-centre offsets and stud-line torsion")
def torsion_coupled(quick: bool) -> list:
    """The full functional (theta'' in the layers' curvatures, the stud lines' torsional
    stiffness) against the Fourier series ``fork_span_twist``: midspan twist under a midspan
    torque and a uniform torque, reference section and a second box, one and two stud lines,
    15/30/60/120 elements (60 only in quick mode).  Conforming element: tol 1e-4 at 60
    elements, the observed order from 30 to 60 under the point torque.  Paper element: its
    documented limit off the oracle (theory.md §2.8), bounded by 3 %."""
    sections = {"reference": SEC, "second box": CompositeSection.box(**SECOND_BOX)}
    out = []
    ns = (60,) if quick else (15, 30, 60, 120)
    for sname, sec in sections.items():
        for lines in (1, 2):
            ln = Connection(K_REF, lines).line_array(sec)
            for load in ("point", "uniform"):
                kw = {"torque": T} if load == "point" else {"distributed_torque": T / L}
                ref = fork_span_twist(sec, ln, L, **kw)
                c = f"{sname}, {lines} line{'s' if lines > 1 else ''}, {load} torque"
                errs = {}
                for n in ns:
                    b = _beam(K_REF, lines=lines, n=n, section=sec)
                    st = (
                        b.static(torques=[(0.5 * L, T)])
                        if load == "point"
                        else b.static(distributed_torque=T / L)
                    )
                    th = float(st.twist(0.5 * L))
                    errs[n] = abs(th / ref - 1.0)
                    if n == 60:
                        out.append(
                            Check(
                                "torsion",
                                f"{c}, 60 elements, conforming",
                                "twist at midspan [rad]",
                                th,
                                ref,
                                1e-4,
                                note="1e-4 at 60 elements (spec of the conforming element); "
                                "measured ~4e-8 (point), < 1e-10 (uniform)",
                            )
                        )
                if load == "point" and not quick:
                    # the fit keeps to 30 and 60 elements: 15 is pre-asymptotic (the torque on a
                    # middle node, the layer at it unresolved), 120 (2e-9) within a factor 3
                    # of the rounding floor (the uniform-torque error there, 7e-10);
                    # docs/element_choice.md tabulates all four meshes
                    h, e = [L / 30, L / 60], [errs[30], errs[60]]
                    out.append(
                        Convergence(
                            "torsion",
                            f"torsion_{sname.replace(' ', '_')}_lines{lines}",
                            f"twist under a midspan torque: {sname}, {lines} line"
                            f"{'s' if lines > 1 else ''}, conforming",
                            h,
                            e,
                            "element length h [m]",
                            6.0,
                        )
                    )
                    out.append(
                        Check(
                            "torsion",
                            f"{c}, 30 -> 60 elements, conforming",
                            "observed order [-]",
                            observed_order(h, e),
                            6.0,
                            2.5,
                            mode="abs",
                            note="theoretical 6 (cubic u, beta: O(h^3) energy norm, the compliance "
                            "at its square), approached from below while the layer "
                            "sqrt(EI_e / GJ) ~ 0.4 m at the torque is resolved; measured "
                            "4.4-4.8; tol 2.5 abs",
                        )
                    )
                paper = _beam(K_REF, lines=lines, n=60, section=sec, element="paper")
                st = (
                    paper.static(torques=[(0.5 * L, T)])
                    if load == "point"
                    else paper.static(distributed_torque=T / L)
                )
                out.append(
                    Check(
                        "torsion",
                        f"{c}, 60 elements, paper (documented limit)",
                        "twist at midspan [rad]",
                        float(st.twist(0.5 * L)),
                        ref,
                        3e-2,
                        note="the paper layout's C0 twist drops sum EI_y e_r^2 theta''^2 and "
                        "converges to a limit off the oracle (theory.md §2.8): measured "
                        "+2.5..2.8 % (point), +0.15..0.22 % (uniform); bounded by 3 %",
                    )
                )
    return out


@case("torsion", "lateral point load and eccentric vertical load")
def torsion_lateral(quick: bool) -> list:
    """A lateral load at the reference height bends the summed layers, w_mid = P L^3 / (48 sum
    E I_y), without twist; a vertical load off the shear centre twists the beam by
    T = P (x_c - x_s), theta_mid = T L / (4 G J); both elements."""
    out = []
    eiy = sum(layer.material.E * layer.Iy for layer in (SEC.concrete, SEC.steel))
    for el in ELEMENTS:
        gj = _gj(SEC)
        for lines in (1, 2):
            st = _beam(K_REF, lines=lines, element=el).static(lateral_loads=[(0.5 * L, P)])
            c = f"lateral P at midspan, {lines} line{'s' if lines > 1 else ''}, {el}"
            out += [
                Check(
                    "torsion",
                    c,
                    "lateral deflection at midspan [m]",
                    st.lateral(0.5 * L),
                    P * L**3 / (48 * eiy),
                    1e-8,
                    note="w is quintic Hermite and the exact w cubic: agreement to rounding, "
                    "measured 2e-10 .. 5e-10 across BLAS kernels; 1e-8 keeps a 20x "
                    "margin",
                ),
                Check(
                    "torsion",
                    c,
                    "largest twist along the span [rad]",
                    float(np.max(np.abs(st.twist(Z)))),
                    0.0,
                    1e-9 * P * 1.0 * L / (4 * gj),
                    mode="abs",
                    note="no twist: below 1e-9 of the twist of the same load at "
                    "a 1 m lever arm (measured ~4e-15 rad, rounding)",
                ),
            ]
        xs = 0.1  # m, shear centres off the centroids
        sec = general_section(Iw=0.0, xs=xs, ys_equal=True, Is=(1e-12, 1e-12))
        gj = _gj(sec)
        b = _beam(K_REF, section=sec, element=el)
        at_sc = b.static(point_loads=[(0.5 * L, -P, xs)])
        at_c = b.static(point_loads=[(0.5 * L, -P, 0.0)])
        v_ref = newmark_point(sec, K_REF, L, P, 0.0)[0]
        c_sc = f"P at the shear centre x = {xs} m, {el}"
        c_c = f"P at the centroid x = 0 (sc x = {xs} m), {el}"
        tol, note = (1e-9, EXACT) if el == "paper" else (5e-3, KINK)
        out += [
            Check(
                "torsion",
                c_sc,
                "twist at midspan [rad]",
                at_sc.twist(0.5 * L),
                0.0,
                1e-9 * P * xs * L / (4 * gj),
                mode="abs",
                note="no twist through the shear centre: 1e-9 of the eccentric twist",
            ),
            Check(
                "torsion",
                c_sc,
                "midspan deflection, downward [m]",
                -at_sc.deflection(0.5 * L),
                v_ref,
                1e-6,
                note="Newmark's deflection; 1e-6 as the test (measured 1e-9)",
            ),
            Check(
                "torsion",
                c_c,
                "twist at midspan [rad]",
                at_c.twist(0.5 * L),
                -P * (0.0 - xs) * L / (4 * gj),
                tol,
                note=note,
            ),
            Check(
                "torsion",
                c_c,
                "midspan deflection, downward [m]",
                -at_c.deflection(0.5 * L),
                v_ref,
                1e-6,
                note="the shear centre deflects as under a centred load: Newmark's deflection, "
                "1e-6 as the test (measured 1e-9)",
            ),
        ]
    return out


#: Mesh-convergence stiffnesses [N/m^2] (alpha L = 1.7, 5.5, 17) and element counts. Every
#: fitted error sits far above the rounding floor that differs between machines (BLAS
#: kernels: <= 1e-11 relative for the static solve, <= 1e-10 for the eigen solve, measured),
#: so the observed order moves by < 0.01 across machines (``ROUNDOFF_FLOOR`` in
#: tests/test_verify.py bounds it): even n for the deflection (midspan on a node), and the
#: frequency on n = 2..4, whose n = 6 error at k = 1e7 (2e-9) is only 20x that floor.
MESH_K = (1e7, 1e8, 1e9)
MESH_NS_V = {1e7: (4, 6), 1e8: (4, 6, 8), 1e9: (4, 6)}
MESH_NS_F = (2, 3, 4)
ORDER_NOTE = (
    "expected 6: cubic axial fields give an O(h^3) energy-norm error and a linear "
    "functional or an eigenvalue converges at its square; tol 0.5 abs (the test "
    "accepts 5.5..6.8; measured 5.97..6.41)"
)


@case("mesh", "mesh convergence of deflection and frequency")
def mesh_convergence(quick: bool) -> list:
    """Uniform-load midspan deflection and first vertical frequency (no axial or rotary
    inertia) against Newmark's closed forms under refinement: one Convergence record each
    (h = L / n) and a Check of the observed order."""
    out = []
    for k in (1e8,) if quick else MESH_K:
        v_ref = newmark_uniform(SEC, k, L, Q, 0.0)[0]
        f_ref = newmark_frequencies(SEC, k, L, 1, SEC.mass_per_length)[0]
        ev = [
            abs(-_beam(k, n=n).static(distributed_load=-Q).deflection(0.5 * L) - v_ref) / v_ref
            for n in MESH_NS_V[k]
        ]
        ef = [
            abs(_vertical_frequencies(_beam(k, n=n, axial_inertia=False), 1, 4)[0] - f_ref) / f_ref
            for n in MESH_NS_F
        ]
        tag = f"{k:.0e}".replace("+", "")
        for what, ns, e, name in (
            ("midspan deflection, uniform load", MESH_NS_V[k], ev, "v_mid"),
            ("first vertical frequency", MESH_NS_F, ef, "f1"),
        ):
            h = [L / n for n in ns]
            out.append(
                Convergence(
                    "mesh",
                    f"beam_mesh_{name}_k{tag}",
                    f"{what}, k = {k:.0e} N/m^2",
                    h,
                    e,
                    "element length h [m]",
                    6.0,
                )
            )
            out.append(
                Check(
                    "mesh",
                    f"{name}: k = {k:.0e} N/m^2, n = {ns[0]}..{ns[-1]}",
                    "observed order [-]",
                    observed_order(h, e),
                    6.0,
                    0.5,
                    mode="abs",
                    note=ORDER_NOTE,
                )
            )
    return out
