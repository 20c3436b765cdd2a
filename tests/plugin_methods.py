"""Outside methods for the plug-in tests, written against the public contract only (``lfd_sim.Plan``).

Imported by the harness through their import path (``plugin_methods:learn_mean``), as a user's would be.
"""

import numpy as np

import lfd_sim


def learn_mean(demos: lfd_sim.DemonstrationSet):
    """Replay the first demonstration's joints at any placement (a weak but well-formed method)."""
    d = demos.demos[0]

    def policy(objects):
        return lfd_sim.Plan(np.asarray(d.time), np.asarray(d.joints), np.asarray(d.gripper), info={"source": "mean"})

    return policy


def _broken(make):
    def learn(demos):
        d = demos.demos[0]
        return lambda objects: make(np.asarray(d.time), np.asarray(d.joints).copy(), np.asarray(d.gripper))
    return learn


def _nan(t, q, g):
    q[3, 2] = np.nan
    return lfd_sim.Plan(t, q, g)


def _outside(t, q, g):
    q[5, 0] = 10.0
    return lfd_sim.Plan(t, q, g)


def _raises(t, q, g):
    raise RuntimeError("this policy is broken")


learn_wrong_shape = _broken(lambda t, q, g: lfd_sim.Plan(t, q[:, :4], g))
learn_nan = _broken(_nan)
learn_outside_limits = _broken(_outside)
learn_not_a_plan = _broken(lambda t, q, g: (t, q, g))
learn_raises = _broken(_raises)


def learn_fails(demos):
    raise ValueError("cannot learn from these")


def learn_with_seed(demos, seed=0):
    """Takes the harness's seed (as the contract allows) and records it in every plan's info."""
    d = demos.demos[0]
    return lambda objects: lfd_sim.Plan(np.asarray(d.time), np.asarray(d.joints), np.asarray(d.gripper),
                                        info={"seed": seed})
