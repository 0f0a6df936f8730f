"""Writes bench/README.md from the measurements bench/run leaves in a results
directory; every figure in the README comes from those files.

  /usr/bin/python3 bench/make_readme.py bench/results > bench/README.md

Inputs: machine.json, {inference,train,sweep,lm_linear_solver}_bench.json
(Google Benchmark JSON with every repetition), peers.json
(bench/run_peers.py), study_time.txt (/usr/bin/time -v of `softik study paper`).
"""

import json
import os
import re
import statistics
import sys

# The targets of issue 7: (value, "<=" or ">=").
TARGET_BP_NS = 100.0
TARGET_ANALYTICAL_NS = 200.0
TARGET_WARM_INVERSION_US = 50.0
# "The best model by default", item 5: the spline inversion's warm query.
TARGET_SPLINE_WARM_US = 50.0
TARGET_LM_GOAL_MS = 20.0
TARGET_SWEEP_SPEEDUP = 1.8
TARGET_PEER_RATIO = 10.0

UNIT_SCALE = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def fmt(x, digits=3):
    if x is None:
        return "n/a"
    if 10 ** (digits - 1) <= abs(x) < 1e7:
        return f"{x:.0f}"
    if x == 0 or 1e-3 <= abs(x):
        return f"{x:.{digits}g}"
    return f"{x:.{digits - 1}e}"


def spread(values, scale=1.0, digits=3):
    """'median [min-max]' of values / scale."""
    v = [x / scale for x in values]
    med, lo, hi = statistics.median(v), min(v), max(v)
    return f"{fmt(med, digits)} [{fmt(lo, digits)}–{fmt(hi, digits)}]"


def verdict(value, target, sense, unit):
    """'met' or the gap, computed."""
    ok = value <= target if sense == "<=" else value >= target
    if ok:
        return "met"
    if sense == "<=":
        return f"**not met**: {fmt(value / target, 2)}x the target (+{fmt(value - target)} {unit})"
    return f"**not met**: {fmt(value)} vs {fmt(target)} ({fmt(target - value)} short)"


class Gbench:
    """The repetitions of every benchmark in a Google Benchmark JSON file."""

    def __init__(self, path):
        self.runs = {}
        self.context = {}
        if not os.path.exists(path):
            return
        data = load(path)
        self.context = data.get("context", {})
        for b in data["benchmarks"]:
            if b.get("run_type", "iteration") != "iteration" or b.get("error_occurred"):
                continue
            self.runs.setdefault(b.get("run_name", b["name"]), []).append(b)

    def seconds(self, name, field="cpu_time"):
        """Per-repetition times in seconds (field: cpu_time or real_time)."""
        return [r[field] * UNIT_SCALE[r["time_unit"]] for r in self.runs.get(name, [])]

    def counter(self, name, key):
        return [r[key] for r in self.runs.get(name, []) if key in r]


def benchmark_rows(inference, train, sweep, lm_solver):
    """(figure, median [range], unit, target text, verdict) rows."""
    rows = []

    def add(label, values, unit, target=None, sense="<="):
        if not values:
            rows.append((label, "missing (benchmark did not run)", unit, "", ""))
            return
        med = statistics.median(values)
        tgt = f"{sense} {fmt(target)} {unit}" if target is not None else ""
        ver = verdict(med, target, sense, unit) if target is not None else ""
        rows.append((label, spread(values), unit, tgt, ver))

    ns, us, ms = 1e-9, 1e-6, 1e-3
    per_query = lambda g, n: [x / ns for x in g.counter(n, "s_per_query")]  # noqa: E731
    add("BP 3-13-3, one query", [x / ns for x in inference.seconds("BM_BpQuery")], "ns",
        TARGET_BP_NS)
    add("BP 3-13-3, batch of 1000, per query", per_query(inference, "BM_BpBatch1000"), "ns",
        TARGET_BP_NS)
    add("analytical, one query", [x / ns for x in inference.seconds("BM_AnalyticalQuery")], "ns",
        TARGET_ANALYTICAL_NS)
    add("analytical, batch of 1000, per query", per_query(inference, "BM_AnalyticalBatch1000"),
        "ns", TARGET_ANALYTICAL_NS)
    for fwd, key in (("analytical", "Analytical"), ("BP", "Bp"), ("spline", "Spline")):
        add(f"inversion of {fwd} forward, warm, one query",
            [x / us for x in inference.seconds(f"BM_Inversion{key}WarmQuery")], "us",
            TARGET_SPLINE_WARM_US if key == "Spline" else TARGET_WARM_INVERSION_US)
        add(f"inversion of {fwd} forward, warm path of 1000, per query",
            [x * ns / us for x in per_query(inference, f"BM_Inversion{key}WarmPath1000")], "us",
            TARGET_WARM_INVERSION_US)
        add(f"inversion of {fwd} forward, cold, one query",
            [x / us for x in inference.seconds(f"BM_Inversion{key}ColdQuery")], "us")
        add(f"inversion of {fwd} forward, cold batch of 1000, per query",
            [x * ns / us for x in per_query(inference, f"BM_Inversion{key}ColdBatch1000")], "us")
    for name, label, target in (("BM_LmToPaperGoal", "LM 3-13-3 to the paper's goal (MSE 0.01)",
                                 TARGET_LM_GOAL_MS),
                                ("BM_LmToConvergence", "LM 3-13-3 to convergence", None),
                                ("BM_Gd500", "gradient descent, 500 batch epochs, lr 0.01", None),
                                ("BM_Gd500Online", "gradient descent, 500 online epochs, lr 0.01",
                                 None)):
        it, mse = train.counter(name, "iterations"), train.counter(name, "train_mse")
        extra = f" ({fmt(it[0])} iterations, MSE {fmt(mse[0])})" if it else ""
        add(label + extra, [x / ms for x in train.seconds(name)], "ms", target)
    conv_s, conv_it = train.seconds("BM_LmToConvergence"), train.counter("BM_LmToConvergence",
                                                                         "iterations")
    add("LM 3-13-3, time per iteration (to convergence)",
        [t / ms / it for t, it in zip(conv_s, conv_it) if it > 0], "ms")
    for solver in ("dense_qr", "dense_normal_cholesky"):
        name = f"BM_LmLinearSolver/{solver}"
        mse = lm_solver.counter(name, "train_mse")
        extra = f" (MSE {fmt(mse[0], 4)} after 40)" if mse else ""
        add(f"Ceres LM per iteration with {solver.upper()}{extra}",
            [x / ms for x in lm_solver.counter(name, "s_per_iteration")], "ms")
    t1 = sweep.seconds("BM_HiddenSweep/threads:1/real_time", "real_time")
    t2 = sweep.seconds("BM_HiddenSweep/threads:2/real_time", "real_time")
    n = sweep.counter("BM_HiddenSweep/threads:1/real_time", "trainings")
    label = f"hidden-size sweep 3..13 ({fmt(n[0]) if n else '?'} LM trainings)"
    add(label + ", 1 thread (wall)", [x / ms for x in t1], "ms")
    add(label + ", 2 threads (wall)", [x / ms for x in t2], "ms")
    ratios = [a / b for a, b in zip(t1, t2)]
    add("sweep speed-up, 2 threads vs 1 (per repetition pair)", ratios, "x",
        TARGET_SWEEP_SPEEDUP, ">=")
    return rows


def reached(values):
    """Times to the target, None where not reached: (median or None, text)."""
    hits = [v for v in values if v is not None]
    if len(hits) * 2 <= len(values):  # the median is "not reached"
        return None, f"not reached ({len(hits)}/{len(values)} rounds)"
    med = statistics.median([v if v is not None else float("inf") for v in values])
    note = "" if len(hits) == len(values) else f" ({len(hits)}/{len(values)} rounds)"
    return med, f"{fmt(med)} [{fmt(min(hits))}–{fmt(max(hits))}]{note}"


def lm_solver_note(lm_solver):
    """One computed sentence on the LM linear-solver comparison, or None."""
    qr = lm_solver.counter("BM_LmLinearSolver/dense_qr", "s_per_iteration")
    ch = lm_solver.counter("BM_LmLinearSolver/dense_normal_cholesky", "s_per_iteration")
    mse_qr = lm_solver.counter("BM_LmLinearSolver/dense_qr", "train_mse")
    mse_ch = lm_solver.counter("BM_LmLinearSolver/dense_normal_cholesky", "train_mse")
    if not qr or not ch:
        return None
    ratio = statistics.median(qr) / statistics.median(ch)
    same = abs(mse_qr[0] - mse_ch[0]) <= 1e-6 * max(mse_qr[0], 1e-300)
    return (f"LM's time per iteration is mostly the dense linear solve: with the "
            f"trainer's DENSE_NORMAL_CHOLESKY instead of DENSE_QR, Ceres is "
            f"{fmt(ratio)}x faster per iteration on this problem, reaching "
            f"{'the same' if same else 'a different'} MSE after 40 iterations "
            f"({fmt(mse_ch[0], 4)} vs {fmt(mse_qr[0], 4)}).")


def peer_section(peers):
    lines = []
    target = peers["target_mse"]
    methods = peers["methods"]
    seeds = peers["seeds"]
    lines.append(f"Same data ({peers['data']}), paper split ({peers['n_train']} training / "
                 f"{peers['n_test']} test pairs), z-score "
                 "standardisation with the training rows' statistics, 3-13-3 logistic network. "
                 f"{peers['rounds']} rounds, methods in rotated order each round; round r seeds "
                 f"every method with seed {seeds[0]} + r, so each figure is the median "
                 "[min–max] over rounds, initialisations included. Each process runs on one "
                 "thread and times one fit in-process after an untimed warm-up fit (imports and "
                 "start-up excluded).")
    lines.append("")
    lines.append("Loss, the same for all: **training MSE on the standardised outputs**, the mean "
                 "over the training rows and 3 outputs of (prediction − target)². Test R² is "
                 "CLI.md's (mean over the three chambers) and MAPE excludes 0 kPa targets, both "
                 "on the test rows in kPa, predictions clipped to 0:200 kPa.")
    lines.append("")
    lines.append(f"Target loss: **MSE {fmt(target, 4)}**, the median final loss of the best peer "
                 f"({peers['best_peer']}).")
    lines.append("")
    lines.append("| method | training time, s | iterations | training MSE | test R² | "
                 "test MAPE % | time to the target loss, s |")
    lines.append("|---|---|---|---|---|---|---|")
    ttt = {}
    for name, m in methods.items():
        if "time_to_target_s" in m:
            ttt[name], ttt_text = reached(m["time_to_target_s"])
        else:
            ttt_text = "see the goal = target loss row"
        label = name.replace("@target", ", goal = target loss")
        lines.append(f"| {label} | {spread(m['seconds'])} | {spread(m['iterations'])} | "
                     f"{spread(m['train_mse'])} | {spread(m['test_r2'], digits=4)} | "
                     f"{spread(m['test_mape_pct'])} | {ttt_text} |")
    lines.append("")
    peer_ttt = {n: t for n, t in ttt.items() if not n.startswith("softik") and t is not None}
    if not peer_ttt:
        lines.append("Verdict: no peer reached the target loss in most rounds; no ratio to report.")
        return lines
    fastest = min(peer_ttt, key=peer_ttt.get)
    decay = peers.get("input_decay")
    variants = [("softik-lm@target", "softik LM, no decay (the default)")]
    if "softik-lm-decay@target" in methods:
        variants.append(("softik-lm-decay@target", f"softik LM, `--input-decay {decay:g}`"))
    lines.append("| figure (medians over rounds) | value | target | verdict |")
    lines.append("|---|---|---|---|")
    met = {}
    notes = []
    for name, label in variants:
        lm_t = ttt.get(name)
        if lm_t is None:
            lines.append(f"| {label}: time to MSE {fmt(target, 4)} | not reached in most rounds | "
                         f">= {fmt(TARGET_PEER_RATIO)}x sooner than {fastest} | **not met** |")
            met[name] = False
            continue
        ratio = peer_ttt[fastest] / lm_t
        ver = ("met" if ratio >= TARGET_PEER_RATIO
               else f"**not met**: {fmt(TARGET_PEER_RATIO / ratio)}x short of the target")
        speed = f"{fmt(ratio)}x sooner" if ratio >= 1 else f"{fmt(1 / ratio)}x later"
        r2_lm = statistics.median(methods[name]["test_r2"])
        r2_peer = statistics.median(methods[fastest]["test_r2"])
        r2_ver = "met" if r2_lm >= r2_peer else f"**not met**: {fmt(r2_peer - r2_lm)} lower"
        met[name] = ratio >= TARGET_PEER_RATIO and r2_lm >= r2_peer
        lines.append(f"| {label}: time to MSE {fmt(target, 4)} vs the fastest peer's "
                     f"({fastest}, {fmt(peer_ttt[fastest])} s) | {speed} ({fmt(lm_t)} s) | "
                     f">= {fmt(TARGET_PEER_RATIO)}x sooner | {ver} |")
        lines.append(f"| {label}: test R² there vs {fastest}'s | "
                     f"{fmt(r2_lm, 4)} vs {fmt(r2_peer, 4)} | equal or better | {r2_ver} |")
        pairs = [(a, b) for a, b in zip(methods[name]["test_r2"], methods[fastest]["test_r2"])
                 if a is not None and b is not None]
        wins = sum(a >= b for a, b in pairs)
        lines.append(f"| {label}: rounds with test R² equal or better than {fastest}'s "
                     f"(same round, same seed number) | {wins} of {len(pairs)} | | |")
        if r2_lm < r2_peer:
            lm_all = [v for v in methods[name]["test_r2"] if v is not None]
            peer_all = [v for v in methods[fastest]["test_r2"] if v is not None]
            spread_min = min(max(lm_all) - min(lm_all), max(peer_all) - min(peer_all))
            relation = "smaller" if r2_peer - r2_lm < spread_min else "not smaller"
            notes.append(f"{label}: the R² medians differ by {fmt(r2_peer - r2_lm)}, {relation} "
                         f"than the spread over initialisations of either method "
                         f"({fmt(min(lm_all), 4)}–{fmt(max(lm_all), 4)} against "
                         f"{fmt(min(peer_all), 4)}–{fmt(max(peer_all), 4)}).")
    lines.append("")
    winners = [label for name, label in variants if met.get(name)]
    if winners:
        lines.append("The target (at least " + fmt(TARGET_PEER_RATIO) + "x sooner at equal or "
                     "better test R²) is met by " + " and by ".join(winners) + ".")
    else:
        lines.append("The target (at least " + fmt(TARGET_PEER_RATIO) + "x sooner at equal or "
                     "better test R²) is **not met** by "
                     + ("either softik LM variant." if len(variants) > 1 else "softik LM."))
    for note in notes:
        lines.append("")
        lines.append(note)
    if decay is not None and len(variants) > 1:
        lines.append("")
        lines.append("softik LM trains without decay by default, as in the paper. "
                     f"The decay adds λ/2·Σv² (λ = {decay:g}) to the loss for the weights from the "
                     "inputs to the hidden layer only (solvers/trainer.h); the goal and every "
                     "MSE above stay the data MSE. It keeps the hidden sigmoids' slopes small. "
                     "The paper split tests chamber 1's 40, 120 and 200 kPa levels; 200 kPa lies "
                     "beyond its training levels (0, 80, 160 kPa), so test R² includes "
                     "extrapolation. The benchmark's λ was picked from a scan of 1e-6 to 1e-4 "
                     "on this samples file; tests/studies/input_decay_test.cc checks the gain "
                     "on grids from two other rig seeds.")
    return lines


def memory_section(path):
    if not os.path.exists(path):
        return ["`softik study paper` was not measured (study_time.txt missing)."]
    text = open(path, encoding="utf-8").read()
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", text)
    status = re.search(r"Exit status: (\d+)", text)
    signal = re.search(r"Command terminated by signal (\d+)", text)
    nonzero = re.search(r"Command exited with non-zero status (\d+)", text)
    if signal:
        outcome = f"**crashed**: terminated by signal {signal.group(1)} (peak up to the crash)"
    elif nonzero:
        outcome = f"**failed**: exit status {nonzero.group(1)}"
    else:
        outcome = f"exit status {status.group(1) if status else 'n/a'}"
    lines = ["| figure | value |", "|---|---|"]
    lines.append(f"| peak resident memory of `softik study paper` | "
                 f"{fmt(int(rss.group(1)) / 1024.0) if rss else 'n/a'} MiB |")
    lines.append(f"| its wall time (one run, m:ss) | {wall.group(1) if wall else 'n/a'} |")
    lines.append(f"| its outcome | {outcome} |")
    return lines


def first_report_section(path):
    if not os.path.exists(path):
        return ["`bench/first-report` has not run (first_report.json missing)."]
    r = load(path)
    share = 100.0 * r["build_s"] / r["total_s"] if r["total_s"] else 0.0
    verdict_text = "met" if r["total_s"] <= r["target_s"] else "NOT met"
    return [
        "From a clean clone to `out/paper/report.html` with `scripts/study-paper`'s two steps "
        "(build only the executable and its image plugin, then the default study), packages "
        "installed, ccache off; measured by `bench/first-report` at softik "
        f"{r['revision']} on {r['cores']} cores.",
        "",
        "| figure | value |",
        "|---|---|",
        f"| time to the first report | {r['total_s']:.0f} s (target <= {r['target_s']} s: "
        f"{verdict_text}) |",
        f"| of which the build ({r['build_steps']} build steps) | {r['build_s']:.0f} s "
        f"({share:.0f} %) |",
        f"| of which `softik study paper` | {r['study_s']:.0f} s |",
        f"| load average before, after | {r['load_before']}; {r['load_after']} |",
    ]


def python_section(path):
    """bench/python_predict.py's figures: the Python module's predict on 10^5
    targets from numpy against the C++ Predict loop, one thread."""
    if not os.path.exists(path):
        return ["The Python comparison did not run (python_predict.json missing)."]
    r = load(path)
    ok = "met" if r["ratio"] <= r["max_ratio"] else "missed"
    when = f" Measured {r['date']} (load average {r['loadavg']})." if r.get("date") else ""
    return [
        f"`model.predict(tips, threads=1)` on {r['queries']} targets in a float64 numpy array "
        f"against bench/python_predict_bench's C++ `Predict` loop over the same model file "
        f"({r['model']}) and targets; best CPU time of the repetitions, per query "
        f"(`bench/python_predict.py`).{when}",
        "",
        "| figure | value | unit | target | verdict |",
        "|---|---|---|---|---|",
        f"| Python predict, per query | {fmt(r['python_s_per_query'] * 1e9)} | ns |  |  |",
        f"| C++ Predict, per query | {fmt(r['cpp_s_per_query'] * 1e9)} | ns |  |  |",
        f"| ratio Python / C++ | {fmt(r['ratio'])} | x | <= {fmt(r['max_ratio'])} x | {ok} |",
    ]


def large_file_section(path):
    """bench/large_file_bench's figures: ReadSamples' heap per row kept and its
    speed on 10^5 and 2*10^6 rows, and the time to report a bad line 3."""
    g = Gbench(path)
    if not g.runs:
        return ["`softik_large_file_bench` did not run (large_file_bench.json missing)."]
    lines = [
        "`ReadSamples` streams a samples file row by row (core/csv.h CsvReader): what it holds is "
        "the rows it keeps. Heap in use after reading minus before (glibc `mallinfo2`, small and "
        "mmap'd blocks), per row; a bad line 3 of a 2-million-row file is reported without "
        "reading the rest (`bench/large_file_bench.cc`).",
        "",
        "| figure | value | unit | target | verdict |",
        "|---|---|---|---|---|",
    ]
    for rows in (100000, 2000000):
        name = f"BM_ReadSamples/{rows}/iterations:2"
        heap = g.counter(name, "heap_bytes_per_row")
        rate = g.counter(name, "rows_per_s")
        if heap:
            h = max(heap)
            lines.append(f"| heap kept per row, {rows} rows | {fmt(h)} | bytes | <= 300 bytes | "
                         f"{verdict(h, 300, '<=', 'bytes')} |")
        if rate:
            lines.append(f"| reading speed, {rows} rows | {fmt(min(rate) / 1e6)} | million rows/s |  |  |")
    bad = g.seconds("BM_BadLine3OfALargeFile")
    if bad:
        lines.append(f"| error on line 3 of a 2-million-row file | {fmt(min(bad) * 1e6)} | us |  |  |")
    return lines


def recipe_section(path):
    """bench/recipe-r2's figures: test R^2 of softik's recipe and the paper's
    on grid seeds 1-8 of the simulated rig."""
    if not os.path.exists(path):
        return ["`bench/recipe-r2` has not run (recipe_r2.json missing)."]
    r = load(path)
    rows = r["rows"]
    target = r["target_r2"]
    on_target = [x for x in rows if x["seed"] in r["target_seeds"]]
    worst = min(x["softik"]["test_r2"] for x in on_target)
    ok = "met" if worst >= target else "NOT met"
    lines = [
        "`softik collect grid --seed S`, then `softik train --json` with each recipe; test R² on "
        "the paper split's test rows, and the training's wall time (`bench/recipe-r2`, softik "
        f"{r['revision']}; load average before {r['load_before']}, after {r['load_after']}). "
        f"Target: R² >= {target} on seeds 1-5 with the default recipe: {ok} "
        f"(lowest {worst:.5f}). Seeds 6-8 were not used to choose the recipe's decay grid.",
        "",
        "| grid seed | softik recipe R² | its time, s | paper recipe R² | its time, s |",
        "|---|---|---|---|---|",
    ]
    for x in rows:
        lines.append(f"| {x['seed']} | {x['softik']['test_r2']:.5f} | {x['softik']['seconds']:.2f} | "
                     f"{x['paper']['test_r2']:.5f} | {x['paper']['seconds']:.2f} |")
    return lines


def spline_section(path):
    """bench/spline-vs-bp's figures: the spline inversion's and the BP
    network's drive error on the noise-free simulated rig, build seeds 1-5."""
    if not os.path.exists(path):
        return ["`bench/spline-vs-bp` has not run (spline_vs_bp.json missing)."]
    r = load(path)
    rows = r["rows"]
    ratios = [x["spline"]["mean_mm"] / x["bp"]["mean_mm"] for x in rows]
    worst = max(ratios)
    ok = "met" if worst <= r["target_ratio"] else "NOT met"
    lines = [
        "`softik collect grid --rig sim --ideal` (no hysteresis, ripple or camera noise, so the error "
        "is the model's own) for each build seed (the fabrication asymmetry), both models trained on "
        "every pair, and `softik drive` to the tips of the 5³ grid between the training levels "
        f"(`bench/spline-vs-bp`, softik {r['revision']}; load average before {r['load_before']}, "
        f"after {r['load_after']}). BP is softik's recipe; the spline is "
        "`--model inversion --forward spline`. "
        f"Target: the spline's mean error at most {r['target_ratio']}x the BP network's: {ok} "
        f"(highest ratio {worst:.2f}).",
        "",
        "| build seed | BP mean, mm | BP max, mm | spline mean, mm | spline max, mm | ratio | "
        "BP training, s | spline fit, s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for x, ratio in zip(rows, ratios):
        b, sp = x["bp"], x["spline"]
        lines.append(f"| {x['seed']} | {b['mean_mm']:.3f} | {b['max_mm']:.3f} | {sp['mean_mm']:.3f} | "
                     f"{sp['max_mm']:.3f} | {ratio:.2f} | {b['train_seconds']:.2f} | "
                     f"{sp['train_seconds']:.2f} |")
    return lines


def kinds_section(path):
    """bench/kinds' figures: every model kind's true and measured figure-8
    error and test R^2, rig seeds 1-5."""
    if not os.path.exists(path):
        return ["`bench/kinds` has not run (kinds.json missing)."]
    r = load(path)
    lines = [
        "Every kind along the figure-8 on the simulated rig (hysteresis, ripple and camera noise) for each "
        "rig seed S (build seed S and noise seed S), trained as `softik train` does by default on "
        "`softik collect grid` (bp-paper: `--recipe paper`; bp-hysteresis on `softik collect excitation "
        "--steps 1080`; analytical from `softik calibrate` on `softik collect elongation`; learned: "
        "`softik learn --rounds 3` from bp along the figure-8), driven from vented "
        f"(`bench/kinds`, softik {r['revision']}; load average before {r['load_before']}, after "
        f"{r['load_after']}). Mean over the seeds, [lowest–highest seed]. Test R^2: `softik evaluate` "
        "on the grid's paper-split test rows, each row predicted alone (for bp-hysteresis, from vented, "
        "which is not the history the grid's rows had).",
        "",
        "| kind | true mean, mm | measured mean, mm | test R^2 | waypoints not ok |",
        "|---|---|---|---|---|",
    ]
    for row in r["rows"]:
        s = row["seeds"]
        t = [x["true_mean_mm"] for x in s]
        m = [x["mean_mm"] for x in s]
        q = [x["test_r2"] for x in s if x["test_r2"] is not None]
        r2 = (f"{sum(q) / len(q):.5f} [{min(q):.5f}–{max(q):.5f}]" if len(q) == len(s)
              else "n/a (trains on every grid row)")
        lines.append(f"| {row['kind']} | {sum(t) / len(t):.3f} [{min(t):.3f}–{max(t):.3f}] | "
                     f"{sum(m) / len(m):.3f} [{min(m):.3f}–{max(m):.3f}] | {r2} | "
                     f"{sum(x['not_ok'] for x in s)} |")
    return lines


def ensemble_section(path):
    """bench/ensemble-vs-bp's figures: BP, the default ensemble (every member
    on every pair) and the bootstrap ensemble along the figure-8 on four
    physics of the simulated rig, rig seeds 1-5."""
    if not os.path.exists(path):
        return ["`bench/ensemble-vs-bp` has not run (ensemble-vs-bp.json missing)."]
    r = load(path)
    names = {"bp": "BP (softik recipe)", "ensemble": "ensemble (default: every member on every pair)",
             "bootstrap": "ensemble `--bootstrap`"}
    physics = list(r["physics"])

    def stat(values, digits):
        return (f"{sum(values) / len(values):.{digits}f} "
                f"[{min(values):.{digits}f}–{max(values):.{digits}f}]")

    def signed(values):
        return (f"{sum(values) / len(values):+.3f} [{min(values):+.3f}, {max(values):+.3f}]")

    lines = [
        "`softik train --model bp|ensemble [--bootstrap]` on `softik collect grid` of the simulated rig "
        "(hysteresis, ripple and camera noise) for rig seeds S = 1-5 (build seed S and noise seed S; "
        "training `--seed S`), on four physics (rig configurations: "
        + "; ".join(f"{k}: `{v}`" for k, v in r["physics"].items())
        + "), driven along that rig's default figure-8 from vented, and on the same build with "
        "`--ideal` (no hysteresis, ripple or noise: the model's own error) "
        f"(`bench/ensemble-vs-bp`, softik {r['revision']}; load average before {r['load_before']}, after "
        f"{r['load_after']}). True error: the noise-free tip's. Mean over the seeds, [lowest–highest seed]; "
        "\"− BP\" is the paired difference to BP's true error on the same rig and seed. Test R^2: "
        "`softik evaluate` on the grid's paper-split test rows.",
        "",
        "| physics | model | true mean, mm | − BP, mm | measured mean, mm | ideal rig, mm | test R^2 |",
        "|---|---|---|---|---|---|---|",
    ]
    for ph in physics:
        rows = [x for x in r["rows"] if x["physics"] == ph]
        for m in ("bp", "ensemble", "bootstrap"):
            diff = ("" if m == "bp" else
                    signed([x[m]["true_mean_mm"] - x["bp"]["true_mean_mm"] for x in rows]))
            lines.append(f"| {ph} | {names[m]} | {stat([x[m]['true_mean_mm'] for x in rows], 3)} | {diff} | "
                         f"{stat([x[m]['mean_mm'] for x in rows], 3)} | "
                         f"{stat([x[m]['ideal_mean_mm'] for x in rows], 3)} | "
                         f"{stat([x[m]['test_r2'] for x in rows], 5)} |")
    lines += [
        "",
        "The members, each saved as a bp model file and evaluated and driven alone (mean over the seeds of "
        "the mean over the 5 members, [lowest–highest member]); the members' training MSE (standardised, "
        "on what each trained on) over BP's; the ensemble's spread (`softik predict`'s uncertainty_kpa) "
        "along the figure-8 and the waypoints it flags, summed over the seeds:",
        "",
        "| physics | ensemble | members' test R^2 | members' true mean, mm | members' training MSE / BP's | "
        "spread along the figure-8, kPa | waypoints flagged |",
        "|---|---|---|---|---|---|---|",
    ]
    for ph in physics:
        rows = [x for x in r["rows"] if x["physics"] == ph]
        for m in ("ensemble", "bootstrap"):
            r2 = [y["test_r2"] for x in rows for y in x[m]["members"]]
            true = [y["true_mean_mm"] for x in rows for y in x[m]["members"]]
            mse = [x[m]["train_loss"] / x["bp"]["train_loss"] for x in rows]
            lines.append(f"| {ph} | {names[m]} | {stat(r2, 5)} | {stat(true, 3)} | {stat(mse, 2)} | "
                         f"{stat([x[m]['figure8_spread_kpa'] for x in rows], 2)} | "
                         f"{sum(x[m]['figure8_flagged'] for x in rows)} |")
    allrows = r["rows"]
    n = len(allrows)
    lower = sum(x["ensemble"]["true_mean_mm"] < x["bp"]["true_mean_mm"] for x in allrows)
    lower_boot = sum(x["ensemble"]["true_mean_mm"] < x["bootstrap"]["true_mean_mm"] for x in allrows)
    r2_boot = sum(x["ensemble"]["test_r2"] >= x["bootstrap"]["test_r2"] for x in allrows)
    worst = max(allrows, key=lambda x: x["ensemble"]["true_mean_mm"] - x["bp"]["true_mean_mm"])
    mean = {m: sum(x[m]["true_mean_mm"] for x in allrows) / n for m in ("bp", "ensemble", "bootstrap")}
    lines += [
        "",
        f"Over the {n} rigs and seeds, the mean true error was {mean['bp']:.3f} mm with BP, "
        f"{mean['ensemble']:.3f} mm with the default ensemble and {mean['bootstrap']:.3f} mm with the "
        f"bootstrap ensemble. The default ensemble drove closer than BP on {lower} and closer than "
        f"the bootstrap ensemble on {lower_boot}; its test R^2 was at least the bootstrap ensemble's on "
        f"{r2_boot}. Its largest deficit to BP: "
        f"{worst['ensemble']['true_mean_mm'] - worst['bp']['true_mean_mm']:+.3f} mm ({worst['physics']}, "
        f"seed {worst['seed']}: {worst['ensemble']['true_mean_mm']:.3f} against "
        f"{worst['bp']['true_mean_mm']:.3f} mm, {worst['bp']['iterations']} iterations chosen by the recipe).",
    ]
    return lines


def closed_loop_section(path):
    """bench/closed-loop's figures: closed-loop drives' true error by tip
    measurements per correction, against open-loop BP, rig seeds 1-5."""
    if not os.path.exists(path):
        return ["`bench/closed-loop` has not run (closed_loop.json missing)."]
    r = load(path)
    rows, counts = r["rows"], r["counts"]
    open_mean = sum(x["open_bp"]["true_mean_mm"] for x in rows) / len(rows)
    lines = [
        "`softik drive --closed-loop` on the simulated rig (hysteresis, ripple and camera noise) for each "
        "rig seed S (build seed S and noise seed S), along that rig's default figure-8: BP (softik's recipe, "
        "trained on `softik collect grid`) and bp-hysteresis (play form, trained on `softik collect "
        "excitation --steps 1080`), by tip measurements averaged per correction (`--measurements`; "
        f"`bench/closed-loop`, softik {r['revision']}; load average before {r['load_before']}, after "
        f"{r['load_after']}). True error: the noise-free tip's, mean over the seeds; open-loop BP: "
        f"{open_mean:.3f} mm. Target: closed loop with the best model at most {r['target_ratio']}x "
        "open-loop BP's. Without `--measurements`, a closed-loop drive averages 4.",
        "",
        "| measurements per correction | BP closed loop, true mean, mm | ratio | bp-hysteresis closed loop, "
        "true mean, mm | ratio | verdict (bp-hysteresis) |",
        "|---|---|---|---|---|---|",
    ]
    for n in counts:
        bp = sum(x["closed"]["bp"][n]["true_mean_mm"] for x in rows) / len(rows)
        h = sum(x["closed"]["bp-hysteresis"][n]["true_mean_mm"] for x in rows) / len(rows)
        ok = "met" if h / open_mean <= r["target_ratio"] else "NOT met"
        default = " (the default)" if n == "4" else ""
        lines.append(f"| {n}{default} | {bp:.3f} | {bp / open_mean:.2f} | {h:.3f} | {h / open_mean:.2f} | {ok} |")
    return lines


def hysteresis_section(path):
    """bench/hysteresis-vs-bp's figures: bp-hysteresis (play form) against
    plain BP along the figure-8 on the simulated rig, rig seeds 1-5."""
    if not os.path.exists(path):
        return ["`bench/hysteresis-vs-bp` has not run (hysteresis_vs_bp.json missing)."]
    r = load(path)
    rows = r["rows"]
    ratios = [x["hysteresis"]["true_mean_mm"] / x["bp"]["true_mean_mm"] for x in rows]
    mean_ratio = sum(x["hysteresis"]["true_mean_mm"] for x in rows) / sum(x["bp"]["true_mean_mm"] for x in rows)
    ok = "met" if max(ratios) <= r["target_ratio"] else "NOT met"
    lines = [
        "The simulated rig with its valve hysteresis, ripple and camera noise, for each rig seed S "
        "(build seed S and noise seed S): "
        "BP (softik's recipe) trained on `softik collect grid`, bp-hysteresis on "
        "`softik collect excitation --steps 1080` (as many measurements as the grid: a random walk "
        "of commands whose rows carry the sensors' "
        "pressures, so the play form is trained: valve play operators fitted to commanded -> "
        "measured pressures and inverted along the path), both driven along the default figure-8 "
        f"(`bench/hysteresis-vs-bp`, softik {r['revision']}; load average before {r['load_before']}, "
        f"after {r['load_after']}). True error: the noise-free tip's. "
        f"Target: bp-hysteresis's true error at most {r['target_ratio']}x plain BP's: {ok} "
        f"(highest ratio {max(ratios):.2f}; over the seeds {mean_ratio:.2f}).",
        "",
        "| rig seed | BP true mean, mm | BP measured mean, mm | bp-hysteresis true mean, mm | "
        "bp-hysteresis measured mean, mm | ratio (true) | valve fit rms / commanded rms, kPa |",
        "|---|---|---|---|---|---|---|",
    ]
    for x, ratio in zip(rows, ratios):
        b, h = x["bp"], x["hysteresis"]
        fit = (f"{h['play_rms_kpa']:.2f} / {h['plain_rms_kpa']:.2f}" if h.get("play_rms_kpa") is not None
               else h["form"])
        lines.append(f"| {x['seed']} | {b['true_mean_mm']:.3f} | {b['mean_mm']:.3f} | "
                     f"{h['true_mean_mm']:.3f} | {h['mean_mm']:.3f} | {ratio:.2f} | {fit} |")
    return lines


def learn_section(path):
    """bench/learn-rounds' figures: softik learn's last model against the
    starting one along the figure-8, rig seeds 1-5, by measurements per
    waypoint; the issue's target is on the mean over the seeds."""
    if not os.path.exists(path):
        return ["`bench/learn-rounds` has not run (learn_rounds.json missing)."]
    r = load(path)
    counts = sorted({x["measurements"] for x in r["rows"]})
    lines = [
        "`softik learn --rounds " + str(r["rounds"]) + "` on the simulated rig (hysteresis, ripple and "
        "camera noise) for each rig seed S (build seed S and noise seed S), starting from BP (softik's "
        "recipe) trained on `softik collect grid`, along that rig's default figure-8; after the rounds "
        "both models are driven along it again, on noise neither was trained on "
        f"(`bench/learn-rounds`, softik {r['revision']}; load average before {r['load_before']}, "
        f"after {r['load_after']}). True error: the noise-free tip's, mean over the seeds. "
        f"Target: the last model's at most {r['target_ratio']}x the starting model's.",
        "",
        "| tip measurements per waypoint | start, true mean, mm | last, true mean, mm | ratio | verdict | "
        "highest ratio of one seed |",
        "|---|---|---|---|---|---|",
    ]
    for m in counts:
        rows = [x for x in r["rows"] if x["measurements"] == m]
        start = sum(x["start"]["true_mean_mm"] for x in rows) / len(rows)
        last = sum(x["final"]["true_mean_mm"] for x in rows) / len(rows)
        ok = "met" if last / start <= r["target_ratio"] else "NOT met"
        default = " (the default)" if m == 1 else ""
        lines.append(f"| {m}{default} | {start:.3f} | {last:.3f} | {last / start:.2f} | {ok} | "
                     f"{max(x['ratio'] for x in rows):.2f} |")
    lines += [
        "",
        "By seed, with the default (one measurement per waypoint):",
        "",
        "| rig seed | true mean by round (the model driven), mm | start, true mean, mm | last, true mean, mm | "
        "start, measured mean, mm | last, measured mean, mm | ratio |",
        "|---|---|---|---|---|---|---|",
    ]
    for x in (x for x in r["rows"] if x["measurements"] == 1):
        by_round = " → ".join(f"{v:.3f}" for v in x["rounds"])
        lines.append(f"| {x['seed']} | {by_round} | {x['start']['true_mean_mm']:.3f} | "
                     f"{x['final']['true_mean_mm']:.3f} | {x['start']['mean_mm']:.3f} | "
                     f"{x['final']['mean_mm']:.3f} | {x['ratio']:.2f} |")
    return lines


def main():
    results = sys.argv[1]
    machine = load(os.path.join(results, "machine.json"))
    inference = Gbench(os.path.join(results, "inference_bench.json"))
    train = Gbench(os.path.join(results, "train_bench.json"))
    sweep = Gbench(os.path.join(results, "sweep_bench.json"))
    lm_solver = Gbench(os.path.join(results, "lm_linear_solver_bench.json"))
    out = []
    out.append("# softik benchmarks")
    out.append("")
    out.append("Generated by `bench/run` from the measurements in `bench/results/`; do not edit "
               "by hand (rerun `bench/run`).")
    out.append("")
    out.append(f"- Machine: {machine['cpu']}, {machine['cores']} cores, {machine['os']}")
    out.append(f"- Date: {machine['date_start']} to {machine['date_end']}; softik "
               f"{machine['revision']}, {machine['compiler']}, Release build: "
               f"{machine.get('build', 'release preset')}")
    out.append(f"- Load average (1, 5, 15 min) at start: {machine['loadavg_start']}; at end: "
               f"{machine['loadavg_end']}. The machine is shared: a load near or above the core "
               "count means other work competed for the CPU, so times are inflated; CPU time "
               "(not wall time) is reported where a benchmark runs on one thread.")
    if machine.get("loadavg_stages"):
        out.append("- Load average as each stage began: " + "; ".join(machine["loadavg_stages"]))
    reps = machine.get("repetitions")
    out.append("")
    out.append("## Google Benchmark programs")
    out.append("")
    out.append(f"{reps} repetitions each, in random interleaved order within each program; "
               "median [min–max] over repetitions; CPU time per "
               "query or training (the sweep: wall time). Data: the simulated rig's grid, "
               "`softik collect grid --seed 7`, paper split.")
    out.append("")
    out.append("| figure | median [min–max] | unit | target | verdict |")
    out.append("|---|---|---|---|---|")
    for label, value, unit, target, ver in benchmark_rows(inference, train, sweep, lm_solver):
        out.append(f"| {label} | {value} | {unit} | {target} | {ver} |")
    note = lm_solver_note(lm_solver)
    if note:
        out.append("")
        out.append(note)
    out.append("")
    out.append("## softik against scikit-learn and PyTorch")
    out.append("")
    peers_path = os.path.join(results, "peers.json")
    if os.path.exists(peers_path):
        out.extend(peer_section(load(peers_path)))
    else:
        out.append("The peer comparison did not run (peers.json missing).")
    out.append("")
    out.append("## Training recipes")
    out.append("")
    out.extend(recipe_section(os.path.join(results, "recipe_r2.json")))
    out.append("")
    out.append("## Every model kind")
    out.append("")
    out.extend(kinds_section(os.path.join(results, "kinds.json")))
    out.append("")
    out.append("## Ensemble against one network")
    out.append("")
    out.extend(ensemble_section(os.path.join(results, "ensemble-vs-bp.json")))
    out.append("")
    out.append("## The spline inversion")
    out.append("")
    out.extend(spline_section(os.path.join(results, "spline_vs_bp.json")))
    out.append("")
    out.append("## History-aware inverse (bp-hysteresis)")
    out.append("")
    out.extend(hysteresis_section(os.path.join(results, "hysteresis_vs_bp.json")))
    out.append("")
    out.append("## Closed loop")
    out.append("")
    out.extend(closed_loop_section(os.path.join(results, "closed_loop.json")))
    out.append("")
    out.append("## Self-improving learning (softik learn)")
    out.append("")
    out.extend(learn_section(os.path.join(results, "learn_rounds.json")))
    out.append("")
    out.append("## Time to the first report")
    out.append("")
    out.extend(first_report_section(os.path.join(results, "first_report.json")))
    out.append("")
    out.append("## Python")
    out.append("")
    out.extend(python_section(os.path.join(results, "python_predict.json")))
    out.append("")
    out.append("## Memory")
    out.append("")
    out.extend(memory_section(os.path.join(results, "study_time.txt")))
    out.append("")
    out.append("## Large files")
    out.append("")
    out.extend(large_file_section(os.path.join(results, "large_file_bench.json")))
    out.append("")
    out.append("## How it is measured")
    out.append("")
    build = machine.get("build", "")
    how = ("builds the release preset (`scripts/setup release`)" if build.startswith("release")
           else "builds the release preset (`scripts/setup release`) or, as in this run, takes "
                "the Release build named by SOFTIK_BENCH_BUILD")
    out.append(f"- `bench/run` {how}, writes the "
               "samples file, runs `inference_bench`, `train_bench`, `lm_linear_solver_bench` "
               "and `sweep_bench` with "
               "`--benchmark_repetitions`, then `bench/run_peers.py`, then `/usr/bin/time -v "
               "softik study paper`, and regenerates this file with `bench/make_readme.py`.")
    out.append("- Peer settings: sklearn MLPRegressor lbfgs (max_iter 2000, defaults otherwise) "
               "and adam (lr 0.01, 500 full-batch epochs), alpha 0; PyTorch float64 LBFGS "
               "(strong Wolfe, max_iter 2000) and SGD (lr 0.01, 500 full-batch epochs) on MSE/2; "
               "softik LM (Ceres, to convergence or at most 2000 iterations; with the goal set "
               "to the target; without and with the input-weight decay) and GD (lr 0.01, 500 epochs). A peer's time to the target is read "
               "from its own loss trajectory, timestamped at every loss evaluation or epoch; "
               "softik's is the training time with the goal set to the target.")
    out.append("")
    sys.stdout.write("\n".join(out))


if __name__ == "__main__":
    main()
