"""Benchmark: the slip study, side by side in one run (targets: benchmarks/README.md).

    python3 benchmarks/bench_sweep.py [--workers W] [--no-full] [--speeds 40,80,120]
                                      [--spans] [--repeat 3] [--json PATH]   (after pip install .)

1. Per-case phases of the default case (CPU time, best of ``--repeat``), each beside the
   method it replaced: the Rayleigh frequency (dense dsygvx vs shift-invert Lanczos, both
   refined, the refinement's own time, and how far each solver's f1 is off before it), the
   quasi-static reference (a band solve per step vs influence lines), the summary (the
   one-record comfort functions per car vs all cars at once), the bare stepper run (and its
   approach part, skipped while the beam is untouched), and the whole ``simulate``.
2. The default slip study (61-point grid): full grid (``slip_study``) vs the adaptive
   search (``slip_search``, what ``monoslip sweep`` runs) with the default executor: cases
   run, wall and CPU time, the critical stiffness and alpha L per metric (identical?), and
   the excursion margin (largest |y - limit| / band over the grid points the search skipped
   at or above its answer: < 1 means nothing was missed).  ``--speeds`` repeats the
   comparison at other speeds [km/h] (the fluctuating beam acceleration).
3. The crossing against the floor: the bare stepper per step over one band solve pair per
   step in C (a quasi-static stepper with no load).
4. ``--spans``: per-step cost and set-up time (beam, Rayleigh frequency, stepper) against the
   number of 30 m spans (1, 3, 5, 10; in series and continuous).

The machine is shared: the load average is printed before and after, CPU times are the
steadier figures, ratios are what to read.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np

# The installed package (pip install .), never the source tree: python/ has no built _core.
import monoslip as ms
from bench_crossing import crossing_stepper  # a sibling script: this directory
from monoslip.assessment import indices as ix
from monoslip.crossing import stepper as sa
from monoslip.foundation.blas import one_thread
from monoslip.model.beam import rayleigh_pair
from monoslip.studies.regions import DEFAULT_SLIP_METRICS
from monoslip.studies.search import excursion_margin
from monoslip.studies.sweep import DEFAULT_STIFFNESSES, ScenarioSpec

channels_mod = importlib.import_module("monoslip.crossing.channels")
reference_mod = importlib.import_module("monoslip.crossing.reference")
stepper_mod = importlib.import_module("monoslip.crossing.stepper")
TARGET_WALL_S = 12.0


def cpu_best(fn, repeat: int) -> tuple[float, object]:
    best, out = math.inf, None
    for _ in range(repeat):
        t = time.process_time()
        out = fn()
        best = min(best, time.process_time() - t)
    return best, out


def per_car_comfort(res) -> dict:
    """The comfort numbers of every car by the one-record public functions (each filters its
    own record): the summary's former per-car path."""
    out = {}
    for car in sorted({n.split(".")[0] for n in res.channels if n.startswith("car")}):
        av, al = res.channels[f"{car}.floor.mid.ay"], res.channels[f"{car}.floor.mid.ax"]
        out[car] = (
            ix.sperling(av, res.dt, "vertical"),
            ix.sperling(al, res.dt, "lateral"),
            ix.weighted_rms(av, res.dt, "Wk"),
            ix.weighted_rms(al, res.dt, "Wd"),
            ix.vdv(av, res.dt, "Wk"),
            ix.vdv(al, res.dt, "Wd"),
            ix.mtvv(av, res.dt, "Wk"),
            ix.mtvv(al, res.dt, "Wd"),
        )
    return out


def refinement_time(beam, repeat: int) -> float:
    """CPU time [s] of the eigenpair refinement alone (two compensated Rayleigh quotients and
    one band solve, ``monoslip.model.eigen.refined_eigenvalue``) on the Lanczos pair of ``beam``."""
    from monoslip.model.band import band_to_sparse
    from monoslip.model.eigen import refined_eigenvalue, stiffness_inverse

    M = band_to_sparse(beam.Mb)
    K_inv = stiffness_inverse(beam.Kb)
    m = beam.modes(6, method="lanczos")
    j = m.kind.index("vertical bending")
    t, _ = cpu_best(
        lambda: refined_eigenvalue(beam.Kb, beam.Mb, M, K_inv, m.shapes[j], m.shapes[:j]),
        repeat,
    )
    return t


def phases(repeat: int) -> dict:
    spec = ScenarioSpec()
    sc = spec.build()
    beam = sc.beam
    out = {}
    with one_thread():
        out["build scenario + assemble beam [s]"], _ = cpu_best(lambda: spec.build().beam, repeat)
        t_dense, f_dense = cpu_best(lambda: beam.first_vertical_frequency("dense"), repeat)
        t_lanczos, f_lanczos = cpu_best(lambda: beam.first_vertical_frequency("lanczos"), repeat)
        out["Rayleigh f1: dense dsygvx [s]"] = t_dense
        out["Rayleigh f1: Lanczos [s]"] = t_lanczos
        out["Rayleigh f1: ratio dense / Lanczos"] = t_dense / t_lanczos
        t_refine = refinement_time(beam, repeat)
        out["Rayleigh f1: of which the refinement [s]"] = t_refine
        # accuracy against the refined f1 (the same from every method; tests/test_rayleigh.py
        # holds it to a 40-digit oracle): what each solver gives before the refinement
        for name in ("dense", "lanczos"):
            m = beam.modes(6, method=name)
            f_raw = float(m.frequencies[m.kind.index("vertical bending")])
            label = "dsygvx" if name == "dense" else "Lanczos"
            out[f"Rayleigh f1: unrefined {label} vs refined, relative"] = f_raw / f_dense - 1
            a_raw = rayleigh_pair(beam.damping_ratio, 2 * np.pi * f_raw, 40 * np.pi)
            a_ref = rayleigh_pair(beam.damping_ratio, 2 * np.pi * f_dense, 40 * np.pi)
            out[f"Rayleigh a0, a1: max relative difference unrefined {label} vs refined"] = float(
                max(abs(x - y) / abs(x) for x, y in zip(a_ref, a_raw))
            )
        a_d = rayleigh_pair(beam.damping_ratio, 2 * np.pi * f_dense, 40 * np.pi)
        a_l = rayleigh_pair(beam.damping_ratio, 2 * np.pi * f_lanczos, 40 * np.pi)
        out["Rayleigh a0, a1: max relative difference Lanczos vs dense (both refined)"] = float(
            max(abs(x - y) / abs(x) for x, y in zip(a_d, a_l))
        )
        res = ms.simulate(sc)
        tt = sc.tyre_table
        run = tt.kind == channels_mod.RUNNING
        f0 = res.events["static_tyre_force"]
        table = sa.moving_load_table(
            tt.z_offset[run], -f0[run], tt.x_beam[run], tt.y_beam[run], tt.nx[run], tt.ny[run]
        )
        probes = channels_mod._beam_probes(beam, sc.stations)
        kin = sa.kinematics_of(sc)
        t_step, ref_a = cpu_best(
            lambda: reference_mod._quasi_static_stepped(sc, table, kin, probes),
            repeat,
        )
        t_il, ref_b = cpu_best(lambda: reference_mod._quasi_static(sc, table, kin, probes), repeat)
        disp = [j for j, p in enumerate(probes) if p[3] == channels_mod.SRC_DISP]
        scale = np.abs(ref_a["beam"][:, disp]).max(axis=0)
        diff = np.abs(ref_a["beam"][:, disp] - ref_b["beam"][:, disp]).max(axis=0)
        out["quasi-static: band solve per step [s]"] = t_step
        out["quasi-static: influence lines [s]"] = t_il
        out["quasi-static: ratio"] = t_step / t_il
        out["quasi-static: max |difference| / channel peak (midspan v)"] = float(diff[0] / scale[0])
        t_old, _ = cpu_best(lambda: per_car_comfort(res), repeat)
        t_rows, _ = cpu_best(
            lambda: ix._comfort_rows(
                [res.channels[f"car{c}.floor.mid.ay"] for c in range(4)],
                [res.channels[f"car{c}.floor.mid.ax"] for c in range(4)],
                res.dt,
            ),
            repeat,
        )
        out["comfort indices: per car, one-record functions [s]"] = t_old
        out["comfort indices: all cars at once [s]"] = t_rows
        out["comfort indices: ratio"] = t_old / t_rows
        out["summary() [s]"], _ = cpu_best(res.summary, repeat)

        def bare(approach_only=False):
            st = crossing_stepper(sc)[0]  # the stepper bench_crossing times
            n = (
                int((-sc.z_ref0 - tt.z_offset.max()) / sc.speed / sc.dt)
                if approach_only
                else sc.n_steps
            )
            t = time.process_time()
            stepper_mod.run(
                st, n, 1, probes, channels_mod._vehicle_probes(sc.train, sc.floor_height), True
            )
            return (time.process_time() - t) / n

        out["stepper per step, whole crossing [us]"] = 1e6 * min(bare() for _ in range(repeat))
        out["stepper per step, approach (beam untouched) [us]"] = 1e6 * min(
            bare(True) for _ in range(repeat)
        )
        out["simulate() default case [s]"], _ = cpu_best(lambda: ms.simulate(spec.build()), repeat)
        floor_st = sa.quasi_static(beam, sc.dt, sa.Motion(-1.0, speed=sc.speed))
        n = 4000
        t = time.process_time()
        stepper_mod.run(floor_st, n, 1, [], [], False)
        floor = (time.process_time() - t) / n
        out["floor: one band solve pair per step in C [us]"] = 1e6 * floor
        out["crossing / floor"] = out["stepper per step, whole crossing [us]"] / (1e6 * floor)
    return out


def compare(spec: ScenarioSpec, workers, label: str, do_full: bool) -> dict:
    metrics = list(DEFAULT_SLIP_METRICS)
    rows = {}
    results = {}
    for mode in ["full grid", "adaptive search"] if do_full else ["adaptive search"]:
        with tempfile.TemporaryDirectory() as store:
            t0, c0 = time.perf_counter(), time.process_time()
            if mode == "full grid":
                sw = ms.slip_study(spec, workers=workers, store=store, progress=False)
            else:
                sw = ms.slip_search(
                    spec, metrics=metrics, workers=workers, store=store, progress=False
                )
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        reg = sw.slip_regions(metrics=metrics)
        results[mode] = reg
        rounds = [len(r) for r in sw.search["rounds"]] if sw.search else [len(sw)]
        n_workers = workers or os.cpu_count()
        per_case = cpu / max(len(sw), 1)
        # wall on an idle machine: each round's batch in ceil(n / workers) waves of cases
        idle = per_case * sum(math.ceil(r / n_workers) for r in rounds)
        rows[mode] = {
            "cases": len(sw),
            "rounds": rounds,
            "wall_s": wall,
            "cpu_s": cpu,
            "idle_wall_estimate_s": idle,
            "critical_stiffness": dict(reg.critical_stiffness),
            "alpha_L": dict(reg.alpha_L),
        }
        print(
            f"  {label} {mode:16s} {len(sw):3d} cases  rounds {rounds}  wall {wall:6.2f} s  "
            f"CPU {cpu:6.2f} s  (idle-machine wall from CPU per case and the rounds: "
            f"{idle:5.1f} s)"
        )
    if do_full:
        full, found = results["full grid"], results["adaptive search"]
        same = all(
            full.critical_stiffness[m] == found.critical_stiffness[m]
            or (math.isnan(full.critical_stiffness[m]) and math.isnan(found.critical_stiffness[m]))
            for m in metrics + ["overall"]
        )
        margin = excursion_margin(full, found)
        rows["identical"] = same
        rows["excursion_margin"] = margin
        print(f"  {label} critical stiffness identical per metric and overall: {same}")
        for m in metrics + ["overall"]:
            print(
                f"    {m:34s} full {full.critical_stiffness[m]:10.3g}  search "
                f"{found.critical_stiffness[m]:10.3g} N/m^2  alpha L {found.alpha_L[m]:6.2f}"
                + (f"  margin {margin[m]:.2f}" if m in margin else "")
            )
    return rows


def _per_step(spec: ScenarioSpec, steps: int, repeat: int) -> dict:
    """Set-up and best per-step CPU time of the bare stepper built from ``spec``."""
    best, setup, eager_s = math.inf, (math.inf, math.inf), math.inf
    for _ in range(repeat):
        t0 = time.process_time()
        sc = spec.build()
        beam = sc.beam
        beam.rayleigh_coefficients()
        t1b = time.process_time()

        def stepper(eager, beam=beam, sc=sc):
            return sa.build(
                beam,
                sa.Integration(
                    dt=sc.dt, gamma=sc.gamma, beta=sc.beta, allow_on_beam=True, eager_inverse=eager
                ),
                sa.Motion(sc.z_ref0, speed=sc.speed),
                vehicle=sa.VehicleTables.of(sc.train, sc.tyre_table, sc.g, profiled=False),
            )

        # before: every column of the inverse of Kb^ at set-up
        t1e = time.process_time()
        stepper(True)
        eager_s = min(eager_s, time.process_time() - t1e)
        t1 = time.process_time()
        st = stepper(False)
        t2 = time.process_time()
        stepper_mod.run(st, steps, steps, [], [], False, nv=sc.train.n_dof)
        t3 = time.process_time()
        best = min(best, (t3 - t2) / steps)
        setup = min(setup, (t1b - t0, t2 - t1))
    return {
        "n_dof": beam.n_dof,
        "setup_beam_rayleigh_s": setup[0],
        "setup_stepper_s": setup[1],
        "setup_stepper_eager_s": eager_s,
        "per_step_us": 1e6 * best,
    }


def spans_scaling(repeat: int) -> dict:
    """Per-step cost and the set-up before the first step, against the number of 30 m spans
    (smooth track, one BLAS thread).  Two loadings:

    * the default 4-car train (60 m), started 25 m onto the first span, 1500 steps (25 m):
      on a single span part of the train is off the beam, on several spans it spans two of
      them — more tyres on the beam and a second span stepped, work the train does;
    * the same work on every structure: one car inside the first span (front from 20 m to
      28.3 m, 500 steps), so a difference is the cost of the idle spans alone.
    """
    out = {}
    loadings = (
        ("4 cars", {"approach": -25.0}, 1500),
        ("1 car in span 1", {"approach": -20.0, "cars": 1}, 500),
    )
    with one_thread():
        for label, kw, steps in loadings:
            for continuous in (False, True):
                for n in (1, 3, 5, 10):
                    if continuous and n == 1:
                        continue
                    spec = ScenarioSpec(
                        spans=(30.0,) * n,
                        continuous=continuous,
                        irregularity="none",
                        reference=False,
                        **kw,
                    )
                    row = _per_step(spec, steps, repeat)
                    key = (
                        f"{label}: {n} span{'s' if n > 1 else ''} "
                        f"{'continuous' if continuous else 'series'}"
                    )
                    out[key] = row
                    single = out.get(f"{label}: 1 span series")
                    ratio = row["per_step_us"] / single["per_step_us"] if single else math.nan
                    print(
                        f"  {key:40s} n_dof {row['n_dof']:5d}  set-up: beam + Rayleigh "
                        f"{row['setup_beam_rayleigh_s']:6.3f} s, stepper "
                        f"{row['setup_stepper_s']:6.3f} s (all columns at set-up "
                        f"{row['setup_stepper_eager_s']:6.3f} s);  per step "
                        f"{row['per_step_us']:7.1f} us ({ratio:4.2f}x the single span)",
                        flush=True,
                    )
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--workers", type=int, default=None, help="pool size (default: all cores)")
    p.add_argument("--no-full", action="store_true", help="skip the 61-case full grid")
    p.add_argument("--speeds", default="", help="also compare at these speeds [km/h]")
    p.add_argument("--spans", action="store_true", help="per-step cost against spans")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--json", default=None)
    args = p.parse_args(argv)
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    report = {"cpu_count": os.cpu_count(), "load_average_start": os.getloadavg()}
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()}")
    print(f"1. per-case phases (default case, CPU time, best of {args.repeat})")
    report["phases"] = phases(args.repeat)
    for k, v in report["phases"].items():
        print(f"  {k:62s} {v:10.4g}")
    print(
        f"2. the default slip study ({DEFAULT_STIFFNESSES.size}-point grid, default "
        f"executor, {args.workers or os.cpu_count()} workers)"
    )
    report["default"] = compare(ScenarioSpec(), args.workers, "60 km/h", not args.no_full)
    wall = report["default"]["adaptive search"]["wall_s"]
    print(
        f"  adaptive search wall {wall:.1f} s against the {TARGET_WALL_S:.0f} s target: "
        f"{'met' if wall <= TARGET_WALL_S else 'NOT met'} (load average now "
        f"{os.getloadavg()[0]:.2f})"
    )
    for v in filter(None, args.speeds.split(",")):
        report[f"{v} km/h"] = compare(
            ScenarioSpec(speed=float(v) / 3.6), args.workers, f"{v} km/h", True
        )
    if args.spans:
        print(
            "4. per-step cost and set-up against the number of spans (smooth track, no "
            "reference; steps from the train's approach, outputs decimated)"
        )
        report["spans"] = spans_scaling(args.repeat)
    report["load_average_end"] = os.getloadavg()
    print(f"load average at the end {os.getloadavg()}")
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=1, default=float))
    ok = all(r.get("identical", True) for r in report.values() if isinstance(r, dict))
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
