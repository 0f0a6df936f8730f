"""`cmake --install` puts the package where Debian's python3 finds it
(lib/python3/dist-packages under the prefix), and the installed copy works."""
import os
import pathlib
import subprocess
import sys

import pytest

BUILD = pathlib.Path(os.environ.get("SOFTIK_BINARY_DIR", pathlib.Path.cwd()))


def test_install_tree_holds_an_importable_package(tmp_path):
    if not (BUILD / "cmake_install.cmake").exists():
        pytest.skip(f"{BUILD} is not a build tree (set SOFTIK_BINARY_DIR)")
    prefix = tmp_path / "usr"
    p = subprocess.run(["cmake", "--install", str(BUILD), "--prefix", str(prefix)], capture_output=True,
                       text=True)
    assert p.returncode == 0, p.stderr
    site = prefix / "lib" / "python3" / "dist-packages"
    assert (site / "softik" / "__init__.py").is_file()
    assert list((site / "softik").glob("_softik*.so"))
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    code = ("import softik, numpy as np; "
            "m = softik.train(softik.SimRig(seed=1).collect_grid(repeats=1), goal=0.05); "
            "p, s = m.predict(np.array([[0.0, -10.0, 220.0]])); "
            "print(softik.__file__, p.shape, s[0])")
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith(str(site / "softik" / "__init__.py")) and "(1, 3)" in p.stdout
