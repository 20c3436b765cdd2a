"""robomimic's BC as registered (``bc``), trained ten times longer: 1000 passes over the samples, up to
200 000 gradient steps (robomimic's own budget for low-dimensional BC). BC's positive control
(docs/results/behaviour-cloning.md):

``python experiments/evaluate.py --task grasp-empty --methods examples.bc_long:learn@demonstrated --demos 10``
"""
from dataclasses import replace

from lfd_sim.methods import bc

SETTINGS = replace(bc.BC, epochs=1000.0, max_steps=200_000)


def learn(demos, seed: int = 0):
    return bc.learn_robomimic(demos, SETTINGS, seed)
