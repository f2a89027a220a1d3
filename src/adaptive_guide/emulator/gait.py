"""Alternating bipedal gait: cadence and step length from walking speed, leg positions.

Cadence and step length follow the walk ratio WR = step length / cadence, which healthy adults
keep nearly constant over walking speeds (Sekiya & Nagasaki 1998, Gait & Posture 7:225; WR
about 0.0055-0.0068 m per step/min, larger for taller people). With cadence c = 60 f [step/min]
and v = L f:  f = sqrt(v / (60 WR)),  L = 60 WR f.  At 1.0 m/s and WR = 0.0062 this gives
1.64 steps/s and 0.61 m steps, in the range of measured gait.
ROS-free and pybullet-free.
"""

from __future__ import annotations

import math


def step_frequency_hz(speed_mps: float, walk_ratio_m_per_spm: float) -> float:
    """Steps per second at a forward walking speed (0 when standing)."""
    if speed_mps <= 0.0:
        return 0.0
    return math.sqrt(speed_mps / (60.0 * walk_ratio_m_per_spm))


def step_length_m(speed_mps: float, walk_ratio_m_per_spm: float) -> float:
    """Step length [m] at a forward speed: L = 60 WR f."""
    return 60.0 * walk_ratio_m_per_spm * step_frequency_hz(speed_mps, walk_ratio_m_per_spm)


def leg_offsets(phase_steps: float, step_len_m: float, height_scale: float) -> tuple[float, float]:
    """Longitudinal offsets [m] of the (left, right) leg from the pelvis at the scan height.

    phase_steps counts steps (one gait cycle = 2 steps). The stance foot moves backwards from
    +L/2 to -L/2 relative to the pelvis during its step; the swing foot comes forward from -L/2
    to +L/2 on a cosine profile. The leg is a pendulum about the hip, so at height h a leg is
    displaced by the foot's offset times height_scale = 1 - h / leg_length.
    """
    u = phase_steps % 2.0
    half = 0.5 * step_len_m

    def one(w: float) -> float:
        if w < 1.0:  # stance
            return half - step_len_m * w
        return -half + step_len_m * 0.5 * (1.0 - math.cos(math.pi * (w - 1.0)))

    return one(u) * height_scale, one((u + 1.0) % 2.0) * height_scale
