"""The side-by-side comparison in one run: softik's LM and gradient descent
against scikit-learn and PyTorch on the same samples file, in alternation.

  /usr/bin/python3 bench/run_peers.py --data samples.csv \
      --softik-bench build/release/bench/softik_train_bench --out peers.json

Round 0 runs every peer once (not counted) and fixes the target: the lowest
final training MSE a peer reaches. Rounds 1..R then run, in an order rotated
each round, every method plus softik LM and GD with the goal set to that
target. Each process does one warm-up fit and times one fit in-process, so
imports and start-up are excluded. Every process runs on one thread.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "peers"))
import common  # noqa: E402

PEERS = ["sklearn-lbfgs", "sklearn-adam", "torch-lbfgs", "torch-sgd"]


def command(name, args, goal=None):
    py = [sys.executable]
    if name.startswith("sklearn-"):
        return py + [os.path.join(HERE, "peers", "sklearn_peer.py"), "--method", name[8:],
                     "--data", args.data, "--seed", str(args.seed)]
    if name.startswith("torch-"):
        return py + [os.path.join(HERE, "peers", "torch_peer.py"), "--method", name[6:],
                     "--data", args.data, "--seed", str(args.seed)]
    solver = name.split("-")[1]
    cmd = [args.softik_bench, "--data", args.data, "--seed", str(args.seed), "--solver", solver]
    if solver == "lm":  # to convergence, or to the target
        cmd += ["--max-iterations", "2000" if goal is None else "10000"]
    else:  # the paper's gradient descent: lr 0.01, 500 epochs
        cmd += ["--lr", "0.01", "--max-iterations", "500"]
    return cmd + ["--goal", repr(goal if goal is not None else 0.0)]


def run(cmd):
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1",
               PYTHONWARNINGS="ignore")
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout
    return json.loads(out.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True)
    ap.add_argument("--softik-bench", required=True)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()

    first = {name: run(command(name, args)) for name in PEERS}
    best_peer = min(PEERS, key=lambda n: first[n]["train_mse"])
    target = first[best_peer]["train_mse"]
    print(f"run_peers: target MSE {target:.6g} (final loss of {best_peer})", file=sys.stderr)

    entries = [(n, None) for n in PEERS + ["softik-lm", "softik-gd"]]
    entries += [("softik-lm@target", target), ("softik-gd@target", target)]
    runs = {name: [] for name, _ in entries}
    for r in range(args.rounds):
        k = r % len(entries)
        for name, goal in entries[k:] + entries[:k]:
            res = run(command(name.split("@")[0], args, goal))
            if "trajectory" in res:
                res["time_to_target_s"] = common.time_to_loss(res.pop("trajectory"), target)
            runs[name].append(res)
            print(f"run_peers: round {r + 1}/{args.rounds} {name}: {res['seconds']:.4g} s, "
                  f"MSE {res['train_mse']:.4g}", file=sys.stderr)

    methods = {}
    for name, results in runs.items():
        last = results[-1]
        summary = {key: last[key] for key in ("library", "iterations", "train_mse", "test_r2",
                                              "test_mape_pct", "n_zero_excluded")}
        summary["seconds"] = [x["seconds"] for x in results]
        summary["train_mse_spread"] = (max(x["train_mse"] for x in results)
                                       - min(x["train_mse"] for x in results))
        if name.endswith("@target"):
            summary["goal_reached"] = all(x["goal_reached"] for x in results)
            summary["time_to_target_s"] = summary["seconds"] if summary["goal_reached"] else None
        elif "time_to_target_s" in last:
            ttt = [x["time_to_target_s"] for x in results]
            summary["time_to_target_s"] = None if None in ttt else ttt
        methods[name] = summary
    report = {"target_mse": target, "best_peer": best_peer, "rounds": args.rounds,
              "seed": args.seed, "data": os.path.basename(args.data),
              "median_seconds": {n: statistics.median(m["seconds"]) for n, m in methods.items()},
              "methods": methods}
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w", encoding="utf-8") as f:
        json.dump(report, f, indent=1)


if __name__ == "__main__":
    main()
