"""Contacts per part and body, unavoidable or not, people clearance and holds
(adaptive_guide.evaluation.contacts, .holds) on scripted traces, ROS-free."""

from __future__ import annotations

import math

import pytest

from adaptive_guide import robot_description as rd
from adaptive_guide.emulator.scenario import PedestrianSpec, Scenario, Wall
from adaptive_guide.evaluation.clearance import ClearanceModel, PedestrianBody
from adaptive_guide.evaluation.contacts import ContactLog, PedestrianVelocity
from adaptive_guide.evaluation.holds import StatusTexts, hold_episodes, hold_figures
from adaptive_guide.evaluation.report import compute_report
from adaptive_guide.evaluation.trace import RunTrace

HALF_W = 0.5 * rd.BASE_WIDTH_M  # the base's half width [m] (0.3075)
DT = 0.05  # the scripted traces' sample period [s] (the bringup's 20 Hz)


def _hall() -> Scenario:
    """An open hall 8 m wide (walls on y = +-4) with one pedestrian (its spec: only the body
    radius is used; its positions are the script's)."""
    return Scenario(
        name="hall",
        walls=[Wall(x0_m=-5.0, y0_m=-4.0, x1_m=15.0, y1_m=-4.0)],
        pedestrians=[PedestrianSpec(waypoints_m=[[5.0, -3.0], [5.0, 3.0]])],
    )


def _crossing(
    robot_vx_mps: float, t_end_s: float = 6.0, ped_y0_m: float = -3.0, ped_v_mps: float = 1.0
):
    """A robot at (5, 0) (moving along x at ``robot_vx_mps``) and a pedestrian walking north
    along x = 5 from y = ``ped_y0_m`` at ``ped_v_mps``, the pedestrian stopping once its body
    overlaps the base by 5 cm. Yields (t [s], base pose, base speed, pedestrian body)."""
    r = 0.22
    stop_y = -(HALF_W + r - 0.05)  # body disc 5 cm into the base's side
    for k in range(int(round(t_end_s / DT)) + 1):
        t = k * DT
        bx = 5.0 + robot_vx_mps * t
        y = min(ped_y0_m + ped_v_mps * t, stop_y)
        vy = ped_v_mps if y < stop_y else 0.0
        yield t, (bx, 0.0, 0.0), robot_vx_mps, PedestrianBody("pedestrian_0", 5.0, y, 0.0, vy, r)


def _log_of(samples, model: ClearanceModel) -> ContactLog:
    log = ContactLog()
    for t, base, speed, ped in samples:
        c = model.evaluate(base, pedestrians=[ped])
        log.add(t, c, speed, 0.0, {ped.name: math.hypot(ped.vx, ped.vy)})
    return log


def test_a_pedestrian_walking_into_a_robot_that_stood_still_is_one_unavoidable_base_contact():
    model = ClearanceModel(_hall())
    # the robot stands at (5, 0) all along; the pedestrian reaches its side after
    # (3 - 0.3075 - 0.22) / 1 = 2.47 s: the robot had been still for 2 s and more
    s = _log_of(_crossing(0.0), model).summary()
    assert len(s["contacts"]) == 1
    c = s["contacts"][0]
    assert (c["part"], c["body"], c["kind"]) == ("base", "pedestrian_0", "pedestrian")
    assert c["unavoidable"] is True
    assert c["start_s"] == pytest.approx(2.5)  # the first sample with the disc at the side
    assert c["end_s"] == pytest.approx(6.0)  # it stays 5 cm in until the end
    assert c["min_clearance_m"] == pytest.approx(-0.05, abs=1e-9)
    assert s["contacts_by_part"] == {"base": 1, "arm": 0, "person": 0}
    assert (s["contacts_unavoidable"], s["contacts_avoidable"]) == (1, 0)
    assert s["people_min_clearance_m"] == pytest.approx(-0.05, abs=1e-9)


def test_the_same_contact_with_the_robot_moving_is_avoidable():
    model = ClearanceModel(_hall())
    # the base drives along x at 0.1 m/s (above the 0.05 m/s of "still"): same contact
    s = _log_of(_crossing(0.1, t_end_s=3.0), model).summary()
    assert [(c["part"], c["body"]) for c in s["contacts"]] == [("base", "pedestrian_0")]
    assert s["contacts"][0]["unavoidable"] is False
    assert (s["contacts_unavoidable"], s["contacts_avoidable"]) == (0, 1)


def test_a_robot_still_for_less_than_a_second_or_a_pedestrian_standing_is_avoidable():
    model = ClearanceModel(_hall())
    # the robot stops 0.5 s before the contact (moving at 0.2 m/s until t = 2.0 s)
    samples = [
        (t, (5.0, 0.0, 0.0), 0.2 if t < 2.0 - 1e-9 else 0.0, ped)
        for t, _b, _v, ped in _crossing(0.0, t_end_s=3.0)
    ]
    assert _log_of(samples, model).summary()["contacts"][0]["unavoidable"] is False
    # the robot still for 3 s but the pedestrian not walking at the contact (0.05 m/s)
    slow = [(t, b, v, ped._replace(vy=0.05)) for t, b, v, ped in _crossing(0.0, t_end_s=3.0)]
    assert _log_of(slow, model).summary()["contacts"][0]["unavoidable"] is False
    # a wall contact is never unavoidable, however still the robot: the base 5 cm into the
    # south wall (face at y = -3.95) after standing 2 s
    log = ContactLog()
    for k in range(60):
        c = model.evaluate((0.0, -3.95 + HALF_W - 0.05, 0.0))
        log.add(k * DT, c, 0.0)
    s = log.summary()
    assert [(c["part"], c["body"], c["kind"]) for c in s["contacts"]] == [
        ("base", "wall_0", "wall")
    ]
    assert s["contacts_avoidable"] == 1 and s["people_min_clearance_m"] is None


def test_two_separate_episodes_of_one_pair_count_as_two_and_parts_count_apart():
    model = ClearanceModel(_hall(), person_radius_m=0.2, arm_radius_m=0.05)
    log = ContactLog()
    # the pedestrian touches the base side at 0.0-0.2 s, is clear at 0.25-0.45 s, touches
    # again at 0.5-0.6 s; the person (Σ_H 1.2 m behind) is touched once at 1.0 s
    side = -(HALF_W + 0.22 - 0.02)
    for k in range(25):
        t = k * DT
        y = side if (t <= 0.2 + 1e-9 or 0.5 - 1e-9 <= t <= 0.6 + 1e-9) else -1.5
        ped = [PedestrianBody("pedestrian_0", 5.0, y, 0.0, 1.0)]
        if abs(t - 1.0) < 1e-9:
            ped = [PedestrianBody("pedestrian_0", 3.8, -0.4, 0.0, 1.0)]  # 0.4 < 0.2 + 0.22
        c = model.evaluate((5.0, 0.0, 0.0), person_xy=(3.8, 0.0), pedestrians=ped)
        log.add(t, c, 0.5)
    s = log.summary()
    pairs = [(c["part"], c["body"], c["start_s"], c["end_s"]) for c in s["contacts"]]
    assert pairs == [
        ("base", "pedestrian_0", 0.0, pytest.approx(0.2)),
        ("base", "pedestrian_0", pytest.approx(0.5), pytest.approx(0.6)),
        ("person", "pedestrian_0", pytest.approx(1.0), pytest.approx(1.0)),
    ]
    assert s["contacts_by_part"] == {"base": 2, "arm": 0, "person": 1}
    assert s["contacts"][2]["min_clearance_m"] == pytest.approx(0.4 - 0.42, abs=1e-9)
    assert s["contacts_avoidable"] == 3


def test_people_min_clearance_is_the_smallest_distance_of_any_part_to_a_pedestrian_body():
    model = ClearanceModel(_hall(), person_radius_m=0.2, arm_radius_m=0.05)
    log = ContactLog()
    # a pedestrian passing 1.0 m beside the base's centre line, then 0.7 m from Σ_H
    log.add(
        0.0,
        model.evaluate((5.0, 0.0, 0.0), pedestrians=[PedestrianBody("pedestrian_0", 5.0, 1.0)]),
        0.3,
    )
    log.add(
        0.05,
        model.evaluate(
            (5.0, 0.0, 0.0),
            person_xy=(3.8, 0.0),
            pedestrians=[PedestrianBody("pedestrian_0", 3.8, 0.7, body_radius_m=0.3)],
        ),
        0.3,
    )
    s = log.summary()
    # base: 1.0 - 0.3075 - 0.22 = 0.4725; person: 0.7 - 0.3 - 0.2 = 0.2
    assert s["people_min_clearance_m"] == pytest.approx(0.2, abs=1e-9)
    assert s["contacts"] == []
    # the wall never counts for it: without a pedestrian it is None
    empty = ContactLog()
    empty.add(0.0, model.evaluate((5.0, -3.0, 0.0)), 0.0)
    assert empty.summary()["people_min_clearance_m"] is None


def test_the_body_is_the_disc_of_the_scenario_radius_not_the_legs():
    spec = PedestrianSpec(waypoints_m=[[0.0, 0.0], [1.0, 0.0]])
    wide = PedestrianSpec(waypoints_m=[[0.0, 0.0], [1.0, 0.0]], body_radius_m=0.3)
    model = ClearanceModel(Scenario(name="p", pedestrians=[spec, wide]))
    assert model.pedestrian_radii_m == [0.22, 0.3]
    radius = spec.body_radius_m
    assert radius == 0.22  # PedestrianSpec's default
    bodies = model.pedestrian_bodies([(5.0, -1.0)], [(0.0, 1.2)])
    assert bodies == [PedestrianBody("pedestrian_0", 5.0, -1.0, 0.0, 1.2, radius)]
    c = model.evaluate((5.0, 0.0, 0.0), pedestrians=bodies)
    assert c.base_m == pytest.approx(1.0 - HALF_W - radius, abs=1e-9)
    # a pedestrian beyond the scenario's (a PoseArray longer than the spec list): 0.22 m
    radii = [b.body_radius_m for b in model.pedestrian_bodies([(0, 0), (1, 1), (2, 2)])]
    assert radii == [0.22, 0.3, 0.22]
    # bad input: a NaN pose is left out (the others keep their names), a NaN velocity is still
    nan = math.nan
    bodies = model.pedestrian_bodies([(nan, 0.0), (1.0, 1.0)], [(0.0, 0.0), (nan, 1.0)])
    assert bodies == [PedestrianBody("pedestrian_1", 1.0, 1.0, 0.0, 0.0, 0.3)]


def test_pedestrian_velocity_from_poses_over_a_window():
    est = PedestrianVelocity(window_s=0.2)
    assert est.update(0.0, [(0.0, 0.0), (1.0, 1.0)]) == [(0.0, 0.0), (0.0, 0.0)]
    for k in range(1, 11):  # the first walks east at 1.2 m/s, the second stands
        v = est.update(0.02 * k, [(0.024 * k, 0.0), (1.0, 1.0)])
    assert v[0] == pytest.approx((1.2, 0.0)) and v[1] == pytest.approx((0.0, 0.0))
    # a PoseArray with another number of poses starts again
    assert est.update(0.3, [(0.0, 0.0)]) == [(0.0, 0.0)]


def test_hold_episodes_and_hold_time_from_status_texts():
    texts = StatusTexts()
    for t, text in [
        (0.0, "following the band"),
        (0.1, "following the band"),  # repeated: not a change
        (2.0, "hold: yielding to person 3"),
        (2.5, "hold: ttc 1.1 s to person 3 (arm)"),  # another reason, the same hold
        (4.0, "following the band"),
        (7.0, "hold: yielding to person 1"),
        (8.5, "holding: not a person hold"),  # no "hold: " prefix: ends it
        (9.0, "hold: ttc 0.9 s to person 2 (base)"),  # still on at the end of the walk
        (12.0, "hold: after the walk"),
    ]:
        texts.observe(t, text)
    assert len(texts.changes) == 8
    eps = hold_episodes(texts.changes, t_end_s=10.0)
    assert [(e["start_s"], e["end_s"]) for e in eps] == [(2.0, 4.0), (7.0, 8.5), (9.0, 10.0)]
    assert eps[0]["reason"] == "yielding to person 3"
    f = hold_figures(texts.changes, t_end_s=10.0)
    assert f["holds"] == 3 and f["hold_time_s"] == pytest.approx(2.0 + 1.5 + 1.0)
    assert hold_figures([], 10.0) == {"holds": 0, "hold_time_s": 0.0, "hold_episodes": []}


def test_the_report_has_the_contact_and_hold_keys():
    tr = RunTrace()
    for i in range(101):
        tr.add(0.1 * i, (0.05 * i, 0.0, 0.0), None, None, None, 0.0, 0.5)
    model = ClearanceModel(_hall())
    log = _log_of(_crossing(0.0), model)
    rep = compute_report(
        tr,
        scenario="hall",
        subject=1,
        condition="adaptive",
        reached=True,
        contacts=log.summary(),
        status_texts=[(1.0, "ok"), (3.0, "hold: yielding to person 0"), (4.5, "ok"),
                      (9.0, "hold: yielding to person 0")],
    )  # fmt: skip
    assert rep["contacts_unavoidable"] == 1 and rep["contacts_by_part"]["base"] == 1
    assert rep["holds"] == 2 and rep["hold_time_s"] == pytest.approx(1.5 + 1.0)
    # the trace's collisions are its own (the clearance column, no contact here)
    assert rep["collisions"] == 0
    plain = compute_report(tr, scenario="hall", subject=1, condition="adaptive", reached=True)
    assert plain["contacts"] == [] and plain["people_min_clearance_m"] is None
    assert plain["contacts_by_part"] == {"base": 0, "arm": 0, "person": 0}
    assert (plain["holds"], plain["hold_time_s"]) == (0, 0.0)


def test_the_guided_person_inside_the_base_footprint_is_an_avoidable_person_contact():
    """The emulator has no contact between the walker and the robot: a base turning over the
    person it guides shows only as the person's disc overlapping the footprint. That is a
    contact (part ``person``, body ``robot_base``, kind ``robot``), never unavoidable (the
    robot stood still, yet it is the robot's own person), and no obstacle clearance."""
    model = ClearanceModel(_hall())
    r = 0.22  # clearance.PERSON_RADIUS_M
    half_l = 0.5 * rd.BASE_LENGTH_M
    log = ContactLog()
    for k in range(41):  # the person walks from 1.2 m behind the base to 0.1 m into its rear
        t = k * DT
        x = min(-1.2 + 0.5 * t, -(half_l + r - 0.1))
        c = model.evaluate((0.0, 0.0, 0.0), person_xy=(x, 0.0))
        assert c.person_m > 3.0  # the hall's wall, 4 m away: the base is not an obstacle
        log.add(t, c, 0.0, 0.0, {})
    s = log.summary()
    assert [(e["part"], e["body"], e["kind"]) for e in s["contacts"]] == [
        ("person", "robot_base", "robot")
    ]
    e = s["contacts"][0]
    assert e["unavoidable"] is False and e["min_clearance_m"] == pytest.approx(-0.1, abs=1e-9)
    # reached -(half_l + r) + 0 at t = (1.2 - half_l - r) / 0.5
    assert e["start_s"] == pytest.approx(math.ceil((1.2 - half_l - r) / 0.5 / DT) * DT)
    assert (s["contacts_by_part"]["person"], s["contacts_avoidable"]) == (1, 1)
    # 1.2 m behind the base centre (the walk's place) is clear by 1.2 - half_l - r
    far = model.evaluate((0.0, 0.0, 0.0), person_xy=(-1.2, 0.0)).pairs["person", "robot_base"]
    assert far == pytest.approx(1.2 - half_l - r)
