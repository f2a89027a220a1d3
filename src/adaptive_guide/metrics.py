"""Re-export of :mod:`adaptive_guide.evaluation` (the run metrics moved there).

Kept only until the last importers (experiments/lane.py, batch.py, poc.py) import
``adaptive_guide.evaluation`` directly; then this module is deleted (/tmp/coord/requests.md).
"""

from adaptive_guide.evaluation.deviation import lateral_deviation, normalized_py_profile
from adaptive_guide.evaluation.footprint import (
    inside_footprint,
    outside_footprint_pct,
    swept_footprint_mask,
)
from adaptive_guide.evaluation.report import compute_report, count_events, path_length_m
from adaptive_guide.evaluation.trace import RunTrace, trace_from_arrays, trace_to_arrays

__all__ = [
    "RunTrace",
    "compute_report",
    "count_events",
    "inside_footprint",
    "lateral_deviation",
    "normalized_py_profile",
    "outside_footprint_pct",
    "path_length_m",
    "swept_footprint_mask",
    "trace_from_arrays",
    "trace_to_arrays",
]
