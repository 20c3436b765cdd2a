import os
import sys

# Before numpy loads: one BLAS thread (small factorisations are 10-100x slower with OpenBLAS's
# threads on two cores), as lfd_sim itself does.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

# Headless rendering: choose EGL before anything imports mujoco (lfd_sim does the same).
if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

# torch's triton segfaults when it loads after Mesa's EGL has made a context (a test module that renders,
# collected before one that imports robomimic or LeRobot): the tests train on the CPU and never use it.
from lfd_sim.methods.torch_session import hide_triton_beside_mesa  # noqa: E402

hide_triton_beside_mesa()

# Property tests draw the same examples on every run (no flaky CI, no example database to carry),
# as everything else here is seeded.
from hypothesis import settings  # noqa: E402

settings.register_profile("lfd_sim", derandomize=True, database=None)
settings.load_profile("lfd_sim")


def pytest_collection_modifyitems(config, items):
    """With pytest-xdist (``-n``, ``--dist loadgroup``, as the README's test command runs): the tests of a
    module that share a module- or session-scoped fixture of their own go to one worker, so that fixture
    (a harness run, recorded demonstrations) is computed once; every other test goes wherever a worker
    is free."""
    import pytest

    for item in items:
        defs = getattr(getattr(item, "_fixtureinfo", None), "name2fixturedefs", {}) or {}
        shared = any(d.scope in ("module", "session") and d.baseid.startswith(item.nodeid.split("::")[0])
                     for fixturedefs in defs.values() for d in fixturedefs)
        if shared:
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))


def _shared_root(tmp_path_factory):
    """A folder every xdist worker of this test run sees (the workers' base temporaries' parent)."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


import pytest  # noqa: E402


@pytest.fixture(scope="session")
def recorded(tmp_path_factory):
    """``recorded(task, n, seed)``: the path of ``task.demonstrations(n, seed=seed)`` saved, recorded once
    per test run and shared by the workers (the registry's tests over every task read the same sets
    instead of each recording its own: a two-cups demonstration is a 45 s rollout). Two workers that ask
    at once both record and rename the same bytes over the file (the teacher is deterministic)."""
    from lfd_sim import tasks
    from lfd_sim.data.demofile import save_demonstrations

    cache = _shared_root(tmp_path_factory) / "recorded_demonstrations"
    cache.mkdir(exist_ok=True)

    def get(name: str, n: int, seed: int):
        path = cache / f"{name}_n{n}_seed{seed}.npz"
        if not path.exists():
            save_demonstrations(path, tasks.get(name).demonstrations(n, seed=seed, workers=1))
        return path

    return get


# A demonstration longer than this is cut to its first FORMAT_SECONDS where a test checks the generic code
# (an environment's stepping, an export's layout and replay, a plan's record) rather than the task: the
# same code runs on every step, and two-cups' 41 s rollout (both cups, a scene 2x slower to step than
# grasp-empty's) cost the suite 3 minutes of a core there. Its first 20 s grasp, pour and set down cup a
# (the hand opens at 16 s); every other task's demonstration is shorter (grasp-empty's 16 s) and whole.
FORMAT_SECONDS = 20.0


def _first_seconds(demos, seconds: float = FORMAT_SECONDS):
    """``demos`` with every demonstration cut to its samples at ``time <= time[0] + seconds`` (its outcome
    and objects kept: they say what the whole demonstration did)."""
    from dataclasses import replace

    import numpy as np

    def cut(d):
        n = int(np.searchsorted(d.time, d.time[0] + seconds, side="right"))
        if n >= len(d.time):
            return d
        return replace(d, **{k: None if getattr(d, k) is None else getattr(d, k)[:n]
                             for k in ("time", "joints", "gripper", "tcp_pos", "tcp_quat")})

    return replace(demos, demos=tuple(cut(d) for d in demos.demos))


@pytest.fixture(scope="session")
def format_demo(recorded):
    """``format_demo(task)``: the first of ``recorded(task, 2, 2)`` alone (the teacher draws each
    demonstration from its own seed: it is ``demonstrations(1, seed=2)``), cut to :data:`FORMAT_SECONDS`."""
    from dataclasses import replace

    from lfd_sim.data.demofile import load_demonstrations

    def get(name: str):
        both = load_demonstrations(recorded(name, 2, 2))
        return _first_seconds(replace(both, demos=both.demos[:1]))

    return get


@pytest.fixture(scope="module")
def gl_available():
    """Skip the module's tests, saying why, where this process cannot render (no OpenGL back end)."""
    from lfd_sim.core.errors import RenderError
    from lfd_sim.sim import render

    try:
        render.ensure_available()
    except RenderError as exc:
        pytest.skip(f"no OpenGL back end: {exc}")
