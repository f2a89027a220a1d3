"""The robot description shared by KDL, pinocchio and PyBullet (``urdf/adaptive_guide.urdf``).

Names of the frames and joints the rest of the code looks up, the default arm posture, and the
guided system's geometry. The robot's dimensions are read from the URDF at import (there is no
second copy of them here): the base footprint from ``base_body``'s collision box, the arm's
mount (arm_link0 in base_link) and the lasers' height from the fixed joints' origins. Other
modules import these names instead of writing the numbers again; test/unit/
test_shared_constants.py fails when a copy elsewhere (a YAML, a params default) disagrees.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from adaptive_guide.geometry import Pose2D, rpy_matrix, wrap_angle

PACKAGE_ROOT = Path(__file__).resolve().parents[2]
URDF_PATH = PACKAGE_ROOT / "urdf" / "adaptive_guide.urdf"

BASE_LINK = "base_link"
BASE_BODY_LINK = "base_body"
ARM_BASE_LINK = "arm_link0"
EE_LINK = "ee_link"
FRONT_LASER = "front_laser"
REAR_LASER = "rear_laser"
ARM_JOINTS = tuple(f"arm_joint{i}" for i in range(1, 8))

#: Default arm posture [rad]: the handle behind the base at a standing person's hand height.
DEFAULT_ARM_POSTURE = np.array([0.0, 0.15, 0.0, -1.8, 0.0, 1.95, 0.785])


def urdf_xml() -> str:
    """The robot description as XML text."""
    return URDF_PATH.read_text()


def _floats(text: str | None, n: int) -> np.ndarray:
    values = np.array([float(v) for v in (text or " ".join(["0"] * n)).split()])
    if values.shape != (n,):
        raise ValueError(f"{URDF_PATH}: expected {n} numbers, got {text!r}")
    return values


def fixed_link_pose(
    link: str, root: ET.Element | None = None, parent: str = BASE_LINK
) -> tuple[np.ndarray, np.ndarray]:
    """Position [m] (3,) and rotation (3, 3) of ``link`` in ``parent`` (base_link), composed
    from the URDF's joint origins (``root``: another robot description's XML tree). Raises
    ValueError if the link is not below ``parent`` or a joint on the way moves."""
    root = ET.fromstring(urdf_xml()) if root is None else root
    parent_joint = {j.find("child").get("link"): j for j in root.iter("joint")}
    position, rotation = np.zeros(3), np.eye(3)
    while link != parent:
        joint = parent_joint.get(link)
        if joint is None:
            raise ValueError(f"{URDF_PATH}: no joint leads from {parent} to link '{link}'")
        if joint.get("type") != "fixed":
            raise ValueError(f"{URDF_PATH}: joint '{joint.get('name')}' above '{link}' moves")
        origin = joint.find("origin")
        xyz = _floats(None if origin is None else origin.get("xyz"), 3)
        rpy = _floats(None if origin is None else origin.get("rpy"), 3)
        r_joint = rpy_matrix(*rpy)
        # T_parent_link @ T_link_child: prepend the joint's transform
        position = r_joint @ position + xyz
        rotation = r_joint @ rotation
        link = joint.find("parent").get("link")
    return position, rotation


def _collision_box_m(link: str, root: ET.Element) -> np.ndarray:
    for el in root.iter("link"):
        if el.get("name") == link:
            box = el.find("collision/geometry/box")
            if box is not None:
                return _floats(box.get("size"), 3)
    raise ValueError(f"{URDF_PATH}: link '{link}' has no collision box")


def _read_urdf_geometry() -> dict[str, float]:
    root = ET.fromstring(urdf_xml())
    size = _collision_box_m(BASE_BODY_LINK, root)
    arm_p, arm_r = fixed_link_pose(ARM_BASE_LINK, root)
    laser_p, _ = fixed_link_pose(FRONT_LASER, root)
    return {
        "base_length": float(size[0]),
        "base_width": float(size[1]),
        "arm_x": float(arm_p[0]),
        "arm_y": float(arm_p[1]),
        "arm_z": float(arm_p[2]),
        "arm_yaw": wrap_angle(math.atan2(arm_r[1, 0], arm_r[0, 0])),  # [-pi, pi): pi -> -pi
        "laser_z": float(laser_p[2]),
    }


_URDF = _read_urdf_geometry()

#: Base footprint (SUMMIT-XL STEEL class chassis) [m], centred on base_link: base_body's box.
BASE_LENGTH_M: float = _URDF["base_length"]
BASE_WIDTH_M: float = _URDF["base_width"]

#: arm_link0 in base_link [m] and [rad]: on the chassis top behind the centre, yawed by pi so
#: that the arm's x axis points backwards, to the person (the yaw in geometry's [-pi, pi): -pi).
ARM_MOUNT_X_M: float = _URDF["arm_x"]
ARM_MOUNT_Y_M: float = _URDF["arm_y"]
ARM_MOUNT_Z_M: float = _URDF["arm_z"]
ARM_MOUNT_YAW_RAD: float = _URDF["arm_yaw"]
#: the same in plan view: arm_link0 in base_link as (x [m], y [m], yaw [rad])
ARM_BASE_IN_BASE = Pose2D(ARM_MOUNT_X_M, ARM_MOUNT_Y_M, ARM_MOUNT_YAW_RAD)

#: Height of the two 2-D lasers' scan plane above the ground [m] (front_laser's joint).
LASER_HEIGHT_M: float = _URDF["laser_z"]

# ---- the guided system (Algorithm 1): nominal distances of the default posture ------------
#: D2 [m]: horizontal distance base_link -> ee_link (the handle) in DEFAULT_ARM_POSTURE
#: (0.804 m by forward kinematics, checked by the test); X_EE_des is taken D2 behind the base
#: on its past path (Algorithm 1 lines 7-13).
HANDLE_DISTANCE_M = 0.80
#: z of the handle in DEFAULT_ARM_POSTURE [m] (the z of X_EE_des, Algorithm 1 line 10).
HANDLE_HEIGHT_M = 0.94
#: D3 [m]: the person's legs centre behind the handle (Algorithm 1 lines 16-22).
PERSON_DISTANCE_M = 0.40
