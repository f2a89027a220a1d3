"""Legs tracker on the real bag (../shared/data/legs/, Leigh et al. ICRA 2015): CLEAR-MOT
figures of the REAL node, replayed in lock-step (publish one scan, wait for its answer), beside
the same figures of the in-process core.

Starts its own roscore on a free port (never 11311) and nodes/legs_tracker with
config/legs_tracker_bag.yaml; stops both by PID. Prints JSON lines (INTERFACES.md).
Scored on the annotated scans (each annotation paired with the latest scan before it in bag
time). The annotations end at scan 1842 (~184 s) although people are still in view; the share
of the later scans with a published pose is printed for information only (not scored).
Latency: the node's figure is the round trip publish -> /legs received (ROS transport
included); the core's is wall time and thread CPU time of process_scan (the CPU figure does
not grow when other processes load the machine).
k-fold (issue 12, adaptive_guide.legs.kfold, as scripts/legs_kfold): 5 contiguous time slices,
settings chosen on the other folds from the grid kfold.BAG_GRID, figures on the held-back fold:
``kfold_motp_m`` etc. per fold (``fold``, ``chosen``) and their mean (``kfold_mean_*``).
Skip it with BENCH_LEGS_KFOLD=0 (it adds ~2 min on 2 cores).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from adaptive_guide.bringup.supervisor import (  # noqa: E402
    free_port,
    ros_env,
    stop_process_group,
    wait_for_master,
)
from adaptive_guide.geometry import Pose2D  # noqa: E402
from adaptive_guide.legs import LegsTracker, LegsTrackerParams  # noqa: E402
from adaptive_guide.legs.kfold import BAG_GRID, judge  # noqa: E402
from adaptive_guide.legs.metrics import MATCH_THRESHOLD_M, clear_mot  # noqa: E402
from adaptive_guide.params import load_yaml  # noqa: E402
from adaptive_guide.ros.legs_io import (  # noqa: E402
    BAG_PATH,
    read_annotated_bag,
    scan_to_arrays,
)

BENCH = "legs_tracker"
CONFIG = ROOT / "config" / "legs_tracker_bag.yaml"
PUBLISHED_MOTP_M = 0.09  # Leigh et al. 2015 on the whole sequence


def emit(metric: str, value: float, unit: str, **extra) -> None:
    print(json.dumps({"bench": BENCH, "metric": metric, "value": value, "unit": unit, **extra}))


def run_core(scans, params) -> tuple[list, np.ndarray, np.ndarray]:
    tracker = LegsTracker(params, info=lambda m: None)
    est, lat, cpu = [], [], []
    for msg in scans:
        s = scan_to_arrays(msg)
        t0, c0 = time.perf_counter(), time.thread_time()
        out = tracker.process_scan(
            s.stamp_s,
            s.ranges,
            s.angle_min_rad,
            s.angle_increment_rad,
            s.range_min_m,
            s.range_max_m,
            Pose2D(),
        )
        lat.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
        est.append(out.person_xy)
    return est, np.asarray(lat), np.asarray(cpu)


def run_node(scans) -> tuple[list, np.ndarray, int]:
    port = free_port()
    logdir = Path(tempfile.mkdtemp(prefix="bench_legs_"))
    env = ros_env(port, logdir)
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME")})
    procs = []
    try:
        core = subprocess.Popen(
            ["roscore", "-p", str(port)],
            env=env,
            stdout=open(logdir / "roscore.log", "w"),
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        procs.append(core)
        wait_for_master(env["ROS_MASTER_URI"], 30.0)
        node = subprocess.Popen(
            [sys.executable, str(ROOT / "nodes" / "legs_tracker"), f"_config_file:={CONFIG}"],
            env=env,
            stdout=open(logdir / "legs_tracker.log", "w"),
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        procs.append(node)
        import rospy

        from adaptive_guide.ros.legs_io import LockstepReplayer, arrays_to_scan

        rospy.init_node("bench_legs_tracker", anonymous=True, disable_signals=True)
        rep = LockstepReplayer()
        if not rep.wait_connected():
            raise RuntimeError(f"legs_tracker did not connect (log: {logdir})")
        est, lat, timeouts = [], [], 0
        for k, msg in enumerate(scans):
            xy, dt = rep.step(arrays_to_scan(scan_to_arrays(msg), seq=k))
            est.append(xy)
            if dt is None:
                timeouts += 1
            else:
                lat.append(dt)
        rospy.signal_shutdown("bench done")
        return est, np.asarray(lat), timeouts
    finally:
        for p in reversed(procs):
            stop_process_group(p, timeout_s=10.0)


def figures(prefix: str, est, bag, lat, ref: dict | None = None) -> dict:
    m = clear_mot([est[k] for k in bag.annotated_scan], list(bag.truth_xy), MATCH_THRESHOLD_M)
    gaps = np.arange(int(bag.annotated_scan.max()) + 1, len(bag.scans))
    tail_pub = sum(est[k] is not None for k in gaps) / max(len(gaps), 1)
    vals = {
        "motp_m": (m.motp_m, "m"),
        "miss_rate_pct": (100 * m.miss_rate, "%"),
        "false_positive_rate_pct": (100 * m.fp_rate, "%"),
        "mota_pct": (100 * m.mota, "%"),
        "published_after_annotations_end_pct": (100 * tail_pub, "%"),
        "latency_median_ms": (1e3 * float(np.median(lat)), "ms"),
        "latency_p99_ms": (1e3 * float(np.percentile(lat, 99)), "ms"),
    }
    for name, (v, unit) in vals.items():
        extra = {}
        if ref is not None and name in ref and ref[name][0]:
            extra = {"reference": "in-process core", "ratio": round(v / ref[name][0], 4)}
        if name == "motp_m" and prefix == "node_":
            extra = {"reference": "Leigh et al. 2015 (published, 0.09 m)",
                     "ratio": round(v / PUBLISHED_MOTP_M, 4)}  # fmt: skip
        emit(prefix + name, round(v, 5), unit, **extra)
    return vals


def main() -> int:
    if not BAG_PATH.exists():
        print(f"# {BENCH}: bag not found at {BAG_PATH}", file=sys.stderr)
        return 1
    bag = read_annotated_bag()
    params = load_yaml(LegsTrackerParams, CONFIG)
    emit("annotated_scans", len(bag.annotated_scan), "count")
    core_est, core_lat, core_cpu = run_core(bag.scans, params)
    core = figures("core_", core_est, bag, core_lat)
    emit("core_cpu_time_median_ms", round(1e3 * float(np.median(core_cpu)), 5), "ms")
    emit("core_cpu_time_p99_ms", round(1e3 * float(np.percentile(core_cpu, 99)), 5), "ms")
    emit("load_average_1min", round(os.getloadavg()[0], 2), "processes")
    node_est, node_lat, timeouts = run_node(bag.scans)
    figures("node_", node_est, bag, node_lat, ref=core)
    emit("node_timeouts", timeouts, "count")
    same = [
        (a is None and b is None) or (a is not None and b is not None and np.hypot(*(a - b)) < 1e-6)
        for a, b in zip(core_est, node_est, strict=True)
    ]
    emit("node_matches_core_pct", round(100.0 * float(np.mean(same)), 3), "%")
    if os.environ.get("BENCH_LEGS_KFOLD", "1") != "0":
        kfold(bag, params)
    return 0


def kfold(bag, params) -> None:
    """The k-fold figures (held-out folds) as bench records."""
    scans = [scan_to_arrays(m) for m in bag.scans]
    j = judge(scans, bag.annotated_scan, bag.truth_xy, params, BAG_GRID, k=5, workers=2)
    units = {"motp_m": "m", "miss_rate_pct": "%", "false_positive_rate_pct": "%",
             "id_switches": "count"}  # fmt: skip
    for rec in j.held_out:
        for name, unit in units.items():
            emit(f"kfold_{name}", rec[name], unit, fold=rec["fold"], chosen=rec["chosen"],
                 annotations=rec["annotations"])  # fmt: skip
    for name, unit in units.items():
        emit(f"kfold_mean_{name}", j.summary["mean"][name], unit, folds=j.summary["folds"],
             target=j.summary["targets"].get(name))  # fmt: skip
    emit("kfold_every_fold_meets_targets", int(j.summary["every_fold_meets_targets"]), "bool")


if __name__ == "__main__":
    sys.exit(main())
