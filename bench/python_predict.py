#!/usr/bin/python3
"""Per-query time of softik's Python predict against the C++ Predict loop.

Trains the BP 3-13-3 (softik.train, seed 7) on the simulated rig's grid,
writes it and 10^5 targets (the grid's tips in turn, as inference_bench
does), times ``model.predict(tips, threads=1)`` from a numpy array (best CPU
time of --repeats calls), runs bench/python_predict_bench on the same model file and
targets, and prints both per-query times and their ratio. Exits 1 when the
ratio is above --max-ratio (1.5: issue 16's target).

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_predict.py \\
        --bench build/release/bench/python_predict_bench [--json out.json]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import softik


def python_per_query(model, tips, repeats, threads):
    """Best CPU time (and best wall time) of one predict call, per query."""
    best_cpu = best_wall = float("inf")
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        pressures, status = model.predict(tips, threads=threads)
        best_cpu = min(best_cpu, time.process_time() - cpu)
        best_wall = min(best_wall, time.perf_counter() - wall)
    assert pressures.shape == tips.shape and status.shape == (len(tips),)
    return best_cpu / len(tips), best_wall / len(tips)


def cpp_per_query(bench, model_path, targets_path, repeats):
    env = dict(os.environ, SOFTIK_BENCH_MODEL=model_path, SOFTIK_BENCH_TARGETS=targets_path)
    out = subprocess.run([bench, "--benchmark_format=json", f"--benchmark_repetitions={repeats}"],
                         env=env, check=True, capture_output=True, text=True).stdout
    runs = [b for b in json.loads(out)["benchmarks"] if b.get("run_type") == "iteration"]
    # The best CPU time per query over the repetitions, as on the Python side.
    return min(b["cpu_time"] * {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}[b["time_unit"]]
               / b["queries"] for b in runs)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default="build/release/bench/python_predict_bench")
    ap.add_argument("--queries", type=int, default=100000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--max-ratio", type=float, default=1.5)
    ap.add_argument("--json", help="also write the figures to this file")
    args = ap.parse_args()

    with tempfile.TemporaryDirectory(prefix="softik-bench-") as tmp:
        samples = softik.SimRig(seed=7).collect_grid()
        model = softik.train(samples, model="bp", seed=7, out=os.path.join(tmp, "bp.json"))
        tips = np.ascontiguousarray(np.resize(samples.tips, (args.queries, 3)))
        targets = os.path.join(tmp, "targets.csv")
        softik.write_targets(targets, tips)
        py, py_wall = python_per_query(model, tips, args.repeats, threads=1)
        cpp = cpp_per_query(args.bench, model.path, targets, args.repeats)

    figures = {"date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
               "loadavg": " ".join(open("/proc/loadavg").read().split()[:3]),
               "queries": args.queries, "model": model.name, "python_s_per_query": py,
               "python_wall_s_per_query": py_wall,
               "cpp_s_per_query": cpp, "ratio": py / cpp, "max_ratio": args.max_ratio}
    print(f"{model.name}, {args.queries} targets, one thread: Python predict {py * 1e9:.1f} ns/query, "
          f"C++ Predict {cpp * 1e9:.1f} ns/query, ratio {py / cpp:.3f} (target <= {args.max_ratio})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(figures, f, indent=1)
    return 0 if py / cpp <= args.max_ratio else 1


if __name__ == "__main__":
    sys.exit(main())
