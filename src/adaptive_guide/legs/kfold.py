"""k-fold judgement of the tracker's settings over contiguous time slices of an annotated
sequence (issue 12: no tuning to one slice).

The annotated scans are cut into k contiguous slices of (nearly) equal annotation counts. For
every setting of a small grid, the tracker runs once over the whole sequence, as deployed (it
carries its state across slice borders: no parameter is learnt from data, a setting is only
chosen), and each slice's annotations are scored. For fold i the setting with the best score
on the OTHER folds (their annotations pooled) is chosen, and the figures reported are those of
that setting on fold i, which took no part in choosing it. How many scans a fresh tracker needs
to lock at each slice's start is reported on the side (cold_start_scans). The score is
``MOTP [m] + 0.5 m x (miss rate + false-positive rate)``: 1 % of misses weighs as 5 mm of
MOTP. Figures: CLEAR-MOT (metrics.py) and identity switches.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from adaptive_guide.legs.metrics import MATCH_THRESHOLD_M, clear_mot, identity_switches

MISS_FP_WEIGHT_M = 0.5  # [m] per unit rate: 1 % of misses or false positives = 5 mm of MOTP


@dataclass(frozen=True)
class Fold:
    """Scans [scan_lo, scan_hi) of the sequence and the annotations in them (indices)."""

    index: int
    scan_lo: int
    scan_hi: int
    annotations: np.ndarray  # indices into the annotation arrays


@dataclass(frozen=True)
class FoldScore:
    frames: int
    matches: int
    misses: int
    false_positives: int
    id_switches: int
    dist_sum_m: float  # sum of the matches' distances [m]

    @property
    def motp_m(self) -> float:
        return self.dist_sum_m / self.matches if self.matches else math.nan

    def rates(self) -> tuple[float, float]:
        """(miss rate, false-positive rate) per annotated frame."""
        return self.misses / max(self.frames, 1), self.false_positives / max(self.frames, 1)

    def score(self) -> float:
        """Lower is better: MOTP + MISS_FP_WEIGHT_M x (miss + FP rates) [m]."""
        miss, fp = self.rates()
        motp = self.motp_m if self.matches else 1.0
        return motp + MISS_FP_WEIGHT_M * (miss + fp)

    def __add__(self, o: FoldScore) -> FoldScore:
        return FoldScore(
            self.frames + o.frames,
            self.matches + o.matches,
            self.misses + o.misses,
            self.false_positives + o.false_positives,
            self.id_switches + o.id_switches,
            self.dist_sum_m + o.dist_sum_m,
        )


def contiguous_folds(annotated_scan: np.ndarray, n_scans: int, k: int) -> list[Fold]:
    """k contiguous slices of the scans with (nearly) equal annotation counts; the first
    starts at scan 0, the last ends at n_scans (its tail without annotations included)."""
    annotated_scan = np.asarray(annotated_scan)
    if k < 2 or len(annotated_scan) < k:
        raise ValueError("need k >= 2 and at least k annotations")
    order = np.argsort(annotated_scan, kind="stable")
    parts = np.array_split(order, k)
    bounds = [0] + [int(annotated_scan[p[0]]) for p in parts[1:]] + [n_scans]
    folds = []
    for i in range(k):
        lo, hi = bounds[i], bounds[i + 1]
        ann = np.flatnonzero((annotated_scan >= lo) & (annotated_scan < hi))
        folds.append(Fold(i, lo, hi, ann))
    return folds


def grid(values: Mapping[str, Sequence]) -> list[dict]:
    """Every combination of the values (a full grid), as dicts name -> value."""
    names = list(values)
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*values.values())]


def score_fold(
    est: Sequence, ids: Sequence[int], fold: Fold, annotated_scan, truth_xy
) -> FoldScore:
    """Score the fold's annotations from the per-scan estimates and track ids of a run over the
    whole sequence (est[k], ids[k] for scan k)."""
    idx = [int(annotated_scan[a]) for a in fold.annotations]
    e = [est[i] for i in idx]
    g = [truth_xy[a] for a in fold.annotations]
    m = clear_mot(e, g, MATCH_THRESHOLD_M)
    sw = identity_switches([ids[i] for i in idx], e, g)
    dsum = m.motp_m * m.matches if m.matches else 0.0
    return FoldScore(m.frames, m.matches, m.misses, m.false_positives, sw, dsum)


def select_and_report(scores: list[list[FoldScore]]) -> list[tuple[int, FoldScore, FoldScore]]:
    """scores[s][i]: setting s on fold i. Per fold i: (the setting chosen on the other folds,
    its pooled score on them, its score on fold i)."""
    n_folds = len(scores[0])
    out = []
    for i in range(n_folds):
        train = [sum((row[j] for j in range(n_folds) if j != i), _ZERO) for row in scores]
        best = min(range(len(scores)), key=lambda s: (train[s].score(), s))
        out.append((best, train[best], scores[best][i]))
    return out


_ZERO = FoldScore(0, 0, 0, 0, 0, 0.0)

# ---------------------------------------------------------------- running a grid in parallel
_JOB: dict = {}


def _init(run_slice_factory, base_params, folds, annotated_scan, truth_xy) -> None:
    _JOB.update(
        factory=run_slice_factory, base=base_params, folds=folds, ann=annotated_scan, gt=truth_xy
    )


def _score_setting(setting: dict) -> list[FoldScore]:
    params = dataclasses.replace(_JOB["base"], **setting)
    run_slice = _JOB["factory"](params)
    est, ids = run_slice(0, _JOB["folds"][-1].scan_hi)
    return [score_fold(est, ids, f, _JOB["ann"], _JOB["gt"]) for f in _JOB["folds"]]


def score_grid(
    run_slice_factory: Callable,
    base_params,
    settings: list[dict],
    folds: list[Fold],
    annotated_scan: np.ndarray,
    truth_xy: np.ndarray,
    workers: int = 2,
) -> list[list[FoldScore]]:
    """scores[s][i] of every setting (dataclasses.replace of base_params) on every fold.

    run_slice_factory(params) -> run_slice(lo, hi) -> (estimates, track ids), one per scan of
    [lo, hi) from a fresh tracker; with workers > 1 the processes are forked (the factory is
    inherited, not pickled)."""
    args = (run_slice_factory, base_params, folds, annotated_scan, truth_xy)
    if workers <= 1:
        _init(*args)
        return [_score_setting(s) for s in settings]
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init, initargs=args) as ex:
        return list(ex.map(_score_setting, settings))


def scan_runner_factory(scans: Sequence, sensor=None) -> Callable:
    """factory(params) -> run_slice(lo, hi) over ScanArrays-like scans (stamp_s, ranges,
    angle_min_rad, angle_increment_rad, range_min_m, range_max_m), all in the base frame
    (``sensor``: the laser's Pose2D in it, identity by default): a fresh LegsTracker per
    slice; returns per scan (Sigma_H or None, track id)."""
    from adaptive_guide.geometry import Pose2D
    from adaptive_guide.legs.tracking import LegsTracker

    pose = sensor or Pose2D()

    def factory(params) -> Callable:
        def run_slice(lo: int, hi: int) -> tuple[list, list[int]]:
            tr = LegsTracker(params, warn=lambda m: None, info=lambda m: None)
            est, ids = [], []
            for s in scans[lo:hi]:
                out = tr.process_scan(
                    s.stamp_s,
                    s.ranges,
                    s.angle_min_rad,
                    s.angle_increment_rad,
                    s.range_min_m,
                    s.range_max_m,
                    pose,
                )
                est.append(out.person_xy)
                ids.append(out.track_id)
            return est, ids

        return run_slice

    return factory


def cold_start_scans(run_slice: Callable, fold: Fold, limit: int = 100) -> int:
    """Scans a fresh tracker started at the fold's first scan needs until its first pose
    (limit: none within that many)."""
    est, _ = run_slice(fold.scan_lo, min(fold.scan_lo + limit, fold.scan_hi))
    return next((k for k, e in enumerate(est) if e is not None), limit)


def fold_record(fold: Fold, setting: dict, train: FoldScore, held: FoldScore) -> dict:
    """One fold's JSON record: the chosen setting, its pooled training score, held-out figures."""
    miss, fp = held.rates()
    return {
        "fold": fold.index,
        "scans": [fold.scan_lo, fold.scan_hi],
        "annotations": int(held.frames),
        "chosen": setting,
        "train_score_m": round(train.score(), 5),
        "train_motp_m": round(train.motp_m, 5),
        "motp_m": round(held.motp_m, 5),
        "miss_rate_pct": round(100 * miss, 3),
        "false_positive_rate_pct": round(100 * fp, 3),
        "id_switches": held.id_switches,
    }


def summary_record(records: list[dict], pooled: FoldScore, targets: Mapping[str, float]) -> dict:
    """Mean over the folds' held-out figures, the pooled held-out figures, and the targets."""
    miss, fp = pooled.rates()
    mean = {
        k: round(float(np.mean([r[k] for r in records])), 5)
        for k in ("motp_m", "miss_rate_pct", "false_positive_rate_pct", "id_switches")
    }
    worst = {
        "motp_m": max(r["motp_m"] for r in records),
        "miss_rate_pct": max(r["miss_rate_pct"] for r in records),
        "false_positive_rate_pct": max(r["false_positive_rate_pct"] for r in records),
    }
    met = all(worst[k] <= v for k, v in targets.items())
    return {
        "summary": "held-out folds",
        "folds": len(records),
        "mean": mean,
        "worst_fold": worst,
        "pooled": {
            "motp_m": round(pooled.motp_m, 5),
            "miss_rate_pct": round(100 * miss, 3),
            "false_positive_rate_pct": round(100 * fp, 3),
            "id_switches": pooled.id_switches,
        },
        "targets": dict(targets),
        "every_fold_meets_targets": met,
    }


#: the first grid of scripts/legs_kfold (``--grid v1``): the three settings chosen while looking
#: at the real bag (docs/legs_tracker.md) and the paper's coherence threshold (Sec. II-D)
GRID_V1 = {
    "coherence_threshold_m": [0.15, 0.2, 0.25],
    "merged_legs_min_width_m": [0.12, 0.15, 0.2],
    "leg_centre_offset_m": [0.03, 0.05, 0.07],
}
#: the grid before the one-leg model of _one_leg_centre (``--grid v2``): the coherence threshold
#: at the paper's 0.2 m, and the weight of one-leg measurements instead (one-leg frames carried
#: most of the error: docs/legs_tracker.md; chosen after a look at the whole bag's error
#: breakdown, which is itself a look at the data)
GRID_V2 = {
    "merged_legs_min_width_m": [0.12, 0.15, 0.2],
    "leg_centre_offset_m": [0.03, 0.05, 0.07],
    "one_leg_meas_std_factor": [2.0, 4.0, 8.0],
}
#: the default grid: as v2, the one-leg weight one step lower (1, 2, 4: a one-leg Sigma_H is now
#: the prediction constrained by the visible leg, not a stale offset, and 8 only ignores it)
BAG_GRID = {
    "merged_legs_min_width_m": [0.12, 0.15, 0.2],
    "leg_centre_offset_m": [0.03, 0.05, 0.07],
    "one_leg_meas_std_factor": [1.0, 2.0, 4.0],
}
QUICK_GRID = {
    "coherence_threshold_m": [0.2, 0.25],
    "merged_legs_min_width_m": [0.12, 0.15],
    "leg_centre_offset_m": [0.05, 0.07],
}
#: issue 12's targets on held-out data
TARGETS = {"motp_m": 0.07, "miss_rate_pct": 1.0, "false_positive_rate_pct": 1.0}


@dataclass
class Judgement:
    held_out: list[dict]  # one record per fold (fold_record + cold_start_scans)
    fixed: list[dict]  # the base configuration's figures per fold (for comparison)
    summary: dict


def judge(
    scans: Sequence,
    annotated_scan: np.ndarray,
    truth_xy: np.ndarray,
    base_params,
    values: Mapping[str, Sequence],
    k: int = 5,
    workers: int = 2,
) -> Judgement:
    """The whole k-fold judgement of a grid (values) around base_params on a sequence."""
    folds = contiguous_folds(annotated_scan, len(scans), k)
    fixed = {name: getattr(base_params, name) for name in values}
    settings = grid(values)
    if fixed not in settings:
        settings.append(fixed)
    factory = scan_runner_factory(scans)
    scores = score_grid(factory, base_params, settings, folds, annotated_scan, truth_xy, workers)
    records, pooled = [], _ZERO
    for fold, (best, train, held) in zip(folds, select_and_report(scores), strict=True):
        rec = fold_record(fold, settings[best], train, held)
        chosen = dataclasses.replace(base_params, **settings[best])
        rec["cold_start_scans"] = cold_start_scans(factory(chosen), fold)
        records.append(rec)
        pooled = pooled + held
    fixed_recs = [
        fold_record(f, fixed, h, h)
        for f, h in zip(folds, scores[settings.index(fixed)], strict=True)
    ]
    summary = summary_record(records, pooled, TARGETS)
    summary.update(grid_size=len(settings), k=k)
    return Judgement(records, fixed_recs, summary)
