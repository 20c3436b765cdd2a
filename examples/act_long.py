"""ACT (LeRobot 0.6.1) trained longer than the registered ``act``: the positive control's setting.

``python experiments/evaluate.py --task grasp-empty --methods examples.act_long:learn@demonstrated --demos 5``
"""
from dataclasses import replace

from lfd_sim.methods import lerobot_policies as lp

STEPS = 10_000


def learn(demos, seed: int = 0):
    return lp.learn_lerobot(demos, replace(lp.ACT, gradient_steps=STEPS), seed=seed)
