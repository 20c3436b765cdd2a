"""ACT (LeRobot 0.6.1) on the agentview camera's 84 x 84 pictures and the state (``act-vision``) trained for
``STEPS`` gradient steps: the visuomotor positive control (docs/results/visuomotor.md).

``python experiments/evaluate.py --task grasp-empty --methods examples.act_vision:learn@demonstrated --demos 10``
"""
from dataclasses import replace

from lfd_sim.methods import lerobot_policies as lp

STEPS = 5_000


def learn(demos, seed: int = 0):
    return lp.learn_lerobot(demos, replace(lp.ACT_VISION, gradient_steps=STEPS), seed=seed)
