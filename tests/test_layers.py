"""The layers of the house (README, Repository layout), checked on the source itself.

- ``lfd_sim.learn`` is numerics only: it imports neither MuJoCo nor a process pool (callers pass a map).
- Outside ``lfd_sim.tasks``, no module names a task: no task's name as a string, no import of a task's
  module. The exceptions are the per-task code by nature: each task's teacher (``lfd_sim.teach``) and
  the command lines of the thesis's two experiments (``lfd_sim.commands``), which pick their task
  from the registry.
- ``import lfd_sim`` changes no environment variable of its host process.
"""

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

from lfd_sim import tasks

PACKAGE = Path(__file__).resolve().parents[1] / "lfd_sim"
TASK_MODULES = {ref.split(":")[0] for ref in tasks.REGISTRY.values()}
PER_TASK = ("tasks", "teach", "commands")


def _modules(sub: str = "") -> list[Path]:
    return sorted((PACKAGE / sub).rglob("*.py"))


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names |= {f"{node.module}.{a.name}" for a in node.names}
    return names


@pytest.mark.parametrize("path", _modules("learn"), ids=lambda p: p.name)
def test_learn_imports_neither_mujoco_nor_a_process_pool(path):
    bad = {n for n in _imports(path) if n.split(".")[0] in ("mujoco", "multiprocessing", "concurrent", "dm_control")
           or n.startswith(("lfd_sim.core.parallel", "lfd_sim.sim", "lfd_sim.eval", "lfd_sim.methods", "lfd_sim.tasks"))}
    assert not bad, f"{path.relative_to(PACKAGE)} imports {sorted(bad)}"


@pytest.mark.parametrize("path", [p for p in _modules() if p.relative_to(PACKAGE).parts[0] not in PER_TASK],
                         ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_module_outside_the_tasks_names_a_task(path):
    tree = ast.parse(path.read_text())
    named = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and n.value in tasks.names()}
    imported = {n for n in _imports(path) if any(n == m or n.startswith(m + ".") for m in TASK_MODULES)}
    assert not named and not imported, f"{path.relative_to(PACKAGE)} names {sorted(named | imported)}"


def test_import_lfd_sim_changes_no_environment_variable():
    code = ("import os, json; before = dict(os.environ); import lfd_sim, lfd_sim.tasks, lfd_sim.methods; "
            "lfd_sim.GaussianProcess; print(json.dumps(dict(os.environ) == before))")
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "OPENBLAS_NUM_THREADS", "PYOPENGL_PLATFORM")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "true"
