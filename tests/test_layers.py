"""The layers of the house (docs/reference/layout.md), checked on the source itself.

- The packages stand in one order, each importing only from those below it (:data:`LAYERS`), and no
  module imports itself back through others: every ``lfd_sim`` import counts, at the top of a module or
  inside a function (only ``if TYPE_CHECKING:`` blocks are left out). A ``__main__`` module is an entry
  point and stands above all. The one exception is listed in :data:`UPWARD`, with its reason.
- ``lfd_sim.learn`` is numerics only: it imports neither MuJoCo nor a process pool (callers pass a map).
- Outside ``lfd_sim.tasks``, no module names a task: no task's name as a string, no import of a task's
  module. The exception is the per-task code by nature:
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
TASK_MODULES = {ref.split(":")[0].rpartition(".")[0] for ref in tasks.REGISTRY.values()} | {"lfd_sim.tasks.tabletop"}  # the packages
PER_TASK = ("tasks", "commands")

LAYERS = ("core", "lfd_sim", "learn", "stats", "sim", "data", "datasets", "viz", "teach", "tasks", "toolkit", "envs",
          "exports", "methods", "eval", "studies", "commands")  # bottom to top; "lfd_sim": the package's __init__
UPWARD = {  # (importer, imported): why
    ("lfd_sim.data.demofile", "lfd_sim.tasks"):
        "a demonstration file's task is checked against the registry's names (lfd_sim.tasks imports no task)",
}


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


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _runtime_imports(path: Path, known: set[str]) -> set[str]:
    """The lfd_sim modules ``path`` imports when it runs (at the top or in a function), by module name."""
    me = _module_name(path)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and getattr(child.test, "id", "") == "TYPE_CHECKING":
                continue
            names: list[str] = []
            if isinstance(child, ast.Import):
                names = [a.name for a in child.names]
            elif isinstance(child, ast.ImportFrom):
                base = child.module or ""
                if child.level:
                    base = ".".join(package.split(".")[: len(package.split(".")) - child.level + 1] + [base]).strip(".")
                names = [base] + [f"{base}.{a.name}" for a in child.names]
            for name in names:
                while name and name not in known:
                    name = name.rpartition(".")[0]
                if name.startswith("lfd_sim") and name != me:
                    found.add(name)
            visit(child)

    visit(ast.parse(path.read_text()))
    return found


def _graph() -> dict[str, set[str]]:
    paths = {_module_name(p): p for p in _modules()}
    return {m: _runtime_imports(p, set(paths)) for m, p in paths.items()}


def _layer(module: str) -> int:
    if module.endswith(".__main__") or module == "lfd_sim.__main__":
        return len(LAYERS)
    parts = module.split(".")
    return LAYERS.index(parts[1] if len(parts) > 1 else "lfd_sim")


def test_the_tests_mirror_the_packages():
    """A package's tests are in ``tests/<package>/`` (the house-wide ones, docs, layers, package and
    regression, at the top)."""
    folders = {p.name for p in PACKAGE.parent.joinpath("tests").iterdir() if p.is_dir() and p.name not in ("data", "__pycache__")}
    assert folders <= set(LAYERS), f"test folders with no package of that name: {sorted(folders - set(LAYERS))}"
    top = {p.name for p in PACKAGE.parent.joinpath("tests").glob("test_*.py")}
    assert top == {"test_docs.py", "test_layers.py", "test_package.py", "test_regression.py"}, sorted(top)


def test_every_package_has_a_layer():
    packages = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    assert packages == set(LAYERS) - {"lfd_sim"}, f"add {sorted(packages - set(LAYERS))} to LAYERS"


def test_the_packages_import_only_downward():
    upward = sorted((m, w) for m, ws in _graph().items() for w in ws if _layer(w) > _layer(m))
    unexplained = [pair for pair in upward if pair not in UPWARD]
    assert not unexplained, f"imports from a lower layer to a higher one: {unexplained}"
    assert len(upward) <= 3


def test_no_import_circle():
    graph = _graph()
    # Tarjan's strongly connected components, iteratively: a circle is a component of more than one module
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    circles: list[list[str]] = []
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            w = next(children, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                component = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    component.append(w)
                    if w == v:
                        break
                if len(component) > 1:
                    circles.append(sorted(component))
    assert not circles, f"import circles: {circles}"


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
