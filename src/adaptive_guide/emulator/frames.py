"""Deprecated re-export: the yaw-frame and quaternion helpers live in :mod:`adaptive_guide.geometry`
(the one planar vocabulary). Kept only while test/unit/test_experiments_poc.py (H3) imports
``YawFrame`` from here; the emulator's own files import from geometry."""

from __future__ import annotations

from adaptive_guide.geometry import Quat, YawFrame, quat_from_yaw, quat_mul, rot2, yaw_from_quat

__all__ = ["Quat", "YawFrame", "quat_from_yaw", "quat_mul", "rot2", "yaw_from_quat"]
