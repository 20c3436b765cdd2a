"""The conventions every plan is played under, stated once.

**Start.** A trial starts with the arm at rest at the plan's first joint angles ``plan.joints[0]`` and
the fingers at ``plan.gripper[0]``, the servos holding there; the objects are placed (the cup's balls
settle for 0.5 s first in grasp-and-empty). A plan that starts far from where the task's teacher starts
(:meth:`lfd_sim.tasks.base.Task.start`) is allowed: the arm simply starts there.

**Time base.** ``plan.time`` (T,) [s] is strictly increasing and may start anywhere: the playback runs
from ``time[0]`` to ``time[-1]``, the servos interpolating the plan (a clamped cubic spline) and led by
their lag ((kv + damping) / kp per joint). Where a joint would pass 90% of its 90 deg/s limit the harness
slows that stretch down (:func:`lfd_sim.sim.plan.servo_trajectory`): the path is kept, not the timing.
No length is enforced; after the plan the last command is held while the scene settles (1.5 s in
grasp-and-empty) and the task scores the state. The demonstrations last 13-18 s (grasp-and-empty) and
9-12 s (the figure eight).

**Gripper.** ``plan.gripper`` is the opening of each finger [m] as the demonstrations record it (0.045 m
open in the grasp tasks, about 0.033 m while a 6.6 cm cup is held; 0.03 m held open throughout the
figure eight and LASA writing). The servo is commanded ``open - 4 (open - gripper)`` clipped to
[0, 0.06] m (:func:`lfd_sim.sim.plan.gripper_command`), where ``open`` is the plan's widest opening: a
plan that closes by 11 mm or more commands the fingers shut, and the actuator's force cap (40 N on the
tendon, 20 N a finger) sets the grip. So a plan holds the cup by asking for the opening it was
demonstrated with (0.033 m); it need not, and cannot, ask for a force. Opening again releases. A
controller's action (:mod:`lfd_sim.envs.controller`) is the other side of that mapping: its gripper
entry ``action[5]`` is the servo command itself [m], applied as it is (a demonstrated 0.033 m sent
there holds the fingers on the cup's wall and squeezes nothing). :func:`gripper_action` turns a
demonstrated opening into that entry exactly as a plan's playback does, given the opening the fingers
are open at (a demonstration's widest, ``demo.gripper.max()``).

**Objects.** ``objects[name]`` (3,) [m] is the position of the object's *base* on the table (z = 0, the
table top, the world frame's origin under the robot's base axis): the cup's bottom centre, the bin's
floor centre. The cup is 9 cm tall and the teacher closes on it with the tool centre point 5 cm above
its base. grasp-and-empty's objects are ``cup`` and ``trash`` (the bin); the figure eight has none.
In a demonstration, ``demos.demos[i].objects`` is a dict of the same names (the file stores them as
an (n_objects, 3) array in ``object_names`` order). Under a condition with perception error a policy is
told the perceived positions, never the true ones.

**Frames and joints.** Joint angles are the thesis's encoder angles theta1..theta5 [rad] (appendix B.1);
the tool centre point (TCP) lies between the finger pads. Its frame's axes, as columns of
``Pose.rotation``: x along the fingers' width (up when the gripper is level: the cup's axis in a side
grasp), y the fingers' closing direction, z the approach direction (along the last link). The teacher
keeps the gripper level (TCP x axis up, :data:`LEVEL`) except while it pours (it rolls joint 5).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from lfd_sim import tasks
from lfd_sim.core.errors import InputError
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.plan import gripper_command

LEVEL = np.array([0.0, 0.0, 1.0])  # the TCP's x axis pointing up: the gripper level, as the teacher holds it
LEVEL.setflags(write=False)
TCP_AXES = {"x": 0, "y": 1, "z": 2}  # columns of Pose.rotation


def arm(task: Any) -> Kinematics:
    """The arm's :class:`~lfd_sim.sim.kinematics.Kinematics` in ``task``'s scene (a name or a task): the
    model a method plans with (nominal: a condition's calibration error is in the played arm only)."""
    return tasks.get(task).kinematics()


def gripper_action(opening: ArrayLike, open_gap: float | None = None) -> float | np.ndarray:
    """The gripper entry of a controller's action [m] for a demonstrated finger opening [m], exactly as
    a plan's playback commands the servo from ``plan.gripper`` (:func:`lfd_sim.sim.plan.gripper_command`:
    ``open - 4 (open - opening)`` clipped to [0, 0.06] m).

    opening: one opening (a float) or any array of them [m] per finger, as the demonstrations record
    it (``demo.gripper`` (T,)). open_gap: the opening [m] at which the fingers are open; a plan's
    playback uses the plan's widest opening, so a controller that follows a demonstration passes that
    demonstration's widest, ``demo.gripper.max()`` (about 0.045 m in the grasp tasks, 0.03 m in the
    figure eight). None: the widest of ``opening`` itself, which must then be a whole trajectory (T,),
    T >= 2 (a single opening would be its own open one and never close the fingers).

    Returns a float for a single opening, else an array of ``opening``'s shape [m]: the servo command,
    to put in ``action[5]`` as it is. Raises :class:`~lfd_sim.core.errors.InputError` for an opening or
    an open_gap that is not finite numbers, or a missing open_gap with a single opening.
    """
    try:
        gap = np.asarray(opening, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"gripper_action: opening {opening!r:.80} is not numbers ({exc}); expected a "
                         "finger opening [m] or an array of them") from None
    bad = np.flatnonzero(~np.isfinite(gap.ravel()))
    if bad.size:
        raise InputError(f"gripper_action: opening has a non-finite value {gap.ravel()[bad[0]]} at flat index "
                         f"{int(bad[0])}; expected finite finger openings [m]")
    if open_gap is None:
        if gap.ndim != 1 or gap.size < 2:
            raise InputError(f"gripper_action: an opening of shape {gap.shape} needs open_gap, the opening [m] "
                             "the fingers are open at (a demonstration's widest, demo.gripper.max()); without it "
                             "opening must be a trajectory (T,) with T >= 2, whose widest opening is taken, as a "
                             "plan's playback takes the plan's")
        open_m = float(gap.max())
    else:
        try:
            open_m = float(open_gap)
        except (TypeError, ValueError):
            open_m = float("nan")  # not a number: named below as it was given
        if not np.isfinite(open_m):
            raise InputError(f"gripper_action: open_gap {open_gap!r:.80}; expected a finite opening [m] (a "
                             "demonstration's widest, demo.gripper.max())")
    command = gripper_command(gap, open_m)  # the plan's mapping itself, never a copy of it
    return float(command) if command.ndim == 0 else command
