"""An independent peer: the same composite beam built in OpenSeesPy (2D).

Peer model.  Each layer is a line of elasticBeamColumn elements at its own centroid (E, A, I
and consistent mass rho A of that layer).  At every station the two centroid nodes share
their vertical displacement and rotation (equalDOF 2, 3: no separation, one slope), and a
twoNodeLink between them carries the connection as a longitudinal (local shear) spring of
stiffness k * dz (k dz / 2 at the ends).  The link is the rigid lever between the centroid
nodes: its shear deformation is u_steel - u_slab - h theta, the interface slip s (with a
common rotation the slip does not depend on where along the lever the spring sits), so it
plays the role of the rigid links to interface nodes plus a zeroLength spring, without
chaining constraints (OpenSees' Transformation handler cannot have a node that is retained by
one constraint and constrained by another).  Supports as ours: steel centroid held
vertically at both ends and axially at the left.

What explains the difference.  The peer's layer elements are exact for a layer under nodal
loads, but it lumps the distributed connection into nodal springs (trapezoidal rule), an
O(dz^2) error.  Ours converges at O(h^6) and is 1e-8 from Newmark's closed form at 30
elements (test_beam_static.py).  So the peer must approach our answer as dz^2: the test
measures the order on 30/60/120 elements and checks the Richardson extrapolation of the peer
against ours.
"""

from __future__ import annotations

import numpy as np
import pytest

try:  # OpenSeesPy raises RuntimeError (not ImportError) when libblas/liblapack are missing
    ops = pytest.importorskip("openseespy.opensees")
except RuntimeError as exc:  # pragma: no cover - depends on the machine
    pytest.skip(f"openseespy cannot load: {exc}", allow_module_level=True)

import monoslip as ms

L = 30.0
P = 100e3
K = 1.3e9  # N/m^2, the default connection (alpha L = 20)
SEC = ms.CompositeSection.reference()


def opensees_beam(n, k=K, n_modes=4):
    """(midspan deflection [m], slip at the left support [m], lowest in-plane frequencies
    [Hz]) of the peer with n elements per layer."""
    c, s = SEC.concrete, SEC.steel
    h = c.yc - s.yc
    ops.wipe()
    ops.model("basic", "-ndm", 2, "-ndf", 3)
    dz = L / n
    S = lambda i: 2 * i + 1  # noqa: E731  steel centroid node
    C = lambda i: 2 * i + 2  # noqa: E731  slab centroid node
    for i in range(n + 1):
        ops.node(S(i), i * dz, s.yc)
        ops.node(C(i), i * dz, c.yc)
        ops.equalDOF(S(i), C(i), 2, 3)
    ops.fix(S(0), 1, 1, 0)
    ops.fix(S(n), 0, 1, 0)
    ops.geomTransf("Linear", 1)
    for i in range(n):
        for tag, node, lay in ((10 * i + 1, S, s), (10 * i + 2, C, c)):
            ops.element(
                "elasticBeamColumn",
                tag,
                node(i),
                node(i + 1),
                lay.A,
                lay.material.E,
                lay.Ix,
                1,
                "-mass",
                lay.material.rho * lay.A,
                "-cMass",
            )
    shear_dist = (SEC.stud_lines[0].y - s.yc) / h  # spring at the interface height
    for i in range(n + 1):
        trib = dz * (0.5 if i in (0, n) else 1.0)
        ops.uniaxialMaterial("Elastic", 100 + i, k * trib)
        ops.element(
            "twoNodeLink",
            100000 + i,
            S(i),
            C(i),
            "-mat",
            100 + i,
            "-dir",
            2,
            "-shearDist",
            shear_dist,
        )
    ops.timeSeries("Linear", 1)
    ops.pattern("Plain", 1, 1)
    ops.load(S(n // 2), 0.0, -P, 0.0)
    ops.constraints("Transformation")
    ops.numberer("RCM")
    ops.system("BandGeneral")
    ops.algorithm("Linear")
    ops.integrator("LoadControl", 1.0)
    ops.analysis("Static")
    assert ops.analyze(1) == 0
    v = ops.nodeDisp(S(n // 2), 2)
    slip = ops.nodeDisp(S(0), 1) - ops.nodeDisp(C(0), 1) - h * ops.nodeDisp(S(0), 3)
    ops.wipeAnalysis()
    ops.remove("loadPattern", 1)
    ops.constraints("Transformation")
    ops.numberer("RCM")
    ops.system("BandGeneral")
    lam = np.array(ops.eigen(n_modes))
    ops.wipe()
    return v, slip, np.sqrt(lam) / (2 * np.pi)


@pytest.fixture(scope="module")
def ours():
    b = ms.TrackBeam(
        spans=[L],
        section=SEC,
        connection=ms.Connection(stiffness=K, lines=1),
        elements_per_span=30,
        axial_inertia=True,
        rotary_inertia=False,
    )
    st = b.static(point_loads=[(0.5 * L, -P)])
    m = b.modes(14)
    # in-plane modes (vertical bending and axial) -- the peer is 2D
    f = np.array([fr for fr, e in zip(m.frequencies, m.energy_fractions) if e[0] + e[3] > 0.99])
    return st.deflection(0.5 * L), st.slip(0.0), f[:4]


@pytest.fixture(scope="module")
def peers():
    return {n: opensees_beam(n) for n in (30, 60, 120)}


def test_peer_converges_to_our_answer_at_second_order(ours, peers):
    v0, s0, f0 = ours
    rows = []
    for n, (v, s, f) in peers.items():
        rows.append((n, (v - v0) / v0, (s - s0) / s0, *((f - f0) / f0)))
    print(f"\npeer - ours, relative: n, v_mid, end slip, f1..f4 (ours f = {np.round(f0, 4)} Hz)")
    for r in rows:
        print(f"  {r[0]:4d} " + " ".join(f"{x:+.2e}" for x in r[1:]))
    e = np.abs(np.array([r[1:] for r in rows]))
    # 30 elements: the peer is within its O(dz^2) lumping error of ours -- 1e-3 for the
    # deflection (measured 8.4e-4), 1e-4 for the end slip (1.9e-5), 2e-3 for f1..f4 (1.3e-3)
    assert e[0, 0] < 1e-3 and e[0, 1] < 1e-4 and np.all(e[0, 2:] < 2e-3)
    # observed order on 30 -> 60 -> 120 for the deflection, f1, f2 and f4: 2 (1.8..2.2)
    for col in (0, 2, 3, 5):
        p = np.log2(e[:-1, col] / e[1:, col])
        assert np.all((1.8 < p) & (p < 2.2)), (col, p)
    # the end slip converges too (its error is small already: 1.9e-5 -> 1.1e-6)
    assert e[2, 1] < e[1, 1] < e[0, 1]


def test_richardson_extrapolated_peer_matches_ours(ours, peers):
    # Removing the dz^2 term from the 60/120-element peer leaves O(dz^4): the extrapolated
    # peer must match ours to 1e-5 (measured ~1e-7 for v, 3e-7 for f1).
    v0, s0, f0 = ours
    (v1, s1, f1), (v2, s2, f2) = peers[60], peers[120]
    vr = v2 + (v2 - v1) / 3
    fr = f2 + (f2 - f1) / 3
    sr = s2 + (s2 - s1) / 3
    print(
        f"\nRichardson(60, 120) - ours: v {(vr - v0) / v0:.1e}, slip {(sr - s0) / s0:.1e}, f {np.array2string((fr - f0) / f0, precision=1)}"
    )
    assert vr == pytest.approx(v0, rel=1e-5)
    assert sr == pytest.approx(s0, rel=1e-5)
    assert np.allclose(fr, f0, rtol=1e-5, atol=0.0)
