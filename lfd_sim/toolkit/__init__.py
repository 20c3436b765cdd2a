"""The toolkit for methods of your own: the arm's kinematics, IK along a path, demonstration events.

Everything an outside method that plans in task space needs, public and tested, so that it needs
neither ``dir()`` nor an IK of its own::

    from lfd_sim import toolkit
    kin = toolkit.arm("grasp-empty")                       # the arm in the task's scene (the planner's model)
    pose = kin.pose(q)                                     # Pose(position (3,) [m], rotation (3, 3))
    J = kin.jacobian(q, orientation=True)                  # (6, 5): linear rows, then angular
    path = toolkit.follow_path(kin, targets, q0, axis=toolkit.LEVEL, posture=mean_joints)
    path.joints, path.position_error, path.axis_error      # (T, 5) [rad], (T,) [m], (T,) [rad]
    events = toolkit.gripper_events(demo.time, demo.gripper)   # when the fingers close and open
    phases = toolkit.phases(demo)                          # approach, closing, holding, rolled, after
    action[5] = toolkit.gripper_action(g, open_gap=demo.gripper.max())   # a controller's gripper entry [m]

The conventions a plan is played under (where the arm starts, the time base, what the gripper command
means, which point of an object a position is, the objects' names) are :mod:`lfd_sim.toolkit.conventions`;
:func:`gripper_action` gives a controller's action the finger command a plan's playback would send for a
demonstrated opening.
"""

from lfd_sim.sim.kinematics import Kinematics, Pose
from lfd_sim.toolkit.conventions import LEVEL, TCP_AXES, arm, gripper_action
from lfd_sim.toolkit.ik import PathIK, follow_path
from lfd_sim.toolkit.segment import GripperEvents, Phase, excursions, gripper_events, phases

__all__ = ["Kinematics", "Pose", "arm", "LEVEL", "TCP_AXES", "gripper_action", "follow_path", "PathIK",
           "gripper_events", "GripperEvents", "excursions", "phases", "Phase"]
