"""Named places and random patrol goals (navigation/places.py): the room check's reasons, places
files (a bad place gets its key's reason), the Willow places, and the goal picker (reproducible
by seed, every goal valid and reachable with a finite plan, unreachable and cramped cells never
chosen)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.geometry import Pose2D
from adaptive_guide.navigation.costmap import INSCRIBED
from adaptive_guide.navigation.global_planner import oracle_costs
from adaptive_guide.navigation.map_io import OccupancyMap, save_map
from adaptive_guide.navigation.places import (
    GoalPickParams,
    MapRoom,
    PlacesError,
    arrival_heading,
    load_places,
    pick_goals,
    places_path,
    read_places,
)
from adaptive_guide.robot_description import PACKAGE_ROOT

RES = 0.05
WILLOW = PACKAGE_ROOT.parent / "shared" / "data" / "maps" / "willow-full-0.05.yaml"


def _box(data, x0, x1, y0, y1, value):
    """Cells whose centres lie in [x0, x1) x [y0, y1) [m] (origin 0, 0) get ``value``."""
    c0, c1 = round(x0 / RES), round(x1 / RES)
    r0, r1 = round(y0 / RES), round(y1 / RES)
    data[r0:r1, c0:c1] = value


def _test_map() -> OccupancyMap:
    """30 m x 10 m: a main room (0.5..20 x 0.5..9.5) with an unknown patch (14..16 x 1..3) and
    a cramped slot (0.6 m wide, 9.8..10.4 x 6..9.5) in a block (8..12 x 6..9.5); a wall
    (20..21) and behind it a closed room (21..29.5) that no path reaches."""
    data = np.full((200, 600), 100, dtype=np.int8)
    _box(data, 0.5, 20.0, 0.5, 9.5, 0)
    _box(data, 21.0, 29.5, 0.5, 9.5, 0)
    _box(data, 14.0, 16.0, 1.0, 3.0, -1)
    _box(data, 8.0, 12.0, 6.0, 9.5, 100)
    _box(data, 9.8, 10.4, 6.0, 9.5, 0)
    return OccupancyMap(data, RES, 0.0, 0.0)


@pytest.fixture(scope="module")
def room() -> MapRoom:
    return MapRoom(_test_map())


def test_check_reasons(room):
    assert room.check((4.0, 4.0, 0.0)) is None  # the middle of the main room
    assert "off the map" in room.check((-3.0, 4.0, 0.0))
    assert "occupied cell" in room.check((20.5, 4.0, 0.0))
    assert "unknown cell" in room.check((15.0, 2.0, 0.0))
    assert "not a finite pose" in room.check((math.nan, 2.0, 0.0))
    # 0.2 m from the south wall: inside the planner's inscribed radius (0.34 m)
    assert "inscribed radius" in room.check((5.0, 0.7, 0.0))
    # the slot is narrower than the base: every cell of it is inscribed
    assert "inscribed radius" in room.check((10.1, 8.0, math.pi / 2))
    # 1.1 m from the west wall facing east: the base fits, the person 1.2 m behind does not
    why = room.check((1.6, 4.0, 0.0))
    assert why.startswith("no room for the guided system") and "person point" in why
    # facing west instead, the person stands in the room: only the base's front is near
    assert room.check((1.6, 4.0, math.pi)) is None
    # facing north above the unknown patch (top edge y = 3): the person's disc 1.2 m behind
    # (radius 0.28 m padded) comes within 0.1 m of it at y = 4.5, not at y = 4.7
    assert "the person is 0.0" in room.check((15.0, 4.5, math.pi / 2))
    assert room.check((15.0, 4.7, math.pi / 2)) is None


def test_room_needs_min_clearance_for_each_part(room):
    # base centre 0.5 m from the south wall: its half width padded is 0.3375 m -> 0.16 m clear
    assert room.check((5.0, 1.0, 0.0)) is None
    tight = MapRoom(_test_map(), room=type(room.room)(min_clearance_m=0.2))
    assert "the base is 0.1" in tight.check((5.0, 1.0, 0.0))


def test_reachable_is_the_planners_finite_plan(room):
    assert room.reachable((4.0, 4.0), (18.0, 8.0))
    assert not room.reachable((4.0, 4.0), (25.0, 4.0))  # behind the wall
    assert not room.reachable((4.0, 4.0), (10.1, 8.0))  # the slot: inscribed, never a node
    # the components agree with the Dijkstra oracle on the same cost graph, cell by cell
    start = room.cell(4.0, 4.0)
    rng = np.random.default_rng(3)
    cells = np.column_stack([rng.integers(0, 600, 400), rng.integers(0, 200, 400)])
    d = oracle_costs(room.cost, start, cells, RES, room.nav.global_planner)
    same = room.component[cells[:, 1], cells[:, 0]] == room.component[start[1], start[0]]
    same &= room.component[cells[:, 1], cells[:, 0]] > 0
    np.testing.assert_array_equal(np.isfinite(d), same)
    assert 50 < same.sum() < 400  # both kinds were sampled


def test_arrival_heading():
    xy = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 3.0]])
    assert arrival_heading(xy, 1.2) == pytest.approx(math.atan2(3.0, 0.0))
    assert arrival_heading(np.array([[0.0, 0.0], [1.0, 1.0]]), 5.0) == pytest.approx(math.pi / 4)


def _write_places(path, text: str):
    path.write_text(text)
    return path


def test_places_file_good_and_lookup(tmp_path, room):
    map_yaml = save_map(_test_map(), tmp_path / "lab.yaml")
    # no places file beside the map: the lookup falls back to config/maps/
    assert places_path(map_yaml) == PACKAGE_ROOT / "config" / "maps" / "lab.places.yaml"
    f = _write_places(
        tmp_path / "lab.places.yaml",
        "door: {x_m: 4.0, y_m: 4.0, yaw_rad: 0.0}\nfar_end: {x_m: 18.0, y_m: 8.0, yaw_rad: 0}\n",
    )
    assert places_path(map_yaml) == f
    places = load_places(map_yaml)
    assert places == {"door": Pose2D(4.0, 4.0, 0.0), "far_end": Pose2D(18.0, 8.0, 0.0)}


@pytest.mark.parametrize(
    ("entry", "expected"),
    [
        ("cramped: {x_m: 1.6, y_m: 4.0, yaw_rad: 0.0}", "cramped: no room for the guided"),
        ("in_wall: {x_m: 20.5, y_m: 4.0, yaw_rad: 0.0}", "in_wall: (20.50, 4.00) is in an occ"),
        ("slot: {x_m: 10.1, y_m: 8.0, yaw_rad: 1.57}", "slot: (10.10, 8.00) is within the plan"),
        ("behind_wall: {x_m: 25.0, y_m: 4.0, yaw_rad: 0.0}", "behind_wall: not reachable from"),
        ("no_yaw: {x_m: 4.0, y_m: 4.0}", "no_yaw/yaw_rad: missing"),
        ("typo: {x_m: 4.0, y_m: 4.0, yaw: 0.0}", "typo/yaw: unknown key"),
        ("text: {x_m: four, y_m: 4.0, yaw_rad: 0.0}", "text/x_m: expected a finite number"),
        ("nan: {x_m: .nan, y_m: 4.0, yaw_rad: 0.0}", "nan/x_m: expected a finite number"),
        ("scalar: 3", "scalar: expected a mapping"),
    ],
)
def test_bad_place_gets_its_keys_reason(tmp_path, room, entry, expected):
    f = _write_places(tmp_path / "p.places.yaml", "good: {x_m: 4.0, y_m: 4.0, yaw_rad: 0.0}\n")
    f.write_text(f.read_text() + entry + "\n")
    with pytest.raises(PlacesError) as e:
        load_places(tmp_path / "p.yaml", places_file=f, room=room)
    assert expected in str(e.value) and str(f) in str(e.value)
    if "missing" in expected or "expected" in expected or "unknown key" in expected:
        return  # parsing stops at the first bad entry
    assert "1 bad place(s)" in str(e.value) and " good: " not in str(e.value)  # only the bad


def test_bad_places_files(tmp_path, room):
    with pytest.raises(PlacesError, match="no places file"):
        load_places(tmp_path / "none.yaml", room=room)
    f = _write_places(tmp_path / "empty.places.yaml", "")
    with pytest.raises(PlacesError, match="non-empty mapping"):
        read_places(f)
    f = _write_places(tmp_path / "broken.places.yaml", "a: {x_m: [\n")
    with pytest.raises(PlacesError, match="cannot read places"):
        read_places(f)
    f = _write_places(tmp_path / "m.places.yaml", "a: {x_m: 1.0, y_m: 1.0, yaw_rad: 0.0}\n")
    with pytest.raises(PlacesError, match="cannot load its map"):
        load_places(tmp_path / "m.yaml", places_file=f)  # no such map


@pytest.mark.skipif(not WILLOW.exists(), reason="the shared Willow map is not checked out")
def test_willow_places_are_all_valid():
    places = load_places(WILLOW)  # config/maps/willow-full-0.05.places.yaml by the lookup rule
    assert len(places) >= 10
    assert {"corridor_east_north_end", "meeting_room", "open_area_south_west"} <= set(places)
    xs = [p.x for p in places.values()]
    ys = [p.y for p in places.values()]
    assert max(xs) - min(xs) > 35.0 and max(ys) - min(ys) > 35.0  # spread over the floor


def _goals(room, seed, n=4, **kw):
    return pick_goals(room, (4.0, 4.0, 0.0), n, seed, GoalPickParams(**kw))


def test_picker_reproducible_by_seed(room):
    a, b, c = _goals(room, 7), _goals(room, 7), _goals(room, 8)
    assert a == b
    assert [g.pose for g in a] != [g.pose for g in c]


def test_picked_goals_are_valid_reachable_and_far_enough(room):
    goals = _goals(room, 1, n=12, max_path_length_m=30.0)
    prev = (4.0, 4.0)
    for g in goals:
        x, y, yaw = g.pose
        assert room.check(g.pose) is None
        assert room.reachable(prev, (x, y))
        assert math.hypot(x - prev[0], y - prev[1]) == pytest.approx(g.straight_m)
        assert 5.0 <= g.straight_m <= g.path_length_m + 1e-9 <= 30.0
        path = room.plan(prev, (x, y))  # a finite plan with the planner's cost model
        assert math.isfinite(path.cost) and path.cost > 0.0
        # the yaw is the plan's arrival heading: the person stands on the path behind
        assert yaw == pytest.approx(arrival_heading(room.path_xy(path), 1.2))
        # never behind the wall, in the slot or the unknown patch (or within reach of it)
        assert x < 20.0
        assert not (8.0 - 0.3 <= x <= 12.0 + 0.3 and y >= 6.0 - 0.3)
        assert not (14.0 - 0.4 <= x <= 16.0 + 0.4 and 1.0 - 0.4 <= y <= 3.0 + 0.4)
        assert room.cost[room.cell(x, y)[1], room.cell(x, y)[0]] < INSCRIBED
        prev = (x, y)


def test_picker_prefers_goals_without_a_turn_on_the_spot(room):
    goals = _goals(room, 2, n=10)  # max_turn_rad 1.75 rad
    prev = (4.0, 4.0, 0.0)
    for g in goals:
        xy = room.path_xy(room.plan(prev[:2], g.pose[:2]))
        # the departure: the chord of the plan's first 1.2 m, against the arrival heading
        far = np.nonzero(np.linalg.norm(xy - xy[0], axis=1) >= 1.2)[0][0]
        leave = math.atan2(xy[far, 1] - xy[0, 1], xy[far, 0] - xy[0, 0])
        turn = abs(math.remainder(leave - prev[2], 2.0 * math.pi))
        assert g.turn_rad == pytest.approx(turn, abs=1e-6)
        prev = tuple(g.pose)
    # arrived facing a wall, every goal 5 m away may lie behind (then the least turn is
    # taken), but the preference turns round on the spot less often than no preference
    over = sum(g.turn_rad > 1.75 for g in goals)
    free = _goals(room, 2, n=10, max_turn_rad=math.pi)
    assert over < sum(g.turn_rad > 1.75 for g in free)
    assert np.mean([g.turn_rad for g in goals]) < np.mean([g.turn_rad for g in free])


def test_picker_turns_round_only_at_a_dead_end():
    data = np.full((60, 340), 100, dtype=np.int8)
    _box(data, 0.5, 15.0, 0.5, 2.3, 0)  # a 1.8 m wide corridor, closed at x = 15
    dead_end = MapRoom(OccupancyMap(data, RES, 0.0, 0.0))
    (g,) = pick_goals(dead_end, (14.0, 1.4, 0.0), 1, 0, GoalPickParams(max_tries_per_goal=50))
    assert g.pose.x < 9.0 and g.turn_rad > 2.8  # west, after a turn of ~180 deg: no other way
    assert dead_end.check(g.pose) is None


def _room_and_dead_end() -> MapRoom:
    """A 10 m x 8 m room (0.5..10.5 x 0.5..8.5) and, off its east wall, a dead-end corridor
    1.6 m wide (10.5..18 x 3.7..5.3): in it the guided system cannot turn round (a turn on
    the spot sweeps the person 1.2 m behind the base through a 1.45 m disc)."""
    data = np.full((180, 500), 100, dtype=np.int8)
    _box(data, 0.5, 10.5, 0.5, 8.5, 0)
    _box(data, 10.5, 18.0, 3.7, 5.3, 0)
    return MapRoom(OccupancyMap(data, RES, 0.0, 0.0))


def _u_turns_without_room(room: MapRoom, start, goals, p: GoalPickParams) -> int:
    """Goals whose plan leaves more than 2.3 rad off the arrival heading at a place nearer
    than turn_room_m to an occupied cell (a U-turn the guided system has no room for)."""
    n, prev = 0, start
    for g in goals:
        c = room.cell(prev[0], prev[1])
        n += g.turn_rad > 2.3 and room.occupied_dist_m[c[1], c[0]] < p.turn_room_m
        prev = tuple(g.pose)
    return n


def test_picker_leaves_no_goal_but_the_last_in_a_dead_end_it_cannot_turn_in():
    """Without the look-ahead the picker sends the system deep into the dead end, and the
    next goal (the way back) is a U-turn in 1.6 m; with it, a goal in the corridor must have
    a next goal ahead (or room to turn), so U-turns without room are (nearly) gone. The last
    goal needs no way out."""
    room = _room_and_dead_end()
    start = (3.0, 4.5, 0.0)
    with_exit, without = GoalPickParams(), GoalPickParams(exit_tries=0)
    a = b = 0
    for seed in range(8):
        a += _u_turns_without_room(
            room, start, pick_goals(room, start, 4, seed, with_exit), with_exit
        )
        b += _u_turns_without_room(room, start, pick_goals(room, start, 4, seed, without), without)
    assert b >= 6  # the bug: the dead end is most of the floor 5 m from the room
    # with it: at most 2 in 8 patrols (one goal ahead only: a goal at the room's east wall has
    # its way on only into the corridor, whose goals have none; then the least turn is taken)
    assert a <= 2 and 3 * a <= b


def test_a_goal_has_a_way_out_ahead_or_room_to_turn():
    from adaptive_guide.navigation.places import PickedGoal, _Cells, _exit

    room = _room_and_dead_end()
    p = GoalPickParams()
    cells = _Cells(room, *np.nonzero(room.free & (room.occupied_dist_m >= 0.6)))
    rng = np.random.default_rng(0)

    def way_out(x, y, yaw, **kw):
        goal = PickedGoal(Pose2D(x, y, yaw), 5.0, 5.0)
        return _exit(room, goal, cells, rng, GoalPickParams(**kw) if kw else p)

    mid = way_out(5.5, 4.5, 0.0)  # the room's middle: 3.9 m to the walls, room to turn
    assert mid is not None and mid.pose.x == 5.5
    nxt = way_out(16.0, 4.5, math.pi)  # in the corridor facing the room: a goal ahead in it
    assert nxt is not None and nxt.pose.x < 10.5 and nxt.turn_rad <= p.max_turn_rad
    assert way_out(12.0, 4.5, 0.0) is None  # facing the dead end: nothing 5 m on ahead
    assert way_out(16.0, 4.5, 0.0) is None
    assert way_out(16.0, 4.5, math.pi, min_goal_distance_m=16.0) is None  # the room too near
    # the corridor is 0.8 m from its walls: with 0.7 m of turn room it could turn anywhere
    assert way_out(16.0, 4.5, 0.0, turn_room_m=0.7) is not None


def test_picker_keeps_plans_out_of_narrow_doors():
    data = np.full((160, 400), 100, dtype=np.int8)
    _box(data, 0.5, 9.5, 0.5, 7.5, 0)  # two rooms, joined by a 0.9 m door at x = 9.5 .. 10.5
    _box(data, 10.5, 19.5, 0.5, 7.5, 0)
    _box(data, 9.5, 10.5, 3.5, 4.4, 0)
    rooms = MapRoom(OccupancyMap(data, RES, 0.0, 0.0))
    assert rooms.reachable((4.0, 4.0), (15.0, 4.0))  # the door is wider than the base
    kw = {"max_path_length_m": 18.0}
    wide = pick_goals(rooms, (4.0, 4.0, 0.0), 6, 4, GoalPickParams(**kw))  # clear by 0.6 m
    assert all(g.pose.x < 9.5 and g.path_clearance_m >= 0.6 for g in wide)
    # the plans' clearance is the distance field along them: 0.45 m in the door
    anyway = pick_goals(rooms, (4.0, 4.0, 0.0), 6, 4, GoalPickParams(min_path_clearance_m=0, **kw))
    through = [g for g in anyway if g.pose.x > 10.5]
    assert through and min(g.path_clearance_m for g in through) == pytest.approx(0.45, abs=0.03)


def test_picker_reasons(room):
    with pytest.raises(ValueError, match="not in the planner's free space"):
        pick_goals(room, (20.5, 4.0, 0.0), 3, 0)
    with pytest.raises(ValueError, match="at least one goal"):
        pick_goals(room, (4.0, 4.0, 0.0), 0, 0)
    # the main room is 19.5 m long: no goal 40 m away
    with pytest.raises(ValueError, match="goal 1 of 2: no cell with room 40"):
        _goals(
            room, 0, n=2, min_goal_distance_m=40.0, max_path_length_m=60.0, max_tries_per_goal=50
        )
