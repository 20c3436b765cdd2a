"""The figure server's plumbing: plain copies of the figures' inputs, and a server that needs no heavy module."""

from __future__ import annotations

import pickle
import subprocess
import sys
import textwrap
import types
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest

from lfd_sim.viz.figures import plain
from lfd_sim.methods.gp_policy import Policy
from lfd_sim.sim.model import load_model

ROOT = Path(__file__).resolve().parents[2]


class _Score(NamedTuple):
    rms: float
    per_axis: np.ndarray


@dataclass(frozen=True)
class _Result:
    score: _Score
    extras: types.MappingProxyType
    steps: tuple

    @property
    def n_steps(self) -> int:
        return len(self.steps)


def test_plain_keeps_fields_properties_and_nesting() -> None:
    r = _Result(_Score(0.5, np.arange(3.0)), types.MappingProxyType({"cup": np.ones(3)}), (1, 2))
    p = plain(r)
    assert isinstance(p, types.SimpleNamespace) and isinstance(p.score, types.SimpleNamespace)
    assert p.score.rms == 0.5 and np.array_equal(p.score.per_axis, np.arange(3.0))
    assert p.extras == {"cup": r.extras["cup"]} and p.steps == (1, 2) and p.n_steps == 2


def test_a_plain_policy_pickles_without_a_reference_to_lfd_sim() -> None:
    policy = Policy("figure-eight", 8.0, np.zeros((10, 6)), np.ones((10, 6)), info={"T": 10})
    data = pickle.dumps(plain(policy))
    assert b"lfd_sim" not in data
    back = pickle.loads(data)
    assert back.T == 10 and back.task == "figure-eight" and back.info == {"T": 10}


def test_plain_refuses_objects_without_a_plain_form() -> None:
    with pytest.raises(TypeError, match="MjModel has no plain form"):
        plain(load_model("katana"))


def test_the_figure_server_draws_without_importing_the_heavy_modules(tmp_path: Path) -> None:
    """In a fresh interpreter, as a command runs it: the server forks before anything heavy is imported,
    and the figure's process never loads SciPy, MuJoCo or the learning code."""
    script = textwrap.dedent(f"""
        import sys
        from lfd_sim.viz.figures import FigureServer

        def heavy_modules():
            return sorted(m for m in ("scipy", "mujoco", "lfd_sim.methods.gp_policy", "lfd_sim.learn") if m in sys.modules)

        server = FigureServer()
        import numpy as np
        from lfd_sim.methods.gp_policy import Policy  # the heavy stack, in this process only

        T, n = 20, 30
        policy = Policy("figure-eight", 1.0, np.zeros((T, 6)), np.full((T, 6), 1e-4), info={{"heteroscedastic": True}})
        server.draw("plot_joint_policy", policy, _demos(n), {str(tmp_path / "joint.png")!r})
        server._server.submit(heavy_modules)
        paths, heavy = server.results()
        server.close()
        print(paths, heavy)
        assert heavy == [], heavy
    """)
    helper = textwrap.dedent("""
        def _demos(n):
            t = np.linspace(0.0, 1.0, n)
            from types import SimpleNamespace
            d = SimpleNamespace(time=t, joints=np.zeros((n, 5)), gripper=np.zeros(n))
            return SimpleNamespace(demos=(d, d), task="figure-eight", seed=0)
    """)
    text = script.replace("T, n = 20, 30", helper + "\nT, n = 20, 30")
    run = subprocess.run([sys.executable, "-c", text], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "joint.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
