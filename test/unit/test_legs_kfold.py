"""The k-fold logic of scripts/legs_kfold (adaptive_guide.legs.kfold) on a tiny synthetic
sequence: contiguous folds, the choice made on the other folds only, the held-out figures."""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import pytest

from adaptive_guide.legs.kfold import (
    FoldScore,
    contiguous_folds,
    grid,
    score_grid,
    select_and_report,
)


def test_folds_are_contiguous_cover_every_scan_and_balance_annotations():
    rng = np.random.default_rng(0)
    annotated = np.sort(rng.choice(200, size=83, replace=False))
    folds = contiguous_folds(annotated, 230, 5)
    assert folds[0].scan_lo == 0 and folds[-1].scan_hi == 230
    assert all(a.scan_hi == b.scan_lo for a, b in itertools.pairwise(folds))
    counts = [len(f.annotations) for f in folds]
    assert sum(counts) == 83 and max(counts) - min(counts) <= 1
    for f in folds:  # each annotation's scan lies inside its fold
        assert all(f.scan_lo <= annotated[a] < f.scan_hi for a in f.annotations)
    with pytest.raises(ValueError):
        contiguous_folds(annotated[:3], 230, 5)


def score(motp_m: float, misses: int = 0, frames: int = 100) -> FoldScore:
    m = frames - misses
    return FoldScore(frames, m, misses, 0, 0, motp_m * m)


def test_the_choice_for_a_fold_ignores_that_fold():
    # setting 0: 0.06 m everywhere; setting 1: superb on fold 0 only (0.01 m), 0.10 elsewhere
    scores = [[score(0.06)] * 3, [score(0.01), score(0.10), score(0.10)]]
    out = select_and_report(scores)
    best0, train0, held0 = out[0]
    assert best0 == 0  # chosen on folds 1 and 2, where setting 1 is worse
    assert held0.motp_m == pytest.approx(0.06)  # reported on fold 0 with setting 0
    assert train0.frames == 200  # the two other folds pooled
    # misses weigh in the score: 1 % of misses = 5 mm of MOTP
    scores = [[score(0.060, misses=2)] * 3, [score(0.065)] * 3]
    assert [b for b, _, _ in select_and_report(scores)] == [1, 1, 1]


@dataclass(frozen=True)
class Fake:
    """A 'tracker' whose estimate is the truth shifted by offset_m, except in scans 60-79,
    where a setting with gain_m != 0 adds gain_m (a slice-specific trap)."""

    offset_m: float = 0.0
    gain_m: float = 0.0


def test_score_grid_reports_held_out_figures_of_settings_chosen_elsewhere():
    n = 100
    annotated = np.arange(0, n, 1)
    truth = np.column_stack((np.linspace(1.0, 2.0, n), np.zeros(n)))

    def factory(p: Fake):
        def run_slice(lo: int, hi: int):
            est = []
            for k in range(lo, hi):
                bias = p.offset_m + (p.gain_m if 60 <= k < 80 else -p.gain_m)
                est.append(truth[k] + (bias, 0.0))
            return est, [1] * (hi - lo)

        return run_slice

    settings = grid({"offset_m": [0.02, 0.05], "gain_m": [0.0, -0.015]})
    assert len(settings) == 4
    folds = contiguous_folds(annotated, n, 5)
    scores = score_grid(factory, Fake(), settings, folds, annotated, truth, workers=1)
    out = select_and_report(scores)
    # fold 3 (scans 60-79): the trap setting (0.02, -0.015) is best there (0.005 m) but worse
    # on the others (0.035 m); chosen on the others: (0.02, 0.0), reported 0.02 m on fold 3
    best3, _, held3 = out[3]
    assert settings[best3] == {"offset_m": 0.02, "gain_m": 0.0}
    assert held3.motp_m == pytest.approx(0.02)
    assert scores[settings.index({"offset_m": 0.02, "gain_m": -0.015})][3].motp_m == pytest.approx(
        0.005
    )
    assert all(h.misses == 0 and h.id_switches == 0 for _, _, h in out)
