"""Algorithm 3.2 on a linear arm (x = A q), where the right answers are known in closed form."""

import numpy as np
import pytest

from lfd_sim.core.errors import InputError
from lfd_sim.methods.gp_policy import Policy
from lfd_sim.methods.reproduce import reproduce

RNG = np.random.default_rng(7)
A = RNG.standard_normal((3, 5))
LOWER, UPPER = np.full(5, -10.0), np.full(5, 10.0)


def fk(q):
    return A @ q


def jac(q):
    return A


def make_policy(T=30, joint_sd=0.1, rel_sd=0.001):
    s = np.linspace(0, 1, T)
    theta = np.column_stack([np.sin(s * (j + 1)) for j in range(5)])
    joint_mean = np.column_stack([theta, np.full(T, 0.03)])
    joint_var = np.full((T, 6), joint_sd**2)
    obj = np.array([0.5, 0.1, 0.0])
    rel = (theta @ A.T + 0.05) - obj  # the frame's targets differ from FK(theta_hat) by 5 cm
    return Policy("grasp-empty", 3.0, joint_mean, joint_var, ("cup",), rel[None], np.full((1, T, 3), rel_sd**2)), obj


def test_joint_mode_returns_the_joint_policy():
    pol, obj = make_policy()
    rep = reproduce(pol, {"cup": obj}, fk, jac, LOWER, UPPER, mode="joint")
    np.testing.assert_allclose(rep.joints, pol.joint_mean[:, :5])
    assert np.all(rep.weights[:, 0] == 1)


def test_tight_task_constraint_wins_and_null_space_follows_the_joint_policy():
    pol, obj = make_policy(joint_sd=0.1, rel_sd=1e-4)
    rep = reproduce(pol, {"cup": obj}, fk, jac, LOWER, UPPER, mode="joint+task")
    target = obj + pol.rel_mean[0]
    # the task constraint is 1000x tighter: the TCP reaches the object-relative targets
    assert np.abs(rep.tcp[1:] - target[1:]).max() < 1e-4
    # ... and in the null space of A the posture is the joint policy's
    null = np.eye(5) - np.linalg.pinv(A) @ A
    np.testing.assert_allclose((rep.joints[1:] - pol.joint_mean[1:, :5]) @ null.T, 0, atol=1e-6)
    assert np.all(rep.weights[1:, 1] > 0.99)


def test_fusion_equals_the_dense_product_of_gaussians():
    """Information form against covariances made proper with a tiny regulariser, at one step."""
    pol, obj = make_policy(joint_sd=0.05, rel_sd=0.01)
    rep = reproduce(pol, {"cup": obj}, fk, jac, LOWER, UPPER, mode="joint+task")
    theta0 = rep.joints[0]
    dx = obj + pol.rel_mean[0, 1] - fk(theta0)
    P_task = A.T @ np.diag(1 / pol.rel_var[0, 1]) @ A
    P_joint = np.diag(1 / pol.joint_var[1, :5])
    mean = np.linalg.solve(P_task + P_joint, A.T @ np.diag(1 / pol.rel_var[0, 1]) @ dx + P_joint @ (pol.joint_mean[1, :5] - theta0))
    np.testing.assert_allclose(rep.joints[1], theta0 + mean, atol=1e-10)


def test_task_only_mode_reaches_targets():
    pol, obj = make_policy(rel_sd=0.01)
    rep = reproduce(pol, {"cup": obj}, fk, jac, LOWER, UPPER, mode="task", damping=1e-6)
    assert np.abs(rep.tcp[1:] - (obj + pol.rel_mean[0, 1:])).max() < 1e-6
    assert np.all(rep.weights[1:, 0] == 0)


def test_joint_limits_are_respected():
    pol, obj = make_policy()
    lo, hi = np.full(5, -0.2), np.full(5, 0.2)
    rep = reproduce(pol, {"cup": obj}, fk, jac, lo, hi)
    assert np.all(rep.joints >= lo) and np.all(rep.joints <= hi) and rep.clipped > 0


def test_bad_input():
    pol, obj = make_policy()
    with pytest.raises(InputError, match="expected one of"):
        reproduce(pol, {"cup": obj}, fk, jac, LOWER, UPPER, mode="magic")
    with pytest.raises(InputError, match="missing"):
        reproduce(pol, {}, fk, jac, LOWER, UPPER)
    with pytest.raises(InputError, match="finite"):
        reproduce(pol, {"cup": np.array([np.nan, 0, 0])}, fk, jac, LOWER, UPPER)


def test_one_linearised_step_per_time_step_is_the_converged_product_on_the_katana():
    """Algorithm 3.2 takes one linearised step per time step from the previous posture. On the Katana's
    kinematics, at the pace of a reproduction (T = 100 over a 0.6 rad sweep) and with a frame 4 cm off the
    joint policy's postures, the TCP lands where the product of the two Gaussians, minimised to convergence
    with the nonlinear forward kinematics (scipy's least squares, an independent reference), puts it: within
    0.2 mm once the first steps have closed the initial 4 cm (1.5 mm at step 1, measured), while the fused
    TCP misses the frame's target by 1-2 cm. That miss is the precision-weighted compromise, not a
    linearisation that has not converged."""
    from scipy.optimize import least_squares

    from lfd_sim import tasks

    kin = tasks.get("grasp-empty").kinematics()
    T = 100
    mid = (kin.lower + kin.upper) / 2
    s = np.linspace(0, 1, T)[:, None]
    theta = mid + (s - 0.5) * np.array([0.6, 0.3, -0.3, 0.2, 0.0])  # (T, 5)
    joint_sd, rel_sd = np.radians(4.0), 0.005
    rel = np.array([kin.fk(q) for q in theta]) + np.array([0.04, 0.0, 0.0])  # (T, 3), object at the origin
    pol = Policy("grasp-empty", 10.0, np.column_stack([theta, np.full(T, 0.03)]), np.full((T, 6), joint_sd**2),
                 ("cup",), rel[None], np.full((1, T, 3), rel_sd**2))
    rep = reproduce(pol, {"cup": np.zeros(3)}, kin.fk, kin.jacobian, kin.lower, kin.upper)
    assert rep.clipped == 0
    for t in range(1, T):
        def r(q, t=t):
            return np.concatenate([(kin.fk(q) - rel[t]) / rel_sd, (q - theta[t]) / joint_sd])
        best = least_squares(r, rep.joints[t - 1], xtol=1e-12, ftol=1e-12).x
        gap = np.abs(kin.fk(best) - rep.tcp[t]).max()  # [m]
        assert gap < (2e-3 if t < 5 else 2e-4), (t, gap)
    assert np.linalg.norm(rep.residual[1:, 0], axis=1).min() > 0.01  # the compromise: the target missed by > 1 cm
