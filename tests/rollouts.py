"""Helpers the tests share: a learned controller's first actions in its task's environment, and a free
body posed by hand for the scorers' tests on constructed states."""

import numpy as np


def pose_free_body(model, data, body: str, xyz, tilt_deg: float = 0.0) -> None:
    """Put the free body ``body`` at ``xyz`` [m], tilted by ``tilt_deg`` about world x (its free joint's qpos)."""
    t = np.deg2rad(tilt_deg)
    adr = model.jnt_qposadr[model.body_jntadr[model.body(body).id]]
    data.qpos[adr:adr + 3] = xyz
    data.qpos[adr + 3:adr + 7] = [np.cos(t / 2), np.sin(t / 2), 0.0, 0.0]


def controller_actions(controller, task, steps: int = 5) -> np.ndarray:
    """The actions (steps, 6) ``controller`` takes from a fresh nominal episode of ``task``, each stepped."""
    from lfd_sim.envs import load  # dm_control opens its EGL display when imported: where a test asks

    env = load(task)
    ts = env.reset()
    controller.reset(ts.observation)
    out = []
    for _ in range(steps):
        a = controller.act(ts.observation)
        out.append(a)
        ts = env.step(a)
    return np.array(out)  # (steps, 6)
