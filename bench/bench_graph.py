"""Benchmark of the whole ROS graph through scripts/bringup (issue 6).

A long guided patrol (the person walks with the robot around a 6 m x 6 m square in an open
room, goal after goal, pre-empting each goal 1.5 m before it: the 90 deg corners are the sharp
turns after which the tracker could report lost and the base stall, issue 12; wave 1 had
bent the patrol into a 16-gon to avoid them) with real_time_factor 0, so the emulator runs as
fast as the graph allows.
Prints JSON lines (bench/run.py, INTERFACES.md):

- real_time_factor: simulated seconds per wall second of the whole graph (goal >= 1.0);
- cpu_<process>: CPU of each process (group) in % of one core, over the run's wall time;
- cpu_s_per_sim_s_<process>: CPU seconds per simulated second (independent of the pace);
- rss_start_<process>, rss_warm_<process>, rss_end_<process>: resident memory [MB] when the
  goal is sent, after WARMUP_S = 60 s of sim (imports, costmap allocation, first plans done) and
  at the end; rss_growth_<process> = end - warm, rss_growth_second_half_<process> = end - the
  sample halfway between warm and end (flat: histories, costmaps and logs are bounded);
- goals_reached, collisions, stalls (report.json: the base still > 30 s sim, no fault active),
  patrol_aborted (1 when a stall ended the patrol), sim_duration.

BENCH_GRAPH_KEEP=DIR keeps the run folder (report.json, resources.json, logs) in DIR/run.
BENCH_GRAPH_HUMAN_POSE=ground_truth takes Σ_H from the emulator instead of the legs tracker.
The issue asks for 30 simulated minutes; by default this runs BENCH_GRAPH_SIM_S = 600 s (10
simulated minutes, about 6-10 wall minutes on 2 shared cores) so that `make bench` stays
reasonable; `BENCH_GRAPH_SIM_S=1800 make bench ARGS=graph` runs the full 30 minutes.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BENCH = "graph"
WARMUP_S = 60.0  # sim seconds after the goal before the "warm" memory sample

ROOM = """\
name: bench_patrol_room
description: open 14 m x 14 m room; the patrol loops a 6 m square, 90 deg corners (bench_graph)
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 6.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -4.0, y0_m: -4.0, x1_m: 10.0, y1_m: -4.0}
  - {x0_m: 10.0, y0_m: -4.0, x1_m: 10.0, y1_m: 10.0}
  - {x0_m: 10.0, y0_m: 10.0, x1_m: -4.0, y1_m: 10.0}
  - {x0_m: -4.0, y0_m: 10.0, x1_m: -4.0, y1_m: -4.0}
boxes: []
pedestrians: []
reference_path_m: [[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0]]
"""


def emit(metric: str, value: float, unit: str) -> None:
    print(json.dumps({"bench": BENCH, "metric": metric, "value": value, "unit": unit}), flush=True)


def main() -> int:
    sim_s = float(os.environ.get("BENCH_GRAPH_SIM_S", "600"))
    human = os.environ.get("BENCH_GRAPH_HUMAN_POSE") or "legs_tracker"
    keep = os.environ.get("BENCH_GRAPH_KEEP")  # a folder to keep the run in (else a temp dir)
    with tempfile.TemporaryDirectory(prefix="bench_graph_") as tmp:
        if keep:
            tmp = keep
            Path(tmp).mkdir(parents=True, exist_ok=True)
        scenario = Path(tmp) / "bench_patrol_room.yaml"
        scenario.write_text(ROOM)
        out = Path(tmp) / "run"
        cmd = [
            sys.executable,
            str(ROOT / "scripts" / "bringup"),
            "--scenario", str(scenario),
            "--planner", "obstacle_avoidance",
            "--human-pose", human,
            "--rtf", "0",
            "--patrol",
            "--timeout", str(sim_s),
            "--wall-timeout", str(max(600.0, 4.0 * sim_s)),
            "--no-bag",
            "--no-plots",
            "--out-dir", str(out),
            "--quiet",
        ]  # fmt: skip
        env = {k: v for k, v in os.environ.items() if not k.startswith("ROS_")}
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
        report_path = out / "report.json"
        if not report_path.exists():
            sys.stderr.write(proc.stdout + proc.stderr)
            return 1
        rep = json.loads(report_path.read_text())
        if rep["outcome"] == "failed":
            sys.stderr.write(f"# bench_graph: the bringup failed: {rep['reason']}\n")
            return 1
        res = rep["resources"]
        print(
            f"# {rep['outcome']} ({rep['reason']}), human pose from {human}, "
            f"{rep.get('goals_reached')} goals, "
            f"load average {os.getloadavg()[0]:.1f} at the end",
            file=sys.stderr,
        )
        emit("real_time_factor", res.get("real_time_factor", 0.0), "sim s / wall s")
        emit("sim_duration", res.get("sim_s", 0.0), "s")
        emit("wall_duration", res.get("wall_s", 0.0), "s")
        emit("goals_reached", rep.get("goals_reached") or 0, "goals")
        emit("collisions", rep.get("collisions", 0), "contacts")
        emit("stalls", (rep.get("stalls") or {}).get("count", 0), "stalls")
        emit("patrol_aborted", int(rep["outcome"] == "aborted"), "runs")
        samples = json.loads((out / "resources.json").read_text())
        # warm-up: imports, costmap allocation, first plans; the growth is measured after it
        t_warm = samples[0]["sim_s"] + min(WARMUP_S, 0.25 * res.get("sim_s", 0.0))
        warm = next((x for x in samples if x["sim_s"] >= t_warm), samples[-1])
        t_mid = 0.5 * (warm["sim_s"] + samples[-1]["sim_s"])
        mid = next((x for x in samples if x["sim_s"] >= t_mid), samples[-1])
        sim = max(res.get("sim_s", 0.0), 1e-9)
        wall = max(res.get("wall_s", 0.0), 1e-9)
        total = 0.0
        for name, p in sorted(res.get("procs", {}).items()):
            total += p["cpu_pct"]
            emit(f"cpu_{name}", p["cpu_pct"], "% of one core")
            emit(f"cpu_s_per_sim_s_{name}", p["cpu_pct"] / 100.0 * wall / sim, "cpu s / sim s")
            emit(f"rss_start_{name}", p["rss_start_mb"], "MB")
            rss_warm = warm["procs"].get(name, {}).get("rss_mb", p["rss_start_mb"])
            emit(f"rss_warm_{name}", rss_warm, "MB")
            emit(f"rss_end_{name}", p["rss_end_mb"], "MB")
            emit(f"rss_growth_{name}", p["rss_end_mb"] - rss_warm, "MB")
            rss_mid = mid["procs"].get(name, {}).get("rss_mb", rss_warm)
            emit(f"rss_growth_second_half_{name}", p["rss_end_mb"] - rss_mid, "MB")
        emit("cpu_total", total, "% of one core")
        return 0 if rep["outcome"] in ("completed", "reached") else 1


if __name__ == "__main__":
    sys.exit(main())
