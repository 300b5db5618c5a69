#!/usr/bin/env python3
"""Long fuzz campaign over every monoslip._core entry point.

Usage: python scripts/fuzz_campaign.py [--inputs 10000] [--seed 0] [--chunk 2000]

Inputs are the perturbed valid calls of tests/fuzz/fuzz_cases.py (for the Stepper and its
methods 30 % start from a cross-array mutation: tables each valid but inconsistent with one
another, counted on their own line), input i drawn from
random.Random(seed * 10**9 + i).  They run in worker subprocesses, so a crash (segfault,
abort) ends only its worker: the parent counts it, records the input's index (the worker
announces each index before the call) and starts a new worker after it.  Prints the number
of inputs, crashes, contract violations (an exception outside TypeError / ValueError /
ArithmeticError / RuntimeError / MemoryError, a modified input, a silent inf/NaN) and the
outcome counts per entry point; exits 1 if anything was found.  Reproduce input i with
``--worker i i+1``.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import subprocess
import sys
import warnings

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def worker(first: int, end: int, seed: int) -> None:
    # the installed package (or the build that PYTHONPATH names, as scripts/asan.sh does)
    sys.path[:0] = [os.path.join(ROOT, "tests", "fuzz")]
    warnings.simplefilter("ignore")
    import random

    import fuzz_cases as fc
    from test_core_fuzz import nonfinite

    for i in range(first, end):
        print(json.dumps({"start": i}), flush=True)
        r = random.Random(seed * 10**9 + i)
        name, cross, call, args, kwargs = fc.labelled_random_case(r)
        outcome, error, res = fc.check_call(call, args, kwargs)
        if error is None and nonfinite(res):
            error = "returned a non-finite value"
        print(
            json.dumps(
                {"done": i, "name": name, "cross": cross, "outcome": outcome, "error": error}
            ),
            flush=True,
        )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--inputs", type=int, default=10_000, help="number of inputs (>= 1)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--chunk", type=int, default=2000, help="inputs per worker process")
    ap.add_argument("--worker", type=int, nargs=2, metavar=("FIRST", "END"), help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        worker(a.worker[0], a.worker[1], a.seed)
        return 0
    counts, cross = collections.Counter(), collections.Counter()
    crashes, violations = [], []
    done = 0
    i = 0
    while i < a.inputs:
        end = min(i + a.chunk, a.inputs)
        p = subprocess.run(
            [
                sys.executable,
                os.path.abspath(__file__),
                "--seed",
                str(a.seed),
                "--worker",
                str(i),
                str(end),
            ],
            capture_output=True,
            text=True,
        )
        last_start, last_done = None, i - 1
        for line in p.stdout.splitlines():
            rec = json.loads(line)
            if "start" in rec:
                last_start = rec["start"]
                continue
            last_done = rec["done"]
            done += 1
            counts[(rec["name"], rec["outcome"])] += 1
            if rec["cross"]:
                cross[rec["outcome"]] += 1
            if rec["error"]:
                violations.append((rec["done"], rec["name"], rec["error"]))
        if p.returncode != 0:
            where = last_start if last_start is not None and last_start > last_done else None
            crashes.append((where, p.returncode, p.stderr.strip().splitlines()[-1:]))
            done += 1
            i = (where if where is not None else last_done + 1) + 1
        else:
            i = end
    per = collections.defaultdict(dict)
    for (name, outcome), n in sorted(counts.items()):
        per[name][outcome] = n
    for name, d in per.items():
        print(f"{name:26s} " + ", ".join(f"{k} {v}" for k, v in d.items()))
    print(
        "cross-array inputs (tables valid alone, inconsistent together): "
        + (", ".join(f"{k} {v}" for k, v in sorted(cross.items())) or "none")
    )
    print(f"inputs: {done}  crashes: {len(crashes)}  contract violations: {len(violations)}")
    for c in crashes:
        print("crash at input", c[0], "exit status", c[1], *c[2])
    for v in violations[:20]:
        print("violation at input", *v)
    return 1 if crashes or violations else 0


if __name__ == "__main__":
    sys.exit(main())
