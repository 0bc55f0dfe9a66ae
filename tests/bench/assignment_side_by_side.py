#!/usr/bin/python3
"""Linear assignment: our solver (tests/bench/assignment_bench) against SciPy's
linear_sum_assignment on the SAME n x n matrices (U(0, 1) costs by default), one table (BENCHMARKS.md,
"Linear assignment vs SciPy").

The matrices come from NumPy (default_rng(seed).random((n, n)), one generator per n) and are
written as raw row-major float64 files that the C++ benchmark reads (--matrix=PATH:N). Each
round runs the C++ binary once over all sizes and SciPy once over all sizes, alternating which
goes first, so that a change of load on the shared machine hits both; the table shows the
median over rounds of each side's time per solve (wall clock), their ratio, and both optimal
costs, which must agree (exit 1 otherwise).

Usage (from the repository root, after building assignment_bench):
  /usr/bin/python3 tests/bench/assignment_side_by_side.py [--rounds 7] [--sizes 10,50,...]
Uses Debian's python3-scipy and python3-numpy (hence /usr/bin/python3).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy
from scipy.optimize import linear_sum_assignment

SIZES = [10, 50, 100, 200, 500, 1000, 2000]


def scipy_time(c, min_time):
    """Mean wall time of one linear_sum_assignment(c) call (s), over >= min_time seconds."""
    reps, total = 0, 0.0
    while total < min_time or reps < 1:
        t0 = time.perf_counter()
        rows, cols = linear_sum_assignment(c)
        total += time.perf_counter() - t0
        reps += 1
    return total / reps, float(c[rows, cols].sum())


def cpp_times(bench, files, min_time):
    """{n: (seconds per solve, cost)} from one run of the C++ benchmark over all files."""
    cmd = [bench] + [f"--matrix={path}:{n}" for n, path in files.items()] + [
        "--benchmark_format=json", f"--benchmark_min_time={min_time}"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    res = {}
    for b in json.loads(out)["benchmarks"]:
        assert b["time_unit"] == "us", b["time_unit"]
        res[int(b["n"])] = (b["real_time"] * 1e-6, b["cost"])
    return res


def cpu_model():
    """'model name' of /proc/cpuinfo, with family and model numbers (a VM may say little)."""
    info = {}
    with open("/proc/cpuinfo") as f:
        for line in f:
            key, _, value = line.partition(":")
            info.setdefault(key.strip(), value.strip())
    return (f"{info.get('model name', 'unknown')} (family {info.get('cpu family', '?')}, "
            f"model {info.get('model', '?')})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bench", default="build/tests/bench/assignment_bench")
    ap.add_argument("--sizes", default=",".join(map(str, SIZES)))
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--kind", choices=["uniform", "ints", "product"], default="uniform",
                    help="uniform: U(0, 1); ints: integers 0..9 (many ties); "
                         "product: (i + 1) * (j + 1) (every search long)")
    ap.add_argument("--min-time", type=float, default=0.3,
                    help="seconds per size and side in each round (at least one solve)")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]

    with tempfile.TemporaryDirectory() as tmp:
        mats, files = {}, {}
        for n in sizes:
            rng = np.random.default_rng([args.seed, n])
            if args.kind == "uniform":
                mats[n] = rng.random((n, n))
            elif args.kind == "ints":
                mats[n] = rng.integers(0, 10, (n, n)).astype(np.float64)
            else:
                k = np.arange(1, n + 1, dtype=np.float64)
                mats[n] = np.outer(k, k)
            files[n] = os.path.join(tmp, f"{args.kind}_{n}.f64")
            mats[n].tofile(files[n])  # C order, native float64

        sp = {n: [] for n in sizes}
        cc = {n: [] for n in sizes}
        sp_cost, cc_cost = {}, {}
        for r in range(args.rounds):
            def run_cpp():
                for n, (t, cost) in cpp_times(args.bench, files, args.min_time).items():
                    cc[n].append(t)
                    cc_cost[n] = cost

            def run_scipy():
                for n in sizes:
                    t, cost = scipy_time(mats[n], args.min_time)
                    sp[n].append(t)
                    sp_cost[n] = cost

            for step in ((run_cpp, run_scipy) if r % 2 == 0 else (run_scipy, run_cpp)):
                step()
            print(f"round {r + 1}/{args.rounds} done", file=sys.stderr)

    print(f"CPU: {cpu_model()} ({os.cpu_count()} logical cores), load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} at the end")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; SciPy {scipy.__version__}, "
          f"NumPy {np.__version__}; {args.kind} costs; {args.rounds} rounds, median per solve (wall clock)")
    floor, _ = scipy_time(np.zeros((1, 1)), args.min_time)
    print(f"SciPy's call overhead (a 1 x 1 matrix): {floor * 1e6:.2f} us per call")
    print(f"command: /usr/bin/python3 {' '.join(sys.argv)}")
    print()
    print("| n | SciPy (ms) | ours (ms) | SciPy / ours | SciPy range (ms) | ours range (ms) "
          "| optimal cost (SciPy) | \\|ours - SciPy\\| |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    ok = True
    for n in sizes:
        s, c = statistics.median(sp[n]), statistics.median(cc[n])
        diff = abs(sp_cost[n] - cc_cost[n])
        # The benchmark's JSON counter carries the cost to ~1e-12 relative; costs are O(1).
        same = diff <= 1e-9 * max(1.0, abs(sp_cost[n]))
        ok &= same
        print(f"| {n} | {s * 1e3:.4g} | {c * 1e3:.4g} | {s / c:.2f} | "
              f"{min(sp[n]) * 1e3:.4g}-{max(sp[n]) * 1e3:.4g} | "
              f"{min(cc[n]) * 1e3:.4g}-{max(cc[n]) * 1e3:.4g} | {sp_cost[n]:.12f} | "
              f"{diff:.1e}{'' if same else ' **DIFFERENT**'} |")
    if not ok:
        print("optimal costs differ", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
