"""Emulator pedestrians (PyBullet DIRECT): a social pedestrian crossing the robot's path keeps
its body disc off the base, the arm and the guided person (an oblivious one on the same path
does not); oblivious pedestrians unchanged; pedestrian_states(); one starting inside a box is
left out with a warning; the pedestrians' clock; determinism."""

from __future__ import annotations

import dataclasses
import logging
import math

import numpy as np
import pybullet
import pytest

from adaptive_guide import robot_description as rd
from adaptive_guide.emulator import Emulator, EmulatorParams, load_scenario
from adaptive_guide.emulator.pedestrian import Pedestrian
from adaptive_guide.emulator.scenario import Box, PedestrianSpec
from adaptive_guide.emulator.social_force import rect_nearest, segment_nearest

pytestmark = pytest.mark.sim

HL, HW = 0.5 * rd.BASE_LENGTH_M, 0.5 * rd.BASE_WIDTH_M
PERSON_R, ARM_R = 0.22, 0.05  # the guided person's disc, the arm capsule [m]


def clearances(emu: Emulator, st) -> dict[str, float]:
    """Body disc of pedestrian ``st`` to the base rectangle, the arm capsule, the person [m]."""
    c = np.array([[st.x, st.y]])
    x, y, yaw = emu.base_pose()
    base = rect_nearest(c, np.array([[x, y, math.cos(yaw), math.sin(yaw), HL, HW]]))[1][0, 0]
    a0, ee = emu.arm0_frame(), emu.ee_position_odom()
    arm = segment_nearest(c, np.array([a0.x, a0.y]), np.array(ee[:2]))[1][0] - ARM_R
    hx, hy, _ = emu.human_pose()
    person = math.hypot(st.x - hx, st.y - hy) - PERSON_R
    r = st.body_radius_m
    return {"base": base - r, "arm": arm - r, "person": person - r}


def crossing(cid: int, behaviour: str) -> tuple[dict[str, float], float, set]:
    """social_crossing with its first pedestrian's behaviour set; the robot drives straight
    at 0.5 m/s for 18 s (it does not yield). Smallest clearances, the pedestrian's largest y,
    and the bodies the front scanner saw."""
    scn = load_scenario("social_crossing")
    ped = dataclasses.replace(scn.pedestrians[0], behaviour=behaviour)
    scn = dataclasses.replace(scn, pedestrians=[ped, scn.pedestrians[1]])
    emu = Emulator(cid, EmulatorParams(), scn, subject_id=3, seed=0)
    worst = {"base": math.inf, "arm": math.inf, "person": math.inf}
    y_max, seen = -math.inf, set()
    while emu.time < 18.0:
        for s in emu.step(0.02, cmd_vel=(0.5, 0.0, 0.0)):
            if s.frame_id == "front_laser":
                seen |= set(s.hit_ids.tolist())
        st = emu.pedestrian_states()[0]
        for k, v in clearances(emu, st).items():
            worst[k] = min(worst[k], v)
        y_max = max(y_max, st.y)
    assert emu.base_pose()[0] > 8.5  # the robot drove through the crossing
    return worst, y_max, seen & set(emu.pedestrians[0][1])


def test_social_pedestrian_crossing_keeps_off_base_arm_and_person(bullet):
    _, cid = bullet
    worst, y_max, seen = crossing(cid, "social")
    # measured: base 1.06 m, arm 1.67 m, person 2.42 m between the body disc and each part (it
    # passes behind the guided person)
    assert worst["base"] > 0.1 and worst["arm"] > 0.1 and worst["person"] > 0.1, worst
    assert y_max > 2.5  # it crossed to the far side
    assert seen  # its legs are in the scans


def test_oblivious_pedestrian_on_the_same_crossing_walks_into_the_base():
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        worst, _, _ = crossing(cid, "oblivious")
    finally:
        pybullet.disconnect(cid)
    assert worst["base"] < -0.3  # measured -0.52 m: the check above can fail


def test_oblivious_pedestrians_unchanged_and_their_states(bullet):
    _, cid = bullet
    scn = load_scenario("crossing_pedestrian")
    emu = Emulator(cid, EmulatorParams(), scn, subject_id=0)
    spec = scn.pedestrians[0]
    ref = Pedestrian([tuple(w) for w in spec.waypoints_m], spec.speed_mps, spec.loop,
                     spec.start_delay_s, spec.leg_radius_m, spec.leg_separation_m)  # fmt: skip
    ped, bodies = emu.pedestrians[0]
    for t_end in (1.0, 3.3, 4.7, 9.1, 13.0):
        emu.step(t_end - emu.time)
        (st,) = emu.pedestrian_states()
        x, y, h, v = ref.state(emu.time)
        assert st.name == "pedestrian_0" and st.body_radius_m == 0.22
        assert (st.x, st.y, st.heading_rad) == pytest.approx((x, y, h), abs=1e-9, rel=0)
        assert (st.vx, st.vy) == pytest.approx((v * math.cos(h), v * math.sin(h)), abs=1e-9)
        assert st.legs == ref.legs(emu.time) == ped.legs(emu.time)
        emu.get_scan(fresh=True)  # the leg bodies move before a scan
        for body, leg in zip(bodies, st.legs, strict=True):
            pos = pybullet.getBasePositionAndOrientation(body, physicsClientId=cid)[0]
            assert pos[:2] == pytest.approx(leg, abs=1e-9)


def test_a_pedestrian_starting_inside_a_box_is_left_out(bullet, caplog):
    _, cid = bullet
    scn = load_scenario("crossing_pedestrian")
    inside = PedestrianSpec(waypoints_m=[[7.0, 1.0], [7.0, 3.0]], behaviour="social")
    scn = dataclasses.replace(
        scn,
        boxes=[Box(x_m=7.0, y_m=1.0, size_x_m=1.0, size_y_m=1.0)],
        pedestrians=[inside, scn.pedestrians[0]],
    )
    with caplog.at_level(logging.WARNING, logger="adaptive_guide.emulator"):
        emu = Emulator(cid, EmulatorParams(), scn, subject_id=0)
    assert "pedestrian_0 (pedestrians[0])" in caplog.text and "left out" in caplog.text
    emu.step(1.0)
    assert [s.name for s in emu.pedestrian_states()] == ["pedestrian_1"]
    assert emu.crowd is None  # the only social one was left out


def test_the_pedestrians_clock_waits_for_its_origin(bullet):
    _, cid = bullet
    emu = Emulator(cid, EmulatorParams(), "social_crossing", subject_id=0)
    emu.start_event_clock(None)  # as the node before the first goal
    emu.step(2.0)
    social, oblivious = emu.pedestrian_states()
    assert (social.x, social.y, oblivious.x, oblivious.y) == (4.0, -3.0, -1.0, 3.2)
    emu.start_event_clock(emu.time)
    emu.step(1.0)
    assert emu.pedestrian_states()[1].x == pytest.approx(-1.0 + 0.9 * 1.0, abs=1e-9)
    assert emu.pedestrian_states()[0].y == -3.0  # start_delay_s 5.3 counts from the origin
    emu.step(6.0)  # its clock at 7 s: walking for 1.7 s
    assert emu.pedestrian_states()[0].y > -2.0


def _social_run(seed: int) -> list:
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        emu = Emulator(cid, EmulatorParams(), "social_crossing", subject_id=2, seed=seed)
        out = []
        for k in range(60):
            emu.step(0.15, cmd_vel=(0.5, 0.0, 0.1 * math.sin(k / 4)))
            out.append(tuple(emu.pedestrian_states()))
        return out
    finally:
        pybullet.disconnect(cid)


def test_social_pedestrians_deterministic():
    assert _social_run(3) == _social_run(3)
