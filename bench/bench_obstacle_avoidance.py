"""Benchmark of the obstacle avoidance (issue 5, `make bench`).

Global plan on a 20 m x 20 m map at 5 cm (400 x 400 cells, random boxes, inflated costmap):
time and path cost of our planner (cached CSR structure + scipy Dijkstra) as ratios to the
exact reference measured in the same run (the graph built from scratch, COO -> CSR, and
scipy.sparse.csgraph.dijkstra). Goals: <= 100 ms, cost <= 1.02x. Also the full global plan
with the guided-footprint check, and the local planner (TEB) cycle time in a closed loop with
a crossing pedestrian (goal <= 20 ms for 10 Hz). Issue 11: the TEB cycle with 4 predicted
people beside the same cycles without people, in one run (goal <= 20 ms median with people, the
ratio reported). Prints JSON lines (INTERFACES.md).
"""

from __future__ import annotations

import copy
import inspect
import json
import math
import os
import time

import numpy as np
from scipy import ndimage

from adaptive_guide.geometry import Pose2D, rot2
from adaptive_guide.navigation.costmap import Costmap, CostmapParams
from adaptive_guide.navigation.footprint import GuidedFootprint
from adaptive_guide.navigation.global_planner import GlobalPlannerParams, GridPlanner, oracle_cost
from adaptive_guide.navigation.map_io import corridor_two_turns_map, map_from_geometry
from adaptive_guide.navigation.people import PredictedPerson
from adaptive_guide.navigation.planner import NavigationPlanner
from adaptive_guide.navigation.ttc_guard import GuardParams, TtcGuard

BENCH = "obstacle_avoidance"


def follow(r, robot: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The base of the closed loops: it follows the band's targets for ``dt`` [s] (pose and
    the velocity it took), or stands (zero velocity) on a hold (no targets: before, the loops
    kept reporting the last cycle's velocity to the planner while the base stood)."""
    if len(r.targets) <= 1:
        return robot, np.zeros(3)
    new = np.array([np.interp(dt, r.target_times_s, r.targets[:, k]) for k in range(3)])
    return new, (new - robot) / dt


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
        # (the planner's people, contract 1: a plain disc of 0.3 m, no uncertainty, as before)
        nav.people = lambda now, y=y, t=t: (
            [PredictedPerson(0, 5.0, y, 0.0, -0.8, 0.3, t)] if -1.1 < y < 1.1 else []
        )
        t0 = time.perf_counter()
        r = nav.step(t, robot, vel)
        step_t.append(time.perf_counter() - t0)
        if r.status != 1:
            break
        robot, vel = follow(r, robot, dt)
        t += dt
    emit("local_plan_cycle_ms", 1e3 * np.median(teb_t), "ms")
    emit("local_plan_cycle_cpu_ms", 1e3 * np.median(teb_cpu), "ms")
    emit("local_plan_cycle_p95_ms", 1e3 * np.percentile(teb_t, 95), "ms")
    emit("planner_step_ms", 1e3 * np.median(step_t), "ms")
    emit("corridor_reached", float(r.status == 3), "bool")
    emit("corridor_duration_s", t, "s")


#: the 4 people of the hall, each walking a segment (a -> b [m]) back and forth at a speed
#: [m/s], so all 4 are within the TEB's range for most of the run: head-on 1.3 m to the left
#: of the robot's line, crossing at 90 deg, crossing at 45 deg, alongside 1.6 m to the right
HALL_PEOPLE = (
    ((10.0, 1.3), (1.0, 1.3), 0.9),
    ((5.5, -3.5), (5.5, 3.5), 0.8),
    ((9.0, 3.5), (3.0, -2.5), 0.8),
    ((-1.0, -1.6), (12.0, -1.6), 0.45),
)


#: the people's disc and uncertainty as the PeopleTracker's defaults give them (body radius
#: 0.25 m; sigma 0.04 m now, + 0.15 m/s, one sigma, capped at 0.3 m)
HALL_UNCERTAINTY = dict(
    radius_m=0.25, sigma0_m=0.04, sigma_growth_mps=0.15, n_sigma=1.0, sigma_max_m=0.3
)


def hall_people(t_s: float) -> list[PredictedPerson]:
    """The hall's people at ``t_s`` [s] (position, velocity of their walk now), predicted at
    constant velocity with a growing uncertainty (people.py)."""
    out = []
    for i, (a, b, v) in enumerate(HALL_PEOPLE):
        a, b = np.array(a), np.array(b)
        length = float(np.linalg.norm(b - a))
        s = (v * t_s) % (2.0 * length)  # arc along a -> b -> a [m]
        u = (b - a) / length
        xy, vel = (a + s * u, v * u) if s < length else (b - (s - length) * u, -v * u)
        out.append(
            PredictedPerson(i, *map(float, xy), *map(float, vel), stamp_s=t_s, **HALL_UNCERTAINTY)
        )
    return out


def bench_local_people() -> None:
    """Closed loop across a 16 m x 8 m hall with 4 walking people given to the planner as
    predicted people; every TEB cycle is run twice on the same start, velocity and path: the
    planner's own (with the people) and a second TebPlanner (same parameters, its own warm
    start) without people. Only cycles with all 4 people within the TEB's range
    (dynamic_obstacle_range_m) count; the others are reported as a number."""
    nav = NavigationPlanner()
    nav.set_map(
        map_from_geometry(
            [
                (-3, -4, 13, -4, 0.1),
                (13, -4, 13, 4, 0.1),
                (13, 4, -3, 4, 0.1),
                (-3, 4, -3, -4, 0.1),
            ],
            [],
            0.05,
            margin_m=0.0,
        )
    )
    nav.set_goal(0.0, 11.0, 0.0, 0.0)
    bare = copy.deepcopy(nav.teb)  # the same planner, not yet warm: its twin without people
    orig, sig = nav.teb.plan, inspect.signature(nav.teb.plan)
    dyn_arg = next(n for n in ("people", "dynamic") if n in sig.parameters)
    t_with, t_without, cpu_with, cpu_without, skipped = [], [], [], [], [0]

    def timed(*a, **k):
        ba = sig.bind(*a, **k)
        sx, sy = ba.arguments["start"][:2]
        rng_m = nav.teb.p.dynamic_obstacle_range_m  # the TEB takes people within this range
        n_people = sum(
            math.hypot(o.x - sx, o.y - sy) <= rng_m for o in ba.arguments.get(dyn_arg) or []
        )
        t0, c0 = time.perf_counter(), time.process_time()
        b = orig(*a, **k)
        w, cw = time.perf_counter() - t0, time.process_time() - c0
        ba.arguments[dyn_arg] = []
        t0, c0 = time.perf_counter(), time.process_time()
        bare.plan(*ba.args, **ba.kwargs)
        wo, cwo = time.perf_counter() - t0, time.process_time() - c0
        if n_people < len(HALL_PEOPLE):
            skipped[0] += 1
            return b
        t_with.append(w), cpu_with.append(cw), t_without.append(wo), cpu_without.append(cwo)
        return b

    nav.teb.plan = timed
    fp = nav.fp
    guard = TtcGuard(
        GuardParams(), fp.half_length_m, fp.half_width_m, fp.arm_radius_m, fp.person_radius_m
    )
    guard_t, guard_stops = [], 0
    robot, vel, t, dt = np.zeros(3), np.zeros(3), 0.0, 0.1
    for _ in range(600):
        people = hall_people(t)
        h = rot2(-fp.p.handle_distance_m, 0.0, robot[2])
        q = rot2(-fp.p.handle_distance_m - fp.p.person_distance_m, 0.0, robot[2])
        t0 = time.perf_counter()
        d = guard.update(
            t, people, Pose2D(*robot), tuple(vel), (robot[0] + h[0], robot[1] + h[1]),
            tuple(vel[:2]), (robot[0] + q[0], robot[1] + q[1]), tuple(vel[:2]),
        )  # fmt: skip
        guard_t.append(time.perf_counter() - t0)
        guard_stops += d.stop
        nav.people = lambda now, people=people: people
        r = nav.step(t, robot, vel)
        if r.status != 1:
            break
        robot, vel = follow(r, robot, dt)
        t += dt
    ref = "the same TEB cycles without people"
    emit(
        "local_plan_cycle_4_people_ms",
        1e3 * np.median(t_with),
        "ms",
        ref,
        1e3 * np.median(t_without),
    )
    emit("local_plan_cycle_no_people_ms", 1e3 * np.median(t_without), "ms")
    emit(
        "local_plan_cycle_4_people_cpu_ms",
        1e3 * np.median(cpu_with),
        "ms",
        ref,
        1e3 * np.median(cpu_without),
    )
    emit("local_plan_cycle_4_people_p95_ms", 1e3 * np.percentile(t_with, 95), "ms")
    emit("local_plan_cycles_with_4_people", len(t_with), "cycles")
    emit("local_plan_cycles_fewer_people", skipped[0], "cycles")
    # the TTC guard on the same cycles (it only watches here: the planner does not hold on it)
    emit("ttc_guard_update_4_people_ms", 1e3 * np.median(guard_t), "ms")
    emit("ttc_guard_would_stop_cycles", guard_stops, "cycles")
    emit("hall_reached", float(r.status == 3), "bool")
    emit("hall_duration_s", t, "s")


if __name__ == "__main__":
    # wall times depend on what else runs on the machine: say how busy it was
    emit("load_average_1min_start", os.getloadavg()[0], "")
    bench_global()
    bench_local()
    bench_local_people()
    emit("load_average_1min_end", os.getloadavg()[0], "")
