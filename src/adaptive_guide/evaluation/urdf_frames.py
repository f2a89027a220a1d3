"""Planar poses of fixed frames read from the URDF (urdf/adaptive_guide.urdf), ROS-free.

The evaluation needs where the arm is mounted on the base (arm_link0 in base_link); it reads
the joint origins of the robot description instead of copying the numbers.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from adaptive_guide import robot_description as rd
from adaptive_guide.geometry import Pose2D


def _floats(text: str | None) -> list[float]:
    return [float(v) for v in (text or "0 0 0").split()]


def fixed_planar_pose(parent: str, child: str, urdf_xml: str | None = None) -> Pose2D:
    """Planar pose (x [m], y [m], yaw [rad]) of link ``child`` in link ``parent`` along a chain
    of fixed joints of the URDF (the robot description's by default).

    Raises ValueError if ``child`` is not below ``parent`` through fixed joints, or if a joint
    on the way rolls or pitches (a planar pose would drop that).
    """
    root = ET.fromstring(rd.urdf_xml() if urdf_xml is None else urdf_xml)
    joints = {j.find("child").get("link"): j for j in root.iter("joint")}
    pose, link = Pose2D(), child
    while link != parent:
        j = joints.get(link)
        if j is None or j.get("type") != "fixed":
            raise ValueError(f"{child} is not fixed below {parent} (at {link})")
        o = j.find("origin")
        x, y, _z = _floats(None if o is None else o.get("xyz"))
        roll, pitch, yaw = _floats(None if o is None else o.get("rpy"))
        if abs(roll) > 1e-12 or abs(pitch) > 1e-12:
            raise ValueError(f"joint {j.get('name')} is not planar (rpy {roll} {pitch} {yaw})")
        # walking up from the child: T_parent_child = T_joint ∘ T_so_far
        pose = Pose2D(x, y, yaw).compose(pose)
        link = j.find("parent").get("link")
    return pose


#: arm_link0 in base_link (x [m], y [m], yaw [rad]): from the URDF's fixed joints
ARM_BASE_IN_BASE = fixed_planar_pose(rd.BASE_LINK, rd.ARM_BASE_LINK)
