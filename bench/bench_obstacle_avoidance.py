"""Benchmark of the obstacle avoidance (issue 5, `make bench`).

Global plan on a 20 m x 20 m map at 5 cm (400 x 400 cells, random boxes, inflated costmap):
time and path cost of our planner (cached CSR structure + scipy Dijkstra) as ratios to the
exact reference measured in the same run (the graph built from scratch, COO -> CSR, and
scipy.sparse.csgraph.dijkstra). Goals: <= 100 ms, cost <= 1.02x. Also the full global plan
with the guided-footprint check, and the local planner (TEB) cycle time in a closed loop with
a crossing pedestrian (goal <= 20 ms for 10 Hz). Prints JSON lines (INTERFACES.md).
"""

from __future__ import annotations

import json
import math
import os
import time

import numpy as np
from scipy import ndimage

from adaptive_guide.navigation.costmap import Costmap, CostmapParams
from adaptive_guide.navigation.footprint import GuidedFootprint
from adaptive_guide.navigation.global_planner import GlobalPlannerParams, GridPlanner, oracle_cost
from adaptive_guide.navigation.map_io import corridor_two_turns_map, map_from_geometry
from adaptive_guide.navigation.planner import NavigationPlanner
from adaptive_guide.navigation.teb import DynamicObstacle

BENCH = "obstacle_avoidance"


def emit(metric, value, unit, reference=None, ref_value=None):
    line = {"bench": BENCH, "metric": metric, "value": round(float(value), 4), "unit": unit}
    if reference is not None and ref_value:
        line["reference"] = reference
        line["ratio"] = round(float(value) / float(ref_value), 4)
    print(json.dumps(line), flush=True)


def big_map(seed: int = 0):
    rng = np.random.default_rng(seed)
    walls = [(0, 0, 20, 0, 0.1), (20, 0, 20, 20, 0.1), (20, 20, 0, 20, 0.1), (0, 20, 0, 0, 0.1)]
    boxes = [
        (
            rng.uniform(2, 18),
            rng.uniform(2, 18),
            rng.uniform(0.3, 2.0),
            rng.uniform(0.3, 2.0),
            rng.uniform(0, math.pi),
        )
        for _ in range(40)
    ]
    m = map_from_geometry(walls, boxes, 0.05, margin_m=0.0)
    return m


def bench_global() -> None:
    fp = GuidedFootprint()
    m = big_map()
    cm = Costmap.from_map(CostmapParams(), fp.inscribed_radius_m, m)
    cost = cm.cost
    res = cm.resolution_m
    p = GlobalPlannerParams()
    planner = GridPlanner(p)
    rng = np.random.default_rng(1)
    # long plans across the map between cells connected to each other (one component)
    comp = ndimage.label(cost < 253)[0]
    main = np.argmax(np.bincount(comp.ravel())[1:]) + 1
    free = np.argwhere(comp == main)
    pairs = []
    while len(pairs) < 8:
        a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
        if np.hypot(*(a - b)) * res > 15.0:
            pairs.append(((int(a[1]), int(a[0])), (int(b[1]), int(b[0]))))
    t0 = time.perf_counter()
    planner.plan(cost, pairs[0][0], pairs[0][1], res)  # builds the cached graph structure
    cold_ms = 1e3 * (time.perf_counter() - t0)
    ours_t, ref_t, ours_c, ref_c, ours_cpu, ref_cpu = [], [], [], [], [], []
    for s, g in pairs:
        t0, c0 = time.perf_counter(), time.process_time()
        path = planner.plan(cost, s, g, res)
        ours_t.append(time.perf_counter() - t0)
        ours_cpu.append(time.process_time() - c0)
        t0, c0 = time.perf_counter(), time.process_time()
        ref = oracle_cost(cost, s, g, res, p)
        ref_t.append(time.perf_counter() - t0)
        ref_cpu.append(time.process_time() - c0)
        ours_c.append(path.cost)
        ref_c.append(ref)
    ref_name = "scipy.sparse.csgraph.dijkstra, graph built from scratch"
    emit("global_plan_time_ms", 1e3 * np.median(ours_t), "ms", ref_name, 1e3 * np.median(ref_t))
    # CPU time of this process: less sensitive to other load on the machine
    emit("global_plan_cpu_ms", 1e3 * np.median(ours_cpu), "ms", ref_name, 1e3 * np.median(ref_cpu))
    emit("global_plan_time_max_ms", 1e3 * np.max(ours_t), "ms", ref_name, 1e3 * np.max(ref_t))
    emit("global_plan_first_call_ms", cold_ms, "ms")
    ratio = np.array(ours_c) / np.array(ref_c)
    emit(
        "global_plan_cost",
        float(np.mean(ours_c)),
        "weighted m",
        "exact Dijkstra cost",
        float(np.mean(ref_c)),
    )
    emit("global_plan_cost_ratio_max", float(ratio.max()), "ratio")
    # the whole global plan: Dijkstra + resampling + guided footprint check (+ repairs)
    nav = NavigationPlanner()
    nav.set_map(m)
    tt = []
    for s, g in pairs[:4]:
        sxy, gxy = cm.cell_to_world(np.array([s, g]))
        nav.set_goal(0.0, gxy[0], gxy[1], 0.0)
        t0 = time.perf_counter()
        nav._plan_global(np.array([sxy[0], sxy[1], 0.0]))
        tt.append(time.perf_counter() - t0)
    emit("global_plan_with_footprint_check_ms", 1e3 * np.median(tt), "ms")


def bench_local() -> None:
    """Closed loop on the corridor with two turns and a pedestrian crossing leg 1."""
    nav = NavigationPlanner()
    nav.set_map(corridor_two_turns_map())
    nav.set_goal(0.0, 14.0, 6.0, 0.0)
    robot, vel, t, dt = np.zeros(3), np.zeros(3), 0.0, 0.1
    teb_t, teb_cpu, step_t = [], [], []
    orig = nav.teb.plan

    def timed(*a, **k):
        t0, c0 = time.perf_counter(), time.process_time()
        b = orig(*a, **k)
        teb_t.append(time.perf_counter() - t0)
        teb_cpu.append(time.process_time() - c0)
        return b

    nav.teb.plan = timed
    # the pedestrian: crosses leg 1 at x = 5 (southwards, 0.8 m/s), given to the planner as a
    # tracked moving obstacle (the tracker is benchmarked with the scans in the sim test)
    for _ in range(700):
        y = 1.1 - 0.8 * max(t - 4.0, 0.0)
        nav.tracker.moving_obstacles = lambda now, y=y: (
            [DynamicObstacle(5.0, y, 0.0, -0.8, 0.3)] if -1.1 < y < 1.1 else []
        )
        t0 = time.perf_counter()
        r = nav.step(t, robot, vel)
        step_t.append(time.perf_counter() - t0)
        if r.status != 1:
            break
        if len(r.targets) > 1:
            new = np.array([np.interp(dt, r.target_times_s, r.targets[:, k]) for k in range(3)])
            vel, robot = (new - robot) / dt, new
        t += dt
    emit("local_plan_cycle_ms", 1e3 * np.median(teb_t), "ms")
    emit("local_plan_cycle_cpu_ms", 1e3 * np.median(teb_cpu), "ms")
    emit("local_plan_cycle_p95_ms", 1e3 * np.percentile(teb_t, 95), "ms")
    emit("planner_step_ms", 1e3 * np.median(step_t), "ms")
    emit("corridor_reached", float(r.status == 3), "bool")
    emit("corridor_duration_s", t, "s")


if __name__ == "__main__":
    # wall times depend on what else runs on the machine: say how busy it was
    emit("load_average_1min_start", os.getloadavg()[0], "")
    bench_global()
    bench_local()
    emit("load_average_1min_end", os.getloadavg()[0], "")
