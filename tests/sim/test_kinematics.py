"""TCP kinematics: MuJoCo against the thesis's closed form, and the Jacobian against finite differences."""

import numpy as np
import pytest

from lfd_sim.core.errors import InputError
from lfd_sim.sim.ik import damped_pinv, side_grasp_rotation, solve_ik
from lfd_sim.sim.kinematics import Kinematics, thesis_fk


@pytest.fixture(scope="module")
def kin():
    return Kinematics("katana")


def test_tcp_matches_thesis_formula(kin):
    rng = np.random.default_rng(3)
    shoulder = kin.shoulder()
    for _ in range(300):
        q = rng.uniform(kin.lower, kin.upper)
        np.testing.assert_allclose(kin.fk(q) - shoulder, thesis_fk(q), atol=1e-6)


def test_stretched_up_configuration():
    """At theta = (0, pi/2, pi, pi, *) the arm points straight up: the TCP is sum(L) above the shoulder."""
    np.testing.assert_allclose(thesis_fk([0, np.pi / 2, np.pi, np.pi, 0]), [0, 0, 0.190 + 0.139 + 0.1473 + 0.166])


@pytest.mark.parametrize("orientation", [False, True])
def test_jacobian_matches_finite_differences(kin, orientation):
    rng = np.random.default_rng(4)
    eps = 1e-6
    for _ in range(20):
        q = rng.uniform(kin.lower + 0.1, kin.upper - 0.1)
        jac = kin.jacobian(q, orientation=orientation)
        num = np.zeros_like(jac)
        for j in range(5):
            dq = np.zeros(5)
            dq[j] = eps
            p1, p0 = kin.pose(q + dq), kin.pose(q - dq)
            num[:3, j] = (p1.position - p0.position) / (2 * eps)
            if orientation:
                # angular velocity from the rotation difference: vee(dR R^T) / (2 eps)
                w = (p1.rotation - p0.rotation) @ kin.pose(q).rotation.T / (2 * eps)
                num[3:, j] = [w[2, 1], w[0, 2], w[1, 0]]
        np.testing.assert_allclose(jac, num, atol=1e-6)


def test_closed_form_jacobian_equals_mj_jac_site(kin):
    rng = np.random.default_rng(5)
    for _ in range(50):
        q = rng.uniform(kin.lower, kin.upper)
        np.testing.assert_allclose(kin.jacobian(q, orientation=True), kin.jacobian_mujoco(q), atol=1e-12)


def test_kinematics_has_no_side_effects(kin):
    q = np.array([3.0, 1.0, 2.0, 2.5, 3.0])
    p = kin.fk(q)
    kin.jacobian(q + 0.3)
    np.testing.assert_array_equal(kin.fk(q), p)


def test_bad_joint_vector_is_refused(kin):
    with pytest.raises(InputError, match="shape"):
        kin.fk(np.zeros(4))
    with pytest.raises(InputError, match="finite"):
        kin.fk(np.array([np.nan, 1, 2, 3, 4]))


def test_ik_reaches_a_side_grasp_and_reports_unreachable(kin):
    target = np.array([0.46, 0.21, 0.05])
    az = np.arctan2(target[1], target[0])
    res = solve_ik(kin, target, np.array([np.pi + az, 0.3, 1.5, 1.5, np.pi]), side_grasp_rotation(az))
    assert res.converged and res.position_error < 1e-5
    far = solve_ik(kin, np.array([2.0, 0.0, 0.2]), np.array([np.pi, 1.0, 2.0, 2.0, np.pi]), max_iter=50)
    assert not far.converged and far.position_error > 1.0 and far.iterations == 50


def test_damped_pinv_is_bounded_at_the_stretched_singularity(kin):
    q = np.array([np.pi, np.pi / 2, np.pi, np.pi, np.pi])  # arm straight up: rank-deficient Jacobian
    jac = kin.jacobian(q)
    assert np.linalg.svd(jac, compute_uv=False)[-1] < 1e-5
    step = damped_pinv(jac, 1e-2) @ np.array([0.01, 0.01, 0.01])
    assert np.all(np.isfinite(step)) and np.abs(step).max() < 2.0
