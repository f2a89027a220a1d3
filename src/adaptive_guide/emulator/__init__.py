"""PyBullet hardware emulator of the robot and of a blindfolded walker (docs/emulator.md).

Pure models (no pybullet): base_drive, gait, walker, subjects, pedestrian, scenario, scan (the
ScanData of one scan), schedule, config. PyBullet parts: robot, lidar, world, core (the Emulator).
"""

from adaptive_guide.emulator.config import EmulatorParams
from adaptive_guide.emulator.scenario import Scenario, load_scenario
from adaptive_guide.emulator.subjects import Subject, all_subjects, subject

__all__ = [
    "Emulator",
    "EmulatorParams",
    "Scenario",
    "Subject",
    "all_subjects",
    "load_scenario",
    "subject",
]


def __getattr__(name: str):
    # the Emulator imports pybullet; import it lazily so the pure models stay pybullet-free
    if name == "Emulator":
        from adaptive_guide.emulator.core import Emulator

        return Emulator
    raise AttributeError(name)
