"""CLEAR-MOT-style figures for one tracked person against annotations (Bernardin &
Stiefelhagen 2008), as the leg_tracker benchmark (Leigh et al., ICRA 2015) uses them.

Per annotated frame: an estimate within the match threshold (0.75 m) is a match (its distance
enters MOTP); no estimate is a miss; an estimate beyond the threshold is a false positive and a
miss. Rates are per annotated frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

MATCH_THRESHOLD_M = 0.75


@dataclass(frozen=True)
class ClearMot:
    frames: int
    matches: int
    misses: int
    false_positives: int
    motp_m: float  # mean distance of the matches [m] (NaN with no match)

    @property
    def miss_rate(self) -> float:
        return self.misses / self.frames if self.frames else float("nan")

    @property
    def fp_rate(self) -> float:
        return self.false_positives / self.frames if self.frames else float("nan")

    @property
    def mota(self) -> float:
        return 1.0 - (self.misses + self.false_positives) / self.frames if self.frames else 0.0


def clear_mot(
    estimates: Sequence[np.ndarray | None],
    truths: Sequence[np.ndarray],
    threshold_m: float = MATCH_THRESHOLD_M,
) -> ClearMot:
    """estimates[k] (2,) or None, truths[k] (2,), one pair per annotated frame [m]."""
    dists: list[float] = []
    misses = fps = 0
    for est, gt in zip(estimates, truths, strict=True):
        if est is None:
            misses += 1
            continue
        d = float(np.hypot(*(np.asarray(est) - np.asarray(gt))))
        if d <= threshold_m:
            dists.append(d)
        else:
            misses += 1
            fps += 1
    motp = float(np.mean(dists)) if dists else float("nan")
    return ClearMot(len(truths), len(dists), misses, fps, motp)
