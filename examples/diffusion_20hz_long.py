"""Diffusion Policy (LeRobot 0.6.1) at 20 Hz frames, trained 15 000 steps: the positive control's second try.

As :mod:`examples.diffusion_20hz` (``frame_stride`` 5: observation 2, prediction 16, execution 8 frames of
0.05 s, Chi et al.'s state-based setting), whose 10 000 steps reached above the cup and never came down
while its loss still fell; 15 000 steps is what this core affords in one sitting (about 75 minutes).

``python experiments/evaluate.py --task grasp-empty --methods examples.diffusion_20hz_long:learn@demonstrated --demos 10 --workers 1``
"""
from dataclasses import replace

from lfd_sim.methods import lerobot_policies as lp

SETTINGS = replace(lp.DIFFUSION, frame_stride=5, gradient_steps=15_000)


def learn(demos, seed: int = 0):
    return lp.learn_lerobot(demos, SETTINGS, seed=seed)
