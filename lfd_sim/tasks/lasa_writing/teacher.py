"""The teacher of the LASA writing task: the arm guided along each human demonstration of a shape.

A person's handwritten LASA demonstration (2-D, [mm], its own time stamps) is scaled into a box in a
vertical plane in front of the arm (:class:`WritingPlane`), and the arm is moved along it as a
kinesthetic teacher would move it (IK with the gripper horizontal, retimed to the joints' speed
limit, played through the servos); the encoders are recorded at 100 Hz with their noise. The human
variability is the data set's own: nothing is added but the encoders' noise.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Callable

import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.core.parallel import parallel_map
from lfd_sim.data.demofile import Demonstration, DemonstrationSet
from lfd_sim.datasets.lasa import load_shape
from lfd_sim.sim.ik import side_grasp_rotation, solve_ik
from lfd_sim.sim.kinematics import Kinematics
from lfd_sim.sim.model import ARM_JOINTS, GRIPPER_JOINTS, home_qpos, load_model
from lfd_sim.sim.playback import RATE_HZ, at_rest, play
from lfd_sim.teach.common import (
    CartesianPlan,
    demo_seeds,
    plan_to_joints,
    record,
    retime_to_speed_limit,
)
from lfd_sim.teach.hand import Perturbation

GRIPPER_GAP = 0.03  # [m] per finger, held open while writing
START_HOLD = 0.3  # [s] at rest before the stroke
END_HOLD = 0.5  # [s] at rest after it
SCENE = "figure_eight"  # the arm before its table


@dataclass(frozen=True)
class WritingPlane:
    """Where a shape is written: a ``box`` [m] square in the vertical plane x = ``x`` [m], centred at
    (y, z) = ``centre`` [m]; the data set's first axis runs along world -y (left to right seen from the
    front camera), its second along +z. ``scale`` [m per data unit] and ``origin`` (2,) [data units]
    (the centre of the shape's bounding box) map a shape onto it (:meth:`fit`)."""

    x: float = 0.50
    centre: tuple[float, float] = (0.0, 0.30)
    box: float = 0.20
    scale: float = 1e-3
    origin: tuple[float, float] = (0.0, 0.0)

    def fit(self, paths: list[np.ndarray]) -> WritingPlane:
        """The plane with ``scale`` and ``origin`` that fit every (n_i, 2) path inside the box."""
        allp = np.concatenate(paths)  # (N, 2)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        span = float(np.max(hi - lo))
        if not span > 0:
            raise InputError("a shape whose demonstrations do not move cannot be scaled into the box")
        return WritingPlane(self.x, self.centre, self.box, self.box / span, tuple(float(v) for v in (lo + hi) / 2))

    def to_world(self, xy: np.ndarray) -> np.ndarray:
        """(n, 2) data coordinates -> (n, 3) world positions [m]."""
        d = (np.asarray(xy, dtype=float) - np.asarray(self.origin)) * self.scale  # (n, 2) [m]
        return np.column_stack([np.full(len(d), self.x), self.centre[0] - d[:, 0], self.centre[1] + d[:, 1]])

    def to_plane(self, world: np.ndarray) -> np.ndarray:
        """(n, 3) world positions -> (n, 2) positions in the plane [m] (data axes, metres, centred)."""
        w = np.asarray(world, dtype=float)
        return np.column_stack([self.centre[0] - w[:, 1], w[:, 2] - self.centre[1]])

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def demonstrate(job: tuple[np.ndarray, np.ndarray, WritingPlane, int, float]) -> Demonstration:
    """One demonstration: the arm moved along one human stroke (time (n,) [s], xy (n, 2)), recorded."""
    time, xy, plane, seed, encoder_noise = job
    rng = np.random.default_rng(seed)
    model = load_model(SCENE)
    kin = Kinematics(model)
    t = np.arange(0.0, START_HOLD + time[-1] + END_HOLD + 0.5 / RATE_HZ, 1.0 / RATE_HZ)
    u = np.clip(t - START_HOLD, 0.0, time[-1])
    stroke = np.column_stack([np.interp(u, time, xy[:, k]) for k in range(2)])  # (n, 2)
    pos = plane.to_world(stroke)  # (n, 3)
    rot = side_grasp_rotation(np.arctan2(pos[:, 1], pos[:, 0]))  # (n, 3, 3)
    start = solve_ik(kin, pos[0], home_qpos(model), rot[0])
    if not start.converged:
        raise InputError(f"writing start {pos[0].round(3).tolist()} m is out of the arm's reach")
    traj = retime_to_speed_limit(plan_to_joints(kin, CartesianPlan(t, pos, rot, np.full(t.size, GRIPPER_GAP)), start.q))
    log = play(model, at_rest(model, start.q, GRIPPER_GAP), traj, rate_hz=RATE_HZ)
    if log.diverged:
        raise AssertionError(f"teacher rollout diverged: {log.diverged}")  # a teacher bug, not user input
    return record(log, kin, rng, encoder_noise, {}, {}, seed, {"duration_s": float(time[-1])})


def demonstrations(shape: str, human: list[int], seed: int = 0, plane: WritingPlane = WritingPlane(),
                   perturbation: Perturbation = Perturbation(), task: str = "lasa-writing",
                   progress: Callable[[int, int], None] | None = None, workers: int | None = None
                   ) -> DemonstrationSet:
    """The arm's demonstrations of LASA ``shape`` from its human demonstrations ``human`` (indices 0-6),
    the plane fitted to all 7 (so every subset of a shape is written at the same place and scale)."""

    people = load_shape(shape)
    if not human or any(not 0 <= k < len(people.demos) for k in human):
        raise InputError(f"human demonstrations {list(human)}: expected indices 0 to {len(people.demos) - 1}")
    fitted = plane.fit([np.asarray(d.joints) for d in people.demos])
    seeds = demo_seeds(seed, len(human))
    jobs = [(np.asarray(people.demos[k].time), np.asarray(people.demos[k].joints), fitted, s,
             perturbation.encoder_noise) for k, s in zip(human, seeds)]
    demos = parallel_map(demonstrate, jobs, workers, progress)
    return DemonstrationSet(task=task, seed=seed, rate_hz=RATE_HZ, joint_names=ARM_JOINTS,
                            gripper_name=GRIPPER_JOINTS[0],
                            task_params={"shape": shape, "human_demos": list(human), "plane": fitted.to_dict(),
                                         "encoder_noise": perturbation.encoder_noise, "model": SCENE},
                            demos=tuple(demos))
