"""The effect of the element layout on the default crossing and on the slip study.

    python3 benchmarks/element_choice.py [--out docs] [--stiffness-count 61]   (after pip install .)

Runs the embedded default scenario (reference section, 30 m span of 30 elements, two stud
lines, 4-car hitachi_large at AW2, 60 km/h, ISO 8608 roughness with seed 1, dt = 1 ms) with
``element="conforming"`` and ``element="paper"``, and the default slip study (61
stiffnesses 1e5 ... 1e11 N/m^2) with both; and the torsion accuracy of both elements
against the Fourier oracle.  Writes ``element_choice.md`` (docs/element_choice.md) and
``element_choice.json`` to ``--out``; ``--from-json`` reuses the crossing and slip-study
rows of an earlier JSON (they take ~11 min) and recomputes the accuracy table.

The two layouts differ only in the twist field (docs/theory.md section 2): vertical bending
and slip are unaffected by it; what moves is what the twist drives.
"""

from __future__ import annotations

import argparse
import json
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

import monoslip as ms
from monoslip.crossing.channels import GUIDE, STABILIZING
from monoslip.studies.recipe import ScenarioSpec
from monoslip.studies.sweep import DEFAULT_SLIP_METRICS, slip_study

ELEMENTS = ("conforming", "paper")
NS = (15, 30, 60, 120)
SECOND_BOX = dict(
    width=1.1, slab_thickness=0.25, box_depth=1.8, top_flange=0.024, bottom_flange=0.030, web=0.014
)


def crossing_metrics(element: str) -> dict:
    res = ms.simulate(ScenarioSpec(element=element).build())
    s = res.summary()
    f = res.channel("tyres.force")
    kind = res.events["tyre_kind"]
    out = {
        "midspan twist peak [urad]": 1e6 * s["beam.midspan.twist.peak"],
        "midspan twist dynamic [urad]": 1e6 * s["beam.midspan.twist.dynamic"],
        "midspan lateral w peak [mm]": 1e3 * s["beam.midspan.w.peak"],
        "car0 floor lateral acc. peak [m/s^2]": s["car0.floor.mid.ax.peak"],
        "max floor lateral acc. peak, all cars [m/s^2]": max(
            v for k, v in s.items() if k.endswith("floor.mid.ax.peak")
        ),
        "Sperling lateral car0 [-]": s["car0.sperling_l"],
        "Sperling lateral, worst car [-]": max(
            v for k, v in s.items() if k.endswith(".sperling_l")
        ),
        "midspan deflection peak [mm]": 1e3 * s["beam.midspan.v.peak"],
        "support slip peak [mm]": 1e3 * s["beam.left_support.slip.peak"],
    }
    for name, code in (("guide", GUIDE), ("stabilizing", STABILIZING)):
        fk = f[:, kind == code]
        out[f"{name} tyre force min [kN]"] = 1e-3 * float(fk.min())
        out[f"{name} tyre force max [kN]"] = 1e-3 * float(fk.max())
        out[f"{name} tyre force range, widest tyre [kN]"] = 1e-3 * float(
            np.max(fk.max(axis=0) - fk.min(axis=0))
        )
    return out


def study_metrics(element: str, n_k: int) -> dict:
    k = np.logspace(5.0, 11.0, n_k)
    with tempfile.TemporaryDirectory() as tmp:
        sw = slip_study(
            ScenarioSpec(element=element),
            stiffness=k,
            store=Path(tmp) / "s",
            progress=False,
            executor="serial",
        )
        metrics = [m for m in DEFAULT_SLIP_METRICS if m in sw.summary]
        reg = sw.slip_regions(metrics=metrics, tol=0.01)
    out = {
        "critical stiffness, overall [N/m^2]": reg.critical_stiffness["overall"],
        "alpha L at the overall critical stiffness [-]": reg.alpha_L["overall"],
    }
    for m in metrics:
        out[f"critical stiffness, {m} [N/m^2]"] = reg.critical_stiffness[m]
    return out


def accuracy() -> list:
    """Midspan twist error against the Fourier oracle (fork_span_twist), 30 m span, two
    sections, one and two stud lines, midspan and uniform torque, 15/30/60/120 elements."""
    from monoslip.verification.oracles import fork_span_twist

    L, T = 30.0, 1e5
    sections = {
        "reference": ms.CompositeSection.reference(),
        "second box": ms.CompositeSection.box(**SECOND_BOX),
    }
    rows = []
    for sname, sec in sections.items():
        for lines in (1, 2):
            ln = ms.Connection(1.3e9, lines).line_array(sec)
            for load in ("point", "uniform"):
                kw = {"torque": T} if load == "point" else {"distributed_torque": T / L}
                ref = fork_span_twist(sec, ln, L, **kw)
                for el in ELEMENTS:
                    errs = []
                    for n in NS:
                        b = ms.TrackBeam(
                            [L],
                            section=sec,
                            connection=ms.Connection(1.3e9, lines),
                            elements_per_span=n,
                            element=el,
                        )
                        st = (
                            b.static(torques=[(0.5 * L, T)])
                            if load == "point"
                            else b.static(distributed_torque=T / L)
                        )
                        errs.append(float(st.twist(0.5 * L)) / ref - 1.0)
                    rows.append(
                        {
                            "section": sname,
                            "lines": lines,
                            "load": load,
                            "element": el,
                            "oracle_rad": ref,
                            "errors": errs,
                        }
                    )
    return rows


def accuracy_markdown(rows: list) -> str:
    head = " | ".join(f"{n} el." for n in NS)
    orders = " | ".join(f"p {a}->{b}" for a, b in zip(NS, NS[1:]))
    lines = [
        f"| section | lines | torque | element | oracle [urad] | {head} | {orders} |",
        "|---" * (5 + 2 * len(NS) - 1) + "|",
    ]
    for r in rows:
        e = np.abs(r["errors"])
        p = [f"{np.log2(a / b):.1f}" if min(a, b) > 1e-9 else "rounding" for a, b in zip(e, e[1:])]
        lines.append(
            f"| {r['section']} | {r['lines']} | {r['load']} | {r['element']} | "
            f"{1e6 * r['oracle_rad']:.4f} | "
            + " | ".join(f"{x:+.1e}" for x in r["errors"])
            + " | "
            + " | ".join(p)
            + " |"
        )
    return "\n".join(lines) + "\n"


def markdown(rows: dict, machine: str, n_k: int, seconds: float) -> str:
    lines = ["| quantity | conforming | paper | paper / conforming - 1 |", "|---|---|---|---|"]
    for name in rows["conforming"]:
        c, p = rows["conforming"][name], rows["paper"][name]
        rel = (p / c - 1.0) if np.isfinite(c) and c != 0.0 else float("nan")
        lines.append(f"| {name} | {c:.6g} | {p:.6g} | {rel:+.1e} |")
    lines.append("")
    lines.append(
        f"Default scenario; slip study over {n_k} log-spaced stiffnesses 1e5 ... 1e11 "
        f"N/m^2 (tolerance 1 %). Measured by `benchmarks/element_choice.py` in "
        f"{seconds:.0f} s on {machine}."
    )
    return "\n".join(lines) + "\n"


PAGE = """# Element choice: conforming (default) or the paper's 32-DOF layout

Generated by `benchmarks/element_choice.py` (do not edit by hand). The two layouts of
[theory.md §2](theory.md#2-the-composite-element-csrcelementc) differ only in the twist
field: the conforming element (34 DOFs) interpolates $\\theta_z$ with quintic Hermite
shapes and $\\theta_z'$ at every node ($C^1$), the paper's (32 DOFs) with $C^0$ cubics,
which drop the $\\theta_z''$ terms of the layers' curvatures (§2.8).

## Torsion accuracy against the oracle

Midspan twist of a 30 m span on fork supports under a 100 kN m midspan torque ("point") or
a uniform 3.33 kN m/m torque ("uniform"), relative error against the Fourier series of the
full functional (`verification/oracles.py: fork_span_twist`; k = 1.3e9 N/m^2), at 15, 30,
60 and 120 elements, with the observed orders p = log2(e_n / e_2n). The second box is
`CompositeSection.box(width=1.1, slab_thickness=0.25, box_depth=1.8, top_flange=0.024,
bottom_flange=0.030, web=0.014)`. The conforming element's theoretical order is 6 (the
cubic $u_r$, $\\beta_r$ fields, compliance at twice the energy-norm rate); with 15
elements the torque sits on a middle node and the layer of width ~0.4 m around it is
unresolved, and at 120 elements the uniform-torque errors are rounding (~1e-9, growing
with the condition number). The paper layout stalls at a limit off the oracle.

{accuracy}
## Effect on the default crossing and on the slip study

{effect}
Reading: the crossing's twist is driven by the eccentric side-tyre forces and distributed
along the span, where the twist is smooth; the paper layout's missing $\\theta_z''$
stiffness shows as the twist difference above, a fraction of its +2.5 % error under a
concentrated torque. Everything vertical (deflection, slip, vertical comfort, the critical
stiffness of the slip study) is the same to the printed digits: with the reference axis on
the shear centres the vertical problem does not see the twist interpolation.
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs")
    ap.add_argument("--stiffness-count", type=int, default=61)
    ap.add_argument(
        "--from-json",
        default=None,
        help="reuse the crossing and slip-study rows of an earlier run's JSON",
    )
    args = ap.parse_args()
    t0 = time.perf_counter()
    if args.from_json:
        old = json.loads(Path(args.from_json).read_text())
        rows, seconds = old["rows"], old["seconds"]
        args.stiffness_count = old["stiffness_count"]
    else:
        rows = {}
        for el in ELEMENTS:
            rows[el] = crossing_metrics(el)
            rows[el].update(study_metrics(el, args.stiffness_count))
            print(el, rows[el], flush=True)
        seconds = time.perf_counter() - t0
    acc = accuracy()
    machine = f"{platform.processor() or platform.machine()}, Python {platform.python_version()}"
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "element_choice.json").write_text(
        json.dumps(
            {
                "rows": rows,
                "stiffness_count": args.stiffness_count,
                "seconds": seconds,
                "accuracy": acc,
                "monoslip": ms.__version__,
            },
            indent=1,
        )
    )
    (out / "element_choice.md").write_text(
        PAGE.format(
            accuracy=accuracy_markdown(acc),
            effect=markdown(rows, machine, args.stiffness_count, seconds),
        )
    )
    print((out / "element_choice.md").read_text())


if __name__ == "__main__":
    main()
