"""Benchmark of parameter sweeps on Dask (issue 16 item 1): trials per second through a
LocalCluster (scripts/experiment --sweep's default) against the validation study's
multiprocessing runner (experiments.batch.run_trials), the same trials (the short trajectory,
subjects 1..N x adaptive/baseline, the study's seeds; N = 12: the study's 24 trials), in the
same run, in alternating rounds;
each side's best round counts (the machine is shared). The Dask figure includes starting the
cluster (what a sweep pays); ``dask_trials_per_s_running`` leaves it out. Also checks that
both give the same figures for every trial (``figures_equal`` = 1). Target ratio >= 0.9.

Prints JSON lines (INTERFACES.md). Usage: python bench/bench_sweep.py [--subjects N]
[--rounds R] [--workers W]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

from adaptive_guide.experiments import batch
from adaptive_guide.experiments.sweep import MACHINE_KEYS, local_cluster, run_on_client
from adaptive_guide.experiments.sweep_spec import SweepSpec, load_base_config, plan_sweep
from adaptive_guide.experiments.sweep_store import JsonlStore

BENCH = "sweep"


def emit(metric: str, value: float, unit: str, reference: str | None = None,
         ratio: float | None = None) -> None:  # fmt: skip
    fig = {"bench": BENCH, "metric": metric, "value": round(value, 4), "unit": unit}
    if reference is not None and ratio is not None:
        fig.update(reference=reference, ratio=round(ratio, 3))
    print(json.dumps(fig))
    sys.stdout.flush()


def run_multiprocessing(subjects: list[int], workers: int, params) -> tuple[float, dict]:
    """The study's runner on the same trials: (wall s, {(subject, condition): report})."""
    v = params.validation
    specs = batch.plan_trials(subjects, ("adaptive", "baseline"), v.order_seed, v.seed,
                              v.scenario, 1.0, short=True)  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        reports = batch.run_trials(specs, Path(tmp), workers, params, progress=False)
        wall = time.perf_counter() - t0
    return wall, {(r["subject"], r["condition"]): r for r in reports}


def run_dask(trials, workers: int) -> tuple[float, float, dict]:
    """(wall s incl. the cluster's start, wall s running, {(subject, condition): report})."""
    from dask.distributed import Client

    with tempfile.TemporaryDirectory() as tmp:
        store = JsonlStore(Path(tmp) / "bench.jsonl")
        t0 = time.perf_counter()
        with local_cluster(workers) as cluster, Client(cluster) as client:
            t1 = time.perf_counter()
            failed = run_on_client(client, trials, store, progress=False)
            t2 = time.perf_counter()
        assert not failed, failed
        rows = store.rows()
    reps = {(r["subject"], r["condition"]): json.loads(r["report_json"]) for r in rows}
    return t2 - t0, t2 - t1, reps


def same_figures(a: dict, b: dict) -> bool:
    """Every trial's report equal (but the machine's own keys and the runner's bookkeeping)."""
    from adaptive_guide.evaluation.report import finite_or_none

    skip = {*MACHINE_KEYS, "order", "trial_dir", "time_to_goal_s"}
    if set(a) != set(b):
        return False
    for k in a:
        ra = {x: v for x, v in finite_or_none(a[k]).items() if x not in skip}
        rb = {x: v for x, v in finite_or_none(b[k]).items() if x not in skip}
        if json.dumps(ra, sort_keys=True) != json.dumps(rb, sort_keys=True):
            return False
    return True


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--subjects", type=int, default=12)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2)
    args = ap.parse_args()
    subjects = list(range(1, args.subjects + 1))
    base = load_base_config()
    trials = plan_sweep(
        SweepSpec(name="bench", short=True, subjects=subjects, seeds=[0],
                  conditions=["adaptive", "baseline"]), base,
    )  # fmt: skip
    n = len(trials)
    mp_best = dask_best = dask_run_best = float("inf")
    equal = True
    cpu_mp: list[float] = []
    cpu_dask: list[float] = []
    for r in range(args.rounds):
        wall_mp, rep_mp = run_multiprocessing(subjects, args.workers, base.experiment)
        wall_d, run_d, rep_d = run_dask(trials, args.workers)
        equal = equal and same_figures(rep_mp, rep_d)
        cpu_mp += [rep["cpu_time_s"] for rep in rep_mp.values()]
        cpu_dask += [rep["cpu_time_s"] for rep in rep_d.values()]
        print(f"round {r + 1}: multiprocessing {wall_mp:.1f} s, dask {wall_d:.1f} s "
              f"({run_d:.1f} s running) for {n} trials", file=sys.stderr)  # fmt: skip
        mp_best, dask_best = min(mp_best, wall_mp), min(dask_best, wall_d)
        dask_run_best = min(dask_run_best, run_d)
    emit("trials", n, "trials")
    emit("workers", args.workers, "processes")
    emit("multiprocessing_trials_per_s", n / mp_best, "1/s")
    emit("dask_trials_per_s", n / dask_best, "1/s", "multiprocessing_trials_per_s",
         mp_best / dask_best)  # fmt: skip
    emit("dask_trials_per_s_running", n / dask_run_best, "1/s",
         "multiprocessing_trials_per_s", mp_best / dask_run_best)  # fmt: skip
    emit("dask_cluster_overhead_s", dask_best - dask_run_best, "s")
    # the trials' own CPU time (process_time of the worker): equal work on both sides
    emit("multiprocessing_cpu_s_per_trial_median", statistics.median(cpu_mp), "s")
    emit("dask_cpu_s_per_trial_median", statistics.median(cpu_dask), "s",
         "multiprocessing_cpu_s_per_trial_median",
         statistics.median(cpu_dask) / statistics.median(cpu_mp))  # fmt: skip
    emit("figures_equal", 1.0 if equal else 0.0, "bool")


if __name__ == "__main__":
    main()
