"""DATA.md's files through softik's readers and writers: arrays, comments,
byte-identical round trips, and the CLI's errors as InputError."""
import numpy as np
import pytest

import softik


def test_read_samples_gives_float64_rows_and_comments(data_dir):
    s = softik.read_samples(data_dir / "samples.csv")
    assert s.pressures.dtype == np.float64 and s.tips.dtype == np.float64
    assert s.pressures.shape == (216 * 2, 3) and s.tips.shape == (216 * 2, 3)
    assert set(np.unique(s.pressures)) == {0.0, 40.0, 80.0, 120.0, 160.0, 200.0}
    assert s.rep is not None and set(np.unique(s.rep)) == {1, 2}
    assert s.measured is not None and s.measured.shape == s.pressures.shape
    assert s.t is not None and np.all(np.diff(s.t) > 0)
    assert any("sim" in c for c in s.comments), s.comments
    # The tips are where the rig measured them: z within the actuator's reach.
    assert 150.0 < s.tips[:, 2].min() < s.tips[:, 2].max() < 300.0


def test_write_samples_is_byte_identical_to_the_cli(data_dir, tmp_path):
    original = (data_dir / "samples.csv").read_bytes()
    s = softik.read_samples(data_dir / "samples.csv")
    softik.write_samples(tmp_path / "copy.csv", s)
    assert (tmp_path / "copy.csv").read_bytes() == original
    # From bare arrays: the required columns and the comments given.
    softik.write_samples(tmp_path / "bare.csv", s.pressures, s.tips, comments=["made in a test"])
    back = softik.read_samples(tmp_path / "bare.csv")
    assert back.rep is None and back.t is None and back.measured is None
    assert back.comments == ["made in a test"]
    np.testing.assert_array_equal(back.pressures, s.pressures)
    np.testing.assert_array_equal(back.tips, s.tips)


def test_targets_round_trip(tmp_path, cli):
    cli("trajectory", "figure8", "--out", tmp_path / "f8.csv", "--waypoints", 21)
    t = softik.read_targets(tmp_path / "f8.csv")
    assert t.tips.shape == (21, 3) and t.tips.dtype == np.float64
    assert t.comments and np.asarray(t).shape == (21, 3)
    np.testing.assert_allclose(t.tips[0], t.tips[-1], atol=1e-6)  # a closed path
    t.write(tmp_path / "copy.csv")
    assert (tmp_path / "copy.csv").read_bytes() == (tmp_path / "f8.csv").read_bytes()
    softik.write_targets(tmp_path / "mine.csv", [[0.0, -20.0, 200.0], [1.5, 2.5, 210.0]], t=[0.0, 0.5])
    mine = softik.read_targets(tmp_path / "mine.csv")
    np.testing.assert_array_equal(mine.tips, [[0.0, -20.0, 200.0], [1.5, 2.5, 210.0]])
    np.testing.assert_array_equal(mine.t, [0.0, 0.5])


def test_python_figure8_is_the_cli_figure8(tmp_path, cli):
    cli("trajectory", "figure8", "--out", tmp_path / "f8.csv")
    np.testing.assert_array_equal(softik.figure8().tips, softik.read_targets(tmp_path / "f8.csv").tips)


def test_malformed_file_raises_input_error_with_file_line_col(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,1,2,200\n40,0,abc,1,2,200\n")
    with pytest.raises(softik.InputError) as e:
        softik.read_samples(bad)
    assert isinstance(e.value, ValueError)
    assert str(e.value).startswith(f"{bad}:3:")
    missing = tmp_path / "missing.csv"
    missing.write_text("p1_kpa,p2_kpa,x_mm,y_mm,z_mm\n0,0,1,2,200\n")
    with pytest.raises(softik.InputError, match="p3_kpa"):
        softik.read_samples(missing)
    with pytest.raises(softik.InputError, match="nope.csv"):
        softik.read_targets(tmp_path / "nope.csv")


def test_bad_arrays_raise_input_error_and_write_nothing(tmp_path):
    with pytest.raises(softik.InputError, match=r"\(N, 3\)"):
        softik.write_targets(tmp_path / "t.csv", np.zeros((4, 2)))
    with pytest.raises(softik.InputError, match="rows"):
        softik.write_samples(tmp_path / "s.csv", np.zeros((4, 3)), np.zeros((3, 3)))
    with pytest.raises(softik.InputError):
        softik.write_samples(tmp_path / "s.csv", np.zeros((2, 3)), np.full((2, 3), np.nan))
    assert list(tmp_path.iterdir()) == []


def test_elongation_reader_refuses_unequal_pressures(data_dir):
    e = softik.read_elongation(data_dir / "elongation.csv")
    assert np.all(e.pressures[:, 0] == e.pressures[:, 1])
    with pytest.raises(softik.InputError, match="samples.csv"):
        softik.read_elongation(data_dir / "samples.csv")
