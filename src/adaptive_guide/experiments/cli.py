"""scripts/experiment: the paper's experiments in simulation (docs/experiments.md).

The validation study (Sec. III-B) by default; ``--poc`` adds the proof of concept (Sec. III-C),
``--drift-sweep`` the walker drift sweep. The last line printed is the run folder;
``--sweep <file>``: a parameter sweep on Dask (:mod:`.sweep_cli`), its last line the store.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from adaptive_guide.experiments.config import CONDITIONS, CONFIG_PATH


def parse(argv: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(
        prog="scripts/experiment",
        description="The paper's validation study (12 subjects x adaptive/baseline, Sec. III-B) "
        "and proof of concept (Sec. III-C) in simulation, in-process (no roscore).",
    )
    ap.add_argument(
        "--subjects",
        type=int,
        default=None,
        help="the first N subjects (default: all of config/experiment.yaml, 12)",
    )
    ap.add_argument("--subject-ids", default=None, help="comma-separated subject ids, e.g. 1,4,7")
    ap.add_argument(
        "--conditions",
        default=",".join(CONDITIONS),
        help="comma-separated: adaptive,baseline (default both)",
    )
    ap.add_argument(
        "--jobs",
        "-j",
        type=int,
        default=os.cpu_count() or 1,
        help="trials in parallel (processes; default: the CPU count)",
    )
    ap.add_argument("--out", default=None, help="parent folder of the run folder (default runs/)")
    ap.add_argument("--config", default=str(CONFIG_PATH), help="experiment YAML")
    ap.add_argument("--short", action="store_true", help="the short CI trajectory (one turn)")
    ap.add_argument(
        "--drift",
        type=float,
        default=None,
        help="walker drift scale for the study (default: config, 1.0)",
    )
    ap.add_argument("--drift-sweep", default=None, nargs="?", const="config",
                    help="also run the study at these drift scales (comma-separated; "
                    "no value: config's drift_sweep)")  # fmt: skip
    ap.add_argument(
        "--axes",
        choices=("equilibrium_motion", "base"),
        default=None,
        help="impedance ellipsoid axes: the controller's eq. 6 (default) or frozen "
        "along the base (workaround, docs/experiments.md)",
    )
    ap.add_argument("--poc", action="store_true", help="also run the proof of concept")
    ap.add_argument("--poc-only", action="store_true", help="only the proof of concept")
    ap.add_argument(
        "--run-dir",
        default=None,
        help="add to this existing run folder (e.g. --poc-only after a study): its "
        "experiment.json / drift_sweep.json are kept and report.md rewritten",
    )
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    ap.add_argument(
        "--sweep",
        default=None,
        metavar="YAML",
        help="a parameter sweep instead (config/sweeps/<name>.yaml) on Dask; "
        "--jobs local workers; the last line is the result store",
    )
    ap.add_argument(
        "--scheduler",
        default=None,
        metavar="tcp://HOST:PORT",
        help="--sweep on this Dask scheduler's workers (default: a LocalCluster)",
    )
    ap.add_argument(
        "--store",
        default=None,
        metavar="PATH",
        help="--sweep's result store, .jsonl or .parquet "
        "(default runs/sweeps/<name>.jsonl, or under --out)",
    )
    return ap.parse_args(argv)  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    args = parse(sys.argv[1:] if argv is None else argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")  # workers: sklearn/BLAS threads cost, not help
    if args.sweep:
        from adaptive_guide.experiments.sweep_cli import main_sweep

        return main_sweep(args)
    from adaptive_guide.experiments import batch, figures
    from adaptive_guide.experiments.config import load_experiment_params
    from adaptive_guide.experiments.report import write_report
    from adaptive_guide.params import ParamError

    try:
        params = load_experiment_params(args.config)
    except ParamError as e:
        print(f"scripts/experiment: {e}", file=sys.stderr)
        return 2
    if args.axes:
        from dataclasses import replace

        params = replace(params, trial=replace(params.trial, impedance_axes=args.axes))
    v = params.validation
    subjects, conditions = selection(args, v)
    bad = [c for c in conditions if c not in CONDITIONS]
    if bad or not subjects or any(not 1 <= s <= 12 for s in subjects):
        print(f"scripts/experiment: bad --conditions {bad} or subjects {subjects}", file=sys.stderr)
        return 2
    jobs = max(1, args.jobs)
    if args.run_dir:
        run_dir = Path(args.run_dir).resolve()
        run_dir.mkdir(parents=True, exist_ok=True)
    else:
        run_dir = batch.make_run_dir(args.out, "experiment" + ("-short" if args.short else ""))
    progress = not args.no_progress
    t0 = time.perf_counter()
    exp = sweep = poc = None
    if not args.poc_only:
        exp = batch.run_validation(
            run_dir, params, subjects=subjects, conditions=conditions, jobs=jobs,
            short=args.short, drift_scale=args.drift, config_path=args.config, progress=progress,
        )  # fmt: skip
        make_validation_figures(run_dir, exp, figures)
        print(summary_line(exp), flush=True)
        if args.drift_sweep:
            scales = (
                v.drift_sweep if args.drift_sweep == "config"
                else [float(s) for s in args.drift_sweep.split(",") if s.strip()]
            )  # fmt: skip
            scale0 = exp["meta"]["drift_scale"]
            scales = sorted({*scales, scale0})  # the study itself is one row of the sweep
            sweep = batch.run_drift_sweep(
                run_dir / "drift_sweep", scales, params, subjects=subjects, jobs=jobs,
                short=args.short, config_path=args.config, progress=progress,
                reuse={scale0: exp} if set(conditions) == set(CONDITIONS) else None,
            )  # fmt: skip
            (run_dir / "drift_sweep.json").write_text(json.dumps(sweep, indent=2) + "\n")
            figures.drift_sweep_plot(sweep, run_dir / "drift_sweep.png")
    if args.poc or args.poc_only:
        from adaptive_guide.experiments.poc import run_poc

        poc = run_poc(
            run_dir, params, subjects=subjects, jobs=jobs, config_path=args.config,
            progress=progress,
        )  # fmt: skip
        print(
            f"proof of concept: {poc['reached']}/{poc['subjects']} reached, "
            f"{poc['collisions_total']} collisions", flush=True,
        )  # fmt: skip
    if exp is None and (run_dir / "experiment.json").exists():
        exp = json.loads((run_dir / "experiment.json").read_text())
    if sweep is None and (run_dir / "drift_sweep.json").exists():
        sweep = json.loads((run_dir / "drift_sweep.json").read_text())
    if poc is None and (run_dir / "poc" / "poc.json").exists():
        poc = json.loads((run_dir / "poc" / "poc.json").read_text())
    write_report(run_dir, exp, sweep, poc)
    print(f"total wall time {time.perf_counter() - t0:.1f} s", flush=True)
    print(run_dir)
    return 0


def selection(args: argparse.Namespace, v) -> tuple[list[int], list[str]]:
    """The subjects (--subject-ids, or the first --subjects of the config) and conditions."""
    if args.subject_ids:
        subjects = [int(s) for s in args.subject_ids.split(",") if s.strip()]
    else:
        subjects = list(v.subjects[: args.subjects] if args.subjects else v.subjects)
    return subjects, [c.strip() for c in args.conditions.split(",") if c.strip()]


def make_validation_figures(run_dir: Path, exp: dict, figures) -> None:
    trials = exp["trials"]
    a = [r for r in trials if r["condition"] == "adaptive"]
    b = [r for r in trials if r["condition"] == "baseline"]
    if a and b:
        # the subject whose baseline leaves the footprint the most (as Fig. 4 shows one)
        both = {r["subject"] for r in a} & {r["subject"] for r in b}
        if both:
            pick = max(
                both,
                key=lambda s: next(
                    (r.get("outside_footprint_walking_pct") or 0.0)
                    + (r.get("mean_abs_py_m") or 0.0)
                    for r in b
                    if r["subject"] == s
                ),
            )
            ra = next(r for r in a if r["subject"] == pick)
            rb = next(r for r in b if r["subject"] == pick)
            figures.fig4_xy(run_dir, ra, rb, run_dir / "fig4_xy.png")
            figures.fig5_time(run_dir, ra, run_dir / "fig5_time.png")
    elif a:
        figures.fig5_time(run_dir, a[0], run_dir / "fig5_time.png")
    figures.fig6_deviation(run_dir, trials, exp["sign_test_p"], run_dir / "fig6_deviation.png")


def summary_line(exp: dict) -> str:
    bc = exp["by_condition"]

    def m(c: str, k: str) -> str:
        v = (bc.get(c, {}).get(k) or {}).get("mean")
        return "n/a" if v is None else f"{v:.3g}"

    return (
        f"validation: {len(exp['trials'])} trials in {exp['meta']['wall_time_s']:.1f} s; "
        f"outside footprint (walking) adaptive {m('adaptive', 'outside_footprint_walking_pct')} % "
        f"vs baseline {m('baseline', 'outside_footprint_walking_pct')} % (paper 0 vs 22.84); "
        f"mean |p_y| {m('adaptive', 'mean_abs_py_m')} vs {m('baseline', 'mean_abs_py_m')} m; "
        f"sign test p = {exp['sign_test_p']}"
    )
