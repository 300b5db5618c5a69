"""Benchmark: assembly and the 10 lowest modes of the default track beam (30 m, 30
elements, reference section, two stud lines), dense (dsygvx) against banded (dsbgvx)
eigen-solution, measured side by side in one run.

Run (after pip install .):  python3 benchmarks/bench_beam.py [--repeat N]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

import monoslip as ms


def timed(fn, repeat):
    out, times = None, []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return out, statistics.median(times), min(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15, help="repetitions per case (median reported)")
    args = ap.parse_args()
    print(
        f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
        f"os.cpu_count() = {os.cpu_count()}, Python {platform.python_version()}, "
        f"NumPy {np.__version__}"
    )
    beam, t_asm, t_asm_min = timed(lambda: ms.TrackBeam(), args.repeat)
    print(
        f"default beam: {beam.n_elements} elements, {beam.n_dof} free DOFs, "
        f"half-bandwidth {beam.kd}"
    )
    print(f"{'case':34s} {'median [ms]':>12s} {'min [ms]':>10s}")
    print(f"{'assembly (TrackBeam(...))':34s} {1e3 * t_asm:12.2f} {1e3 * t_asm_min:10.2f}")
    res = {}
    for method in ("dense", "banded"):
        m, t, tmin = timed(lambda method=method: beam.modes(10, method=method), args.repeat)
        res[method] = (m, t)
        print(f"{'10 modes, ' + method:34s} {1e3 * t:12.2f} {1e3 * tmin:10.2f}")
    (md, td), (mb, tb) = res["dense"], res["banded"]
    total_d, total_b = t_asm + td, t_asm + tb
    print(f"{'assembly + 10 modes, dense':34s} {1e3 * total_d:12.2f}")
    print(f"{'assembly + 10 modes, banded':34s} {1e3 * total_b:12.2f}")
    print(f"ratio banded / dense (modes only): {tb / td:.2f}")
    dev = np.max(np.abs(md.frequencies - mb.frequencies) / md.frequencies)
    print(f"max relative frequency difference dense vs banded: {dev:.1e}")
    print("frequencies [Hz]:", np.array2string(md.frequencies, precision=3))


if __name__ == "__main__":
    main()
