"""Diffusion Policy (LeRobot 0.6.1) at 20 Hz frames, the rate of Chi et al.'s robomimic tasks: the positive
control's setting.

At the registered 100 Hz (``frame_stride`` 1), Diffusion's observation horizon of 2 frames spans 0.01 s
and its prediction horizon of 16 spans 0.16 s; with ``frame_stride`` 5 they span 0.05 s and 0.8 s, as in
the authors' state-based setting (observation 2, prediction 16, execution 8 at 20 Hz). Each action is held
for the 5 control steps of its frame. Trained longer than the registered ``diffusion`` (10 000 steps).

``python experiments/evaluate.py --task grasp-empty --methods examples.diffusion_20hz:learn@demonstrated --demos 10 --workers 1``
"""
from dataclasses import replace

from lfd_sim.methods import lerobot_policies as lp

SETTINGS = replace(lp.DIFFUSION, frame_stride=5, gradient_steps=10_000)


def learn(demos, seed: int = 0):
    return lp.learn_lerobot(demos, SETTINGS, seed=seed)
