"""Experiment II's scene: the cup with its balls, the trash bin, where they may stand.

The documented placement regions, a trial's placement and how it is set in the model, and the new
placements a trial is played at (never near a demonstrated one). Scoring is in
:mod:`lfd_sim.tasks.grasp_empty.score`, the task in :mod:`lfd_sim.tasks.grasp_empty.task`. The MJCF is
``lfd_sim/assets/cup_trash.xml`` (it stays there, beside the arm, as the project's mission names it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, NamedTuple

import mujoco
import numpy as np

from lfd_sim.core.errors import InputError
from lfd_sim.sim.model import body_id, geom_id
from lfd_sim.tasks.tabletop.scene import prepare_with

BALL_COUNT = 12
CUP_BOTTOM_HALF = 0.002  # [m] half thickness of the cup's bottom plate
TRASH_INNER_HALF = 0.09  # [m] half width of the bin's inside
TRASH_WALL_HEIGHT = 0.07  # [m]


@dataclass(frozen=True)
class Region:
    """An annular sector of the table around the base axis: radius [m] and azimuth [rad] ranges."""

    radius: tuple[float, float]
    azimuth: tuple[float, float]

    def contains(self, xy: np.ndarray, tol: float = 1e-9) -> bool:
        r = float(np.hypot(xy[0], xy[1]))
        a = float(np.arctan2(xy[1], xy[0]))
        return (self.radius[0] - tol <= r <= self.radius[1] + tol) and (self.azimuth[0] - tol <= a <= self.azimuth[1] + tol)

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """A point (2,) [m] drawn uniformly by area."""
        r2 = rng.uniform(self.radius[0] ** 2, self.radius[1] ** 2)
        a = rng.uniform(*self.azimuth)
        return np.sqrt(r2) * np.array([np.cos(a), np.sin(a)])

    def describe(self) -> str:
        return (f"radius {self.radius[0]:.2f}-{self.radius[1]:.2f} m, azimuth "
                f"{np.rad2deg(self.azimuth[0]):.0f} to {np.rad2deg(self.azimuth[1]):.0f} deg")


@dataclass(frozen=True)
class RangedRegion:
    """A place on the table and one more coordinate: (x, y, v) (3,), the point in ``footprint`` (uniform
    by area) and v in ``span`` (uniform); ``name``, ``unit`` and ``scale`` (v to the unit) say v in
    :meth:`describe` (peg-in-hole's block and its yaw, pick-and-place's wall and its height)."""

    footprint: Region
    span: tuple[float, float]
    name: str
    unit: str
    scale: float = 1.0

    def contains(self, p: np.ndarray, tol: float = 1e-9) -> bool:
        return self.footprint.contains(p[:2], tol) and self.span[0] - tol <= p[2] <= self.span[1] + tol

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """A place (3,): the point uniform by area, then v uniform."""
        return np.append(self.footprint.sample(rng), rng.uniform(*self.span))

    def describe(self) -> str:
        return (f"{self.footprint.describe()}, {self.name} {self.scale * self.span[0]:.0f} to "
                f"{self.scale * self.span[1]:.0f} {self.unit}")


# Documented regions. A horizontal side grasp reaches 0.44-0.59 m from the base axis at 5 cm above
# the table (the grasp), 0.445-0.63 m at 12 cm (above the cup) and 0.465-0.635 m at 16 cm (carrying
# and pouring); see assets/README.md. The cup region lies inside all three with 1 cm margins; its
# arc is 21.8 cm long at its inner radius and it is 10 cm deep. The bin's region is 10 cm deep and at
# least 22 cm long; the two are at least 17 cm apart centre to centre, so the arm must carry the cup.
CUP_REGION = Region(radius=(0.48, 0.58), azimuth=(np.deg2rad(10.0), np.deg2rad(36.0)))
TRASH_REGION = Region(radius=(0.49, 0.59), azimuth=(np.deg2rad(-38.0), np.deg2rad(-12.0)))


class Placement(NamedTuple):
    cup_xy: np.ndarray  # (2,) [m]
    trash_xy: np.ndarray  # (2,) [m]

    def to_dict(self) -> dict[str, list[float]]:
        return {"cup_xy": [float(v) for v in self.cup_xy], "trash_xy": [float(v) for v in self.trash_xy]}


def sample_placement(rng: np.random.Generator) -> Placement:
    return Placement(CUP_REGION.sample(rng), TRASH_REGION.sample(rng))


def check_placement(placement: Placement, allow_outside: bool = False) -> None:
    """Refuse a placement outside the documented regions (unless ``allow_outside``)."""
    if allow_outside:
        return
    for name, xy, region in (("cup", placement.cup_xy, CUP_REGION), ("trash", placement.trash_xy, TRASH_REGION)):
        if not region.contains(np.asarray(xy)):
            raise InputError(f"{name} position {np.round(xy, 3).tolist()} m is outside its region "
                             f"({region.describe()}); pass allow_outside / --allow-outside to try it anyway")


@dataclass(frozen=True)
class SceneIds:
    cup: int
    cup_qpos: int
    cup_bottom: int
    trash: int
    balls: np.ndarray  # (12,) body ids
    ball_qpos: np.ndarray  # (12,) qpos addresses of the balls' free joints
    pads: np.ndarray  # (2,) geom ids
    cup_geoms: np.ndarray  # geom ids of the cup

    @staticmethod
    def of(model: mujoco.MjModel, cup: str = "cup", balls: str = "ball") -> "SceneIds":
        """The ids of the cup body ``cup`` (its bottom plate ``<cup>_bottom``), of its balls ``<balls>00``..
        ``<balls>11``, of the bin and of the pads (a scene with two cups names each: ``cup_a``, ``ball_a``)."""
        cup_body = body_id(model, cup)
        ball_ids = np.array([body_id(model, f"{balls}{i:02d}") for i in range(BALL_COUNT)])
        jnt = lambda b: model.body_jntadr[b]  # noqa: E731
        return SceneIds(cup=cup_body, cup_qpos=int(model.jnt_qposadr[jnt(cup_body)]),
                        cup_bottom=geom_id(model, f"{cup}_bottom"),
                        trash=body_id(model, "trash"), balls=ball_ids,
                        ball_qpos=np.array([model.jnt_qposadr[jnt(b)] for b in ball_ids]),
                        pads=np.array([geom_id(model, n) for n in ("pad_left", "pad_right")]),
                        cup_geoms=np.flatnonzero(model.geom_bodyid == cup_body))


def place_objects(model: mujoco.MjModel, data: mujoco.MjData, placement: Placement) -> None:
    """Put the cup (with its balls, in their arrangement of the MJCF) and the bin at ``placement``.

    Done before a trial starts: the bin is fixed to the table, so its position is set in the model;
    the cup and balls are free bodies, set through their free joints' qpos. The cup is turned to
    face the base axis (a stave faces each finger pad).
    """
    ids = SceneIds.of(model)
    place_cup(model, data, ids, placement.cup_xy)
    model.body_pos[ids.trash] = [placement.trash_xy[0], placement.trash_xy[1], 0.0]
    data.qvel[:] = 0
    mujoco.mj_forward(model, data)


def place_cup(model: mujoco.MjModel, data: mujoco.MjData, ids: SceneIds, cup_xy: np.ndarray) -> None:
    """Put the cup of ``ids`` and its balls (in their arrangement of the MJCF, where the cup is not
    turned) at ``cup_xy`` (2,) [m], turned to face the base axis: their free joints' qpos only."""
    cup0 = model.qpos0[ids.cup_qpos:ids.cup_qpos + 3].copy()
    cup_xy = np.asarray(cup_xy, dtype=float)
    yaw = float(np.arctan2(cup_xy[1], cup_xy[0]))
    quat = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
    data.qpos[ids.cup_qpos:ids.cup_qpos + 3] = [cup_xy[0], cup_xy[1], cup0[2]]
    data.qpos[ids.cup_qpos + 3:ids.cup_qpos + 7] = quat
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    for adr in ids.ball_qpos:
        rel = model.qpos0[adr:adr + 3] - cup0
        data.qpos[adr:adr + 2] = cup_xy + rot @ rel[:2]
        data.qpos[adr + 2] = model.qpos0[adr + 2]
        data.qpos[adr + 3:adr + 7] = [1, 0, 0, 0]


# --- new placements --------------------------------------------------------------------------------

FIXED_PLACEMENT = Placement(np.array([0.53 * np.cos(np.deg2rad(24.0)), 0.53 * np.sin(np.deg2rad(24.0))]),
                            np.array([0.54 * np.cos(np.deg2rad(-24.0)), 0.54 * np.sin(np.deg2rad(-24.0))]))
NOVELTY = 0.03  # [m] a new placement's objects each lie at least this far from where they were demonstrated
NOVELTY_DEMOS = 8
"""The novelty rule: how many demonstrations a trial's placement is new to.

A trial's placement is drawn from the regions (trial i from its own child of the seed) and drawn again
while any of its objects lies within :data:`NOVELTY` (3 cm) of where that object stood in one of the
first ``min(n, NOVELTY_DEMOS)`` demonstrations of the set (:func:`novelty_reference`), n being the
demonstrations the placements must be new to: the set's size in an evaluation
(:meth:`~lfd_sim.tasks.base.Task.conditions`), and in the data-efficiency study the smallest count,
the demonstrations every count holds (1 for its default counts: :mod:`lfd_sim.studies.data_efficiency`).
A set of up to ``NOVELTY_DEMOS`` gets the placements it got when they were new to every demonstration;
a larger one's may lie near its later demonstrations, as a placement in use would.

Why 8: the largest size at which every table-top task draws its placements quickly, with margin.
Measured on 1000 stand-in sets a size, placed as the teacher places its demonstrations (the table in
``docs/topics/conditions.md``, ``benchmarks/bench_novelty.py``): at 8 a placement takes 5.1 draws on
average on the tasks with two objects and 51 on two-cups (three objects, each to be new), the worst set
11 and 328 draws, 30 times under :data:`MAX_REDRAWS`; at 10 two-cups' worst set takes 3077 and one
placement in 20 000 exhausts :data:`MAX_REDRAWS`; at 30 one in 200 does on every task.
"""
MAX_REDRAWS = 10_000  # draws of one new placement before the demonstrated ones count as covering the regions


def novelty_reference(demos: Any) -> tuple[Any, ...]:
    """The demonstrations a trial's placement must be new to under the novelty rule
    (:data:`NOVELTY_DEMOS`): the first ``NOVELTY_DEMOS`` of ``demos.demos`` (all of a smaller set)."""
    return tuple(demos.demos[:NOVELTY_DEMOS])


def novel_draw(draw: Callable[[], Any], is_novel: Callable[[Any], bool], used: int) -> Any:
    """The first of ``draw()``'s results that ``is_novel``; an InputError after :data:`MAX_REDRAWS`
    draws (``used`` demonstrated placements cover the regions: no new one is left to draw)."""
    for _ in range(MAX_REDRAWS):
        p = draw()
        if is_novel(p):
            return p
    raise InputError(f"no new placement {100 * NOVELTY:.0f} cm from each of the {used} demonstrated ones in "
                     f"{MAX_REDRAWS} draws: they cover the regions (the novelty rule keeps a placement new to a "
                     f"set's first {NOVELTY_DEMOS} demonstrations, lfd_sim.tasks.grasp_empty.scene.NOVELTY_DEMOS; "
                     f"evaluate on placements of your own instead: Task.condition_at)")


def placement_of(demo: Any) -> Placement:
    """Where the cup and bin stood (xy [m]) in a grasp-empty demonstration."""
    return Placement(np.asarray(demo.objects["cup"][:2]), np.asarray(demo.objects["trash"][:2]))


def trial_placements(n: int, seed: int, randomize: bool, demos: Any) -> list[Placement]:
    """New placements: drawn from the regions (each trial from its own child of ``seed``) or one fixed.

    Never near one used by a demonstration: a draw whose cup or bin lies within :data:`NOVELTY` of a
    demonstrated cup or bin is redrawn (the novelty rule, :data:`NOVELTY_DEMOS`).
    """
    used = [(d.objects["cup"][:2], d.objects["trash"][:2]) for d in novelty_reference(demos)]
    if not randomize:
        return [FIXED_PLACEMENT] * n
    out = []
    for child in np.random.SeedSequence([seed, 1]).spawn(n):
        rng = np.random.default_rng(child)
        out.append(novel_draw(lambda: sample_placement(rng),
                              lambda p: all(np.linalg.norm(p.cup_xy - c) >= NOVELTY and np.linalg.norm(p.trash_xy - t) >= NOVELTY
                                            for c, t in used), len(used)))
    return out


def placement_condition(p: Placement) -> dict[str, list[float]]:
    return {"cup_xy": [float(v) for v in p.cup_xy], "trash_xy": [float(v) for v in p.trash_xy]}


def condition_placement(condition: dict[str, Any]) -> Placement:
    return Placement(np.array(condition["cup_xy"], dtype=float), np.array(condition["trash_xy"], dtype=float))


SETTLE = 0.5  # [s] the balls settle in the cup before the demonstration starts


prepare_scene = prepare_with(place_objects, SETTLE)  # the objects placed, then SETTLE s of settling
