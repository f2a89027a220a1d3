"""The validation study's batch (paper Sec. III-B): subjects x conditions in randomised order,
trials in parallel processes (one PyBullet client each), a progress bar, statistics.

runs/<run-id>/experiment.json          trials, by_condition, sign_test_p, paper (INTERFACES.md)
runs/<run-id>/trials/<NN>-s<S>-<cond>/  report.json (INTERFACES.md keys) and trace.npz
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import random
import time
from collections.abc import Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from adaptive_guide.evaluation.report import finite_or_none
from adaptive_guide.experiments.config import ExperimentParams, load_experiment_params
from adaptive_guide.robot_description import PACKAGE_ROOT

RUNS_DIR = PACKAGE_ROOT / "runs"
#: trials in parallel by default: one process per core (scripts/experiment --jobs' default too)
DEFAULT_JOBS = os.cpu_count() or 1

#: the paper's values (Sec. III-B, Fig. 4, Fig. 6a)
PAPER = {
    "outside_footprint_pct": {"adaptive": 0.0, "baseline": 22.84},
    "sign_test_p": "< 0.001",
    "sign_test_p_max": 0.001,
    "subjects": 12,
    "source": "Balatti et al., Sec. III-B: Fig. 4 (footprint), Fig. 6a (sign test on |p_y|)",
}

#: the figures aggregated across subjects (mean and median per condition)
FIGURES = (
    "outside_footprint_pct",
    "outside_footprint_walking_pct",
    "mean_abs_py_m",
    "max_abs_py_m",
    "duration_s",
    "max_hand_force_n",
    "min_clearance_m",
    "collisions",
    # ride comfort (experiments/comfort.py, issue 16 item 3)
    "base_speed_cv",
    "base_rms_jerk_mps3",
    "alpha_reversals",
)


@dataclass(frozen=True)
class TrialSpec:
    """One trial of the batch; ``order`` is its place in the randomised sequence."""

    order: int
    subject: int
    condition: str
    seed: int
    scenario: str
    drift_scale: float = 1.0
    short: bool = False

    @property
    def name(self) -> str:
        d = "" if self.drift_scale == 1.0 else f"-drift{self.drift_scale:g}"
        return f"{self.order:02d}-s{self.subject:02d}-{self.condition}{d}"


def plan_trials(
    subjects: Sequence[int],
    conditions: Sequence[str],
    order_seed: int,
    seed: int = 0,
    scenario: str = "open_lab",
    drift_scale: float = 1.0,
    short: bool = False,
) -> list[TrialSpec]:
    """Every subject x condition, in an order shuffled by ``order_seed`` (Sec. III-B: "by
    randomizing the trials"). Each trial's emulator seed is ``seed`` + the subject id, so a
    subject walks with the same noise draws in both conditions (a paired comparison)."""
    pairs = [(s, c) for s in subjects for c in conditions]
    random.Random(order_seed).shuffle(pairs)
    return [
        TrialSpec(i + 1, s, c, seed + s, scenario, drift_scale, short)
        for i, (s, c) in enumerate(pairs)
    ]


def warm_imports() -> None:
    """Import what a trial runs (the lane, the emulator, pybullet, the legs tracker with
    scikit-learn) without running anything: no PyBullet client is opened, so a process may
    fork after it."""
    import pybullet  # noqa: F401

    import adaptive_guide.experiments.lane
    import adaptive_guide.legs  # noqa: F401


def _run_spec(spec: TrialSpec, params: ExperimentParams) -> tuple[TrialSpec, dict, dict]:
    """Worker: one trial in this process (its own PyBullet client)."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from adaptive_guide.evaluation.trace import trace_to_arrays
    from adaptive_guide.experiments.lane import default_targets, run_trial

    res = run_trial(
        spec.scenario,
        spec.subject,
        spec.condition,
        spec.seed,
        targets=default_targets(params, short=spec.short),
        params=params,
        drift_scale=spec.drift_scale,
    )
    res.report["order"] = spec.order
    return spec, res.report, trace_to_arrays(res.trace)


def run_trials(
    specs: Sequence[TrialSpec],
    out_dir: Path,
    jobs: int = DEFAULT_JOBS,
    params: ExperimentParams | None = None,
    progress: bool = True,
    desc: str = "trials",
    executor: Executor | None = None,
) -> list[dict]:
    """Run ``specs`` on ``jobs`` processes; writes trials/<name>/{report.json, trace.npz}.
    Returns the reports in the trials' order. ``executor``: a pool already started (e.g. by
    bench/bench_sweep.py, warmed up as its Dask side is) instead of a new one of ``jobs``."""
    from tqdm import tqdm

    out_dir = Path(out_dir)
    (out_dir / "trials").mkdir(parents=True, exist_ok=True)
    cfg = params or load_experiment_params()  # passed to the workers (picklable)
    reports: list[dict] = []
    bar = tqdm(total=len(specs), desc=desc, unit="trial", disable=not progress, dynamic_ncols=True)

    def store(spec: TrialSpec, report: dict, arrays: dict) -> None:
        d = out_dir / "trials" / spec.name
        d.mkdir(parents=True, exist_ok=True)
        report["trial_dir"] = str(d.relative_to(out_dir))
        (d / "report.json").write_text(json.dumps(finite_or_none(report), indent=2) + "\n")
        np.savez_compressed(d / "trace.npz", **arrays)
        reports.append(report)
        bar.set_postfix_str(
            f"s{spec.subject} {spec.condition} |p_y| {report['mean_abs_py_m']:.3f} m", refresh=False
        )
        bar.update(1)

    try:
        if executor is not None:
            for f in as_completed([executor.submit(_run_spec, s, cfg) for s in specs]):
                store(*f.result())
        elif jobs <= 1:
            for spec in specs:
                store(*_run_spec(spec, cfg))
        else:
            # fork: the parent holds no PyBullet client; each worker opens its own. The lane's
            # modules (pybullet, scikit-learn, the cores: 1.1 CPU-s) are imported here once,
            # before the fork, instead of once in every worker (the wall time stays: the
            # workers imported in parallel)
            warm_imports()
            with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("fork")) as ex:
                futs = [ex.submit(_run_spec, s, cfg) for s in specs]
                for f in as_completed(futs):
                    store(*f.result())
    finally:
        bar.close()
    reports.sort(key=lambda r: r["order"])
    return reports


def by_condition(reports: Sequence[dict], figures: Sequence[str] = FIGURES) -> dict:
    """Mean and median (across subjects) of each figure per condition."""
    out: dict = {}
    for cond in sorted({r["condition"] for r in reports}):
        rs = [r for r in reports if r["condition"] == cond]
        entry: dict = {"n": len(rs), "reached": sum(bool(r["reached"]) for r in rs)}
        for f in figures:
            v = np.array([r.get(f, np.nan) for r in rs], dtype=float)
            v = v[np.isfinite(v)]
            entry[f] = {
                "mean": float(v.mean()) if v.size else None,
                "median": float(np.median(v)) if v.size else None,
            }
        out[cond] = entry
    return out


def paired(reports: Sequence[dict], figure: str) -> tuple[list[int], np.ndarray, np.ndarray]:
    """(subjects, adaptive values, baseline values) of the subjects with both trials."""
    a = {r["subject"]: r[figure] for r in reports if r["condition"] == "adaptive"}
    b = {r["subject"]: r[figure] for r in reports if r["condition"] == "baseline"}
    subj = sorted(set(a) & set(b))
    return subj, np.array([a[s] for s in subj], float), np.array([b[s] for s in subj], float)


def sign_test(adaptive: np.ndarray, baseline: np.ndarray) -> dict:
    """Two-sided sign test (scipy.stats.binomtest) of adaptive vs baseline, paired per subject.

    Ties (equal values) are dropped, as the sign test does. ``p`` is None with no untied pair.
    """
    from scipy.stats import binomtest

    d = np.asarray(adaptive, float) - np.asarray(baseline, float)
    d = d[np.isfinite(d)]
    lower, higher = int(np.sum(d < 0)), int(np.sum(d > 0))
    n = lower + higher
    p = float(binomtest(lower, n, 0.5, alternative="two-sided").pvalue) if n else None
    return {"n": n, "adaptive_lower": lower, "adaptive_higher": higher, "ties": int(d.size - n),
            "p": p}  # fmt: skip


def summarize(reports: Sequence[dict], meta: dict) -> dict:
    """experiment.json's content (INTERFACES.md keys first)."""
    _, a, b = paired(reports, "mean_abs_py_m")
    st = sign_test(a, b)
    _, fa, fb = paired(reports, "outside_footprint_walking_pct")
    return {
        "trials": [finite_or_none(r) for r in reports],
        "by_condition": finite_or_none(by_condition(reports)),
        "sign_test_p": st["p"],
        "paper": PAPER,
        "sign_test": st,
        "sign_test_outside_footprint": sign_test(fa, fb),
        "meta": meta,
    }


def make_run_dir(out: str | Path | None, tag: str = "experiment") -> Path:
    """``out``/<UTC stamp>-<tag> (``out`` defaults to runs/), created empty."""
    base = Path(out) if out else RUNS_DIR
    now = _dt.datetime.now(_dt.UTC)
    d = base / f"{now:%Y%m%d-%H%M%S}-{tag}"
    k = 1
    while d.exists():
        k += 1
        d = base / f"{now:%Y%m%d-%H%M%S}-{tag}-{k}"
    d.mkdir(parents=True)
    return d.resolve()


def run_validation(
    out_dir: Path,
    params: ExperimentParams | None = None,
    *,
    subjects: Sequence[int] | None = None,
    conditions: Sequence[str] | None = None,
    jobs: int = DEFAULT_JOBS,
    short: bool = False,
    drift_scale: float | None = None,
    config_path: str | Path | None = None,
    progress: bool = True,
) -> dict:
    """The validation study into ``out_dir``: trials, experiment.json. Returns its content."""
    params = params or load_experiment_params(config_path)
    v = params.validation
    specs = plan_trials(
        subjects or v.subjects,
        conditions or v.conditions,
        v.order_seed,
        v.seed,
        v.scenario,
        v.drift_scale if drift_scale is None else drift_scale,
        short,
    )
    t0 = time.perf_counter()
    reports = run_trials(specs, out_dir, jobs, params, progress, desc="validation")
    wall = time.perf_counter() - t0
    meta = {
        "scenario": v.scenario,
        "trajectory_waypoints_m": params.short_waypoints_m if short else v.waypoints_m,
        "corner_radius_m": v.corner_radius_m,
        "order": [s.name for s in specs],
        "jobs": jobs,
        "wall_time_s": wall,
        # the trials' own CPU time: on a machine shared with other work the wall time grows,
        # cpu_time_s_total / jobs is what the batch needs on free cores
        "cpu_time_s_total": float(sum(r.get("cpu_time_s", 0.0) for r in reports)),
        "drift_scale": specs[0].drift_scale if specs else None,
        "lane": "in_process",
        "short": short,
        "impedance_axes": params.trial.impedance_axes,
        "motion_axes_frame": reports[0].get("motion_axes_frame") if reports else None,
    }
    exp = summarize(reports, meta)
    (Path(out_dir) / "experiment.json").write_text(json.dumps(exp, indent=2) + "\n")
    return exp


def run_drift_sweep(
    out_dir: Path,
    scales: Sequence[float],
    params: ExperimentParams | None = None,
    *,
    subjects: Sequence[int] | None = None,
    jobs: int = DEFAULT_JOBS,
    short: bool = False,
    config_path: str | Path | None = None,
    progress: bool = True,
    reuse: dict | None = None,
) -> list[dict]:
    """The study at each walker drift scale; ``reuse``: {scale: experiment dict} already run.
    Returns one row per scale (the figures per condition and the sign test)."""
    params = params or load_experiment_params(config_path)
    v = params.validation
    rows = []
    for sc in scales:
        if reuse and sc in reuse:
            exp = reuse[sc]
            reports = exp["trials"]
        else:
            specs = plan_trials(
                subjects or v.subjects, ("adaptive", "baseline"), v.order_seed, v.seed,
                v.scenario, sc, short,
            )  # fmt: skip
            reports = run_trials(
                specs, Path(out_dir) / f"drift_{sc:g}", jobs, params, progress,
                desc=f"drift x{sc:g}",
            )  # fmt: skip
            exp = summarize(reports, {"drift_scale": sc})
        bc = exp["by_condition"]
        rows.append(
            {
                "drift_scale": sc,
                "sign_test_p": exp["sign_test_p"],
                **{
                    f"{c}_{f}": bc.get(c, {}).get(f, {}).get("mean")
                    for c in ("adaptive", "baseline")
                    for f in (
                        "outside_footprint_walking_pct",
                        "outside_footprint_pct",
                        "mean_abs_py_m",
                        "max_abs_py_m",
                    )
                },
            }
        )
    return rows
