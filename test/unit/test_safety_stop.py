"""The stop and the resume through the chain the base really follows: the supervisor's limit
(50 Hz) -> VirtualTorquesStep (eqs. 22-24, 50 Hz) -> BaseAdmittanceStep (eq. 12, 100 Hz), with
the shipped YAMLs. Figures quoted in docs/safety.md."""

from __future__ import annotations

from dataclasses import replace

import pytest

from adaptive_guide.geometry import Pose2D
from adaptive_guide.guidance.base_admittance import BaseAdmittanceParams
from adaptive_guide.guidance.steps import BaseAdmittanceStep, VirtualTorquesStep
from adaptive_guide.guidance.virtual_torques import VirtualTorquesParams
from adaptive_guide.params import load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT
from adaptive_guide.safety import SafetySupervisor, SafetySupervisorParams

CFG = PACKAGE_ROOT / "config"
SP = replace(load_yaml(SafetySupervisorParams, CFG / "safety_supervisor.yaml"), sources=[])
VT = replace(
    load_yaml(VirtualTorquesParams, CFG / "virtual_torques.yaml"), require_alpha_limit=True
)
BA = load_yaml(BaseAdmittanceParams, CFG / "base_admittance.yaml")
TS = BA.sample_time_s


def simulate(alpha_b: float, e_stop_s: float, release_s: float, end_s: float):
    """v_x [m/s] per base_admittance period; the target stays 2 m ahead, the tracker tracks."""
    sup, vt, adm = SafetySupervisor(SP), VirtualTorquesStep(VT), BaseAdmittanceStep(BA)
    sup.on_tracker_status(0.0, "tracking")
    every = round(1.0 / (50.0 * TS))
    vs = []
    for k in range(round(end_s / TS)):
        t = k * TS
        if k % every == 0:
            if abs(t - e_stop_s) < TS / 2 or abs(t - release_s) < TS / 2:
                sup.on_e_stop(t, t < release_s)
            limit = sup.step(t).alpha_limit
            vt.on_alpha_limit(t, limit)
            adm.on_alpha_limit(t, limit)  # the brake at limit 0 (base_admittance's stop)
            vt.on_target(t, Pose2D(2.0, 0.0, 0.0), "base_link")
            vt.on_alpha(t, alpha_b)
            adm.on_virtual_torques(t, vt.step(t), "base_link")
        vs.append(float(adm.step(t)[0]))
    return vs


def first(vs, pred, from_s: float) -> float:
    k0 = round(from_s / TS)
    return next(k for k in range(k0, len(vs)) if pred(vs[k])) * TS - from_s


@pytest.mark.parametrize("alpha_b, v_walk, stop_s", [(0.55, 0.275, 0.15), (1.0, 0.5, 0.30)])
def test_a_stop_brings_the_base_below_5_cm_s_with_bounded_deceleration(alpha_b, v_walk, stop_s):
    vs = simulate(alpha_b, e_stop_s=6.0, release_s=100.0, end_s=10.0)
    k0 = round(6.0 / TS)
    assert vs[k0 - 1] == pytest.approx(v_walk, rel=1e-3)  # walking at α_B F / D
    # below 0.05 m/s within 0.5 s from the study's walking speed (α_B ~ 0.55) and from the
    # chain's top speed (α_B = 1): the limit falls in one 0.02 s cycle, then base_admittance's
    # brake at 1.5 m/s^2 (without the brake eq. 10's tail under the 1 m/s^2 bound took 0.49 /
    # 0.67 s)
    assert first(vs, lambda v: v < 0.05, 6.0) == pytest.approx(stop_s, abs=0.015)
    decel = [(vs[k - 1] - vs[k]) / TS for k in range(k0, len(vs))]
    assert max(decel) <= BA.stop_deceleration[0] + 1e-9  # never harder than the brake's bound
    assert min(decel) >= -1e-6  # monotone: no overshoot, no bounce
    assert vs[-1] == 0.0


def test_after_the_release_the_walk_resumes_within_3_s_without_a_jerk():
    vs = simulate(0.55, e_stop_s=6.0, release_s=9.0, end_s=14.0)
    assert vs[round(8.98 / TS)] < 1e-4  # at rest (eq. 12's tail: exactly 0 below 1e-6 m/s)
    assert first(vs, lambda v: v > 0.05, 9.0) < 0.6
    assert first(vs, lambda v: v > 0.95 * 0.275, 9.0) < 3.0
    acc = [(vs[k] - vs[k - 1]) / TS for k in range(round(9.0 / TS), len(vs))]
    assert max(acc) < 0.6  # the limit's 0.5 /s ramp: gentler than the 1 m/s^2 bound
