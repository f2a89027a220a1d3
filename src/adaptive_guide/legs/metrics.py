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


def identity_switches(
    track_ids: Sequence[int],
    estimates: Sequence[np.ndarray | None],
    truths: Sequence[np.ndarray],
    threshold_m: float = MATCH_THRESHOLD_M,
) -> int:
    """CLEAR-MOT identity switches of the one annotated person: how often the track matched to
    them (estimate within threshold_m) is another track than at their previous match.
    track_ids[k]: the tracker's id of the estimate of frame k (a re-lock is a new id)."""
    switches, last = 0, None
    for tid, est, gt in zip(track_ids, estimates, truths, strict=True):
        if est is None or np.hypot(*(np.asarray(est) - np.asarray(gt))) > threshold_m:
            continue
        if last is not None and tid != last:
            switches += 1
        last = tid
    return switches
