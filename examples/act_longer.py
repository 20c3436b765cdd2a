"""ACT (LeRobot 0.6.1) trained for 20 000 steps, twice ``examples/act_long.py``: the positive control's
second setting (docs/results/action-chunking.md).

``python experiments/evaluate.py --task grasp-empty --methods examples.act_longer:learn@demonstrated --demos 10``
"""
from dataclasses import replace

from lfd_sim.methods import lerobot_policies as lp

STEPS = 20_000


def learn(demos, seed: int = 0):
    return lp.learn_lerobot(demos, replace(lp.ACT, gradient_steps=STEPS), seed=seed)
