"""Controller demonstration (headless PyBullet): what the impedance tuning does for a guided hand.

1. The equilibrium of the handle moves 10 cm along the walking direction (the arm base's x): the
   stiffness ellipsoid turns to follow it (a_x along the motion, eqs. 5-8).
2. A person pulls the handle sideways with 10 N. With the paper's compliant lateral profile
   (k_y = 100 N/m) the handle yields ~10 cm; with the stiff profile that the adaptive pulling
   raises when the person veers (k_y = 1000 N/m) it yields ~1 cm. Along a_x it stays stiff.

Prints a summary and writes runs/<run-id>/controller_demo.json and controller_demo.png.
Usage: python -m adaptive_guide.demo_controller [--out runs]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from adaptive_guide.arm_sim import TorqueControlledArm
from adaptive_guide.impedance_config import ImpedanceControllerParams, make_controller

FORCE_N = 10.0


def run_profile(pb, k_y: float) -> dict:
    cid = pb.connect(pb.DIRECT)
    try:
        ctrl = make_controller(
            ImpedanceControllerParams(translational_stiffness_n_per_m=[1000.0, k_y, 500.0])
        )
        arm = TorqueControlledArm(pb, cid, ctrl)
        s0 = arm.state()
        ctrl.reset_equilibrium(s0.q)
        trace = []
        # 1. the equilibrium walks 10 cm along the arm base's x in 1 s
        for i in range(1, 1001):
            ctrl.set_equilibrium(s0.ee_position + [0.10 * i / 1000, 0, 0], s0.ee_quaternion_xyzw)
            arm.step()
            trace.append(arm.state().ee_position - s0.ee_position)
        trace += [s.ee_position - s0.ee_position for s in arm.run(1.0)]
        axes = np.asarray(ctrl.motion_axes())
        eq = s0.ee_position + [0.10, 0, 0]
        _, R = arm.arm_base_pose_world()
        result = {"k_y_n_per_m": k_y, "motion_axes_columns": axes.round(6).tolist()}
        # 2. a sideways pull (a_y), then a pull along the motion (a_x)
        for name, direction in (("lateral", [0, 1, 0]), ("along_motion", [1, 0, 0])):
            arm.external_force_world = R @ (FORCE_N * np.asarray(direction, float))
            states = arm.run(2.5)
            arm.external_force_world = np.zeros(3)
            trace += [s.ee_position - s0.ee_position for s in states]
            trace += [s.ee_position - s0.ee_position for s in arm.run(1.5)]
            d = np.mean([s.ee_position for s in states[-500:]], axis=0) - eq
            result[f"{name}_displacement_m"] = float(np.dot(d, direction))
        result["trace_m"] = np.asarray(trace)[::10].round(5).tolist()
        return result
    finally:
        pb.disconnect(cid)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs", help="folder of run folders")
    args = parser.parse_args(argv)
    import pybullet as pb

    run_dir = Path(args.out) / time.strftime("%Y%m%d-%H%M%S-controller-demo")
    run_dir.mkdir(parents=True, exist_ok=True)
    profiles = [run_profile(pb, k_y) for k_y in (100.0, 1000.0)]

    print("Cartesian impedance controller, 1 kHz torque control in PyBullet (DIRECT)")
    print(f"  equilibrium moved 10 cm along the arm base x; then a {FORCE_N:.0f} N pull")
    a_x = profiles[0]["motion_axes_columns"]
    print(f"  motion axis a_x after the move: {np.asarray(a_x)[:, 0].round(3).tolist()}")
    print("  k_y [N/m]   sideways yield [m] (F/k_y)   yield along a_x [m] (F/k_x = 0.010)")
    for p in profiles:
        print(
            f"  {p['k_y_n_per_m']:8.0f}   {p['lateral_displacement_m']:8.4f} "
            f"({FORCE_N / p['k_y_n_per_m']:.3f})            {p['along_motion_displacement_m']:8.4f}"
        )
    print("  -> compliant sideways when k_y is low (the person may deviate a little), stiff")
    print("     when the adaptive pulling raises k_y; always stiff along the walking direction.")

    report = {"demo": "controller", "force_n": FORCE_N, "profiles": profiles}
    (run_dir / "controller_demo.json").write_text(json.dumps(report, indent=1))
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 3.5))
        for p in profiles:
            tr = np.asarray(p["trace_m"])
            t = np.arange(len(tr)) * 0.01
            ax.plot(t, tr[:, 1], label=f"y (k_y = {p['k_y_n_per_m']:.0f} N/m)")
            ax.plot(t, tr[:, 0], "--", label=f"x (k_y = {p['k_y_n_per_m']:.0f} N/m)")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("handle displacement [m]")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(run_dir / "controller_demo.png", dpi=120)
    except ImportError:
        pass
    print(run_dir)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
