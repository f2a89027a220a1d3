"""Scenario and emulator YAML files: all load; errors name the key and the file."""

from __future__ import annotations

import pytest

from adaptive_guide.emulator import EmulatorParams, load_scenario
from adaptive_guide.emulator.scenario import SCENARIO_DIR
from adaptive_guide.params import ParamError, load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT


@pytest.mark.parametrize("name", ["open_lab", "corridor_two_turns", "crossing_pedestrian"])
def test_required_scenarios_load(name):
    s = load_scenario(name)
    assert s.name == name
    assert s.walls
    assert len(s.reference_path_m) >= 2


def test_scenarios_have_what_they_promise():
    assert load_scenario("crossing_pedestrian").pedestrians[0].loop
    assert len(load_scenario("corridor_two_turns").boxes) >= 2
    for f in SCENARIO_DIR.glob("*.yaml"):
        load_scenario(f)


def test_emulator_yaml_lists_every_parameter():
    p = load_yaml(EmulatorParams, PACKAGE_ROOT / "config" / "emulator.yaml", strict=True)
    assert p.base.cmd_timeout_s == 0.2
    assert p.lidar.fov_deg == 270.0


def test_bad_scenario_names_key_and_file(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("walls:\n  - {x0_m: 0, y0_m: 0, x1_m: 1, y1_m: 0, thickness_m: -1}\n")
    with pytest.raises(ParamError, match=r"walls\[0\]/thickness_m.*bad\.yaml"):
        load_scenario(f)
    f.write_text("pedestrians:\n  - {waypoints_m: [[0, 0]], speed_mps: 1}\n")
    with pytest.raises(ParamError, match=r"pedestrians\[0\].*2 \[x, y\].*bad\.yaml"):
        load_scenario(f)
    f.write_text("boxes:\n  - {x_m: 0, y_m: 0, size_x_m: 1, size_y_m: .nan}\n")
    with pytest.raises(ParamError, match=r"boxes\[0\]/size_y_m: NaN.*bad\.yaml"):
        load_scenario(f)
    f.write_text("startt: {x_m: 0}\n")
    with pytest.raises(ParamError, match=r"startt: unknown parameter.*bad\.yaml"):
        load_scenario(f)
    with pytest.raises(ParamError, match="no such scenario"):
        load_scenario("does_not_exist")
