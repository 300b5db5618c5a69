"""Static response of the composite beam against closed forms (docs/theory.md §1, §3.3).

Oracles (monoslip.verification.oracles): Newmark's partial-interaction solution, the two
limits of no interaction and full interaction, St Venant torsion, Benscoter's warping torsion
(ODE solved with scipy's solve_bvp), lateral bending of the summed layers and the torque of an
eccentric load about the shear centre.
"""

from __future__ import annotations

import numpy as np
import pytest

import monoslip as ms
from monoslip.verification.oracles import (
    benscoter_twist,
    general_section,
    newmark_constants,
    newmark_point,
    newmark_point_design,
    newmark_uniform,
)

L = 30.0
P = 100e3  # N, downward magnitude
Q = 50e3  # N/m, downward magnitude
STIFFNESSES = np.logspace(3, 12, 13)  # N/m^2, log-spaced over the slip-locking range (theory §2.6)
SEC = ms.CompositeSection.reference()
Z = np.linspace(0.0, L, 301)


def beam(k, lines=1, n=30, section=SEC, **kw):
    return ms.TrackBeam(
        spans=[L],
        section=section,
        connection=ms.Connection(stiffness=k, lines=lines),
        elements_per_span=n,
        **kw,
    )


# -- Newmark partial interaction --------------------------------------------------------------
def test_oracle_matches_design_form():
    # Two independent derivations of the same v_mid (unit-load integral vs the closed form);
    # both are closed forms in double precision, so they agree to rounding.
    for k in STIFFNESSES:
        v1, _, _ = newmark_point(SEC, k, L, P, 0.0)
        assert v1 == pytest.approx(newmark_point_design(SEC, k, L, P), rel=1e-9)


@pytest.mark.parametrize("lines", [1, 2])
def test_point_load_matches_newmark(lines, element):
    """Central point load, 30 elements of 1 m, 13 stiffnesses 1e3..1e12 N/m^2.

    Tolerance 1e-3 (theory §2.6: no slip locking at 1 m elements).  Measured: deflection
    < 1e-7, N and slip < 1e-4 away from the load.  Under a point load the slip flips sign over
    a layer of width 1/alpha around the load (5 cm at k = 1e12), which no 1 m element resolves:
    slip and N are compared outside |z - L/2| < 3 m (three elements) here, and the layer's
    convergence under refinement is checked in test_point_load_interior_layer_converges.
    The lines=2 model (two stud lines over the webs) gives the same vertical answer by symmetry.
    """
    far = np.abs(Z - 0.5 * L) >= 3.0
    worst = []
    for k in STIFFNESSES:
        st = beam(k, lines, element=element).static(point_loads=[(0.5 * L, -P)])
        v, s, N = newmark_point(SEC, k, L, P, Z)
        ev = abs(-st.deflection(0.5 * L) - v) / v
        es = np.max(np.abs(st.slip(Z) - s)[far]) / np.max(np.abs(s))
        eN = np.max(np.abs(st.axial_force(Z, "steel") - N)[far]) / np.max(N)
        eNc = np.max(np.abs(st.axial_force(Z, "concrete") + N)[far]) / np.max(N)
        worst.append((k, ev, es, eN, eNc))
        assert ev < 1e-3, (k, ev)
        assert es < 1e-3, (k, es)
        assert eN < 1e-3 and eNc < 1e-3, (k, eN, eNc)
    print(f"\npoint load, lines={lines}: k, rel err v_mid, slip, N_steel, N_concrete")
    for row in worst:
        print("  {:.1e}  {:.1e}  {:.1e}  {:.1e}  {:.1e}".format(*row))


def test_point_load_interior_layer_converges():
    # Near the load the max slip error over the whole beam falls as the mesh is refined
    # (k = 1e11, alpha L = 174): the error is resolution of the sign-flip layer, not locking.
    k = 1e11
    errs = []
    for n in (30, 60, 120):
        st = beam(k, n=n).static(point_loads=[(0.5 * L, -P)])
        _, s, _ = newmark_point(SEC, k, L, P, Z)
        errs.append(np.max(np.abs(st.slip(Z) - s)) / np.max(np.abs(s)))
    print("\nslip max error near the load, n = 30/60/120:", errs)
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-3  # 120 elements (25 cm, 1.5 layer widths 1/alpha = 17 cm) reach spec


@pytest.mark.parametrize("lines", [1, 2])
def test_uniform_load_matches_newmark(lines, element):
    """Uniform load: no interior layer, so slip, N and deflection are compared over the
    whole beam, 1e-3 relative (spec).  Measured worst: see the printed table."""
    worst = []
    for k in STIFFNESSES:
        st = beam(k, lines, element=element).static(distributed_load=-Q)
        v, s, N = newmark_uniform(SEC, k, L, Q, Z)
        ev = abs(-st.deflection(0.5 * L) - v) / v
        es = np.max(np.abs(st.slip(Z) - s)) / np.max(np.abs(s))
        eN = np.max(np.abs(st.axial_force(Z, "steel") - N)) / np.max(N)
        eNc = np.max(np.abs(st.axial_force(Z, "concrete") + N)) / np.max(N)
        worst.append((k, ev, es, eN, eNc))
        assert ev < 1e-3 and es < 1e-3 and eN < 1e-3 and eNc < 1e-3, worst[-1]
    print(f"\nuniform load, lines={lines}: k, rel err v_mid, slip, N_steel, N_concrete")
    for row in worst:
        print("  {:.1e}  {:.1e}  {:.1e}  {:.1e}  {:.1e}".format(*row))


def test_signs_under_gravity():
    """Signs (docs/theory.md §1): under gravity the beam sags, the slab is in compression, the steel in
    tension, and the slip at the left support is positive (steel moves further along +z
    than the slab at the interface), as the closed form s(0) = h P/(2 EI0 a^2)(1 - sech) > 0
    says; antisymmetric at the right support."""
    b = beam(1.3e9, lines=2)
    st = ms.BeamResponse(b, b.solve(b.self_weight_load()))
    assert st.deflection(0.5 * L) < 0
    assert st.axial_force(0.5 * L, "concrete") < 0
    assert st.axial_force(0.5 * L, "steel") > 0
    _, s, _ = newmark_uniform(SEC, 1.3e9, L, 9.81 * SEC.mass_per_length, [0.0, L])
    assert s[0] > 0 > s[1]
    assert np.sign(st.slip(0.0)) == 1 and np.sign(st.slip(L)) == -1
    assert st.slip(0.0) == pytest.approx(s[0], rel=1e-3)
    # connector force per unit length = k s
    assert st.connector_force(0.0) == pytest.approx(1.3e9 * st.slip(0.0), rel=1e-12)


# -- limits -------------------------------------------------------------------------------------
def test_limit_no_interaction(element):
    # k -> 0: two independent layers sharing v, deflection P L^3 / (48 EI0).  At k = 1e-2
    # N/m^2 the interaction term is O((alpha L)^2) ~ 1e-11; tolerance 1e-6 covers rounding.
    _, ei0, _, _, _, _ = newmark_constants(SEC, 1.0)
    st = beam(1e-2, element=element).static(point_loads=[(0.5 * L, -P)])
    assert -st.deflection(0.5 * L) == pytest.approx(P * L**3 / (48 * ei0), rel=1e-6)


def test_limit_full_interaction(element):
    # k -> inf: one composite Euler-Bernoulli beam P L^3 / (48 EI_inf).  At k = 1e14 the
    # closed form is 12 beta/(aL)^2 ~ 1e-6 above the limit; tolerance 1e-5.
    _, _, ei_inf, _, _, _ = newmark_constants(SEC, 1.0)
    st = beam(1e14, element=element).static(point_loads=[(0.5 * L, -P)])
    assert -st.deflection(0.5 * L) == pytest.approx(P * L**3 / (48 * ei_inf), rel=1e-5)
    assert abs(st.slip(0.0)) < 1e-9  # m; the slip vanishes


# -- torsion and lateral bending -----------------------------------------------------------------
@pytest.mark.parametrize("element", ["paper", "conforming"])
def test_st_venant_torsion(element):
    # Uniform torsion: Iw = 0 and a vanishing warping-shear constant (Is = 1e-12 m^4, which
    # decouples beta from theta and keeps K regular), so the twist is St Venant's: a midspan
    # torque on fork supports gives theta_mid = T L / (4 G J_total).  The twist is linear,
    # exactly representable by the cubic twist shapes -> agreement to rounding (1e-9).  The
    # layers' shear centres sit at one height so the twist does not bend them laterally.
    # (With Iw = 0 but Is ~ J the exact beta = theta' jumps at the torque; the continuous
    # beta cannot follow, and the twist converges only O(h): 0.9 % stiff at 1 m elements.)
    # This section has no theta'' stiffness, so the exact twist has a kink at the torque:
    # the paper's C0 twist holds it exactly; the conforming element's C1 twist cannot
    # (theory.md section 2.8) and converges O(h): measured -2.7e-3 / -1.4e-3 / -6.8e-4 at
    # 30 / 60 / 120 elements; checked: error < 5e-3 and halving with the element size
    # (ratio 1.8-2.2). A uniform torque (smooth twist) is exact for both (1e-9).
    sec = general_section(Iw=0.0, ys_equal=True, Is=(1e-12, 1e-12))
    T = 1e5
    gj = sec.concrete.material.G * sec.concrete.J + sec.steel.material.G * sec.steel.J
    st = beam(1.3e9, section=sec, element=element).static(torques=[(0.5 * L, T)])
    if element == "paper":
        assert st.twist(0.5 * L) == pytest.approx(T * L / (4 * gj), rel=1e-9)
        assert st.twist(0.25 * L) == pytest.approx(T * L / (8 * gj), rel=1e-9)
    else:
        errs = [
            abs(
                beam(1.3e9, section=sec, n=n).static(torques=[(0.5 * L, T)]).twist(0.5 * L)
                / (T * L / (4 * gj))
                - 1.0
            )
            for n in (30, 60, 120)
        ]
        assert errs[0] < 5e-3
        assert 1.8 < errs[0] / errs[1] < 2.2 and 1.8 < errs[1] / errs[2] < 2.2
    assert abs(st.deflection(0.5 * L)) < 1e-15 and abs(st.lateral(0.5 * L)) < 1e-15
    uni = beam(1.3e9, section=sec, element=element).static(distributed_torque=T / L)
    assert uni.twist(0.5 * L) == pytest.approx(T * L / (8 * gj), rel=1e-9)


@pytest.mark.parametrize("element", ["paper", "conforming"])
def test_benscoter_warping_torsion(element):
    """Warping torsion (Iw > 0) of a general section whose layer shear centres share one
    height: the FE twist converges to the Benscoter solution.  Paper element: tolerance 1e-3
    at 30 elements (measured 4.0e-5 / 3.1e-6 / 1.1e-7 at 30 / 60 / 120 elements: the warping
    layer near the load is only partly resolved by 1 m elements) and a falling error under
    refinement.  Conforming element: no theta'' stiffness here (equal shear-centre heights),
    the exact theta' jumps at the torque and the C1 twist converges O(h) (theory.md 2.8):
    measured 2.2e-3 / 1.1e-3 / 5.5e-4; tolerance 3e-3 at 30 elements, falling."""
    sec = general_section(Iw=2.4e-4, ys_equal=True)
    T = 1e5
    ref = benscoter_twist((sec.concrete, sec.steel), T, L)
    errs = [
        abs(
            beam(1.3e9, section=sec, n=n, element=element)
            .static(torques=[(0.5 * L, T)])
            .twist(0.5 * L)
            - ref
        )
        / ref
        for n in (30, 60, 120)
    ]
    gj = sum(layer.material.G * layer.J for layer in (sec.concrete, sec.steel))
    print(
        "\nBenscoter: theta_mid / St Venant = %.4f; FE rel err n=30/60/120:"
        % (ref * 4 * gj / (T * L)),
        errs,
    )
    assert errs[0] < (1e-3 if element == "paper" else 3e-3)
    assert errs[0] > errs[1] > errs[2]


PAPER_C0_TWIST = pytest.mark.xfail(
    strict=True,
    reason=(
        "element.c interpolates theta_z with C0 cubics, but the energy holds theta_z'' through the "
        "layers' lateral curvature w'' - e_r theta_z'' (e_r = ys_r - y_ref, theory §2.4).  Kinks at "
        "the nodes cost nothing, so the FE drops the sum E I_y e_r^2 theta''^2 (3.0e8 N m^4 for "
        "the reference section, 6x the steel's E I_w) and converges to the twist without it: "
        "+2.65% at midspan under a midspan torque, not falling with refinement."
    ),
)


@pytest.mark.parametrize("element", [pytest.param("paper", marks=PAPER_C0_TWIST), "conforming"])
def test_twist_with_layer_shear_centre_offsets(element):
    """Reference section, midspan torque: the Benscoter ODE including the term
    sum_r E I_y,r e_r^2 theta''^2 that the lateral curvature of each layer brings in.  The
    conforming element (theta_z C1) holds it: measured 4.2e-8 at 60 elements; asserted 1e-6
    (the paper layout stays a documented strict xfail)."""
    sec = SEC
    T = 1e5
    lay = (sec.concrete, sec.steel)
    EIe = sum(layer.EI_y * (layer.ys - sec.y_ref) ** 2 for layer in lay)
    ref = benscoter_twist(lay, T, L, EIe)
    th = beam(1.3e9, lines=1, n=60, element=element).static(torques=[(0.5 * L, T)]).twist(0.5 * L)
    assert th == pytest.approx(ref, rel=1e-6 if element == "conforming" else 1e-3)


def test_lateral_point_load(element):
    # Lateral load at the reference height y_ref: w_mid = P L^3 / (48 sum E I_y) and no
    # twist.  w is quintic Hermite, the exact w is cubic: agreement to rounding (1e-9).
    # A uniform lateral load q: w_mid = 5 q L^4 / (384 sum E I_y), w quartic: exact (1e-9).
    for lines in (1, 2):
        st = beam(1.3e9, lines=lines, element=element).static(lateral_loads=[(0.5 * L, P)])
        eiy = SEC.concrete.material.E * SEC.concrete.Iy + SEC.steel.material.E * SEC.steel.Iy
        assert st.lateral(0.5 * L) == pytest.approx(P * L**3 / (48 * eiy), rel=1e-9)
        gj = sum(layer.material.G * layer.J for layer in (SEC.concrete, SEC.steel))
        # "no twist": below 1e-9 of what the same load with a 1 m lever arm would give
        # (measured 4e-15 rad, rounding)
        assert np.max(np.abs(st.twist(Z))) < 1e-9 * P * 1.0 * L / (4 * gj)
        uni = beam(1.3e9, lines=lines, element=element).static(distributed_lateral_load=Q)
        assert uni.lateral(0.5 * L) == pytest.approx(5 * Q * L**4 / (384 * eiy), rel=1e-9)


@pytest.mark.parametrize("element", ["paper", "conforming"])
def test_eccentric_vertical_load_twists_about_shear_centre(element):
    """Layers with their shear centres at x_s = 0.1 m off their centroids (x_c = 0), St Venant
    torsion (Iw = 0, equal shear-centre heights).  The section puts the reference axis at the
    shear centre (x_ref = sum EI_x x_s / sum EI_x = 0.1 m).  A vertical load there gives no
    twist and Newmark's deflection; the same load at the centroid twists the beam by
    T = P (x_c - x_s): theta_mid = T L / (4 G J) (twist linear -> exact, 1e-9) with the
    deflection at the shear centre unchanged (1e-9).  The conforming element's C1 twist
    cannot hold the kink of this section's twist (no theta'' stiffness, theory.md 2.8): its
    twist is 2.7e-3 low at 30 elements (bound 5e-3), the rest as for the paper layout."""
    xs = 0.1
    sec = general_section(Iw=0.0, xs=xs, ys_equal=True, Is=(1e-12, 1e-12))
    assert sec.x_ref == pytest.approx(xs, rel=1e-12)
    gj = sum(layer.material.G * layer.J for layer in (sec.concrete, sec.steel))
    b = beam(1.3e9, section=sec, element=element)
    at_sc = b.static(point_loads=[(0.5 * L, -P, xs)])
    assert abs(at_sc.twist(0.5 * L)) < 1e-9 * P * xs * L / (4 * gj)
    v_ref = newmark_point(sec, 1.3e9, L, P, 0.0)[0]
    assert -at_sc.deflection(0.5 * L) == pytest.approx(v_ref, rel=1e-6)  # measured 1e-9
    at_c = b.static(point_loads=[(0.5 * L, -P, 0.0)])
    assert at_c.twist(0.5 * L) == pytest.approx(
        -P * (0.0 - xs) * L / (4 * gj), rel=1e-9 if element == "paper" else 5e-3
    )
    assert at_c.deflection(0.5 * L) == pytest.approx(at_sc.deflection(0.5 * L), rel=1e-9)


PAPER_REFERENCE_AXIS = pytest.mark.xfail(
    strict=True,
    reason=(
        "same cause as test_twist_with_layer_shear_centre_offsets: with the reference axis off "
        "the shear centre (a_r = xs_r - x_ref != 0) the layer curvature v'' + a_r theta_z'' holds "
        "theta_z'' of the C0 twist; kinks of theta_z at nodes soften the bending for free and a "
        "load through the shear centre twists the beam (-2.4e-5 rad, half the twist of a 0.1 m "
        "eccentricity)."
    ),
)


@pytest.mark.parametrize(
    "element", [pytest.param("paper", marks=PAPER_REFERENCE_AXIS), "conforming"]
)
def test_reference_axis_choice_does_not_change_the_physics(element):
    """The same section with the reference axis moved to the centroids (x_ref = 0) is only a
    change of variables v = v_s - x_s theta: a load through the shear centre still must not
    twist the beam, and the deflection at the shear centre (v + x_s theta) is unchanged."""
    xs = 0.1
    sec = general_section(Iw=0.0, xs=xs, ys_equal=True, Is=(1e-12, 1e-12))
    gj = sum(layer.material.G * layer.J for layer in (sec.concrete, sec.steel))
    st = beam(1.3e9, section=sec.with_reference_axis(0.0, sec.y_ref), element=element).static(
        point_loads=[(0.5 * L, -P, xs)]
    )
    assert abs(st.twist(0.5 * L)) < 1e-3 * P * xs * L / (4 * gj)
    at_sc = beam(1.3e9, section=sec, element=element).static(point_loads=[(0.5 * L, -P, xs)])
    v_sc = st.deflection(0.5 * L) + xs * st.twist(0.5 * L)
    assert v_sc == pytest.approx(at_sc.deflection(0.5 * L), rel=1e-6)


# -- mesh convergence -------------------------------------------------------------------------
def test_deflection_convergence_order():
    """Uniform load, k = 1e8 N/m^2 (alpha L = 5.5): the midspan deflection error falls as
    n^-p.  Expected p = 6: the cubic axial fields give an O(h^3) energy-norm error and a
    linear functional of the solution converges at twice that (v is quintic, O(h^4)).
    Fitted on n = 4..12 (above the rounding floor ~1e-11; even n keep midspan on a node
    pattern of one kind); accepted 5.5 <= p <= 6.8 (measured 6.0)."""
    k = 1e8
    ns = np.array([4, 6, 8, 12])
    v_ref = newmark_uniform(SEC, k, L, Q, 0.0)[0]
    err = [
        abs(-beam(k, n=int(n)).static(distributed_load=-Q).deflection(0.5 * L) - v_ref) / v_ref
        for n in ns
    ]
    p = -np.polyfit(np.log(ns), np.log(err), 1)[0]
    print("\ndeflection error", err, f"observed order {p:.2f}")
    assert 5.5 <= p <= 6.8


# -- bad input ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs,exc,name",
    [
        (dict(spans=[0.0]), ValueError, "spans"),
        (dict(spans=[-30.0]), ValueError, "spans"),
        (dict(spans=[]), ValueError, "spans"),
        (dict(spans=[np.nan]), ValueError, "spans"),
        (dict(spans=[np.inf]), ValueError, "spans"),
        (dict(elements_per_span=0), ValueError, "elements_per_span"),
        (dict(elements_per_span=-3), ValueError, "elements_per_span"),
        (dict(elements_per_span=2.5), TypeError, "elements_per_span"),
        (dict(damping_ratio=-0.1), ValueError, "damping_ratio"),
        (dict(damping_ratio=np.nan), ValueError, "damping_ratio"),
        (dict(nonstructural_mass=-1.0), ValueError, "nonstructural_mass"),
        (dict(section="reference"), TypeError, "section"),
        (dict(connection=1.3e9), TypeError, "connection"),
    ],
)
def test_beam_bad_input(kwargs, exc, name):
    with pytest.raises(exc, match=name):
        ms.TrackBeam(**kwargs)


@pytest.mark.parametrize(
    "kwargs,exc,name",
    [
        (dict(stiffness=-1.0), ValueError, "stiffness"),
        (dict(stiffness=np.nan), ValueError, "stiffness"),
        (dict(stiffness=np.inf), ValueError, "stiffness"),
        (dict(stiffness="stiff"), TypeError, "stiffness"),
        (dict(lines=3), ValueError, "lines"),
    ],
)
def test_connection_bad_input(kwargs, exc, name):
    with pytest.raises(exc, match=name):
        ms.Connection(**kwargs)


def test_load_bad_input():
    b = beam(1.3e9)
    with pytest.raises(ValueError, match="off the beam"):
        b.static(point_loads=[(31.0, -P)])
    with pytest.raises(ValueError, match="off the beam"):
        b.static(point_loads=[(-0.5, -P)])
    with pytest.raises(ValueError, match="point_loads"):
        b.static(point_loads=[(15.0, np.nan)])
    with pytest.raises(ValueError, match="point_loads"):
        b.static(point_loads=[(np.inf, -P)])
    with pytest.raises(TypeError, match="point_loads"):
        b.static(point_loads=[(15.0, "heavy")])
    with pytest.raises(ValueError, match="point_loads"):
        b.static(point_loads=[(15.0,)])
    with pytest.raises(ValueError, match="lateral_loads"):
        b.static(lateral_loads=[(15.0, P, np.nan)])
    with pytest.raises(ValueError, match="torques"):
        b.static(torques=[(15.0, 1.0, 2.0)])
    with pytest.raises(ValueError, match="distributed_load"):
        b.static(distributed_load=np.inf)
    st = b.static(point_loads=[(15.0, -P)])
    with pytest.raises(ValueError, match="off the beam"):
        st.deflection(40.0)
    with pytest.raises(ValueError, match="layer"):
        st.axial_force(15.0, "timber")
    with pytest.raises(ValueError, match="line"):
        st.slip(15.0, line=5)
    with pytest.raises(ValueError, match="n "):
        b.modes(0)
    with pytest.raises(ValueError, match="method"):
        b.modes(3, method="arpack")


def test_slip_at_a_joint_reads_the_span_asked_for():
    """Two simply supported spans in series, each loaded at its own midspan: by symmetry of
    each span the slip at its right end is minus that at its left end (1e-12: round-off),
    so at the joint z = 30 m span 0 and span 1 differ; without span= the span starting at
    the joint is read."""
    import monoslip as ms

    b = ms.TrackBeam(spans=[30.0, 30.0], elements_per_span=10)
    st = b.static(point_loads=[(15.0, -100e3), (45.0, -50e3)])
    s0 = float(st.slip(30.0, span=0))
    s1 = float(st.slip(30.0, span=1))
    assert s0 == pytest.approx(-float(st.slip(0.0)), rel=1e-12)
    assert s1 == pytest.approx(-float(st.slip(60.0)), rel=1e-12)
    assert s0 == pytest.approx(-2.0 * s1, rel=1e-9)  # the loads are 100 kN and 50 kN
    assert float(st.slip(30.0)) == s1
    with pytest.raises(ValueError, match=r"span = 0: a station z lies outside"):
        st.slip(40.0, span=0)
