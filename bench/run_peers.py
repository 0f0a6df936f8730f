"""The side-by-side comparison in one run: softik's LM and gradient descent
against scikit-learn and PyTorch on the same samples file, in alternation.

  /usr/bin/python3 bench/run_peers.py --data samples.csv \
      --softik-bench build/release/bench/softik_train_bench --out peers.json

Rounds 1..R run every method once, in an order rotated each round; round r
seeds every method with seed + r. The target is then the lowest median final
training MSE of a peer; each peer's time to it is read from its timestamped
loss trajectory, and softik LM and GD are trained R more times (same seeds)
with the goal set to it. softik LM runs twice each time: as `softik train`
trains by default (the paper's unregularised LM, "softik-lm") and with its
input-weight decay ("softik-lm-decay", --input-decay, 1e-5 unless given).
Each process does one warm-up fit and times one fit in-process, so imports
and start-up are excluded; every process runs on one thread.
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


def log(text):
    print("run_peers: " + text, file=sys.stderr, flush=True)


def command(name, args, seed, goal=None):
    py = [sys.executable]
    if name.startswith("sklearn-"):
        return py + [os.path.join(HERE, "peers", "sklearn_peer.py"), "--method", name[8:],
                     "--data", args.data, "--seed", str(seed)]
    if name.startswith("torch-"):
        return py + [os.path.join(HERE, "peers", "torch_peer.py"), "--method", name[6:],
                     "--data", args.data, "--seed", str(seed)]
    solver = name.split("-")[1]
    cmd = [args.softik_bench, "--data", args.data, "--seed", str(seed), "--solver", solver]
    if name.endswith("-decay"):  # softik LM with its input-weight decay
        cmd += ["--input-decay", repr(args.input_decay)]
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
    ap.add_argument("--rounds", type=int, default=15)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--input-decay", type=float, default=1e-5,
                    help="lambda of the softik-lm-decay rows (softik train --input-decay)")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()

    # Phase 1: every method once per round, in rotated order; round r uses
    # seed + r for every method, so the medians cover initialisation too.
    names = PEERS + ["softik-lm", "softik-lm-decay", "softik-gd"]
    runs = {name: [] for name in names}
    trajectories = {name: [] for name in PEERS}
    for r in range(args.rounds):
        k = r % len(names)
        for name in names[k:] + names[:k]:
            res = run(command(name, args, args.seed + r))
            if "trajectory" in res:
                trajectories[name].append(res.pop("trajectory"))
            runs[name].append(res)
            log(f"round {r + 1}/{args.rounds} {name}: {res['seconds']:.4g} s, "
                f"MSE {res['train_mse']:.4g}")

    # The target: the lowest median final loss of a peer.
    median_mse = {n: statistics.median(x["train_mse"] for x in runs[n]) for n in PEERS}
    best_peer = min(PEERS, key=median_mse.get)
    target = median_mse[best_peer]
    log(f"target MSE {target:.6g} (median final loss of {best_peer})")
    for name in PEERS:
        for res, trajectory in zip(runs[name], trajectories[name]):
            res["time_to_target_s"] = common.time_to_loss(trajectory, target)

    # Phase 2: softik trained with the goal set to the target, same seeds.
    at_target = ("softik-lm@target", "softik-lm-decay@target", "softik-gd@target")
    for name in at_target:
        runs[name] = []
    for r in range(args.rounds):
        for name in at_target:
            res = run(command(name.split("@")[0], args, args.seed + r, goal=target))
            res["time_to_target_s"] = res["seconds"] if res["goal_reached"] else None
            runs[name].append(res)
            log(f"round {r + 1}/{args.rounds} {name}: {res['seconds']:.4g} s, "
                f"MSE {res['train_mse']:.4g}")

    keys = ("seconds", "iterations", "train_mse", "test_r2", "test_mape_pct",
            "time_to_target_s")
    methods = {name: {"library": results[0]["library"],
                      **{key: [x[key] for x in results] for key in keys if key in results[0]}}
               for name, results in runs.items()}
    report = {"target_mse": target, "best_peer": best_peer, "rounds": args.rounds,
              "input_decay": args.input_decay,
              "seeds": [args.seed + r for r in range(args.rounds)],
              "data": os.path.basename(args.data), "n_train": runs["softik-lm"][0]["n_train"],
              "n_test": runs["softik-lm"][0]["n_test"], "methods": methods}
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w", encoding="utf-8") as f:
        json.dump(report, f, indent=1)


if __name__ == "__main__":
    main()
