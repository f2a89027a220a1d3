"""One emulated laser scan, as sensor_msgs/LaserScan has it (pure: no pybullet, no ROS), so the
message conversion (ros/emulator_io.py) and its unit tests need no physics client."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class ScanData:
    """One scan in the laser's frame, as sensor_msgs/LaserScan has it (REP 117: +inf = no
    return within range, which includes dropouts)."""

    frame_id: str
    stamp_s: float
    angle_min: float
    angle_max: float
    angle_increment: float
    scan_time: float
    range_min: float
    range_max: float
    ranges: np.ndarray  # float32 [m]
    hit_ids: np.ndarray  # PyBullet body id per ray (-1 none); ground truth for tests

    def points(self) -> np.ndarray:
        """Finite returns as (N, 2) points in the laser frame."""
        a = self.angle_min + self.angle_increment * np.arange(self.ranges.size)
        ok = np.isfinite(self.ranges)
        r = self.ranges[ok].astype(float)
        return np.column_stack((r * np.cos(a[ok]), r * np.sin(a[ok])))
