"""The ROS-free emulator: robot, scanners, walker and world stepped at 1 kHz in one PyBullet
client. ``nodes/emulator`` wraps it for ROS; experiments and sim tests step it directly.

Per physics step (1 ms): base driver -> base pose; arm: q, dq -> controller update (eq. 1-3,
the C++ controller as ros_control would run it) + gravity compensation (the Franka's own) +
the person's hand force J^T F -> joint torques -> stepSimulation; the walker feels the
reaction. Scans are cast at their own rate only. See docs/emulator.md for the API.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pybullet as p

from adaptive_guide import robot_description as rd
from adaptive_guide.emulator.base_drive import BaseDrive
from adaptive_guide.emulator.config import EmulatorParams
from adaptive_guide.emulator.events import START, EventRecord, EventTimeline
from adaptive_guide.emulator.lidar import Lidar2D
from adaptive_guide.emulator.pedestrian import Pedestrian, PedestrianState
from adaptive_guide.emulator.robot import RobotSim
from adaptive_guide.emulator.scan import ScanData
from adaptive_guide.emulator.scenario import Scenario, load_scenario
from adaptive_guide.emulator.social_force import (
    Robot,
    SocialCrowd,
    SocialPedestrian,
    inside_any,
    rect_table,
)
from adaptive_guide.emulator.subjects import Subject, subject
from adaptive_guide.emulator.walker import Walker
from adaptive_guide.emulator.world import World
from adaptive_guide.geometry import Quat, YawFrame, rot2
from adaptive_guide.impedance_config import ImpedanceControllerParams, make_controller
from adaptive_guide.params import load_yaml

log = logging.getLogger("adaptive_guide.emulator")

SCAN_FRONT = "front"
SCAN_REAR = "rear"
#: the guided person's body disc and the arm capsule's radius [m] as the social pedestrians
#: avoid them (config/bringup.yaml's person_radius_m and arm_radius_m defaults)
GUIDED_PERSON_RADIUS_M = 0.22
ARM_RADIUS_M = 0.05


class Emulator:
    """Robot + walker + world in an injected PyBullet client, stepped from Python.

    client: a PyBullet physics client id (``p.connect(p.DIRECT)``, owned by the caller, empty).
    scenario: a Scenario, a scenario name (config/scenarios/<name>.yaml) or None (params').
    subject_id: 1..12, 0 for no walker, None for params'. Same seed -> same trajectory.
    """

    def __init__(
        self,
        client: int,
        params: EmulatorParams | None = None,
        scenario: Scenario | str | Path | None = None,
        subject_id: int | None = None,
        seed: int | None = None,
        walker_subject: Subject | None = None,
    ):
        self.params = prm = params or EmulatorParams()
        self.cid = client
        self.seed = prm.seed if seed is None else seed
        if scenario is None:
            scenario = prm.scenario
        self.scenario = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        self.dt = 1.0 / prm.rates.physics_rate_hz
        self.time = 0.0
        self.steps = 0
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=client)
        p.setTimeStep(self.dt, physicsClientId=client)
        # the order of the set-up fixes the PyBullet body ids (the scans' hit_ids) and the
        # draws from the seeded generators: keep it for bit-identical trajectories
        self._init_robot()
        self.world = World(client, self.scenario)
        self._init_scanners()
        self._init_pedestrians()
        self._init_walker(prm.subject_id if subject_id is None else subject_id, walker_subject)
        self._update_legs()
        self._init_events()

    # ================================================================ set-up helpers
    def _init_robot(self) -> None:
        """The robot at the scenario's start, its controller (1 kHz, in the physics loop) at
        the default posture with the equilibrium there, and the base driver."""
        prm = self.params
        self.robot = RobotSim(self.cid)
        ctrl_path = Path(prm.arm.controller_config)
        if not ctrl_path.is_absolute():
            ctrl_path = rd.PACKAGE_ROOT / ctrl_path
        self.ctrl_params = load_yaml(ImpedanceControllerParams, ctrl_path)
        self.controller = make_controller(self.ctrl_params)
        self.controller.reset_equilibrium(rd.DEFAULT_ARM_POSTURE)
        self.controller.set_nullspace_posture(rd.DEFAULT_ARM_POSTURE)
        self._last_equilibrium_odom: tuple[float, float, float] | None = None
        self._rot_stiffness = list(self.ctrl_params.rotational_stiffness_nm_per_rad)
        st = self.scenario.start
        self.base = BaseDrive(prm.base, st.x_m, st.y_m, st.yaw_rad)
        self.robot.set_base_pose(self.base.x, self.base.y, self.base.yaw)
        self.arm0 = self.robot.frames[rd.ARM_BASE_LINK]  # arm_link0 in base_link
        self._q, self._dq = self.robot.joint_states()
        self._tau = [0.0] * 7
        self._f_ee_arm = (0.0, 0.0, 0.0)
        self._gravity_comp = prm.arm.gravity_compensation
        self._joint_damping = prm.arm.joint_damping_nms_per_rad

    def _init_scanners(self) -> None:
        """The two scanners (one noise generator seeded by the seed) and their schedule."""
        lidar = self.params.lidar
        rng = np.random.default_rng([self.seed, 17])
        near_pass = lidar.map_near_pass_m if self.world.map_box_count else 0.0
        self.lidars = {
            name: Lidar2D(self.cid, lidar, frame, self.robot.frames[frame], rng, near_pass)
            for name, frame in ((SCAN_FRONT, rd.FRONT_LASER), (SCAN_REAR, rd.REAR_LASER))
        }
        self._scan_period = 1.0 / lidar.rate_hz
        # the rear scanner is half a period out of phase, as two free-running devices are
        self._next_scan = {SCAN_FRONT: self._scan_period, SCAN_REAR: 1.5 * self._scan_period}
        self.last_scans: dict[str, ScanData] = {}
        self._new_scans: list[ScanData] = []

    def _init_pedestrians(self) -> None:
        """The scenario's pedestrians, each with two leg bodies in the world; the social ones
        are moved together by one SocialCrowd every ``social_force.step_s``. A pedestrian whose
        start waypoint is inside a wall or box is left out (a warning names it)."""
        self.pedestrians: list[tuple[Pedestrian | SocialPedestrian, tuple[int, int]]] = []
        social: list[SocialPedestrian] = []
        rects = rect_table(self.world.boxes)
        for i, spec in enumerate(self.scenario.pedestrians):
            name = f"pedestrian_{i}"
            if inside_any(spec.waypoints_m[0], rects):
                log.warning(
                    "scenario %s: %s (pedestrians[%d]) starts at %s inside a wall or box: left "
                    "out", self.scenario.name, name, i, spec.waypoints_m[0],
                )  # fmt: skip
                continue
            ped = (SocialPedestrian if spec.social else Pedestrian)(
                [tuple(w) for w in spec.waypoints_m],
                spec.speed_mps,
                spec.loop,
                spec.start_delay_s,
                spec.leg_radius_m,
                spec.leg_separation_m,
                wait_s=spec.wait_s,
                body_radius_m=spec.body_radius_m,
                name=name,
            )
            legs = (self.world.add_leg(spec.leg_radius_m), self.world.add_leg(spec.leg_radius_m))
            self.pedestrians.append((ped, legs))
            if spec.social:
                social.append(ped)
        sf = self.scenario.social_force
        self.crowd = SocialCrowd(social, self.world.boxes, sf) if social else None
        # the pedestrians' time origin [s] sim: the event clock's (start_event_clock); None
        # holds every pedestrian at its first waypoint
        self._ped_origin_s: float | None = 0.0
        # the social force's fixed step, in whole physics steps
        self._social_every = max(1, int(round(sf.step_s / self.dt)))

    def _init_walker(self, sid: int, walker_subject: Subject | None) -> None:
        """The walker (subject ``sid``, or ``walker_subject``; none for 0) and its leg bodies."""
        self.walker: Walker | None = None
        self._walker_legs: tuple[int, int] | None = None
        if walker_subject is not None or sid:
            subj = walker_subject or subject(sid)
            self.walker = self._place_walker(subj, self.params.walker_holds_handle)
            self._walker_legs = (
                self.world.add_leg(subj.leg_radius_m),
                self.world.add_leg(subj.leg_radius_m),
            )

    def _init_events(self) -> None:
        """The scenario's fault-event timeline (None without events: nothing is added to the
        physics step then). It draws nothing from the seeded generators."""
        self.faults: EventTimeline | None = None
        self.travelled_m = 0.0  # the base's path length since the start [m] (with events)
        self.event_records: list[EventRecord] = []  # every start and end, in order
        self._records_read = 0
        if self.scenario.events:
            self.faults = EventTimeline(self.scenario.events)
            self._odo_xy = (self.base.x, self.base.y)

    def _place_walker(self, subj: Subject, holding: bool) -> Walker:
        """The walker placed so that its relaxed hand is at the handle."""
        ee = self.ee_position_odom()
        yaw = self.base.yaw
        rx, ry = rot2(subj.hand_reach_m, subj.hand_lateral_m, yaw)
        w = Walker(
            subj,
            ee[0] - rx,
            ee[1] - ry,
            yaw,
            seed=self.seed,
            holding=holding,
            stance_brace_per_weight=self.params.events.stance_brace_per_weight,
        )
        # the person holds the handle where it is: their relaxed hand height is the handle's
        w.hand_height_m = ee[2]
        return w

    def base_frame(self) -> YawFrame:
        """base_link in odom."""
        return YawFrame(self.base.x, self.base.y, 0.0, self.base.yaw)

    def arm0_frame(self) -> YawFrame:
        """arm_link0 in odom."""
        return self._in_odom(self.arm0)

    def _in_odom(self, frame: YawFrame) -> YawFrame:
        """A frame of the robot (given in base_link) in odom (its yaw the plain sum: see
        YawFrame.compose)."""
        return self.base_frame().compose(frame)

    # ================================================================ inputs
    def set_cmd_vel(self, vx: float, vy: float, wz: float) -> str | None:
        """Base velocity command in base_link [m/s, m/s, rad/s], stamped now (sim time).
        NaN/inf is dropped, over-limit clamped; the returned message says so (also logged)."""
        msg = self.base.command(vx, vy, wz, self.time)
        if msg:
            log.warning(msg)
        return msg

    def set_equilibrium(
        self, position: Sequence[float], quaternion_xyzw: Sequence[float], frame: str = "arm_link0"
    ) -> bool:
        """X̂_EE_des: a pose in arm_link0, base_link or odom (transformed into arm_link0 now).
        Returns False (and logs) for an unknown frame or a NaN/zero-quaternion pose."""
        pos = tuple(float(v) for v in position)
        quat = tuple(float(v) for v in quaternion_xyzw)
        if frame in ("odom", rd.BASE_LINK):
            f = self.arm0_frame() if frame == "odom" else self.arm0
            pos, quat = f.from_parent(pos), f.quat_from_parent(quat)
        elif frame != rd.ARM_BASE_LINK:
            log.warning("equilibrium pose in unknown frame %r dropped", frame)
            return False
        ok = self.controller.set_equilibrium(list(pos), list(quat))
        if not ok:
            log.warning("equilibrium pose %s %s rejected (NaN/inf or zero quaternion)", pos, quat)
        elif self.params.arm.motion_axes_frame == "odom":
            self._motion_in_odom(pos)
        return ok

    def _motion_in_odom(self, pos_arm0: tuple[float, float, float]) -> None:
        """Eq. 6 measured in odom: the equilibrium's displacement since the last set-point, in
        arm_link0 axes, for the controller's impedance tuning. In arm_link0, which the base
        carries, a handle that follows the path at a fixed offset hardly moves, and what does
        move is the lateral correction: a_x would turn sideways."""
        f = self.arm0_frame()
        pos_odom = f.to_parent(pos_arm0)
        last = self._last_equilibrium_odom
        self._last_equilibrium_odom = pos_odom
        if last is None:
            return
        a = f.from_parent(pos_odom)
        b = f.from_parent(last)
        self.controller.set_motion_direction([a[0] - b[0], a[1] - b[1], a[2] - b[2]])

    def set_stiffness(
        self, translational: Sequence[float], rotational: Sequence[float] | None = None
    ) -> bool:
        """k_x, k_y, k_z along the motion axes [N/m] (rotational [Nm/rad] stays unless given)."""
        rot = list(rotational) if rotational is not None else self._rot_stiffness
        ok = self.controller.set_stiffness([float(k) for k in translational], rot)
        if ok:
            self._rot_stiffness = rot
        else:
            log.warning("stiffness %s rejected (NaN/inf)", list(translational))
        return ok

    # ================================================================ stepping
    def step(
        self, duration_s: float | None = None, cmd_vel: Sequence[float] | None = None
    ) -> list[ScanData]:
        """Advance by duration_s (default one physics step), in whole physics steps.
        cmd_vel (vx, vy, wz), if given, is commanded first. Returns the scans taken."""
        if cmd_vel is not None:
            self.set_cmd_vel(*cmd_vel)
        n = 1 if duration_s is None else max(1, int(round(duration_s / self.dt)))
        self._new_scans = []
        for _ in range(n):
            self._physics_step()
        return self._new_scans

    def _physics_step(self) -> None:
        dt = self.dt
        base = self.base
        base.step(self.time, dt)
        # The base pose is pushed into PyBullet only before ray casts and distance queries
        # (_sync_base): nothing collides with the robot in the physics step and the fixed base
        # stays upright, so the arm's dynamics do not depend on where the base is.
        q, dq = self.robot.joint_states()
        ctrl = self.controller
        tau = ctrl.update(q, dq, dt)  # eq. 1-3 (gravity excluded)
        if self._gravity_comp:
            tau += ctrl.gravity_at(q)  # the Franka's own gravity compensation
        dq_a = np.asarray(dq)
        if self._joint_damping:
            tau -= self._joint_damping * dq_a
        pos_a, _ = ctrl.ee_pose()
        Jv = ctrl.jacobian()[:3]
        v_a = Jv @ dq_a
        walker = self.walker
        if walker is not None:
            # handle position and velocity in odom (the base moves kinematically)
            yaw = base.yaw + self.arm0.yaw
            c, s = math.cos(base.yaw), math.sin(base.yaw)
            ca, sa = math.cos(yaw), math.sin(yaw)
            ox, oy = self.arm0.x, self.arm0.y
            px, py, pz = float(pos_a[0]), float(pos_a[1]), float(pos_a[2])
            # arm_link0 offset in odom, then the ee relative to the base centre
            rx = c * ox - s * oy + ca * px - sa * py
            ry = s * ox + c * oy + sa * px + ca * py
            ee = (base.x + rx, base.y + ry, self.arm0.z + pz)
            vax, vay = float(v_a[0]), float(v_a[1])
            bvx, bvy, bw = base.world_velocity()
            ee_vel = (
                ca * vax - sa * vay + bvx - bw * ry,
                sa * vax + ca * vay + bvy + bw * rx,
                float(v_a[2]),
            )
            fx, fy, fz = walker.hand_force(ee, ee_vel)
            walker.step(dt, (fx, fy, fz))
            f_a = (ca * fx + sa * fy, -sa * fx + ca * fy, fz)
            tau += Jv.T @ f_a  # the hand's force acts on ee_link
        else:
            f_a = (0.0, 0.0, 0.0)
        tau_l = tau.tolist()
        self.robot.apply_torques(tau_l)
        p.stepSimulation(physicsClientId=self.cid)
        self.steps += 1
        self.time = self.steps * dt
        self._q, self._dq, self._tau = q, dq, tau_l
        self._f_ee_arm = f_a
        if self.faults is not None:
            self._advance_faults()
        if self.crowd is not None and self.steps % self._social_every == 0:
            self._step_social()
        for name, t_next in self._next_scan.items():
            if self.time + 1e-9 >= t_next:
                self._next_scan[name] = t_next + self._scan_period
                self._scan(name)

    # ================================================================ fault events
    def _advance_faults(self) -> None:
        """The base's odometer, then the timeline; a starting walker event acts at once."""
        x, y = self.base.x, self.base.y
        self.travelled_m += math.hypot(x - self._odo_xy[0], y - self._odo_xy[1])
        self._odo_xy = (x, y)
        w = self.walker
        records = self.faults.step(
            self.time,
            self.travelled_m,
            None if w is None else w.holding,
            w is not None and w.side_stepping,
        )
        for rec in records:
            self.event_records.append(rec)
            log.info("fault event %s %s at %.3f s sim, %.2f m", rec.kind, rec.phase, rec.t_s,
                     rec.travelled_m)  # fmt: skip
            if rec.phase == START:
                self._apply_to_walker(self.faults.events[rec.index])

    def _apply_to_walker(self, ev) -> None:
        """A walker event (let_go, regrasp, stop/resume_walking, step_aside) on the walker."""
        w, ep = self.walker, self.params.events
        if ev.kind not in ("let_go", "regrasp", "stop_walking", "resume_walking", "step_aside"):
            return
        if w is None:
            log.warning("fault event %s: no walker in this run, nothing to do", ev.kind)
        elif ev.kind == "let_go":
            w.let_go(ev.keep_walking)
        elif ev.kind == "regrasp":
            w.request_regrasp(ep.regrasp_reach_m, ep.regrasp_search_m, ep.regrasp_speed_mps)
        elif ev.kind in ("stop_walking", "resume_walking"):
            w.walking = ev.kind == "resume_walking"
        else:
            w.start_side_step(ev.distance_m, ep.step_aside_speed_mps)

    def start_event_clock(self, t_s: float | None) -> None:
        """Where the events' at_s clock and the pedestrians' time start [s] sim (None: held
        until called again; the pedestrians stand at their first waypoints meanwhile); the
        in-process default is 0, the emulator's start. Pedestrian start_delay_s, pauses and
        the oblivious walk's timing count from it."""
        if self.faults is not None:
            self.faults.origin_s = t_s
        self._ped_origin_s = t_s

    def pedestrian_time(self) -> float:
        """The pedestrians' clock [s]: sim time since their origin (0 while it is held)."""
        return 0.0 if self._ped_origin_s is None else self.time - self._ped_origin_s

    def new_event_records(self) -> list[EventRecord]:
        """The event records since the last call (the node publishes them)."""
        out = self.event_records[self._records_read :]
        self._records_read = len(self.event_records)
        return out

    # ================================================================ social pedestrians
    def _step_social(self) -> None:
        """One step of the social force (the step just ended): the social pedestrians avoid
        the base rectangle, the arm (arm_link0 to ee_link), the guided person, the other
        pedestrians and the walls and boxes."""
        dt = self._social_every * self.dt
        if self._ped_origin_s is None:
            return  # held at their first waypoints
        t = self.pedestrian_time()
        base = self.base
        bvx, bvy, _ = base.world_velocity()
        a0 = self.arm0_frame()
        ee = self.ee_position_odom()
        w = self.walker
        person = None if w is None else (w.x, w.y, w.vx, w.vy, GUIDED_PERSON_RADIUS_M)
        robot = Robot(
            base.x, base.y, base.yaw, 0.5 * rd.BASE_LENGTH_M, 0.5 * rd.BASE_WIDTH_M, bvx, bvy,
            (a0.x, a0.y, ee[0], ee[1]), ARM_RADIUS_M, person,
        )  # fmt: skip
        oblivious = [
            ped.pedestrian_state(t) for ped, _ in self.pedestrians
            if isinstance(ped, Pedestrian)
        ]  # fmt: skip
        others = np.array([(o.x, o.y, o.vx, o.vy, o.body_radius_m) for o in oblivious])
        others = others.reshape(-1, 5)
        self.crowd.step(t - dt, dt, robot, others)

    def pedestrian_states(self) -> list[PedestrianState]:
        """Every pedestrian now (ground truth in odom, scenario order, those left out
        skipped): name ``pedestrian_<i>``, body centre, heading, velocity, body radius, legs."""
        t = self.pedestrian_time()
        return [ped.pedestrian_state(t) for ped, _ in self.pedestrians]

    def _sync_base(self) -> None:
        self.robot.set_base_pose(self.base.x, self.base.y, self.base.yaw)

    def _update_legs(self) -> None:
        if self.walker is not None and self._walker_legs is not None:
            for body, (x, y) in zip(self._walker_legs, self.walker.legs(), strict=True):
                self.world.move_leg(body, x, y)
        t = self.pedestrian_time()
        for ped, bodies in self.pedestrians:
            for body, (x, y) in zip(bodies, ped.legs(t), strict=True):
                self.world.move_leg(body, x, y)

    def _scan(self, name: str) -> None:
        self._sync_base()
        self._update_legs()
        lidar = self.lidars[name]
        scan = lidar.scan(self._in_odom(lidar.mount), self.time)
        self.last_scans[name] = scan
        self._new_scans.append(scan)

    # ================================================================ outputs
    def get_scan(self, name: str = SCAN_FRONT, fresh: bool = False) -> ScanData:
        """The latest scan of "front" or "rear"; fresh=True casts one now (at self.time)."""
        if fresh or name not in self.last_scans:
            self._scan(name)
        return self.last_scans[name]

    def base_pose(self) -> tuple[float, float, float]:
        """(x, y, yaw) of base_link in odom [m, rad] (odom = the start's world frame)."""
        return self.base.x, self.base.y, self.base.yaw

    def base_velocity(self) -> tuple[float, float, float]:
        """(vx, vy, wz) of base_link in base_link [m/s, rad/s]."""
        return self.base.vx, self.base.vy, self.base.wz

    def joint_states(self) -> tuple[tuple[str, ...], list[float], list[float], list[float]]:
        """Arm joint names, positions [rad], velocities [rad/s], commanded torques [Nm]."""
        return rd.ARM_JOINTS, list(self._q), list(self._dq), list(self._tau)

    def ee_pose(self) -> tuple[tuple[float, float, float], Quat]:
        """Measured ee_link pose in arm_link0 (position [m], quaternion xyzw)."""
        pos, quat = self.controller.forward_kinematics(self._q)
        return tuple(float(v) for v in pos), tuple(float(v) for v in quat)

    def ee_position_odom(self) -> tuple[float, float, float]:
        pos, _ = self.controller.forward_kinematics(self._q)
        return self.arm0_frame().to_parent(tuple(float(v) for v in pos))

    def ee_wrench(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """External wrench at ee_link (the person's hand): force [N], torque [Nm], in the axes
        of arm_link0 (as a Franka's O_F_ext_hat_K); the hand transmits no torque."""
        return tuple(float(v) for v in self._f_ee_arm), (0.0, 0.0, 0.0)

    def human_pose(self) -> tuple[float, float, float] | None:
        """Ground-truth walker pose (pelvis x, y, heading) in odom, None without a walker."""
        return None if self.walker is None else self.walker.pose()

    def human_legs(self) -> tuple[tuple[float, float], tuple[float, float]] | None:
        """Ground-truth (left, right) leg centres at scan height in odom."""
        return None if self.walker is None else self.walker.legs()

    def static_frames(self) -> dict[str, YawFrame]:
        """base_link -> arm_link0, front_laser, rear_laser (from the URDF)."""
        return dict(self.robot.frames)

    def min_clearance(self, max_distance_m: float = 1.0) -> float:
        """Smallest distance [m] between the robot (base and arm) and any static obstacle,
        capped at max_distance_m (negative = penetration, i.e. a collision)."""
        self._sync_base()
        best = max_distance_m
        for ob in self.world.obstacles:
            pts = p.getClosestPoints(self.robot.body, ob, max_distance_m, physicsClientId=self.cid)
            for pt in pts:
                best = min(best, pt[8])
        return best

    def walker_clearance(self, max_distance_m: float = 1.0) -> float:
        """Smallest distance [m] between the walker's legs (at scan height, now) and any static
        obstacle or the robot, capped at max_distance_m (negative = contact); the walker's
        body is not simulated physically, so this is how its collisions are counted."""
        if self._walker_legs is None:
            return max_distance_m
        self._sync_base()
        self._update_legs()
        best = max_distance_m
        for leg in self._walker_legs:
            for ob in (*self.world.obstacles, self.robot.body):
                for pt in p.getClosestPoints(leg, ob, max_distance_m, physicsClientId=self.cid):
                    best = min(best, pt[8])
        return best
