"""The two parameter files (our robot, the real bag) and the CLEAR-MOT figures."""

import math

import numpy as np
import pytest
import yaml

from adaptive_guide.legs import LegsTrackerParams, passthrough_mask
from adaptive_guide.legs.metrics import clear_mot
from adaptive_guide.params import ParamError, from_mapping, load_yaml
from adaptive_guide.robot_description import BASE_LENGTH_M, BASE_WIDTH_M, PACKAGE_ROOT

ROBOT = PACKAGE_ROOT / "config" / "legs_tracker.yaml"
BAG = PACKAGE_ROOT / "config" / "legs_tracker_bag.yaml"


@pytest.mark.parametrize("path", [ROBOT, BAG])
def test_files_load_strictly_and_expect_the_person_inside_the_region(path):
    p = load_yaml(LegsTrackerParams, path, strict=True)
    exp = np.array([[p.expected_person_x_m, p.expected_person_y_m]])
    assert passthrough_mask(exp, p.roi_min_range_m, p.roi_max_range_m, p.roi_min_angle_rad,
                            p.roi_max_angle_rad)[0]  # fmt: skip
    assert p.coherence_threshold_m == 0.2  # the paper's value


def test_robot_file_looks_behind_past_the_chassis():
    p = load_yaml(LegsTrackerParams, ROBOT)
    assert p.scan_topics == ["/scan_front", "/scan_rear"] and p.base_frame == "base_link"
    assert p.expected_person_x_m < -0.80  # behind the handle (ee_link 0.80 m behind)
    assert p.roi_min_range_m > math.hypot(BASE_LENGTH_M, BASE_WIDTH_M) / 2  # chassis corners
    assert math.cos((p.roi_min_angle_rad + p.roi_max_angle_rad) / 2) < -0.99  # centred on -x


def test_bag_file_looks_ahead():
    p = load_yaml(LegsTrackerParams, BAG)
    assert p.scan_topics == ["/scan_base2"] and p.base_frame == "base_laser_link"
    assert p.expected_person_x_m > 0.0


def test_bad_values_name_the_key():
    data = yaml.safe_load(ROBOT.read_text())
    with pytest.raises(ParamError, match="/legs_tracker/coherence_threshold_m"):
        from_mapping(LegsTrackerParams, {**data, "coherence_threshold_m": -0.1}, "/legs_tracker")
    with pytest.raises(ParamError, match="roi_max_range_m"):
        from_mapping(LegsTrackerParams, {**data, "roi_max_range_m": 0.1}, "/legs_tracker")


def test_clear_mot_counts():
    truths = [np.zeros(2)] * 4
    est = [np.array([0.1, 0.0]), None, np.array([1.0, 0.0]), np.array([0.0, 0.3])]
    m = clear_mot(est, truths)
    assert (m.frames, m.matches, m.misses, m.false_positives) == (4, 2, 2, 1)
    assert m.motp_m == pytest.approx(0.2)
    assert m.miss_rate == 0.5 and m.fp_rate == 0.25 and m.mota == pytest.approx(0.25)
