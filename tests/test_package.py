"""The package as users install it: a wheel (not an editable checkout) runs from an unrelated folder.

The wheel is built from this tree without build isolation (no network), installed with ``--no-deps``
into a fresh virtual environment that sees this environment's dependencies through a ``.pth`` line
(so nothing is downloaded); lfd_sim itself must come from the wheel, with its MJCF files inside it.
"""

import json
import os
import shutil
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


def _run(cmd, cwd, env=None, timeout=300):
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)
    assert proc.returncode == 0, f"{cmd}: {proc.stderr[-2000:]}"
    return proc


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    base = tmp_path_factory.mktemp("wheel")
    source = base / "source"  # a copy: the build writes build/ and *.egg-info, and must not see stale ones
    shutil.copytree(ROOT, source, symlinks=True, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "dist", "results", "*.egg-info", "__pycache__", ".pytest_cache", ".hypothesis"))
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(base / "dist"),
          str(source)], cwd=base)
    (wheel,) = (base / "dist").glob("lfd_sim-*.whl")
    venv = base / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], cwd=base)
    py = venv / "bin" / "python"
    purelib = Path(_run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], cwd=base).stdout.strip())
    deps = [p for p in {sysconfig.get_paths()["purelib"], *site.getsitepackages()} if Path(p).is_dir()]
    (purelib / "deps.pth").write_text("\n".join(deps) + "\n")  # this environment's packages, after the venv's own
    _run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps", "-q", str(wheel)], cwd=base)
    return venv


def test_the_wheel_ships_the_models_and_runs_both_experiments_from_an_unrelated_folder(installed, tmp_path):
    py, cli = installed / "bin" / "python", installed / "bin" / "lfd-sim"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}
    where = _run([str(py), "-c", "import lfd_sim, lfd_sim.sim.model as m; print(lfd_sim.__file__); print(m.ASSETS_DIR)"],
                 cwd=tmp_path, env=env).stdout.split()
    assert all(str(installed) in w for w in where), where  # from the wheel, not from this checkout
    _run([str(py), "-m", "lfd_sim.teach", "figure-eight", "--demos", "2", "--out", "x.npz"], cwd=tmp_path, env=env)
    assert (tmp_path / "x.npz").is_file()
    _run([str(cli), "figure-eight", "--demos", "x.npz", "--no-video", "--no-plots", "--out", "f8"], cwd=tmp_path, env=env)
    metrics = json.loads((tmp_path / "f8" / "metrics.json").read_text())
    assert metrics["n_demos"] == 2 and metrics["hausdorff_m"] < 0.05
    _run([str(cli), "grasp-empty", "--demos", "2", "--trials", "1", "--no-video", "--no-plots", "--out", "ge"],
         cwd=tmp_path, env=env)
    assert len(json.loads((tmp_path / "ge" / "metrics.json").read_text())["trials"]) == 1


def test_the_version_is_pyprojects():
    import tomllib

    import lfd_sim

    project = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())["project"]
    assert lfd_sim.__version__ == project["version"]
