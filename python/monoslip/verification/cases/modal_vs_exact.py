"""Verification cases of the modal and partitioned methods against the exact stepper (family
``modal_vs_exact``): every mode, truncation with and without the static correction, and
the partitioned iteration's convergence."""

from __future__ import annotations

from monoslip.crossing.run import simulate
from monoslip.crossing.scenario import Scenario
from monoslip.model import channels

from .._framework import Check, case
from .harness import hitachi_crossing, rel_diff, ss_beam


def _small(k=1e9, elements=6, span=12.0, damping_ratio=0.02):
    return ss_beam(damping_ratio, k=k, elements=elements, span=span, lines=2, axial_inertia=True)


@case("modal_vs_exact", "modal with every mode equals exact")
def modal_all_modes(quick: bool) -> list:
    """With every mode, R = K^-1 - Phi W^-2 Phi' vanishes: the modal stepper is the exact
    model in another basis (Hitachi car at 20 m/s on a 10 m span, 4 elements)."""
    out = []
    for k in (1e9,) if quick else (1e8, 1e9, 1e11):
        beam = _small(k=k, elements=4, span=10.0)
        kw = hitachi_crossing(tail=0.3)
        exact = simulate(Scenario(beam, **kw))
        modal = simulate(Scenario(beam, method="modal", n_modes=beam.n_dof, **kw))
        for c in (
            "beam.midspan.v",
            "beam.left_support.slip",
            "beam.midspan.v_acc",
            "car0.floor.mid.ay",
            "tyres.force",
        ):
            out.append(
                Check(
                    "modal_vs_exact",
                    f"all {beam.n_dof} modes, k {k:.0e} N/m^2",
                    f"{c} max|diff| / peak [-]",
                    rel_diff(modal.channel(c), exact.channel(c)),
                    0.0,
                    1e-7,
                    mode="abs",
                    note="same equations in another basis: measured 1e-12 "
                    "(displacements, forces) to 6e-9 (floor acceleration); "
                    "any truncation errs by 1e-4 and more",
                )
            )
    return out


@case("modal_vs_exact", "modal truncation error falls; static correction helps")
def modal_truncation(quick: bool) -> list:
    """Modal error against exact (max over midspan deflection and support slip) for 4 ... 32
    modes, with and without the static correction of the truncated modes (quick: k = 1e9
    N/m^2, the test; full: also 1e8 and 1e10 N/m^2)."""
    kw = hitachi_crossing(tail=0.2)
    fam, ns = "modal_vs_exact", (4, 8, 16, 32)
    out = []
    for k in (1e9,) if quick else (1e8, 1e9, 1e10):
        beam = _small(k=k, elements=8, span=16.0)
        exact = simulate(Scenario(beam, **kw))
        errs = {}
        for corr in (True, False):
            for n in ns:
                res = simulate(
                    Scenario(beam, method="modal", n_modes=n, static_correction=corr, **kw)
                )
                errs[corr, n] = max(
                    rel_diff(res.channel(c), exact.channel(c))
                    for c in ("beam.midspan.v", "beam.left_support.slip")
                )
        tag = f"k {k:.0e} N/m^2"
        out += [
            Check(
                fam,
                f"{n1} vs {n0} modes, corrected, {tag}",
                "error ratio e(n1) / e(n0) [-]",
                errs[True, n1] / errs[True, n0],
                0.0,
                1.0,
                mode="abs",
                note="more modes, smaller error (< 1: the error "
                "falls); a stiffer connection converges more slowly in the modes (the "
                "support slip's boundary layer): at 1e11 N/m^2 16 -> 32 modes stalls",
            )
            for n0, n1 in zip(ns[:-1], ns[1:])
        ]
        out += [
            Check(
                fam,
                f"{n} modes, {tag}",
                "error ratio corrected / plain [-]",
                errs[True, n] / errs[False, n],
                0.0,
                1 / 3,
                mode="abs",
                note="the truncated modes' static flexibility dominates plain "
                "truncation; measured factors 45-105, 3 required (the test's)",
            )
            for n in ns
        ]
        if k == 1e9:
            out.append(
                Check(
                    fam,
                    f"32 modes, corrected, {tag}",
                    "max|diff| / peak [-]",
                    errs[True, 32],
                    0.0,
                    1e-3,
                    mode="abs",
                    note="measured 4.3e-4 (the test's bound; at 1e10 N/m^2 it is "
                    "2.8e-3: slower modal convergence of the slip)",
                )
            )
    return out


@case("modal_vs_exact", "partitioned iteration converges to exact")
def partitioned(quick: bool) -> list:
    """The partitioned iteration's fixed point is the monolithic step: error against the
    exact stepper within 30 x its tolerance, falling with it; and the modal (every mode) and
    partitioned options under generalised-alpha equal the exact generalised-alpha run."""
    kw = hitachi_crossing(tail=0.2)
    chans = ("beam.midspan.v", "car0.floor.mid.ay", "tyres.force")
    out = []
    runs = [(1e9, 1e-4), (1e9, 1e-10)]
    if not quick:
        runs += [(1e9, 1e-6), (1e9, 1e-7), (1e9, 1e-8)] + [
            (k, t) for k in (1e8, 1e10) for t in (1e-4, 1e-7, 1e-10)
        ]
    exact = {}
    for k, tol in runs:
        beam = _small(k=k, elements=8, span=16.0)
        if k not in exact:
            exact[k] = simulate(Scenario(beam, **kw))
        res = simulate(Scenario(beam, method="partitioned", tol=tol, **kw))
        for c in chans:
            # the floor acceleration (a small difference of large terms) has a round-off
            # floor of 3e-9 to 6e-9 (the every-mode modal run): 1e-8 is added for it
            floor = 1e-8 if channels.parse(c).quantity is channels.FLOOR["ay"] else 0.0
            out.append(
                Check(
                    "modal_vs_exact",
                    f"partitioned, tol {tol:.0e}, k {k:.0e} N/m^2",
                    f"{c} max|diff| / peak [-]",
                    rel_diff(res.channel(c), exact[k].channel(c)),
                    0.0,
                    30 * tol + floor,
                    mode="abs",
                    note="the step residual maps onto the response "
                    "with a gain of order one and does not accumulate: measured "
                    "error/tol 0.01-8, 30 allowed (the test's), plus 1e-8 of "
                    "round-off floor for the floor acceleration",
                )
            )
    beam = _small(elements=4, span=10.0)
    base = dict(kw, tail=0.3, integrator="generalized-alpha", rho_inf=0.6)
    ex = simulate(Scenario(beam, **base))
    for opt in (dict(method="modal", n_modes=beam.n_dof), dict(method="partitioned", tol=1e-11)):
        res = simulate(Scenario(beam, **opt, **base))
        out.append(
            Check(
                "modal_vs_exact",
                f"{opt['method']}, generalised-alpha rho 0.6",
                "max|diff| / peak (deflection, floor acc., forces) [-]",
                max(rel_diff(res.channel(c), ex.channel(c)) for c in chans),
                0.0,
                1e-7,
                mode="abs",
                note="the exact generalised-alpha step in another basis "
                "/ converged iteration: measured 4.5e-9",
            )
        )
    return out
