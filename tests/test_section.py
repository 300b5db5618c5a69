"""Section properties of CompositeSection.box against hand formulas written here.

Box (thin-walled, on the plate mid-lines): mid-line half-width xm = (b - tw)/2, flange
mid-lines at yb = tb/2 and yt = D - tf/2, cell height d = yt - yb, A_m = 2 xm d,
oint ds/t = 2 xm/tf + 2 xm/tb + 2 d/tw.

Warping function of the closed cell (Benscoter): omega(s) = int (rho - psi/t) ds with
psi = 2 A_m / oint ds/t, rho the arm of the mid-line tangent about the pole (0, ys), path
counter-clockwise (top flange towards -x, left web down, bottom flange towards +x, right
web up).  rho is constant on each wall: c_t = yt - ys (top), xm (webs), c_b = ys - yb
(bottom), so omega is linear on each wall.  With p_t = c_t - psi/tf, p_w = xm - psi/tw,
p_b = c_b - psi/tb and omega odd in x (it vanishes at x = 0 on both flanges, which closes
the cell because A_m = psi oint ds/t / 2):
    top flange omega = -p_t x,  bottom flange omega = p_b x,
    left web   omega = p_t xm + p_w (yt - y),  right web the negative.
The shear centre is the pole that makes omega orthogonal to x:  oint omega x t ds = 0 gives
    (2 xm/3)(c_b tb - c_t tf) = tw d (c_t - c_b - psi (1/tf - 1/tb)),
linear in ys.  I_w = oint omega^2 t ds, I_p(shear centre) = oint rho^2 t ds.
For equal flanges (tf = tb) it integrates to
    I_w = bm^2 d^2 (d tf - bm tw)^2 (bm tf + d tw) / (24 (bm tw + d tf)^2),  bm = 2 xm,
and for one wall thickness t everywhere to the published rectangular hollow section value
    I_w = bm^2 d^2 t (bm - d)^2 / (24 (bm + d))
(Kollbrunner & Basler, Torsion in Structures; also the value section programs use for RHS),
which the tests check.
"""

from __future__ import annotations

import numpy as np
import pytest

import monoslip as ms
from monoslip.model.section import _single_cell_box

B, TS, D, TF, TB, TW = 0.85, 0.30, 1.30, 0.020, 0.025, 0.016


def box_closed_form(b, D, tf, tb, tw):
    xm, yb, yt = 0.5 * (b - tw), 0.5 * tb, D - 0.5 * tf
    d = yt - yb
    Am = 2 * xm * d
    oint = 2 * xm / tf + 2 * xm / tb + 2 * d / tw
    J = 4 * Am**2 / oint
    psi = 2 * Am / oint

    # shear centre: linear equation in ys (c_t = yt - ys, c_b = ys - yb)
    def residual(ys):
        ct, cb = yt - ys, ys - yb
        return (2 * xm / 3) * (cb * tb - ct * tf) - tw * d * (ct - cb - psi * (1 / tf - 1 / tb))

    r0, r1 = residual(0.0), residual(1.0)
    ys = -r0 / (r1 - r0)
    ct, cb = yt - ys, ys - yb
    pt, pw, pb = ct - psi / tf, xm - psi / tw, cb - psi / tb
    A_, B_ = pt * xm, -pb * xm  # omega at the top and bottom of the left web
    Iw = (2 * xm**3 / 3) * (pt**2 * tf + pb**2 * tb) + 2 * tw * d * (A_**2 + A_ * B_ + B_**2) / 3
    Ip = ct**2 * tf * 2 * xm + cb**2 * tb * 2 * xm + 2 * xm**2 * tw * d
    omega = dict(
        top=lambda x: -pt * x, bottom=lambda x: pb * x, left=lambda y: pt * xm + pw * (yt - y)
    )
    return dict(J=J, ys=ys, Iw=Iw, Ip=Ip, omega=omega, xm=xm, yb=yb, yt=yt, d=d)


def test_box_areas_centroid_and_second_moments():
    # outer rectangle minus the void (another decomposition than the code's four plates);
    # both are exact for the plate rectangles -> agreement to rounding (1e-12)
    sec = ms.CompositeSection.box(
        width=B, slab_thickness=TS, box_depth=D, top_flange=TF, bottom_flange=TB, web=TW
    )
    st = sec.steel
    hv, bv = D - TF - TB, B - 2 * TW  # void
    A = B * D - bv * hv
    Sy = B * D**2 / 2 - bv * hv * (TB + hv / 2)
    yc = Sy / A
    Ix_base = B * D**3 / 3 - (bv * hv**3 / 12 + bv * hv * (TB + hv / 2) ** 2)
    Iy = D * B**3 / 12 - hv * bv**3 / 12
    assert st.A == pytest.approx(A, rel=1e-12)
    assert st.yc == pytest.approx(yc, rel=1e-12)
    assert st.xc == pytest.approx(0.0, abs=1e-15)
    assert st.Ix == pytest.approx(Ix_base - A * yc**2, rel=1e-12)
    assert st.Iy == pytest.approx(Iy, rel=1e-12)
    # slab: solid rectangle on top of the box
    c = sec.concrete
    assert c.A == pytest.approx(B * TS, rel=1e-12)
    assert c.yc == pytest.approx(D + TS / 2, rel=1e-12)
    assert c.Ix == pytest.approx(B * TS**3 / 12, rel=1e-12)
    assert c.Iy == pytest.approx(TS * B**3 / 12, rel=1e-12)
    r = TS / B
    assert c.J == pytest.approx(B * TS**3 * (1 / 3 - 0.21 * r * (1 - r**4 / 12)), rel=1e-12)
    cc = (B**2 - TS**2) / (B**2 + TS**2)
    # I_w = int (c x y)^2 dA = c^2 (b^3/12)(t^3/12)
    assert c.Iw == pytest.approx(cc**2 * B**3 * TS**3 / 144, rel=1e-12)
    assert c.Is == pytest.approx(c.Ix + c.Iy - c.J, rel=1e-12)
    assert sec.y_top == pytest.approx(D + TS)


def test_composite_properties():
    sec = ms.CompositeSection.reference()
    c, s = sec.concrete, sec.steel
    assert sec.h == pytest.approx(c.yc - s.yc)
    ea1, ea2 = 3.45e10 * c.A, 2.06e11 * s.A
    ei0 = 3.45e10 * c.Ix + 2.06e11 * s.Ix
    ea_star = ea1 * ea2 / (ea1 + ea2)
    assert sec.EA_star == pytest.approx(ea_star, rel=1e-12)
    assert sec.EI0 == pytest.approx(ei0, rel=1e-12)
    assert sec.EI_inf == pytest.approx(ei0 + ea_star * sec.h**2, rel=1e-12)
    # EI_inf is also the transformed-section second moment about the composite neutral axis
    yn = (ea1 * c.yc + ea2 * s.yc) / (ea1 + ea2)
    ei_tr = ei0 + ea1 * (c.yc - yn) ** 2 + ea2 * (s.yc - yn) ** 2
    assert sec.EI_inf == pytest.approx(ei_tr, rel=1e-12)
    k = 1.3e9
    assert sec.alpha(k) == pytest.approx(np.sqrt(k * (1 / ea_star + sec.h**2 / ei0)), rel=1e-12)
    assert sec.mass_per_length == pytest.approx(2600 * c.A + 7850 * s.A, rel=1e-12)
    # reference axis: where a lateral force does not twist, sum EI_y y_s / sum EI_y
    assert sec.y_ref == pytest.approx(
        (c.EI_y * c.ys + s.EI_y * s.ys) / (c.EI_y + s.EI_y), rel=1e-12
    )
    assert sec.x_ref == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("tf,tb", [(TF, TB), (0.040, 0.012), (0.020, 0.020)])
def test_box_torsion_and_shear_centre(tf, tb):
    """Bredt's J exact (same mid-line formula, 1e-12); the shear centre, I_w, I_s and the
    warping at the stud lines come from a 400-points-per-wall midpoint discretisation in the
    code: agreement 1e-5 (midpoint rule, O(n^-2) ~ 1e-6 measured)."""
    layer, omega_at = _single_cell_box(ms.model.section.Q345, B, D, tf, tb, TW)
    cf = box_closed_form(B, D, tf, tb, TW)
    assert layer.J == pytest.approx(cf["J"], rel=1e-12)
    assert layer.ys == pytest.approx(cf["ys"], rel=1e-5)
    assert layer.Iw == pytest.approx(cf["Iw"], rel=1e-5)
    assert layer.Is == pytest.approx(cf["Ip"] - cf["J"], rel=1e-5)
    for x in (0.1, 0.3, cf["xm"]):
        assert omega_at(x) == pytest.approx(cf["omega"]["top"](x), rel=1e-4, abs=1e-7)
    if tf == tb:
        # symmetric box: shear centre at mid-height and the published I_w
        bm, d = 2 * cf["xm"], cf["d"]
        assert cf["ys"] == pytest.approx(0.5 * (cf["yb"] + cf["yt"]), rel=1e-12)
        assert cf["Iw"] == pytest.approx(
            bm**2
            * d**2
            * (d * tf - bm * TW) ** 2
            * (bm * tf + d * TW)
            / (24 * (bm * TW + d * tf) ** 2),
            rel=1e-12,
        )
    else:
        # unequal flanges: the shear centre moves towards the heavier flange
        mid = 0.5 * (cf["yb"] + cf["yt"])
        assert (cf["ys"] - mid) * (tf - tb) > 0


def test_uniform_thickness_box_matches_published_warping_constant():
    # one thickness for all walls: I_w = bm^2 d^2 t (bm - d)^2 / (24 (bm + d)); code
    # discretisation 1e-5 (measured ~1e-6)
    t = 0.018
    layer, _ = _single_cell_box(ms.model.section.Q345, B, D, t, t, t)
    bm, d = B - t, D - t
    assert layer.Iw == pytest.approx(bm**2 * d**2 * t * (bm - d) ** 2 / (24 * (bm + d)), rel=1e-5)
    assert layer.J == pytest.approx(4 * (bm * d) ** 2 / (2 * (bm + d) / t), rel=1e-12)
    assert layer.ys == pytest.approx(D / 2, rel=1e-9)


def test_warping_function_orthogonality():
    """The closed-form omega (pole at the shear centre) integrated on a fine mid-line grid:
    oint omega t ds = 0 (normalised), oint omega x t ds = 0 (pole = shear centre),
    oint omega y t ds = 0 (symmetry), and its sum of squares reproduces I_w.  Midpoint rule
    with 20000 points per wall: 1e-8 of the natural scale."""
    cf = box_closed_form(B, D, TF, TB, TW)
    xm, yb, yt, d = cf["xm"], cf["yb"], cf["yt"], cf["d"]
    n = 20000
    u = (np.arange(n) + 0.5) / n
    xs_t, xs_b = xm - 2 * xm * u, -xm + 2 * xm * u
    ys_l = yt - d * u
    walls = [  # (x, y, omega, t, ds)
        (xs_t, np.full(n, yt), cf["omega"]["top"](xs_t), TF, 2 * xm / n),
        (np.full(n, -xm), ys_l, cf["omega"]["left"](ys_l), TW, d / n),
        (xs_b, np.full(n, yb), cf["omega"]["bottom"](xs_b), TB, 2 * xm / n),
        (np.full(n, xm), ys_l, -cf["omega"]["left"](ys_l), TW, d / n),
    ]
    x = np.concatenate([w[0] for w in walls])
    y = np.concatenate([w[1] for w in walls])
    om = np.concatenate([w[2] for w in walls])
    tds = np.concatenate([np.full(n, w[3] * w[4]) for w in walls])
    scale = np.sqrt(np.sum(om**2 * tds) * np.sum(tds))
    assert abs(np.sum(om * tds)) < 1e-8 * scale
    assert abs(np.sum(om * x * tds)) < 1e-8 * scale * xm
    assert abs(np.sum(om * (y - cf["ys"]) * tds)) < 1e-8 * scale * d
    assert np.sum(om**2 * tds) == pytest.approx(cf["Iw"], rel=1e-7)
    # omega is continuous round the cell (corners)
    assert cf["omega"]["top"](-xm) == pytest.approx(cf["omega"]["left"](yt), rel=1e-12)
    assert cf["omega"]["left"](yb) == pytest.approx(cf["omega"]["bottom"](-xm), rel=1e-12)


def test_stud_lines_of_the_box():
    sec = ms.CompositeSection.reference()
    cf = box_closed_form(B, D, TF, TB, TW)
    cc = (B**2 - TS**2) / (B**2 + TS**2)
    assert len(sec.stud_lines) == 2
    assert sum(s.share for s in sec.stud_lines) == pytest.approx(1.0)
    for line in sec.stud_lines:
        assert abs(line.x) == pytest.approx(cf["xm"], rel=1e-12)  # over the webs
        assert line.y == pytest.approx(D)  # at the interface
        assert line.omega_steel == pytest.approx(cf["omega"]["top"](line.x), rel=1e-4)
        # slab omega = c (x - xc)(y - yc) at the slab's bottom face
        assert line.omega_concrete == pytest.approx(cc * line.x * (-TS / 2), rel=1e-12)


@pytest.mark.parametrize(
    "kwargs,name",
    [
        (dict(width=0.0), "width"),
        (dict(width=-1.0), "width"),
        (dict(slab_thickness=np.nan), "slab_thickness"),
        (dict(box_depth=np.inf), "box_depth"),
        (dict(top_flange=-0.01), "top_flange"),
        (dict(web=0.5), "web"),
        (dict(top_flange=0.7, bottom_flange=0.7), "box_depth"),
    ],
)
def test_box_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ms.CompositeSection.box(**kwargs)


def test_layer_and_material_bad_input():
    mat = ms.Material(E=2.06e11, nu=0.3, rho=7850)
    good = dict(
        material=mat,
        A=0.08,
        Ix=0.02,
        Iy=0.01,
        J=0.02,
        Iw=2e-4,
        Is=3e-3,
        Ip=0.03,
        xc=0.0,
        yc=0.6,
        xs=0.0,
        ys=0.6,
    )
    with pytest.raises(ValueError, match="LayerProperties.A"):
        ms.LayerProperties(**{**good, "A": 0.0})  # a layer with no area
    with pytest.raises(ValueError, match="LayerProperties.Ix"):
        ms.LayerProperties(**{**good, "Ix": -1.0})
    with pytest.raises(ValueError, match="LayerProperties.yc"):
        ms.LayerProperties(**{**good, "yc": np.nan})
    with pytest.raises(TypeError, match="LayerProperties.J"):
        ms.LayerProperties(**{**good, "J": "0.02"})
    with pytest.raises(ValueError, match="Material.E"):
        ms.Material(E=-1.0, nu=0.3, rho=7850)
    with pytest.raises(ValueError, match="Material.nu"):
        ms.Material(E=1.0, nu=0.5, rho=7850)
    with pytest.raises(ValueError, match="Material.rho"):
        ms.Material(E=1.0, nu=0.3, rho=np.inf)
    steel = ms.LayerProperties(**good)
    with pytest.raises(ValueError, match="concrete centroid"):
        ms.CompositeSection(concrete=steel, steel=steel)
