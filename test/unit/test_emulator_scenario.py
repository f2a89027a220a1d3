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


def test_pedestrian_keys_and_their_defaults(tmp_path):
    from adaptive_guide.emulator.social_force import SocialForceParams

    old = load_scenario("crossing_pedestrian").pedestrians[0]
    assert (old.behaviour, old.wait_s, old.body_radius_m) == ("oblivious", [], 0.22)
    s = load_scenario("social_crossing")
    social, oblivious = s.pedestrians
    assert social.social and social.wait_s == [1.0, 1.0] and not oblivious.social
    assert s.social_force == SocialForceParams()  # Helbing & Molnar 1995's values
    f = tmp_path / "sf.yaml"
    f.write_text(
        "pedestrians:\n  - {waypoints_m: [[0, 0], [1, 0], [2, 0]], behaviour: social,"
        " wait_s: [0, 2.5, 0], body_radius_m: 0.3}\n"
        "social_force: {pedestrian_strength_m2ps2: 3.0, field_of_view_deg: 180}\n"
    )
    s = load_scenario(f)
    assert s.pedestrians[0].wait_s == [0.0, 2.5, 0.0] and s.pedestrians[0].body_radius_m == 0.3
    assert s.social_force.pedestrian_strength_m2ps2 == 3.0
    assert s.social_force.obstacle_range_m == 0.2


@pytest.mark.parametrize(
    ("text", "error"),
    [
        ("pedestrians:\n  - {}\n  - {wait_s: [1.0]}\n",
         r"pedestrians\[1\]/wait_s: 1 pauses for 2 waypoints.*bad\.yaml"),
        ("pedestrians:\n  - {wait_s: [1.0, -2]}\n",
         r"pedestrians\[0\]/wait_s\[1\]: -2.0 is below its minimum 0.0.*bad\.yaml"),
        ("pedestrians:\n  - {behaviour: polite}\n",
         r"pedestrians\[0\]/behaviour: 'polite' is not one of oblivious, social.*bad\.yaml"),
        ("pedestrians:\n  - {body_radius_m: 0}\n",
         r"pedestrians\[0\]/body_radius_m: 0.0 is below its minimum.*bad\.yaml"),
        ("social_force: {relaxation_time_s: .nan}\n",
         r"social_force/relaxation_time_s: NaN.*bad\.yaml"),
        ("social_force: {tau: 0.5}\n", r"social_force/tau: unknown parameter.*bad\.yaml"),
    ],
)  # fmt: skip
def test_bad_pedestrian_keys_name_the_full_key(tmp_path, text, error):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(ParamError, match=error):
        load_scenario(f)
