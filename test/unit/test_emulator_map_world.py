"""Worlds from maps (issue 13 item 2), without pybullet: the rectangle merge covers exactly the
occupied cells (never an unknown or free one), boxes sit where the map says (also with a
rotated origin), a scenario's ``map:`` loads or names its reason, the map publisher serves the
same map (a rotated one on an unrotated grid that keeps every wall), and the bringup hands
the scenario's map to map_publisher."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from adaptive_guide.bringup.config import BringupParams
from adaptive_guide.bringup.planning import plan_nodes
from adaptive_guide.emulator.map_world import (
    OCCUPIED_THRESHOLD,
    cell_to_map,
    gap_to_occupied,
    map_boxes,
    map_to_cell,
    merge_rectangles,
    occupied_mask,
    rectangles_mask,
)
from adaptive_guide.emulator.scenario import load_scenario
from adaptive_guide.navigation.map_io import (
    MapError,
    OccupancyMap,
    axis_aligned,
    load_map,
    map_from_scenario,
    save_map,
)
from adaptive_guide.navigation.map_publisher_core import resolve_map_file, served_map
from adaptive_guide.params import ParamError
from adaptive_guide.robot_description import PACKAGE_ROOT

WILLOW = PACKAGE_ROOT.parent / "shared" / "data" / "maps" / "willow-full-0.05.yaml"
needs_willow = pytest.mark.skipif(not WILLOW.exists(), reason="the shared Willow map is not there")


# ==================================================================== the merge
@pytest.mark.parametrize("seed", range(6))
def test_merge_covers_exactly_the_mask_disjointly(seed):
    rng = np.random.default_rng(seed)
    h, w = rng.integers(1, 40, size=2)
    # blobs and speckle, like a SLAM map: rows of runs of every length
    mask = rng.random((h, w)) < [0.05, 0.3, 0.7, 0.95][seed % 4]
    rects = merge_rectangles(mask)
    np.testing.assert_array_equal(rectangles_mask(rects, mask.shape), mask.astype(np.int32))
    assert np.all(rects[:, 0] < rects[:, 2]) and np.all(rects[:, 1] < rects[:, 3])
    assert rects[:, [0, 2]].min() >= 0 and rects[:, 2].max() <= h and rects[:, 3].max() <= w
    assert len(rects) <= mask.sum()


def test_merge_makes_one_box_of_a_block_and_none_of_nothing():
    mask = np.zeros((10, 12), dtype=bool)
    assert merge_rectangles(mask).shape == (0, 4)
    mask[2:7, 3:11] = True  # one block: one rectangle
    np.testing.assert_array_equal(merge_rectangles(mask), [[2, 3, 7, 11]])
    mask[7, 3:5] = True  # an L: the block and the foot
    assert sorted(merge_rectangles(mask).tolist()) == [[2, 3, 7, 11], [7, 3, 8, 5]]
    with pytest.raises(ValueError, match="2-D"):
        merge_rectangles(np.zeros(5, dtype=bool))


def test_unknown_and_free_cells_are_never_walls():
    data = np.array([[-1, 0, 64, 65, 100, -1]], dtype=np.int8)
    m = OccupancyMap(data, 0.1, 0.0, 0.0)
    np.testing.assert_array_equal(occupied_mask(m), [[0, 0, 0, 1, 1, 0]])
    assert OCCUPIED_THRESHOLD == 65
    boxes = map_boxes(m, height_m=1.5)
    assert len(boxes) == 1  # cells 3 and 4 merged; the unknown ones are not there
    x, y, yaw, sx, sy, h = boxes[0]
    assert (x, y, yaw, sx, sy, h) == pytest.approx((0.4, 0.05, 0.0, 0.2, 0.1, 1.5))


def test_boxes_sit_on_their_cells_unrotated():
    data = np.zeros((20, 30), dtype=np.int8)
    data[5, 7] = 100
    m = OccupancyMap(data, 0.05, -1.0, 2.0)
    (x, y, yaw, sx, sy, _), = map_boxes(m)  # fmt: skip
    assert (x, y) == pytest.approx((-1.0 + 7.5 * 0.05, 2.0 + 5.5 * 0.05))
    assert (yaw, sx, sy) == pytest.approx((0.0, 0.05, 0.05))
    assert map_to_cell(m, x, y) == (5, 7)
    assert map_to_cell(m, -1.01, 2.1) is None and map_to_cell(m, 0.0, 3.0) is None


@pytest.mark.parametrize("yaw", [math.pi / 2, 0.3, -2.5])
def test_rotated_origin_places_every_box_on_its_cells(yaw):
    rng = np.random.default_rng(1)
    data = np.where(rng.random((25, 35)) < 0.2, 100, 0).astype(np.int8)
    data[rng.random(data.shape) < 0.1] = -1
    m = OccupancyMap(data, 0.05, 3.0, -2.0, origin_yaw_rad=yaw)
    # a cell's centre maps back to the cell
    for r, c in ((0, 0), (24, 34), (10, 3)):
        assert map_to_cell(m, *cell_to_map(m, r + 0.5, c + 0.5)) == (r, c)
    # the lower-left corner is the origin; the grid's x axis points along yaw
    assert cell_to_map(m, 0, 0) == pytest.approx((3.0, -2.0))
    assert cell_to_map(m, 0, 10) == pytest.approx(
        (3.0 + 0.5 * math.cos(yaw), -2.0 + 0.5 * math.sin(yaw))
    )
    boxes = map_boxes(m)
    hit = np.zeros(data.shape, dtype=int)
    c, s = math.cos(yaw), math.sin(yaw)
    for x, y, byaw, sx, sy, _ in boxes:
        assert byaw == yaw
        # sample the box's interior in its own frame: every point is on an occupied cell
        for fx in np.linspace(-0.45, 0.45, 4):
            for fy in np.linspace(-0.45, 0.45, 4):
                lx, ly = fx * sx, fy * sy
                cell = map_to_cell(m, x + c * lx - s * ly, y + s * lx + c * ly)
                assert cell is not None and data[cell] == 100
                hit[cell] += 1
    assert np.array_equal(hit > 0, data == 100)  # and every occupied cell is covered


def test_gap_to_occupied_measures_to_the_cell_surface():
    data = np.zeros((10, 10), dtype=np.int8)
    data[5, 5] = 100  # covers [0.5, 0.6] x [0.5, 0.6] m
    for yaw in (0.0, 0.9):
        m = OccupancyMap(data, 0.1, 0.0, 0.0, origin_yaw_rad=yaw)
        assert gap_to_occupied(m, *cell_to_map(m, 5.5, 5.5)) == 0.0
        assert gap_to_occupied(m, *cell_to_map(m, 5.5, 4.3)) == pytest.approx(0.07)
        assert gap_to_occupied(m, *cell_to_map(m, 4.5, 4.5)) == pytest.approx(0.05 * math.sqrt(2))
        assert gap_to_occupied(m, *cell_to_map(m, 2.5, 2.5)) == math.inf  # not within 3 x 3
        assert gap_to_occupied(m, -1.0, -1.0) == math.inf


# ==================================================================== rotated maps served
def test_axis_aligned_keeps_every_wall_where_it_is():
    rng = np.random.default_rng(2)
    data = np.where(rng.random((30, 40)) < 0.1, 100, 0).astype(np.int8)
    data[:5, :5] = -1
    m = OccupancyMap(data, 0.05, 1.0, 1.0, origin_yaw_rad=0.7)
    assert axis_aligned(OccupancyMap(data, 0.05, 1.0, 1.0)).data is data  # unrotated: as is
    flat = axis_aligned(m)
    assert flat.origin_yaw_rad == 0.0 and flat.resolution_m == 0.05
    # every occupied source cell's centre lies on an occupied output cell
    for r, c in zip(*np.nonzero(data == 100), strict=True):
        cell = map_to_cell(flat, *cell_to_map(m, r + 0.5, c + 0.5))
        assert cell is not None and flat.data[cell] == 100
    # and an output cell is free only where the source is free there
    for r, c in zip(*np.nonzero(flat.data == 0), strict=True):
        src = map_to_cell(m, *cell_to_map(flat, r + 0.5, c + 0.5))
        assert src is None or data[src] != 100
    # outside the rotated grid's footprint nothing is known
    assert flat.data[0, -1] == -1 and (flat.data == -1).sum() > 25


def test_map_publisher_serves_the_file_and_a_rotated_one_unrotated(tmp_path):
    data = np.zeros((10, 20), dtype=np.int8)
    data[4, 2:18] = 100
    path = save_map(
        OccupancyMap(data, 0.1, 0.5, -0.5, origin_yaw_rad=math.pi / 2), tmp_path / "r.yaml"
    )
    with pytest.raises(MapError, match="rotated origin"):
        load_map(path)  # the planner's own reader still refuses it
    m, note = served_map(str(path))
    assert "served on an unrotated" in note and m.origin_yaw_rad == 0.0
    # the wall row 4 runs along the grid's x = map +y, at grid y = 0.45 m = map x = 0.5 - 0.45
    for y in (0.0, 1.0):
        cell = map_to_cell(m, 0.05, -0.5 + 0.25 + y)
        assert cell is not None and m.data[cell] == 100
    flat, note = served_map("corridor_two_turns")
    assert (
        note == ""
        and flat.data.shape == load_map(resolve_map_file("corridor_two_turns")).data.shape
    )
    assert (
        resolve_map_file("corridor_two_turns")
        == PACKAGE_ROOT / "config/maps/corridor_two_turns.yaml"
    )
    assert resolve_map_file("config/maps/open_lab.yaml").exists()
    with pytest.raises(MapError, match="cannot read map YAML"):
        served_map(str(tmp_path / "none.yaml"))


# ==================================================================== scenarios with a map
def _scenario(
    tmp_path: Path, map_line: str, start="{x_m: 0.5, y_m: 0.5}", goal="{x_m: 1.0, y_m: 0.5}"
) -> Path:
    f = tmp_path / "s.yaml"
    f.write_text(f"name: s\n{map_line}\nstart: {start}\ngoal: {goal}\n")
    return f


def test_a_scenario_names_a_map_and_its_reasons(tmp_path):
    data = np.zeros((20, 30), dtype=np.int8)
    data[:, 25] = 100
    mp = save_map(OccupancyMap(data, 0.05, 0.0, 0.0), tmp_path / "m.yaml")
    s = load_scenario(_scenario(tmp_path, f"map: {mp}"))
    assert s.map_path == mp and s.grid is not None
    np.testing.assert_array_equal(s.grid.data, data)
    assert map_from_scenario(s).data is s.grid.data  # the planner's map in-process: the same
    # relative paths are from the repository root
    rel = load_scenario(_scenario(tmp_path, "map: config/maps/open_lab.yaml", "{x_m: 0, y_m: 0}"))
    assert rel.map_path == PACKAGE_ROOT / "config" / "maps" / "open_lab.yaml"
    for line, start, words in (
        (f"map: {tmp_path / 'nope.yaml'}", "{x_m: 0.5, y_m: 0.5}", r"^map: .*nope\.yaml: cannot"),
        (f"map: {mp}", "{x_m: 1.27, y_m: 0.5}", r"^start: \(1\.27, 0\.5\) is on an occupied"),
        (f"map: {mp}", "{x_m: -0.1, y_m: 0.5}", r"^start: .* is off the map"),
        (f"map: {mp}\nmap_wall_height_m: 0", "{x_m: 0.5, y_m: 0.5}", r"map_wall_height_m"),
    ):
        with pytest.raises(ParamError, match=words) as e:
            load_scenario(_scenario(tmp_path, line, start))
        assert "s.yaml" in str(e.value)


def test_a_rotated_map_scenario_loads(tmp_path):
    data = np.zeros((20, 30), dtype=np.int8)
    mp = save_map(
        OccupancyMap(data, 0.05, 0.0, 0.0, origin_yaw_rad=math.pi / 2), tmp_path / "m.yaml"
    )
    # grid x along map +y (1.5 m), grid y along map -x (1 m): x in [-1, 0], y in [0, 1.5]
    goal = "{x_m: -0.5, y_m: 1.4}"
    s = load_scenario(_scenario(tmp_path, f"map: {mp}", "{x_m: -0.5, y_m: 0.5}", goal))
    assert s.grid.origin_yaw_rad == pytest.approx(math.pi / 2)
    with pytest.raises(ParamError, match=r"^start: .* off the map"):  # map +x is off this grid
        load_scenario(_scenario(tmp_path, f"map: {mp}", "{x_m: 0.5, y_m: 0.5}", goal))


@needs_willow
def test_willow_walk_loads_merges_and_is_served(tmp_path):
    s = load_scenario("willow_walk")
    assert s.map_path == WILLOW.resolve() and s.grid.data.shape == (945, 1165)
    mask = occupied_mask(s.grid)
    rects = merge_rectangles(mask)
    np.testing.assert_array_equal(rectangles_mask(rects, mask.shape), mask.astype(np.int32))
    # 13459 occupied cells in 6308 boxes (a SLAM map's walls are ragged: about 2 cells a box)
    assert (int(mask.sum()), len(rects)) == (13459, 6308)
    assert len(map_boxes(s.grid)) == len(rects)
    # start and goal free, with 0.75 m of free corridor on either side
    for pose in (s.start, s.goal):
        r, c = map_to_cell(s.grid, pose.x_m, pose.y_m)
        assert np.all(s.grid.data[r - 15 : r + 16, c - 10 : c + 11] == 0)
    # the bringup serves this very file
    specs, _ = plan_nodes(BringupParams(), tmp_path / "scn.yaml", s, tmp_path)
    mp = {n.name: n.params for n in specs}["map_publisher"]
    assert Path(mp["map_file"]) == WILLOW.resolve()
    served, note = served_map(mp["map_file"])
    assert note == "" and np.array_equal(served.data, s.grid.data)


@needs_willow
def test_clearance_sees_the_map_walls_and_finds_the_nearest_exactly():
    from adaptive_guide import robot_description as rd
    from adaptive_guide.evaluation.clearance import MAP_MEASURED_WITHIN_M, ClearanceModel
    from adaptive_guide.evaluation.polygons import (
        point_polygon_signed,
        polygon_distance,
        rectangle,
        segment_polygon_distance,
    )
    from adaptive_guide.geometry import Pose2D
    from adaptive_guide.robot_description import ARM_BASE_IN_BASE

    s = load_scenario("willow_walk")
    model = ClearanceModel(s)
    assert len(model.map_polygons) == 6308 and model.map_polygons[0][0] == "map_0"
    # the corridor's middle; against its south wall (the base overlaps it); a doorway corner
    for base, ee, person in (
        ((20.0, 17.5, 0.0), (19.2, 17.5), (18.6, 17.5)),
        ((25.0, 16.75, 0.3), (24.3, 16.5), (23.7, 16.4)),
        ((30.3, 18.1, -0.8), (29.8, 18.7), (29.4, 19.1)),
    ):
        c = model.evaluate(base, ee, person)
        # brute force over every map box with its centre within 6 m of the base
        near = [
            (n, q) for n, q in model.map_polygons if np.hypot(*(q.mean(axis=0) - base[:2])) < 6.0
        ]
        pose = Pose2D(*base)
        foot = rectangle(*base, rd.BASE_LENGTH_M, rd.BASE_WIDTH_M)
        a = np.array(pose.transform_point(ARM_BASE_IN_BASE.x, ARM_BASE_IN_BASE.y))
        exact = {
            "base": {n: polygon_distance(foot, q) for n, q in near},
            "arm": {n: segment_polygon_distance(a, np.array(ee), q) - 0.05 for n, q in near},
            "person": {n: point_polygon_signed(np.array(person), q) - 0.22 for n, q in near},
        }
        got = {"base": c.base_m, "arm": c.arm_m, "person": c.person_m}
        for part, d in exact.items():
            assert got[part] == pytest.approx(min(d.values()), abs=1e-12)
            for name, v in d.items():  # every pair within the margin is in the contact pairs
                if v <= MAP_MEASURED_WITHIN_M:
                    assert c.pairs[part, name] == pytest.approx(v, abs=1e-12)
    assert c.min_m < 0.5  # the last pose is near a wall: a finite, measured clearance


@needs_willow
def test_social_pedestrians_on_a_map_use_only_the_near_walls_and_walk_the_same(monkeypatch):
    from adaptive_guide.emulator import social_force as sf

    boxes = map_boxes(load_scenario("willow_walk").grid)
    assert len(boxes) > sf.MANY_RECTS

    def walk() -> tuple[np.ndarray, int]:
        # two social pedestrians along the corridor, one brushing its south wall
        peds = [
            sf.SocialPedestrian([(30.0, 17.5), (21.0, 17.5)], 1.2),
            sf.SocialPedestrian([(22.0, 16.9), (31.0, 16.9)], 1.0),
        ]
        crowd = sf.SocialCrowd(peds, boxes)
        used = len(crowd.rects)
        for k in range(300):  # 3 s at the 10 ms step
            crowd.step(0.01 * k, 0.01)
            if crowd._near is not None:
                used = min(used, len(crowd._near[2]))
        return np.array([p.pos for p in peds]), used

    culled, used = walk()
    monkeypatch.setattr(sf, "MANY_RECTS", 10**9)  # every rectangle, every step
    full, used_full = walk()
    assert used_full == len(boxes) and used < len(boxes) // 5  # a few hundred of 6308
    np.testing.assert_allclose(culled, full, atol=1e-6)
    assert np.hypot(*(full[0] - (30.0, 17.5))) > 2.5  # they did walk
