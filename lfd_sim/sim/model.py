"""Loading the MJCF models by name and indexing the arm inside them."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import NamedTuple

import mujoco
import numpy as np

from lfd_sim.core.errors import ModelError

PACKAGE_DIR = Path(str(resources.files("lfd_sim")))  # package data: in a wheel as in a checkout
ASSETS_DIR = PACKAGE_DIR / "assets"  # the arm, the room and grasp-empty's scene
# name -> MJCF file relative to PACKAGE_DIR: a task's scene lies in its task package (includes: ../../assets/)
MODELS = {"katana": "assets/katana.xml", "cup_trash": "assets/cup_trash.xml",
          "cup_coaster": "tasks/pick_place/cup_coaster.xml", "cup_coaster_wall": "tasks/pick_place/cup_coaster_wall.xml",
          "peg_hole": "tasks/peg_in_hole/peg_hole.xml", "two_cups": "tasks/two_cups/two_cups.xml",
          "figure_eight": "tasks/figure_eight/figure_eight.xml"}
ARM_JOINTS = ("joint1", "joint2", "joint3", "joint4", "joint5")
GRIPPER_JOINTS = ("finger_left", "finger_right")
GRIPPER_ACTUATOR = "gripper"
TCP_SITE = "tcp"
SPEED_LIMIT = float(np.deg2rad(90.0))  # [rad/s] per joint, Katana 6M180 data sheet
GRIPPER_OPEN_MAX = 0.06  # [m] per finger: the fingers' travel (katana.xml)
GRIPPER_SPEED_LIMIT = 0.06  # [m/s] per finger: closed to open in one second


def model_path(name: str = "cup_trash") -> Path:
    """The MJCF file of ``name``: one of :data:`MODELS` (shipped inside the package) or a path to an MJCF file."""
    if name in MODELS:
        path = PACKAGE_DIR / MODELS[name]
    else:
        path = Path(name)
        if path.suffix != ".xml":
            raise ModelError(f"unknown model {name!r}: expected one of {sorted(MODELS)} or a path to an .xml file")
    if not path.is_file():
        raise ModelError(f"{path}: model file not found")
    return path


def load_model(name: str = "cup_trash") -> mujoco.MjModel:
    """Load the MJCF file :func:`model_path` gives (shipped inside the package); ``name`` is one of :data:`MODELS` or a path to an MJCF file."""
    path = model_path(name)
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:  # mujoco reports parse and compile errors as ValueError
        raise ModelError(f"{path}: {exc}") from exc


def _named_id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    idx = mujoco.mj_name2id(model, kind, name)
    if idx < 0:
        label = kind.name.removeprefix("mjOBJ_").lower()
        count = {"joint": model.njnt, "body": model.nbody, "site": model.nsite, "actuator": model.nu,
                 "camera": model.ncam, "geom": model.ngeom, "key": model.nkey}.get(label, 0)
        names = [mujoco.mj_id2name(model, kind, i) for i in range(count)]
        raise ModelError(f"model has no {label} named {name!r}; available: {names}")
    return idx


def body_id(model: mujoco.MjModel, name: str) -> int:
    return _named_id(model, mujoco.mjtObj.mjOBJ_BODY, name)


def joint_id(model: mujoco.MjModel, name: str) -> int:
    return _named_id(model, mujoco.mjtObj.mjOBJ_JOINT, name)


def geom_id(model: mujoco.MjModel, name: str) -> int:
    return _named_id(model, mujoco.mjtObj.mjOBJ_GEOM, name)


def camera_id(model: mujoco.MjModel, name: str) -> int:
    return _named_id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)


class ArmIndex(NamedTuple):
    """Addresses of the arm inside a model (the robot alone or a scene that includes it)."""

    qpos: np.ndarray  # (5,) qpos addresses of joint1..joint5
    dof: np.ndarray  # (5,) dof addresses of joint1..joint5
    actuators: np.ndarray  # (5,) actuator ids of joint1..joint5
    gripper_qpos: np.ndarray  # (2,) qpos addresses of the two fingers
    gripper_actuator: int
    tcp: int  # site id
    lower: np.ndarray  # (5,) joint lower limits [rad]
    upper: np.ndarray  # (5,) joint upper limits [rad]


def arm_index(model: mujoco.MjModel) -> ArmIndex:
    joints = [_named_id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in ARM_JOINTS]
    fingers = [_named_id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in GRIPPER_JOINTS]
    acts = [_named_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in ARM_JOINTS]
    return ArmIndex(
        qpos=np.array([model.jnt_qposadr[j] for j in joints]),
        dof=np.array([model.jnt_dofadr[j] for j in joints]),
        actuators=np.array(acts),
        gripper_qpos=np.array([model.jnt_qposadr[j] for j in fingers]),
        gripper_actuator=_named_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, GRIPPER_ACTUATOR),
        tcp=_named_id(model, mujoco.mjtObj.mjOBJ_SITE, TCP_SITE),
        lower=model.jnt_range[joints, 0].copy(),
        upper=model.jnt_range[joints, 1].copy(),
    )


def home_qpos(model: mujoco.MjModel) -> np.ndarray:
    """The arm's ``home`` keyframe: (5,) joint angles [rad]."""
    key = _named_id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    return model.key_qpos[key, arm_index(model).qpos].copy()


def resized(model: mujoco.MjModel, geoms) -> None:
    """Make the collision detection see ``geoms`` (boxes or cylinders) at their sizes in ``geom_size`` now,
    after a compiled model's geoms were moved or resized: each geom's bounding box and sphere
    (``geom_aabb``, ``geom_rbound``, about its centre) and its body's tree of boxes (:func:`refit_bvh`)."""
    geoms = np.atleast_1d(np.asarray(geoms, dtype=int))
    for g in geoms:
        size = model.geom_size[g]
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            model.geom_aabb[g] = [0.0, 0.0, 0.0, *size]
            model.geom_rbound[g] = float(np.linalg.norm(size))
        elif model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER:
            model.geom_aabb[g] = [0.0, 0.0, 0.0, size[0], size[0], size[1]]
            model.geom_rbound[g] = float(np.hypot(size[0], size[1]))
        else:
            raise ModelError(f"resized: geom {int(g)} is a {mujoco.mjtGeom(model.geom_type[g]).name}; expected a box "
                             f"or a cylinder")
    for body in np.unique(model.geom_bodyid[geoms]):
        refit_bvh(model, int(body))


def refit_bvh(model: mujoco.MjModel, body: int) -> None:
    """Recompute the bounding boxes of ``body``'s collision tree (``bvh_aabb``) from its geoms as they are
    now, keeping the tree's shape: after a geom of a compiled model was moved or resized.

    MuJoCo's broad and mid phase test these boxes (each node's centre and half size in the body's inertial
    frame) before any geom pair; ``mj_compile`` fits them once. A geom grown past its stale box is not
    tested against another until that one has entered the old box: the pads then met a cup made 3.4% wider
    only 1 mm inside its wall, sank through a stave and squeezed it with 200-280 N (drops; twice a blow-up)."""
    adr, n = int(model.body_bvhadr[body]), int(model.body_bvhnum[body])
    if n == 0:
        return
    frame = np.empty(9)
    mujoco.mju_quat2Mat(frame, model.body_iquat[body])
    frame = frame.reshape(3, 3)
    origin = model.body_ipos[body]
    geom_mat = np.empty(9)

    def fit(node: int) -> tuple[np.ndarray, np.ndarray]:
        left, right = (int(c) for c in model.bvh_child[adr + node])
        if left < 0 and right < 0:  # a leaf: one geom's box, turned into the frame
            g = int(model.bvh_nodeid[adr + node])
            mujoco.mju_quat2Mat(geom_mat, model.geom_quat[g])
            rot = frame.T @ geom_mat.reshape(3, 3)
            centre = frame.T @ (model.geom_pos[g] - origin) + rot @ model.geom_aabb[g, :3]
            half = np.abs(rot) @ model.geom_aabb[g, 3:]
            lo, hi = centre - half, centre + half
        else:
            boxes = [fit(c) for c in (left, right) if c >= 0]
            lo, hi = np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
        model.bvh_aabb[adr + node] = np.concatenate([(lo + hi) / 2, (hi - lo) / 2])
        return lo, hi

    fit(0)
