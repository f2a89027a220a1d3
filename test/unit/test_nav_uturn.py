"""The guided U-turn's via point (navigation/uturn.py) on synthetic maps: no roscore, no pybullet.

The map: a 1.4 m wide east-west passage (y in [2.3, 3.7]) from x = 4 to x = 10, a 5 m x 5 m
room west of it (x in [0, 4]) and a hall east of it (x in [10, 14]). The robot stands in the
passage at x = 6 facing west (it came from the east), the person 1.2 m behind it (x = 7.2);
the goal is in the east hall, behind them: a U-turn with 0.7 m of room.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.navigation.costmap import Costmap, CostmapParams
from adaptive_guide.navigation.footprint import GuidedFootprint
from adaptive_guide.navigation.global_planner import GridPlanner
from adaptive_guide.navigation.map_io import OccupancyMap
from adaptive_guide.navigation.uturn import (
    UTurnManoeuvre,
    UTurnParams,
    departure_turn,
    path_length_m,
)

RES = 0.05
FP = GuidedFootprint()
ROBOT = np.array([6.0, 3.0, math.pi])  # facing west [m, m, rad]
PERSON = np.array([7.2, 3.0])
GOAL = np.array([12.0, 3.0])


def _map(west_room: bool = True) -> Costmap:
    w, h = int(14 / RES), int(6 / RES)
    data = np.full((h, w), 100, dtype=np.int8)

    def free(x0, x1, y0, y1):
        data[int(y0 / RES) : int(y1 / RES), int(x0 / RES) : int(x1 / RES)] = 0

    free(4.0, 10.0, 2.3, 3.7)  # the passage
    free(10.0, 13.9, 0.1, 5.9)  # the east hall
    if west_room:
        free(0.1, 4.0, 0.1, 5.9)  # the west room (room for the turn)
    return Costmap.from_map(CostmapParams(), FP.inscribed_radius_m, OccupancyMap(data, RES, 0, 0))


def _manoeuvre(**kw) -> UTurnManoeuvre:
    kw.setdefault("turn_room_m", 1.5)  # the full turn on the spot (the map has the room)
    return UTurnManoeuvre(
        UTurnParams(**kw), GridPlanner(), FP.inscribed_radius_m, FP.person_radius_m
    )


def test_departure_turn():
    xy = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [2.0, 0.0]])
    assert departure_turn(xy, 0.0, 1.0) == pytest.approx(0.0)
    assert departure_turn(xy, math.pi, 1.0) == pytest.approx(math.pi)
    assert departure_turn(xy, math.pi / 2, 1.0) == pytest.approx(math.pi / 2)
    # a path shorter than the chord: its last point
    assert departure_turn(xy[:2], -math.pi / 2, 5.0) == pytest.approx(math.pi / 2)
    assert departure_turn(xy[:1], 1.0, 1.0) == 0.0
    assert path_length_m(xy) == pytest.approx(2.0)


def test_no_room_at_the_robot_goes_on_to_the_room_ahead():
    cm = _map()
    u = _manoeuvre()
    via = u.via(cm, cm.cost.copy(), ROBOT, PERSON, GOAL)
    assert via is not None, u.last_reason
    s = u.spot
    # the spot is in the west room (ahead of the robot), with the room the turn needs
    # (the nearest: the passage's mouth corners (4.0, 2.3), (4.0, 3.7) are 1.5 m from it)
    assert 2.4 < via[0] < 2.8 and abs(via[1] - 3.0) < 0.3
    assert s.room_m >= 1.5
    assert u._room_here == pytest.approx(0.7, abs=0.06)
    assert s.turn_rad > 3.0
    # robot -> spot (forwards, west), then spot -> goal back through the passage
    assert s.to_spot_m == pytest.approx(math.hypot(via[0] - 6.0, via[1] - 3.0), abs=0.3)
    direct = 6.0
    back = math.hypot(GOAL[0] - via[0], GOAL[1] - via[1])
    assert s.detour_m == pytest.approx(s.to_spot_m + back - direct, abs=0.4)


def test_spot_kept_until_reached_then_released_once_per_goal():
    cm = _map()
    u = _manoeuvre(reached_m=0.5)
    via = u.via(cm, cm.cost.copy(), ROBOT, PERSON, GOAL)
    assert via is not None
    # on the way: the same spot, whatever the person does
    mid = np.array([4.5, 3.0, math.pi])
    assert np.allclose(u.via(cm, cm.cost.copy(), mid, None, GOAL), via)
    # within reached_m: on to the goal, and no new spot for this goal
    near = np.array([via[0] + 0.3, via[1], math.pi])
    assert u.via(cm, cm.cost.copy(), near, near[:2] + [1.2, 0.0], GOAL) is None
    assert u.via(cm, cm.cost.copy(), ROBOT, PERSON, GOAL) is None
    u.reset()  # a new goal: again
    assert u.via(cm, cm.cost.copy(), ROBOT, PERSON, GOAL) is not None
    # the planner found no clear path to it: dropped, and not made again for this goal
    u.abandon()
    assert u.spot is None
    assert u.via(cm, cm.cost.copy(), ROBOT, PERSON, GOAL) is None


def test_dead_end_without_room_changes_nothing():
    cm = _map(west_room=False)
    u = _manoeuvre()
    assert u.via(cm, cm.cost.copy(), ROBOT, PERSON, GOAL) is None
    assert "no spot" in u.last_reason
    # the only room is behind the person (the east hall): never through them
    u2 = _manoeuvre(search_radius_m=12.0)
    assert u2.via(cm, cm.cost.copy(), ROBOT, PERSON, GOAL) is None
    assert "no spot" in u2.last_reason or "off the heading" in u2.last_reason


def test_room_here_or_goal_ahead_or_no_person_changes_nothing():
    cm = _map()
    u = _manoeuvre()
    # in the east hall: room to turn where it stands
    robot = np.array([12.0, 3.0, 0.0])
    assert u.via(cm, cm.cost.copy(), robot, robot[:2] - [1.2, 0.0], np.array([6.0, 3.0])) is None
    assert u.last_reason.startswith("room to turn here")
    # the goal ahead (west room): no U-turn
    assert u.via(cm, cm.cost.copy(), ROBOT, PERSON, np.array([2.0, 3.0])) is None
    assert u.last_reason.startswith("no U-turn")
    # no fresh person, non-finite inputs: nothing, never an exception
    assert u.via(cm, cm.cost.copy(), ROBOT, None, GOAL) is None
    assert u.via(cm, cm.cost.copy(), ROBOT, np.array([math.nan, 3.0]), GOAL) is None
    assert u.via(cm, cm.cost.copy(), np.array([math.inf, 3.0, 0.0]), PERSON, GOAL) is None
    assert u.spot is None


def test_detour_bound_and_disabled():
    cm = _map()
    assert _manoeuvre(max_detour_m=1.0).via(cm, cm.cost.copy(), ROBOT, PERSON, GOAL) is None
    assert _manoeuvre(enabled=False).via(cm, cm.cost.copy(), ROBOT, PERSON, GOAL) is None
