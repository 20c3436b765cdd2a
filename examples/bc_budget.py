"""Behaviour cloning (robomimic's BC, lfd_sim's ``bc``) with ten times the registered training budget.

The registered ``bc`` trains 1000 gradient steps (about a minute of a CPU thread, see
``lfd_sim.methods.bc``); this plug-in trains 10 000, all else the same, to ask whether the study of how much
data each method needs measures behaviour cloning or its budget::

    python experiments/data_efficiency.py --levels nominal --counts 200 --demo-sets 1 --trials 5 \\
        --methods full examples.bc_budget:learn

Needs ``pip install -e '.[robomimic]'``.
"""

from dataclasses import replace

from lfd_sim.methods.bc import BC, learn_robomimic

GRADIENT_STEPS = 10_000  # ten times lfd_sim.methods.bc.BC's


def learn(demos, seed: int = 0):
    """A robomimic BC controller trained for :data:`GRADIENT_STEPS` steps on ``demos``."""
    return learn_robomimic(demos, replace(BC, gradient_steps=GRADIENT_STEPS), seed)
