"""The robot description shared by KDL, pinocchio and PyBullet (``urdf/adaptive_guide.urdf``).

Names of the frames and joints the rest of the code looks up, and the default arm posture.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

PACKAGE_ROOT = Path(__file__).resolve().parents[2]
URDF_PATH = PACKAGE_ROOT / "urdf" / "adaptive_guide.urdf"

BASE_LINK = "base_link"
ARM_BASE_LINK = "arm_link0"
EE_LINK = "ee_link"
FRONT_LASER = "front_laser"
REAR_LASER = "rear_laser"
ARM_JOINTS = tuple(f"arm_joint{i}" for i in range(1, 8))

#: Default arm posture [rad]: the handle behind the base at a standing person's hand height.
DEFAULT_ARM_POSTURE = np.array([0.0, 0.15, 0.0, -1.8, 0.0, 1.95, 0.785])

#: Base footprint (SUMMIT-XL STEEL class chassis) [m], centred on base_link.
BASE_LENGTH_M = 0.978
BASE_WIDTH_M = 0.615


def urdf_xml() -> str:
    """The robot description as XML text."""
    return URDF_PATH.read_text()
