"""Diffusion Policy (LeRobot 0.6.1) trained longer than the registered ``diffusion``, on smaller batches:
the positive control's setting.

``python experiments/evaluate.py --task grasp-empty --methods examples.diffusion_long:learn@demonstrated --demos 5``
"""
from dataclasses import replace

from lfd_sim.methods import lerobot_policies as lp

STEPS = 5_000
BATCH = 32


def learn(demos, seed: int = 0):
    return lp.learn_lerobot(demos, replace(lp.DIFFUSION, gradient_steps=STEPS, batch_size=BATCH), seed=seed)
