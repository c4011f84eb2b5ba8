#!/usr/bin/env python3
"""Figures of the Python package (docs/python.md, issue 13), measured in one run:

1. the overhead of a fit called from Python against the CLI on the same motion, same arguments
   (wall time of synergy.fit in this process against the wall time of `synergy fit`, which also
   loads the file: both do the same work);
2. the cost per evaluation of a synergy model written in Python against the built-in SC (one
   thread, the fit's own time divided by its evaluations).

Usage (from the repository root, after a build):
  PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_overhead.py \
      --synergy build/apps/synergy --motion ../shared/mocap/hug_mp/csv/S01_trajs.csv
"""
import argparse
import statistics
import subprocess
import time

import numpy as np

import synergy


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--synergy", default="build/apps/synergy", help="the CLI of the same build")
    ap.add_argument("--motion", default="../shared/mocap/hug_mp/csv/S01_trajs.csv", help="HuG-MP subject file")
    ap.add_argument("--budget", type=int, default=20000, help="evaluations (the paper's budget by default)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=0, help="threads of the fit (0 = all cores)")
    a = ap.parse_args()
    sel = dict(subject="S01", task=1, repetition=1, kind="reach", limit=1)
    cli = [a.synergy, "fit", "--motion", a.motion, "--subject", "S01", "--task", "1", "--repetition", "1",
           "--kind", "reach", "--limit", "1", "--model", "SC", "--budget", str(a.budget), "--json",
           "--threads", str(a.threads)]

    import json

    py_times, cli_times, py_inner, cli_inner = [], [], [], []
    synergy.fit(a.motion, model="SC", budget=a.budget, **sel)  # warm the page cache and the module
    for _ in range(a.repeats):
        t = time.perf_counter()
        out = subprocess.run(cli, check=True, capture_output=True, text=True).stdout
        cli_times.append(time.perf_counter() - t)
        cli_inner.append(json.loads(out)["seconds"])
        t = time.perf_counter()
        r = synergy.fit(a.motion, model="SC", budget=a.budget, threads=a.threads, **sel)
        py_times.append(time.perf_counter() - t)
        py_inner.append(r.seconds)
    py, c = statistics.median(py_times), statistics.median(cli_times)
    print(f"fit SC of one HuG-MP reach ({r.evaluations} evaluations, {r.threads} threads), median of {a.repeats}:")
    print(f"  CLI    {c * 1000:8.1f} ms   (synergy fit, whole process)")
    print(f"  Python {py * 1000:8.1f} ms   (synergy.fit, in process)")
    print(f"  Python vs CLI: {100 * (py / c - 1):+.1f}%")
    pi, ci = statistics.median(py_inner), statistics.median(cli_inner)
    print(f"  the search alone (the run's wall time): CLI {ci * 1000:.1f} ms, Python {pi * 1000:.1f} ms, "
          f"{100 * (pi / ci - 1):+.1f}%")

    def parameters(n):
        return [(f"g{i + 1}", -5.0, 5.0, 1.0) for i in range(n)] + [("o", 0.0, 20.0, 0.0), ("s", 1.0, 10.0, 10.0)]

    synergy.register_model("PySC", parameters, lambda p: p[:-2],
                           lambda p, t: 1.0 / (1.0 + np.exp(p[-2] - p[-1] * t)))
    per_eval = {}
    for model in ("SC", "PySC"):
        costs = []
        for _ in range(a.repeats):
            f = synergy.fit(a.motion, model=model, budget=a.budget // 4, threads=1, **sel)
            costs.append(f.seconds / f.evaluations)
        per_eval[model] = statistics.median(costs)
    frames = r.captured[0].frames
    print(f"cost per evaluation ({frames}-frame motion, 1 thread), median of {a.repeats}:")
    for model, cost in per_eval.items():
        print(f"  {model:5s} {cost * 1e6:7.1f} µs")
    print(f"  Python model / built-in SC: {per_eval['PySC'] / per_eval['SC']:.2f}×")


if __name__ == "__main__":
    main()
