"""Benchmark of parameter sweeps on Dask (issue 16 item 1): trials per second through a
LocalCluster (scripts/experiment --sweep's default) against the validation study's
multiprocessing runner (experiments.batch.run_trials), the same trials (the short trajectory,
subjects 1..N x adaptive/baseline, the study's seeds; N = 12: the study's 24 trials) submitted
in the same order, in the same run, over several rounds.

Both sides are measured the same way. Each side starts its pool of ``--workers`` single-threaded
processes (fork for the multiprocessing runner, the nannies' spawn for Dask) and warms every
worker up once with the same function (``batch.warm_imports``: the lane's modules, no trial);
the timed window is from the first trial's submission to the last trial's result, each trial
stored by its own runner (report.json and trace.npz; a JSON-lines row). ``*_cold_*`` adds the
pool's start and the warm-up (what a one-off sweep pays; a fork inherits what the parent has
imported, a spawned Dask worker imports it all). The two sides alternate which goes first
(A B, B A, ...), so a drift of the shared machine's load hits both alike; the ratio is taken
round by round (Dask / multiprocessing trials per second) and its median and range printed.
Also checks that both give the same figures for every trial (``figures_equal`` = 1). Target
ratio >= 0.9.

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
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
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


def _warm_task(pause_s: float) -> int:
    """A pool task that holds its worker for ``pause_s`` [s] (so each of the pool's workers
    takes one) after the warm-up; returns the worker's pid."""
    batch.warm_imports()
    time.sleep(pause_s)
    return os.getpid()


def run_multiprocessing(specs, workers: int, params) -> tuple[float, float, dict]:
    """The study's runner on ``specs``: (wall s incl. the pool's start and warm-up, wall s
    running, {(subject, condition): report})."""
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("fork")) as ex:
            # every worker warmed up once, as client.run does on the Dask side
            pids = {f.result() for f in [ex.submit(_warm_task, 0.2) for _ in range(workers)]}
            t1 = time.perf_counter()
            reports = batch.run_trials(specs, Path(tmp), workers, params, progress=False,
                                       executor=ex)  # fmt: skip
            t2 = time.perf_counter()
    if len(pids) != workers:
        print(f"multiprocessing: {len(pids)} of {workers} workers warmed", file=sys.stderr)
    return t2 - t0, t2 - t1, {(r["subject"], r["condition"]): r for r in reports}


def run_dask(trials, workers: int) -> tuple[float, float, dict]:
    """The sweep's runner on ``trials``: (wall s incl. the cluster's start and warm-up, wall s
    running, {(subject, condition): report})."""
    from dask.distributed import Client

    with tempfile.TemporaryDirectory() as tmp:
        store = JsonlStore(Path(tmp) / "bench.jsonl")
        t0 = time.perf_counter()
        with local_cluster(workers) as cluster, Client(cluster) as client:
            client.wait_for_workers(workers)
            client.run(batch.warm_imports)  # every worker, once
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
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2)
    args = ap.parse_args()
    subjects = list(range(1, args.subjects + 1))
    base = load_base_config()
    v = base.experiment.validation
    specs = batch.plan_trials(subjects, ("adaptive", "baseline"), v.order_seed, v.seed,
                              v.scenario, 1.0, short=True)  # fmt: skip
    trials = plan_sweep(
        SweepSpec(name="bench", short=True, subjects=subjects, seeds=[0],
                  conditions=["adaptive", "baseline"]), base,
    )  # fmt: skip
    # the same trials in the same order on both sides (the order sets which trial ends last)
    order = {(s.subject, s.condition): s.order for s in specs}
    trials = sorted(trials, key=lambda t: order[(t.subject, t.condition)])
    assert [(t.subject, t.condition) for t in trials] == [(s.subject, s.condition) for s in specs]
    assert all(t.seed == s.seed for t, s in zip(trials, specs, strict=True))
    n = len(trials)
    ratios, ratios_cold = [], []
    mp_run, dask_run, mp_cold, dask_cold = [], [], [], []
    equal = True
    cpu_mp: list[float] = []
    cpu_dask: list[float] = []
    for r in range(args.rounds):
        sides = ["mp", "dask"] if r % 2 == 0 else ["dask", "mp"]
        got = {}
        for side in sides:
            if side == "mp":
                got[side] = run_multiprocessing(specs, args.workers, base.experiment)
            else:
                got[side] = run_dask(trials, args.workers)
        (cold_m, run_m, rep_m), (cold_d, run_d, rep_d) = got["mp"], got["dask"]
        equal = equal and same_figures(rep_m, rep_d)
        cpu_mp += [rep["cpu_time_s"] for rep in rep_m.values()]
        cpu_dask += [rep["cpu_time_s"] for rep in rep_d.values()]
        mp_run.append(run_m)
        dask_run.append(run_d)
        mp_cold.append(cold_m)
        dask_cold.append(cold_d)
        ratios.append(run_m / run_d)  # (n / run_d) / (n / run_m)
        ratios_cold.append(cold_m / cold_d)
        print(f"round {r + 1} ({' then '.join(sides)}): multiprocessing {run_m:.1f} s "
              f"running ({cold_m:.1f} s with start), dask {run_d:.1f} s ({cold_d:.1f} s) for "
              f"{n} trials: ratio {ratios[-1]:.3f} ({ratios_cold[-1]:.3f})",
              file=sys.stderr)  # fmt: skip
    med = statistics.median
    emit("trials", n, "trials")
    emit("workers", args.workers, "processes")
    emit("rounds", args.rounds, "rounds")
    emit("multiprocessing_trials_per_s", n / med(mp_run), "1/s")
    emit("dask_trials_per_s", n / med(dask_run), "1/s", "multiprocessing_trials_per_s",
         med(ratios))  # fmt: skip
    emit("dask_ratio_min", min(ratios), "ratio")
    emit("dask_ratio_max", max(ratios), "ratio")
    emit("multiprocessing_cold_trials_per_s", n / med(mp_cold), "1/s")
    emit("dask_cold_trials_per_s", n / med(dask_cold), "1/s",
         "multiprocessing_cold_trials_per_s", med(ratios_cold))  # fmt: skip
    emit("dask_cold_ratio_min", min(ratios_cold), "ratio")
    emit("dask_cold_ratio_max", max(ratios_cold), "ratio")
    emit("multiprocessing_start_s", med(mp_cold) - med(mp_run), "s")
    emit("dask_cluster_start_s", med(dask_cold) - med(dask_run), "s")
    # the trials' own CPU time (process_time of the worker): equal work on both sides
    emit("multiprocessing_cpu_s_per_trial_median", med(cpu_mp), "s")
    emit("dask_cpu_s_per_trial_median", med(cpu_dask), "s",
         "multiprocessing_cpu_s_per_trial_median", med(cpu_dask) / med(cpu_mp))  # fmt: skip
    emit("figures_equal", 1.0 if equal else 0.0, "bool")


if __name__ == "__main__":
    main()
