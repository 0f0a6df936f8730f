"""Rigs, calibration, driving and the study from Python agree with the CLI:
the same seed collects the same data, calibrate gives `softik calibrate
--json`'s constants, drive writes `softik drive`'s run, study_paper writes
`softik study paper`'s Table 1; the rig's limits hold."""
import json

import numpy as np
import pytest

import softik


def test_sim_rig_commands_and_measures():
    rig = softik.SimRig(seed=2)
    assert rig.limits == (0.0, 200.0) and rig.length_at_rest_mm > 100.0
    rest = rig.measure()
    rig.command([120.0, 0.0, 0.0])
    bent = rig.measure()
    assert bent.shape == (3,)
    # Chamber 1 (at +y) lengthens and the tip bends away from it, towards -y.
    assert bent[1] < rest[1] - 5.0
    np.testing.assert_allclose(rig.read_pressures(), [120.0, 0.0, 0.0], atol=5.0)
    # The noise-free tip without history, a few mm from the measured one (hysteresis, noise).
    np.testing.assert_allclose(rig.equilibrium_tip([120.0, 0.0, 0.0]), bent, atol=5.0)
    rig.vent()


def test_rig_refuses_pressures_beyond_its_limits():
    rig = softik.SimRig(seed=2, limits=(0, 150))
    rig.command([100.0, 100.0, 100.0])
    for bad in ([151.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [np.nan, 0.0, 0.0]):
        with pytest.raises(softik.InputError):
            rig.command(bad)
    # Nothing was sent: the chambers still hold 100 kPa (to the sensors' noise).
    np.testing.assert_allclose(rig.read_pressures(), [100.0, 100.0, 100.0], atol=3.0)
    with pytest.raises(softik.InputError):
        rig.command([1.0, 2.0])
    with pytest.raises(softik.InputError, match="rig"):
        softik.Rig("warp:drive")


def test_collect_grid_equals_softik_collect(tmp_path, cli):
    cli("collect", "grid", "--out", tmp_path / "g.csv", "--levels", "0:200:100", "--repeats", 2,
        "--seed", 9)
    mine = softik.SimRig(seed=9).collect_grid(levels="0:200:100", repeats=2)
    theirs = softik.read_samples(tmp_path / "g.csv")
    assert len(mine) == 27 * 2
    for column in ("pressures", "tips", "measured", "t", "rep"):
        np.testing.assert_array_equal(getattr(mine, column), getattr(theirs, column))
    mine.write(tmp_path / "mine.csv")
    assert (tmp_path / "mine.csv").read_bytes() == (tmp_path / "g.csv").read_bytes()


def test_calibrate_equals_softik_calibrate(data_dir, tmp_path, cli):
    out = cli("calibrate", "--data", data_dir / "elongation.csv", "--out", tmp_path / "cli.json", "--json")
    want = json.loads(out.stdout)
    c = softik.calibrate(data_dir / "elongation.csv", out=tmp_path / "py.json")
    for key in ("k_per_mpa", "k_stderr", "l0_mm", "l0_stderr", "mu0_mpa", "rms_residual_kpa", "n"):
        assert getattr(c, key) == pytest.approx(want[key], rel=1e-12, abs=1e-15), key
    assert c.k == c.k_per_mpa and c.l0 == c.l0_mm and c.mu0 == c.mu0_mpa
    assert 0 < c.k_stderr < 0.1 * c.k and c.mu0_stderr > 0
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    assert c.model.kind == "analytical"
    # From a Samples object (the elongation reader's check applies to it too).
    again = softik.calibrate(softik.read_elongation(data_dir / "elongation.csv"))
    assert again.k_per_mpa == pytest.approx(c.k_per_mpa, rel=1e-12)
    with pytest.raises(softik.InputError, match="--loss"):
        softik.calibrate(data_dir / "elongation.csv", loss="square")


def test_drive_equals_softik_drive(bp_file, tmp_path, cli):
    cli("trajectory", "figure8", "--out", tmp_path / "f8.csv", "--waypoints", 21)
    cli("drive", "--model", bp_file, "--targets", tmp_path / "f8.csv", "--out", tmp_path / "cli.csv",
        "--seed", 4)
    targets = softik.read_targets(tmp_path / "f8.csv")
    run = softik.drive(softik.load_model(bp_file), targets, rig=softik.SimRig(seed=4),
                       out=tmp_path / "py.csv")
    theirs = softik.read_run(tmp_path / "cli.csv")
    for column in ("targets", "commanded", "measured", "error_mm", "true_tips", "true_error_mm"):
        np.testing.assert_array_equal(getattr(run, column), getattr(theirs, column))
    # The simulated rig's noise-free tip: within the camera noise of the
    # measurement, and its distance from the target.
    assert run.true_tips.shape == (21, 3)
    assert np.max(np.linalg.norm(run.true_tips - run.measured, axis=1)) < 2.0
    np.testing.assert_allclose(run.true_error_mm, np.linalg.norm(run.true_tips - run.targets, axis=1),
                               rtol=1e-12, atol=1e-12)
    assert list(run.status) == list(theirs.status)
    assert np.all((run.commanded >= 0) & (run.commanded <= 200))
    m = run.metrics()
    assert 0 < m["mean_mm"] < 15 and m["max_mm"] >= m["mean_mm"] and 0 < m["mean_pct_length"] < 10


def test_drive_refuses_a_model_for_other_limits(data_dir):
    m = softik.train(data_dir / "samples.csv", goal=0.05, limits="300:400")
    with pytest.raises(softik.InputError, match="limits"):
        softik.drive(m, softik.figure8(waypoints=5))


def test_study_paper_writes_the_clis_table1(tmp_path, cli):
    options = ["--quick", "--seed", 3, "--no-pointer", "--threads", 2]
    cli("study", "paper", "--out", tmp_path / "cli", *options)
    r = softik.study_paper(tmp_path / "py", quick=True, seed=3, no_pointer=True, threads=2)
    assert (tmp_path / "py" / "table1.csv").read_bytes() == (tmp_path / "cli" / "table1.csv").read_bytes()
    models = [row["model"] for row in r["table1"]]
    assert "bp" in models and "analytical" in models
    assert r["best_path"].endswith("best.json")
    with pytest.raises(softik.InputError, match="unknown option"):
        softik.study_paper(tmp_path / "x", quik=True)
    with pytest.raises(softik.InputError, match="--seed"):
        softik.study_paper(tmp_path / "x", seed=-2)


def _without_seconds(j):
    for run in j["runs"]:
        run.pop("seconds", None)
    return j


@pytest.mark.parametrize("kind,options,flags", [
    ("hidden", {"from_": 3, "to": 4, "repeats": 2, "epochs": 100},
     ["--from", 3, "--to", 4, "--repeats", 2, "--epochs", 100]),
    ("lr", {"lrs": [0.01, 0.1], "hidden": 5, "epochs": 50}, ["--lrs", "0.01,0.1", "--hidden", 5, "--epochs", 50]),
])
def test_sweep_equals_softik_sweep(data_dir, tmp_path, cli, kind, options, flags):
    samples = data_dir / "samples.csv"
    out = cli("sweep", kind, "--data", samples, "--out", tmp_path / "cli", "--seed", 6, "--json", *flags)
    want = _without_seconds(json.loads(out.stdout))
    got = softik.sweep(kind, samples, seed=6, threads=2, **options)
    assert all(run["seconds"] >= 0 for run in got["runs"])
    assert _without_seconds(got) == want
    assert len(got["runs"]) == (8 if kind == "hidden" else 3)
    with pytest.raises(softik.InputError, match="unknown option"):
        softik.sweep(kind, samples, tooo=4)
