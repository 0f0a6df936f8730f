"""Shared fixtures of the Python module's suite: the softik executable (the
CLI the module must agree with) and small data sets made with it once per
session."""
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(os.environ.get("SOFTIK_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


def _exe():
    exe = os.environ.get("SOFTIK_EXE")
    if exe:
        return exe
    for build in ("build/release", "build/debug"):
        candidate = ROOT / build / "app" / "softik"
        if candidate.exists():
            return str(candidate)
    pytest.skip("the softik executable is not built (set SOFTIK_EXE)")


@pytest.fixture(scope="session")
def softik_exe():
    return _exe()


@pytest.fixture(scope="session")
def cli(softik_exe):
    """Runs `softik ARGS...`, returning the completed process; fails the test
    on a non-zero exit unless check=False."""
    def run(*args, check=True):
        p = subprocess.run([softik_exe, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"softik {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
        return p
    return run


@pytest.fixture(scope="session")
def data_dir(tmp_path_factory, cli):
    """A small grid (6 levels, 2 passes) and an elongation run from the
    simulated rig with seed 3, written by the CLI."""
    d = tmp_path_factory.mktemp("data")
    cli("collect", "grid", "--out", d / "samples.csv", "--repeats", 2, "--seed", 3)
    cli("collect", "elongation", "--out", d / "elongation.csv", "--seed", 3)
    return d


@pytest.fixture(scope="session")
def bp_file(data_dir, cli):
    """A BP model file trained by the CLI on data_dir's grid."""
    path = data_dir / "bp.json"
    cli("train", "--data", data_dir / "samples.csv", "--model", "bp", "--out", path, "--seed", 5,
        "--goal", 0.005)
    return path
