"""train() from Python is `softik train`: the same model (within 1e-9 kPa,
in fact the same file) for the same data, options and seed; the CLI's option
names, defaults and errors; the GIL released; Ctrl-C stops it."""
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import softik

TOL_KPA = 1e-9


def _probe_tips(data_dir):
    s = softik.read_samples(data_dir / "samples.csv")
    return np.vstack([s.tips, s.tips.mean(axis=0) + [5.0, -3.0, 1.0]])


@pytest.mark.parametrize("options,flags", [
    ({}, []),
    ({"hidden": 7, "goal": 0.002, "restarts": 3}, ["--hidden", 7, "--goal", 0.002, "--restarts", 3]),
    ({"solver": "gd", "lr": 0.05, "epochs": 200, "gd_mode": "online", "split": "all"},
     ["--solver", "gd", "--lr", 0.05, "--epochs", 200, "--gd-mode", "online", "--split", "all"]),
    ({"input_decay": 1e-4, "limits": (0, 180)}, ["--input-decay", 1e-4, "--limits", "0:180"]),
    ({"recipe": "paper", "restarts": 2}, ["--recipe", "paper", "--restarts", 2]),
    ({"patience": 10, "validation": 0.3, "epochs": 80},
     ["--patience", 10, "--validation", 0.3, "--epochs", 80]),
])
def test_python_training_equals_cli_training(data_dir, tmp_path, cli, options, flags):
    samples = data_dir / "samples.csv"
    cli("train", "--data", samples, "--model", "bp", "--out", tmp_path / "cli.json", "--seed", 11, *flags)
    m = softik.train(samples, model="bp", seed=11, out=tmp_path / "py.json", **options)
    # The same file, byte for byte: weights, normalisation and provenance.
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    tips = _probe_tips(data_dir)
    p_py, s_py = m.predict(tips)
    p_cli, s_cli = softik.load_model(tmp_path / "cli.json").predict(tips)
    np.testing.assert_allclose(p_py, p_cli, rtol=0, atol=TOL_KPA)
    assert list(s_py) == list(s_cli)
    assert m.training["kind"] == "bp" and m.training["iterations"] >= 1
    assert m.path == str(tmp_path / "py.json")


def test_training_from_arrays_gives_the_same_model(data_dir, tmp_path, cli):
    samples = data_dir / "samples.csv"
    cli("train", "--data", samples, "--model", "bp", "--out", tmp_path / "cli.json", "--seed", 2)
    s = softik.read_samples(samples)
    from_samples = softik.train(s, seed=2)
    from_pair = softik.train((s.pressures, s.tips), seed=2)
    tips = _probe_tips(data_dir)
    p_cli, _ = softik.load_model(tmp_path / "cli.json").predict(tips)
    for m in (from_samples, from_pair):
        np.testing.assert_allclose(m.predict(tips)[0], p_cli, rtol=0, atol=TOL_KPA)
        assert m.path == ""  # kept in memory only
        assert m.provenance["data_path"].startswith("(array of 432 rows")


def test_inversion_training_equals_cli(data_dir, tmp_path, cli):
    samples = data_dir / "samples.csv"
    cli("train", "--data", samples, "--model", "inversion", "--out", tmp_path / "cli.json", "--seed", 4,
        "--hidden", 8)
    m = softik.train(samples, model="inversion", seed=4, hidden=8, out=tmp_path / "py.json")
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    assert m.kind == "inversion" and m.forward.kind == "bp"
    tips = softik.figure8(waypoints=9).tips
    np.testing.assert_allclose(m.predict_path(tips)[0],
                               softik.load_model(tmp_path / "cli.json").predict_path(tips)[0],
                               rtol=0, atol=TOL_KPA)


def test_defaults_are_the_clis(data_dir):
    m = softik.train(data_dir / "samples.csv", goal=0.05)
    opts = m.provenance["options"]
    assert opts["hidden"] == 13 and opts["solver"] == "lm" and opts["split"] == "paper"
    assert opts["limits"] == "0:200" and m.provenance["seed"] == 1


def test_bad_options_raise_the_clis_errors(data_dir, tmp_path, cli):
    samples = data_dir / "samples.csv"
    cli_err = cli("train", "--data", samples, "--out", tmp_path / "x.json", "--solver", "newton",
                  check=False)
    assert cli_err.returncode == 2
    with pytest.raises(softik.InputError) as e:
        softik.train(samples, solver="newton")
    assert str(e.value) in cli_err.stderr
    with pytest.raises(softik.InputError, match="unknown option 'hiden'"):
        softik.train(samples, hiden=5)
    with pytest.raises(softik.InputError, match="--hidden"):
        softik.train(samples, hidden="many")
    with pytest.raises(softik.InputError, match="--model: unknown kind 'svm'"):
        softik.train(samples, model="svm")
    with pytest.raises(softik.InputError, match="--limits"):
        softik.train(samples, limits="200:0")
    with pytest.raises(softik.InputError, match="nope.csv"):
        softik.train(tmp_path / "nope.csv")
    with pytest.raises(softik.InputError, match="--seed"):
        softik.train(samples, seed=-1)
    assert not (tmp_path / "x.json").exists()


def test_training_releases_the_gil(data_dir):
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.perf_counter()
    try:
        softik.train(data_dir / "samples.csv", goal=0.0, epochs=60, restarts=2, threads=1)
    finally:
        seconds = time.perf_counter() - start
        done.set()
        counter.join()
    during = [t for t in ticks if start < t < start + seconds]
    # With the GIL held the counter would stall for the whole training.
    assert seconds > 0.05, seconds
    assert len(during) > 0.25 * seconds / 0.0012, (len(during), seconds)


def test_ctrl_c_stops_a_long_training(data_dir):
    script = textwrap.dedent(f"""
        import sys, time, softik
        print("start", flush=True)
        t = time.perf_counter()
        try:
            softik.train({str(data_dir / 'samples.csv')!r}, recipe="paper", goal=0.0,
                         epochs=100000, solver="gd", lr=0.01, threads=1)
        except KeyboardInterrupt:
            print("interrupted after %.2f s" % (time.perf_counter() - t), flush=True)
            sys.exit(7)
        print("finished", flush=True)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=dict(os.environ))
    assert p.stdout.readline().strip() == "start"
    time.sleep(1.0)
    sent = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 7, (out, err)
    assert "interrupted" in out
    assert time.perf_counter() - sent < 10.0
