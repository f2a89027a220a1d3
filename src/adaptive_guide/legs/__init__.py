"""Legs tracker core (ROS-free), paper Sec. II-D: passthrough, DBSCAN, coherent tracking."""

from adaptive_guide.legs.clustering import LegCluster, leg_clusters
from adaptive_guide.legs.config import LegsTrackerParams
from adaptive_guide.legs.filter import ConstantVelocityFilter
from adaptive_guide.legs.passthrough import passthrough_mask, ranges_to_points
from adaptive_guide.legs.tracking import LegsTracker, Status, TrackerOutput

__all__ = [
    "ConstantVelocityFilter",
    "LegCluster",
    "LegsTracker",
    "LegsTrackerParams",
    "Status",
    "TrackerOutput",
    "leg_clusters",
    "passthrough_mask",
    "ranges_to_points",
]
