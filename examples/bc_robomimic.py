"""Behaviour cloning with robomimic's own low-dimensional settings instead of lfd_sim's CPU budget.

The registered ``bc`` (``lfd_sim.methods.bc.BC``) trains a smaller MLP for 100 passes over the data (5 000
to 50 000 gradient steps) with input noise; this plug-in trains robomimic's ``config_factory("bc")``
defaults as its paper does (MLP 1024 x 1024, Adam 1e-4, batch 100, 200 000 steps, the tool's pose among
the inputs, no input noise: ``lfd_sim.methods.bc.BC_ROBOMIMIC``), to compare the two on the same sets::

    python experiments/data_efficiency.py --levels nominal --counts 50 --demo-sets 1 --trials 10 \\
        --methods bc examples.bc_robomimic:learn

200 000 steps of that network are hours of a CPU thread here. Needs ``pip install -e '.[robomimic]'``.
"""

from lfd_sim.methods.bc import BC_ROBOMIMIC, learn_robomimic


def learn(demos, seed: int = 0):
    """A robomimic BC controller trained with :data:`lfd_sim.methods.bc.BC_ROBOMIMIC` on ``demos``."""
    return learn_robomimic(demos, BC_ROBOMIMIC, seed)
