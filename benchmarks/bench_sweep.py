"""Benchmark: the default slip study (61 crossings of the default scenario at log-spaced
connection stiffnesses 1e5 - 1e11 N/m^2) with each executor, measured side by side in one
run, and the results compared bit for bit.

    python3 benchmarks/bench_sweep.py [--cases N] [--workers W]    (after pip install .)
                                                        [--executors serial,threads,...]

Target (benchmarks/README.md): the 61-run study under 15 s with the default executor on 2 cores.
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np

from monoslip.regions import slip_regions
from monoslip.sweep import DEFAULT_STIFFNESSES, ScenarioSpec, sweep

TARGET_S = 15.0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--cases", type=int, default=61,
                   help="number of stiffnesses (a subset of the default grid, default 61)")
    p.add_argument("--workers", type=int, default=None, help="pool size (default: all cores)")
    p.add_argument("--executors", default="default,serial,threads,processes",
                   help="comma-separated executors to time ('default' is executor=None)")
    args = p.parse_args()
    idx = np.unique(np.linspace(0, DEFAULT_STIFFNESSES.size - 1, args.cases).round().astype(int))
    k = DEFAULT_STIFFNESSES[idx]
    spec = ScenarioSpec()
    print(f"default slip study: {k.size} cases, {os.cpu_count()} cores, "
          f"workers={args.workers or os.cpu_count()}")
    # warm up imports and LAPACK once, outside the timings
    sweep(spec.with_values(tail=0.0), connection_stiffness=k[:1], executor="serial",
          progress=False)
    results, walls = {}, {}
    for name in args.executors.split(","):
        ex = None if name == "default" else name
        t0 = time.perf_counter()
        sw = sweep(spec, connection_stiffness=k, executor=ex, workers=args.workers,
                   progress=False)
        walls[name] = time.perf_counter() - t0
        results[name] = sw
        print(f"  {name:10s} {walls[name]:8.2f} s wall   {walls[name] / k.size:6.3f} s/case   "
              f"(sum of case times {np.nansum(sw.seconds):7.2f} s)")
    names = list(results)
    ref = results[names[0]]
    same = all(np.array_equal(ref.summary[m], results[n].summary[m], equal_nan=True)
               for n in names[1:] for m in ref.summary)
    print(f"  results bit-identical across {', '.join(names)}: {same}")
    if "serial" in walls:
        for n in names:
            if n != "serial":
                print(f"  speed-up {n} / serial: {walls['serial'] / walls[n]:.2f}x")
    if "default" in walls and k.size == DEFAULT_STIFFNESSES.size:
        ok = walls["default"] <= TARGET_S
        print(f"  default executor {walls['default']:.1f} s against the {TARGET_S:.0f} s target: "
              f"{'met' if ok else 'NOT met'}")
    if k.size >= 3:
        reg = slip_regions(ref)
        print(f"  critical stiffness (tol 1 %): {reg.critical_stiffness['overall']:.3g} N/m^2, "
              f"alpha L = {reg.alpha_L['overall']:.1f}")
        for m in reg.metrics:
            print(f"    {m:34s} {reg.critical_stiffness[m]:10.3g} N/m^2  "
                  f"alpha L {reg.alpha_L[m]:6.2f}")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
