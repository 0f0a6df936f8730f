"""Model files from Python: predict and predict_path equal `softik predict`
on the same file, save writes the file back byte for byte, and forward
models give tips and Jacobians."""
import csv
import json

import numpy as np
import pytest

import softik

TOL_KPA = 1e-9


def _cli_predictions(cli, model, tips, tmp_path, t=None, independent=False):
    targets = tmp_path / "targets.csv"
    softik.write_targets(targets, tips, t=t)
    out = tmp_path / "pressures.csv"
    cli("predict", "--model", model, "--targets", targets, "--out", out,
        *(["--independent"] if independent else []))
    rows = list(csv.DictReader(line for line in out.read_text().splitlines() if not line.startswith("#")))
    p = np.array([[float(r["p1_kpa"]), float(r["p2_kpa"]), float(r["p3_kpa"])] for r in rows])
    return p, np.array([r["status"] for r in rows])


def _grid_tips(data_dir):
    s = softik.read_samples(data_dir / "samples.csv")
    # Measured tips plus a few beyond the workspace (clamped or unreachable).
    far = np.array([[0.0, 0.0, 400.0], [80.0, 0.0, 150.0], [0.0, -20.0, 200.0]])
    return np.vstack([s.tips[::3], far])


def test_model_properties(bp_file):
    m = softik.load_model(bp_file)
    assert m.kind == "bp" and m.limits == (0.0, 200.0)
    assert "13" in m.name
    assert m.provenance["seed"] == 5 and m.provenance["options"]["hidden"] == 13
    assert m.forward is None
    with pytest.raises(TypeError, match="forward"):
        m.tip([100.0, 100.0, 100.0])


def test_predict_equals_softik_predict(bp_file, data_dir, tmp_path, cli):
    m = softik.load_model(bp_file)
    tips = _grid_tips(data_dir)
    p, status = m.predict(tips)
    assert p.shape == tips.shape and p.dtype == np.float64 and status.shape == (len(tips),)
    cli_p, cli_status = _cli_predictions(cli, bp_file, tips, tmp_path)
    np.testing.assert_allclose(p, cli_p, rtol=0, atol=TOL_KPA)
    assert list(status) == list(cli_status)
    assert "clamped" in set(status)  # the far targets hit the limits
    assert np.all((p >= 0.0) & (p <= 200.0))
    # One row in, one row out; any thread count gives the same numbers.
    one, s1 = m.predict(tips[0])
    assert one.shape == (3,) and s1 == status[0]
    np.testing.assert_array_equal(m.predict(tips, threads=1)[0], m.predict(tips, threads=3)[0])


def test_predict_path_equals_softik_predict_on_a_path(data_dir, tmp_path, cli):
    cli("calibrate", "--data", data_dir / "elongation.csv", "--out", tmp_path / "an.json")
    cli("train", "--data", data_dir / "samples.csv", "--model", "inversion", "--forward", "analytical",
        "--calibration", tmp_path / "an.json", "--out", tmp_path / "inv.json")
    f8 = softik.figure8(waypoints=15)
    t = np.linspace(0.0, 7.0, len(f8))  # timed targets: `softik predict` solves them as a path
    m = softik.load_model(tmp_path / "inv.json")
    p, status = m.predict_path(f8.tips)
    cli_p, cli_status = _cli_predictions(cli, tmp_path / "inv.json", f8.tips, tmp_path, t=t)
    np.testing.assert_allclose(p, cli_p, rtol=0, atol=TOL_KPA)
    assert list(status) == list(cli_status)
    ind, _ = m.predict(f8.tips)
    cli_ind, _ = _cli_predictions(cli, tmp_path / "inv.json", f8.tips, tmp_path, t=t, independent=True)
    np.testing.assert_allclose(ind, cli_ind, rtol=0, atol=TOL_KPA)


def test_save_writes_what_the_cli_wrote(bp_file, tmp_path):
    softik.load_model(bp_file).save(tmp_path / "again.json")
    assert (tmp_path / "again.json").read_bytes() == bp_file.read_bytes()


def test_forward_models_give_tip_and_jacobian(data_dir, tmp_path, cli):
    cli("calibrate", "--data", data_dir / "elongation.csv", "--out", tmp_path / "an.json")
    for path in [tmp_path / "an.json"]:
        m = softik.load_model(path)
        assert m.forward is not None and m.forward.kind == "analytical"
        p = np.array([[60.0, 20.0, 100.0], [0.0, 0.0, 0.0], [150.0, 150.0, 150.0]])
        tips = m.tip(p)
        jac = m.jacobian(p)
        assert tips.shape == (3, 3) and jac.shape == (3, 3, 3)
        # The Jacobian is the tip's derivative: central differences, 1e-3 kPa.
        h = 1e-3
        for i in range(3):
            dp = np.zeros(3)
            dp[i] = h
            fd = (m.tip(p[0] + dp) - m.tip(p[0] - dp)) / (2 * h)
            np.testing.assert_allclose(jac[0][:, i], fd, rtol=1e-5, atol=1e-7)
        # Equal pressures lengthen the actuator straight along z.
        assert abs(tips[2][0]) < 1e-9 and abs(tips[2][1]) < 1e-9 and tips[2][2] > tips[1][2]
        # The inverse of the forward model's tip is its pressures again.
        back, status = m.predict(tips[:1])
        assert status[0] == "ok"
        np.testing.assert_allclose(back[0], p[0], atol=1e-6)


def test_bad_model_files_raise_input_error(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"kind": "bp"')
    with pytest.raises(softik.InputError, match="bad.json"):
        softik.load_model(bad)
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps({"format_version": 1, "kind": "nonsense"}))
    with pytest.raises(softik.InputError, match="wrong.json"):
        softik.load_model(wrong)
    with pytest.raises(softik.InputError, match="missing.json"):
        softik.load_model(tmp_path / "missing.json")


def test_bad_tips_raise_input_error(bp_file):
    m = softik.load_model(bp_file)
    with pytest.raises(softik.InputError, match=r"\(N, 3\)"):
        m.predict(np.zeros((5, 2)))
    with pytest.raises(softik.InputError):
        m.predict(np.zeros((2, 3, 3)))
    with pytest.raises(softik.InputError, match="tips"):
        m.predict("abc")
    with pytest.raises(softik.InputError, match="row 1 is not finite"):
        m.predict([[0.0, 0.0, 200.0], [np.inf, 0.0, 200.0]])
