"""softik's quick start from Python: collect the grid on the simulated rig,
train the BP network, predict the figure-8's pressures, drive it, and plot
the path and the pressures into a PNG.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/quickstart.py figure8.png
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import softik  # noqa: E402


def main(out="figure8.png"):
    rig = softik.SimRig(seed=1)
    samples = rig.collect_grid(repeats=2)                   # 216 points, 2 passes
    model = softik.train(samples, model="bp", seed=1, goal=0.001)
    targets = softik.figure8(rig=rig)                        # 41 waypoints, checked reachable
    pressures, status = model.predict_path(targets.tips)
    run = softik.drive(model, targets, rig=rig)
    m = run.metrics()
    print(f"{model.name}: trained in {model.training['iterations']} iterations; figure-8 of "
          f"{len(targets)} waypoints, position error mean {m['mean_mm']:.2f} mm, max {m['max_mm']:.2f} mm "
          f"({m['mean_pct_length']:.2f} % of the length at rest); "
          f"{int((status != 'ok').sum())} clamped or unreachable")

    fig, (path_ax, p_ax) = plt.subplots(1, 2, figsize=(11, 4.5))
    path_ax.plot(targets.tips[:, 0], targets.tips[:, 1], "o-", ms=3, label="target")
    path_ax.plot(run.measured[:, 0], run.measured[:, 1], "x--", ms=4, label="measured")
    path_ax.set(xlabel="x (mm)", ylabel="y (mm)", title=f"figure-8, {model.name}")
    path_ax.set_aspect("equal", adjustable="datalim")
    path_ax.legend()
    for i in range(3):
        p_ax.plot(pressures[:, i], label=f"p{i + 1}")
    p_ax.set(xlabel="waypoint", ylabel="pressure (kPa)", ylim=model.limits,
             title="predicted pressures")
    p_ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    print(f"wrote {out}")
    return run


if __name__ == "__main__":
    main(*sys.argv[1:2])
