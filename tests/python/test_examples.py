"""The Python examples run as written: examples/python/quickstart.py makes
its PNG, and README.md's Python section runs."""
import os
import re
import subprocess
import sys

import numpy as np

from conftest import ROOT


def _run(args, cwd):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=300)


def test_quickstart_plots_the_figure8(tmp_path):
    png = tmp_path / "figure8.png"
    p = _run([str(ROOT / "examples" / "python" / "quickstart.py"), str(png)], tmp_path)
    assert p.returncode == 0, p.stderr
    assert f"wrote {png}" in p.stdout
    mean_mm = float(re.search(r"position error mean ([0-9.]+) mm", p.stdout).group(1))
    assert 0.0 < mean_mm < 10.0, p.stdout
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    import matplotlib.image
    image = matplotlib.image.imread(png)
    assert image.shape[:2] == (450, 1100)
    # Not blank: lines of several colours over the white background.
    assert np.unique(image.reshape(-1, image.shape[2]), axis=0).shape[0] > 50


def test_readme_python_section_runs(tmp_path):
    readme = (ROOT / "README.md").read_text()
    section = readme.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    (tmp_path / "readme_block.py").write_text(block)
    p = _run([str(tmp_path / "readme_block.py")], tmp_path)
    assert p.returncode == 0, p.stderr
    assert "mm mean error" in p.stdout
    assert "missing.csv" in p.stdout
