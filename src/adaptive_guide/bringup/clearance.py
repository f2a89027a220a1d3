"""Re-export of :mod:`adaptive_guide.evaluation.clearance` (the clearance model moved there).

Kept only until experiments/lane.py and experiments/figures.py import
``adaptive_guide.evaluation`` directly; then this module is deleted (/tmp/coord/requests.md).
"""

from adaptive_guide.evaluation.clearance import ClearanceModel, Clearances, ee_in_odom
from adaptive_guide.evaluation.polygons import rectangle

__all__ = ["ClearanceModel", "Clearances", "ee_in_odom", "rectangle"]
