"""A learned controller's first actions in its task's environment, for the learners' tests."""

import numpy as np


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
