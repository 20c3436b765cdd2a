"""The pinned build reproduces a recorded grasp trial bit for bit, so a changed simulator is caught here.

``tests/data/pinned_trial.json`` holds one grasp-and-empty plan (the thesis method's, trial 0 at seed 0,
nominal) with its placement, and what this build made of it: the SHA-256 of the final MuJoCo state
(``mjSTATE_INTEGRATION``) of two replays and the trial's record. The replays:

- *MuJoCo alone*: the plan's knots interpolated linearly (exact IEEE arithmetic, no library numerics)
  into one control per physics step, stepped with ``mj_step`` from rest in the scene with the cup and
  bin placed: only MuJoCo (and the model) decides the final state.
- *the trial*: the task's own playback and score of the plan (servo trajectory, spline, monitor):
  MuJoCo, numpy and scipy together, as every result of the README is made.

If the first fails, the simulator changed; if only the second does, the numerics did. Either way the
published tables no longer come from this build: regenerate them, then record the new build with
``python tests/sim/test_pinned_build.py --write`` (a deliberate act, in the commit that changes the pin).
Hashes are recorded per machine architecture; another architecture is skipped, saying so.
"""

from __future__ import annotations

import hashlib
import json
import platform
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

DATA = Path(__file__).resolve().parents[1] / "data" / "pinned_trial.json"
RECORD_KEYS = ("success", "failure", "detail", "balls_in_trash", "lifted", "max_lift_m", "max_tilt_before_pour_deg",
               "max_bin_force_n", "max_table_force_n")


def _hash(model: mujoco.MjModel, data: mujoco.MjData) -> str:
    from lfd_sim.sim.states import get_state

    return hashlib.sha256(get_state(model, data).tobytes()).hexdigest()


def _plan(stored: dict):
    from lfd_sim.sim.plan import Plan

    return Plan(np.array(stored["time"]), np.array(stored["joints"]), np.array(stored["gripper"]))


def mujoco_alone(stored: dict) -> str:
    """The final state's hash of the plan's knots, linearly interpolated, stepped from rest."""
    from lfd_sim import tasks
    from lfd_sim.sim.model import arm_index
    from lfd_sim.sim.playback import at_rest

    task = tasks.get("grasp-empty")
    model = task.model()
    plan = _plan(stored)
    data = at_rest(model, plan.joints[0], float(plan.gripper[0]))
    task.prepare(model, data, stored["condition"])
    index = arm_index(model)
    act = np.append(index.actuators, index.gripper_actuator)
    knots = np.column_stack([plan.joints, plan.gripper])  # (T, 6)
    dt = model.opt.timestep
    steps = int(round((plan.time[-1] - plan.time[0]) / dt))
    t = plan.time[0] + dt * np.arange(1, steps + 1)
    ctrl = np.column_stack([np.interp(t, plan.time, knots[:, j]) for j in range(6)])  # (steps, 6)
    for u in ctrl:
        data.ctrl[act] = u
        mujoco.mj_step(model, data)
    return _hash(model, data)


def the_trial(stored: dict) -> tuple[str, dict]:
    """The final state's hash and the record of the task's own playback and score of the plan."""
    from lfd_sim import tasks

    task = tasks.get("grasp-empty")
    final: dict[str, str] = {}
    model = task.play_model(stored["condition"])
    result = task.play(_plan(stored), stored["condition"], None,
                       on_sample=lambda data: final.__setitem__("hash", _hash(model, data)))
    return final["hash"], {k: result.record[k] for k in RECORD_KEYS}


def _build() -> dict:
    from lfd_sim.core.versions import versions

    return {k: versions()[k] for k in ("mujoco", "numpy", "scipy", "python")}


@pytest.fixture(scope="module")
def stored():
    data = json.loads(DATA.read_text())
    arch = platform.machine()
    if arch not in data["builds"]:
        pytest.skip(f"no build recorded for {arch} (recorded: {sorted(data['builds'])}); "
                    f"record one with python tests/sim/test_pinned_build.py --write")
    return data, data["builds"][arch]


def test_mujoco_alone_reproduces_the_recorded_final_state(stored):
    data, build = stored
    assert mujoco_alone(data) == build["mujoco_alone_sha256"], (
        f"the simulator or the scene changed: recorded with {build['versions']}, running {_build()}; the README's tables no "
        f"longer come from this build (regenerate them, then python tests/sim/test_pinned_build.py --write)")


def test_the_trial_reproduces_the_recorded_final_state_and_record(stored):
    data, build = stored
    digest, record = the_trial(data)
    assert record == build["record"], f"recorded with {build['versions']}, running {_build()}"
    assert digest == build["trial_sha256"], (
        f"the trial's physics or numerics changed: recorded with {build['versions']}, running {_build()}")


def write() -> None:
    """Record the plan (the thesis method's trial 0 at seed 0, nominal) and this build's hashes."""
    from lfd_sim import tasks
    from lfd_sim.methods.gp_policy import learn
    from lfd_sim.methods.thesis import GPPlanner

    task = tasks.get("grasp-empty")
    old = json.loads(DATA.read_text()) if DATA.exists() else {"builds": {}}
    demos = task.demonstrations(4, seed=0)
    condition = task.conditions(1, 0, demos)[0]
    plan = GPPlanner(learn(demos, seed=0))(task.objects_for(condition))
    data = {"about": "tests/sim/test_pinned_build.py", "condition": condition, "time": plan.time.tolist(),
            "joints": plan.joints.tolist(), "gripper": plan.gripper.tolist(), "builds": old["builds"]}
    if old.get("condition") not in (None, condition) or old.get("joints") not in (None, data["joints"]):
        data["builds"] = {}  # another plan: the hashes of the old one no longer apply
    digest, record = the_trial(data)
    data["builds"][platform.machine()] = {"versions": _build(), "mujoco_alone_sha256": mujoco_alone(data),
                                          "trial_sha256": digest, "record": record}
    DATA.parent.mkdir(exist_ok=True)
    DATA.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {DATA}: {platform.machine()} {data['builds'][platform.machine()]}")


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python tests/sim/test_pinned_build.py --write   (records this build; read the docstring first)")
    write()
