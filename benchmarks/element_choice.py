"""The effect of the element layout on the default crossing and on the slip study.

    PYTHONPATH=python python3 benchmarks/element_choice.py [--out docs] [--stiffness-count 61]

Runs the embedded default scenario (reference section, 30 m span of 30 elements, two stud
lines, 4-car hitachi_large at AW2, 60 km/h, ISO 8608 roughness with seed 1, dt = 1 ms) with
``element="conforming"`` and ``element="paper"``, and the default slip study (61
stiffnesses 1e5 ... 1e11 N/m^2) with both.  Writes ``element_choice.md`` (the table of
docs/element_choice.md) and ``element_choice.json`` to ``--out``.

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
from monoslip.recipe import ScenarioSpec
from monoslip.simulate import GUIDE, STABILIZING
from monoslip.sweep import DEFAULT_SLIP_METRICS, slip_study

ELEMENTS = ("conforming", "paper")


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
            v for k, v in s.items() if k.endswith("floor.mid.ax.peak")),
        "Sperling lateral car0 [-]": s["car0.sperling_l"],
        "Sperling lateral, worst car [-]": max(
            v for k, v in s.items() if k.endswith(".sperling_l")),
        "midspan deflection peak [mm]": 1e3 * s["beam.midspan.v.peak"],
        "support slip peak [mm]": 1e3 * s["beam.left_support.slip.peak"],
    }
    for name, code in (("guide", GUIDE), ("stabilizing", STABILIZING)):
        fk = f[:, kind == code]
        out[f"{name} tyre force min [kN]"] = 1e-3 * float(fk.min())
        out[f"{name} tyre force max [kN]"] = 1e-3 * float(fk.max())
        out[f"{name} tyre force range, widest tyre [kN]"] = 1e-3 * float(
            np.max(fk.max(axis=0) - fk.min(axis=0)))
    return out


def study_metrics(element: str, n_k: int) -> dict:
    k = np.logspace(5.0, 11.0, n_k)
    with tempfile.TemporaryDirectory() as tmp:
        sw = slip_study(ScenarioSpec(element=element), stiffness=k, store=Path(tmp) / "s",
                        progress=False, executor="serial")
        metrics = [m for m in DEFAULT_SLIP_METRICS if m in sw.summary]
        reg = sw.slip_regions(metrics=metrics, tol=0.01)
    out = {"critical stiffness, overall [N/m^2]": reg.critical_stiffness["overall"],
           "alpha L at the overall critical stiffness [-]": reg.alpha_L["overall"]}
    for m in metrics:
        out[f"critical stiffness, {m} [N/m^2]"] = reg.critical_stiffness[m]
    return out


def markdown(rows: dict, machine: str, n_k: int, seconds: float) -> str:
    lines = ["| quantity | conforming | paper | paper / conforming - 1 |", "|---|---|---|---|"]
    for name in rows["conforming"]:
        c, p = rows["conforming"][name], rows["paper"][name]
        rel = (p / c - 1.0) if np.isfinite(c) and c != 0.0 else float("nan")
        lines.append(f"| {name} | {c:.6g} | {p:.6g} | {rel:+.1e} |")
    lines.append("")
    lines.append(f"Default scenario; slip study over {n_k} log-spaced stiffnesses 1e5 ... 1e11 "
                 f"N/m^2 (tolerance 1 %). Measured by `benchmarks/element_choice.py` in "
                 f"{seconds:.0f} s on {machine}.")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs")
    ap.add_argument("--stiffness-count", type=int, default=61)
    args = ap.parse_args()
    t0 = time.perf_counter()
    rows = {}
    for el in ELEMENTS:
        rows[el] = crossing_metrics(el)
        rows[el].update(study_metrics(el, args.stiffness_count))
        print(el, rows[el], flush=True)
    seconds = time.perf_counter() - t0
    machine = f"{platform.processor() or platform.machine()}, Python {platform.python_version()}"
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "element_choice.json").write_text(json.dumps(
        {"rows": rows, "stiffness_count": args.stiffness_count, "seconds": seconds,
         "monoslip": ms.__version__}, indent=1))
    (out / "element_choice_table.md").write_text(
        markdown(rows, machine, args.stiffness_count, seconds))
    print((out / "element_choice_table.md").read_text())


if __name__ == "__main__":
    main()
