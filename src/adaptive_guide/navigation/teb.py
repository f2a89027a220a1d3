"""Timed elastic band (TEB) local planner for the omnidirectional base (Rösmann et al. 2015).

The band is a sequence of poses s_i = (x_i, y_i, theta_i), i = 0..n-1, with time intervals
dT_i between consecutive poses. s_0 is the robot's current pose and s_{n-1} the local goal (the
global path at ``horizon_m``); both stay fixed. The free poses and all dT_i are optimised as a
sparse nonlinear least-squares problem (Levenberg-Marquardt as g2o in TEB, or
scipy.optimize.least_squares' TRF with ``solver: trf``), minimising

- time: sum dT_i^2 (TEB's time-optimal term);
- velocity and acceleration limits: penalty(|v| - v_max), in the frame of the pose, per axis
  (x forward/backward, y lateral, yaw); accelerations include the robot's current velocity
  (start) and, at the final goal, the stop;
- smoothness: lateral motion in the pose's frame (the person is behind the handle, so the base
  should move along its x) and the segment lengths (shortest path);
- via-points: each pose is drawn to the nearest point of the global path (TEB's
  weight_viapoint), which the global planner keeps centred in the free space;
- clearance: the base as circles (GuidedFootprint.base_circles) keeps ``min_obstacle_dist_m``
  from the costmap's obstacles (a distance field) and ``dynamic_obstacle_dist_m`` from moving
  obstacles predicted at constant velocity to the time of each pose, t_i = sum_{k<i} dT_k
  (TEB's include_dynamic_obstacles, on here); the guided person, who reaches the band's poses
  (D2 + D3) of arc later, is checked against them at the same predicted times.

Each penalty term is one block of residuals over a few neighbouring variables (one
``TebPlanner._*_term(s)`` helper each); its Jacobian is evaluated blockwise by vectorised
finite differences and assembled (:class:`_Problem`). As in
TEB, the times t_i used for the moving obstacles are frozen during one inner solve and updated
in the outer iterations, where the band is also resized (dT near ``dt_ref_s``). The solution is
kept and warm-starts the next cycle (pruned to the robot's new pose, new local goal).
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares
from scipy.sparse import csr_matrix

from adaptive_guide.geometry import wrap_angle
from adaptive_guide.navigation.people import PredictedPerson
from adaptive_guide.params import param


@dataclass(frozen=True)
class TebParams:
    """Local planner parameters (TEB's names where they exist; SI units)."""

    horizon_m: float = param(3.0, lo=0.3, hi=20.0)  # local goal distance along the global path
    dt_ref_s: float = param(0.3, lo=0.02, hi=2.0)
    dt_hysteresis_s: float = param(0.1, lo=0.0, hi=1.0)
    min_samples: int = param(3, lo=3, hi=100)
    max_samples: int = param(40, lo=3, hi=500)
    max_vel_x_mps: float = param(0.5, lo=0.01, hi=5.0)
    max_vel_x_backwards_mps: float = param(0.1, lo=0.0, hi=5.0)
    max_vel_y_mps: float = param(0.3, lo=0.0, hi=5.0)
    max_vel_theta_rps: float = param(0.8, lo=0.01, hi=10.0)
    acc_lim_x_mps2: float = param(0.5, lo=0.01, hi=20.0)
    acc_lim_y_mps2: float = param(0.5, lo=0.01, hi=20.0)
    acc_lim_theta_rps2: float = param(1.0, lo=0.01, hi=50.0)
    # from the base circles; margin for the guidance, which chases a target D1 = 1 m ahead and
    # so cuts the band's corners by ~0.1 m
    min_obstacle_dist_m: float = param(0.25, lo=0.0, hi=5.0)
    dynamic_obstacle_dist_m: float = param(0.30, lo=0.0, hi=5.0)
    dynamic_obstacle_range_m: float = param(5.0, lo=0.0, hi=50.0)
    max_dynamic_obstacles: int = param(4, lo=0, hi=50)
    include_dynamic_obstacles: bool = True
    penalty_epsilon: float = param(0.05, lo=0.0, hi=1.0)
    weight_max_vel: float = param(10.0, lo=0.0)
    weight_acc_lim: float = param(1.0, lo=0.0)
    weight_optimaltime: float = param(1.0, lo=0.0)
    weight_lateral: float = param(5.0, lo=0.0)
    weight_shortest_path: float = param(0.1, lo=0.0)
    weight_viapoint: float = param(2.0, lo=0.0)  # attraction to the global path
    weight_obstacle: float = param(1000.0, lo=0.0)
    weight_dynamic_obstacle: float = param(1000.0, lo=0.0)
    no_outer_iterations: int = param(2, lo=1, hi=20)
    no_inner_iterations: int = param(4, lo=1, hi=100)  # LM iterations (trf: max_nfev)
    n_base_circles: int = param(3, lo=1, hi=10)
    # "lm": sparse Levenberg-Marquardt (g2o's method in TEB, sparse LU of J^T J + lambda D);
    # "trf": scipy.optimize.least_squares (TRF, lsmr on the sparse Jacobian), slower here
    solver: str = "lm"

    def __post_init__(self) -> None:
        if self.solver not in ("lm", "trf"):
            raise ValueError(f"solver must be 'lm' or 'trf', got {self.solver!r}")
        if self.max_samples < self.min_samples:
            raise ValueError("max_samples < min_samples")


@dataclass
class DynamicObstacle:
    """A moving obstacle: position [m], velocity [m/s] (constant) and radius [m], the radius
    inflated at prediction time t [s] by ``n_sigma * min(sigma0_m + sigma_growth_mps t,
    sigma_max_m)`` (a person's prediction uncertainty: people.PredictedPerson)."""

    x: float
    y: float
    vx: float
    vy: float
    radius: float
    sigma0_m: float = 0.0
    sigma_growth_mps: float = 0.0
    n_sigma: float = 0.0
    sigma_max_m: float = math.inf
    id: int = -1  # the person's id (-1: not a tracked person)

    @classmethod
    def from_person(cls, q: PredictedPerson, now_s: float) -> DynamicObstacle:
        """The person predicted to ``now_s`` [s] (the band's t = 0), its uncertainty too."""
        dt = max(now_s - q.stamp_s, 0.0)
        x, y, _ = q.at(dt)
        return cls(
            x,
            y,
            q.vx,
            q.vy,
            q.radius_m,
            q.sigma_m(dt),
            q.sigma_growth_mps,
            q.n_sigma,
            q.sigma_max_m,
            q.id,
        )

    def radius_at(self, t_s: np.ndarray) -> np.ndarray:
        """The inflated radius [m] at the prediction times ``t_s`` [s] (>= 0)."""
        sig = np.minimum(
            self.sigma0_m + self.sigma_growth_mps * np.maximum(t_s, 0.0), self.sigma_max_m
        )
        return self.radius + self.n_sigma * sig


@dataclass
class Band:
    poses: np.ndarray  # (n, 3) x, y, yaw
    dts: np.ndarray  # (n - 1,) [s]
    info: dict = field(default_factory=dict)

    @property
    def times(self) -> np.ndarray:
        """Time of each pose from the start [s]."""
        return np.concatenate([[0.0], np.cumsum(self.dts)])


_POOL = None


def _one_blas_thread():
    """OpenBLAS threads on these ~100 x 100 products only spin (6x the CPU time measured on
    2 cores): run the optimisation single-threaded (threadpoolctl ships with scikit-learn)."""
    global _POOL
    try:
        if _POOL is None:
            from threadpoolctl import ThreadpoolController

            _POOL = ThreadpoolController()
        return _POOL.limit(limits=1, user_api="blas")
    except ImportError:  # pragma: no cover - without threadpoolctl: BLAS defaults
        return contextlib.nullcontext()


def _pen_sym(v, lim, eps):
    return np.maximum(np.abs(v) - (lim - eps), 0.0)


def _pen_asym(v, hi, lo, eps):
    return np.maximum(v - (hi - eps), 0.0) + np.maximum(-v - (lo - eps), 0.0)


class _Term:
    """A block of residuals f(L) over local variables L = F[idx] (m rows x k locals)."""

    def __init__(self, idx: np.ndarray, q: int, fn: Callable[..., np.ndarray], aux=()):
        self.idx = idx
        self.q = q
        self.fn = fn
        self.aux = tuple(aux)  # per-row data (first axis = rows), passed to fn after L


def _levenberg_marquardt(fun, jac, z0, lb, ub, max_iter: int):
    """Minimise 0.5 |fun(z)|^2 with bounds by projection: Levenberg-Marquardt steps
    (J^T J + lam I) dz = -J^T r (J assembled from the sparse blocks; n ~ 100, so the normal
    matrix is solved densely), lam
    adapted as in g2o (Nielsen's rule). Returns (z, cost, nfev)."""
    z = z0.copy()
    r = fun(z)
    cost = 0.5 * float(r @ r)
    nfev = 1
    lam = None
    nu = 2.0
    n = len(z)
    eye = np.eye(n)
    for _ in range(max_iter):
        converged = False
        J = jac(z)
        # rows of inactive penalties (most of the people clearances) are zero: leave them
        # out of the products (the same normal equations, to rounding)
        act = np.flatnonzero(J.any(axis=1)) if isinstance(J, np.ndarray) else slice(None)
        Ja = J[act]
        g = Ja.T @ r[act]
        if float(np.abs(g).max(initial=0.0)) < 1e-9:
            break
        H = Ja.T @ Ja  # n ~ 100: dense normal equations beat sparse LU's overhead
        if lam is None:
            lam = 1e-3 * max(float(H.diagonal().max()), 1e-9)
        for _try in range(6):
            try:
                step = np.linalg.solve(H + lam * eye, -g)
            except np.linalg.LinAlgError:  # pragma: no cover - damped H is positive definite
                lam *= nu
                continue
            z2 = np.clip(z + step, lb, ub)
            r2 = fun(z2)
            nfev += 1
            c2 = 0.5 * float(r2 @ r2)
            dz = z2 - z
            pred = -(g @ dz) - 0.5 * float(dz @ (H @ dz))  # predicted decrease
            if np.isfinite(c2) and c2 < cost:
                rho = (cost - c2) / max(pred, 1e-12)
                converged = cost - c2 <= 1e-6 * cost
                z, r, cost = z2, r2, c2
                lam *= max(1.0 / 3.0, 1.0 - (2.0 * min(rho, 1.0) - 1.0) ** 3)
                nu = 2.0
                break
            lam *= nu
            nu *= 2.0
        else:
            break  # no decrease in 6 tries: at a (local) minimum
        if converged:
            break
    return z, cost, nfev


def path_progress(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Arc length [m] of each point's closest point on ``polyline`` (K x 2, K >= 1), measured
    from its first vertex; a point behind the first vertex (before the first segment's start)
    gets a negative value, its distance behind it along that segment."""
    pts = np.asarray(points, float).reshape(-1, 2)
    poly = np.asarray(polyline, float).reshape(-1, 2)
    if len(poly) < 2:
        return np.zeros(len(pts))
    a, d = poly[:-1], np.diff(poly, axis=0)
    seg_len = np.linalg.norm(d, axis=1)
    s0 = np.concatenate([[0.0], np.cumsum(seg_len)])[:-1]
    keep = seg_len > 1e-9
    a, d, seg_len, s0 = a[keep], d[keep], seg_len[keep], s0[keep]
    if len(a) == 0:
        return np.zeros(len(pts))
    rel = pts[:, None, :] - a[None, :, :]  # (N, K, 2)
    t = np.einsum("nkj,kj->nk", rel, d) / (seg_len**2)[None, :]
    lo = np.zeros_like(t)
    lo[:, 0] = -np.inf  # before the first vertex: negative progress
    t = np.clip(t, lo, 1.0)
    closest = a[None, :, :] + t[..., None] * d[None, :, :]
    dist = np.linalg.norm(pts[:, None, :] - closest, axis=2)
    k = np.argmin(dist, axis=1)
    n = np.arange(len(pts))
    return s0[k] + t[n, k] * seg_len[k]


#: the last band warm-starts the next cycle unless the local goal moved farther than this [m]
#: (a new goal or a replanned path: TEB's "goal changed" re-initialisation) ...
REINIT_GOAL_SHIFT_M = 0.5
#: ... or the robot is farther than this from the band's start [m] (it did not follow it)
REINIT_START_SHIFT_M = 1.0
#: ... or, once pruned, a pose of the band lies this far behind the robot along the path [m]:
#: a band folded back on itself (left behind while the robot was held, e.g. by the TTC guard,
#: then kept by the pruning, whose nearest pose is then the start) would turn the base around
#: toward it (in a 1.2 m doorway it turned the base 110 deg into the jambs); teb_local_planner
#: drops candidate bands that detour backwards for the same reason
REINIT_BACKWARD_M = 0.25
#: forward-difference step of the blockwise Jacobian (in the variables' units: m, rad, s)
FD_STEP = 1e-6
#: bounds of every dT_i, as multiples of dt_ref_s (keeps the band's times positive)
DT_LOWER_FACTOR = 0.02
DT_UPPER_FACTOR = 20.0


class _TermContext:
    """What every penalty term of one solve shares: n poses, the index helpers into the
    variables F = (x_0, y_0, th_0, ..., x_n-1, y_n-1, th_n-1, dT_0, ..., dT_n-2), the
    penalty epsilon and the square roots of the weights (the residuals are squared)."""

    def __init__(self, n: int, eps: float, sw: dict[str, float]):
        self.n = n
        self.nP = 3 * n
        self.eps = eps
        self.sw = sw
        self.seg = np.arange(n - 1)
        self.inner = np.arange(1, n - 1)
        #: per segment i: (s_i, s_i+1, dT_i)
        self.seg_idx = np.hstack([self.Pi(self.seg), self.Pi(self.seg + 1), self.Ti(self.seg)])

    @staticmethod
    def Pi(i: np.ndarray) -> np.ndarray:  # noqa: N802 - the paper's P_i
        """Variable indices (m, 3) of poses i."""
        return np.stack([3 * i, 3 * i + 1, 3 * i + 2], axis=1)

    def Ti(self, i: np.ndarray) -> np.ndarray:  # noqa: N802 - the paper's dT_i
        """Variable indices (m, 1) of the time intervals i."""
        return (self.nP + i)[:, None]


def _local_velocity(L: np.ndarray):
    """(vx, vy, omega) of segment (s_i, s_i+1, dT_i) in the frame of pose i.
    L: x0 y0 th0 x1 y1 th1 T."""
    dx, dy = L[:, 3] - L[:, 0], L[:, 4] - L[:, 1]
    c, s = np.cos(L[:, 2]), np.sin(L[:, 2])
    T = L[:, 6]
    return (
        (c * dx + s * dy) / T,
        (-s * dx + c * dy) / T,
        wrap_angle(L[:, 5] - L[:, 2], trig=True) / T,
    )


def _to_frame(a: np.ndarray, th: np.ndarray):
    """World vectors a (m, 2) in the frames yawed by th (m,): (x components, y components)."""
    c, s = np.cos(th), np.sin(th)
    return c * a[:, 0] + s * a[:, 1], -s * a[:, 0] + c * a[:, 1]


class _Problem:
    """The least-squares problem of one inner solve: the variables F = (poses, dT), the free
    ones z = F[free] (s_0 and s_n-1 stay fixed), the residual blocks and the sparsity pattern
    of their Jacobian (fixed within the solve; its CSR order is computed once)."""

    def __init__(self, b: Band, terms: list[_Term], dense: bool):
        n = len(b.poses)
        self.nP = nP = 3 * n
        self.terms = terms
        self.dense = dense  # LM: ~300 x 100, a dense J^T J beats sparse products here
        self.F0 = np.concatenate([b.poses.ravel(), b.dts])
        free = np.ones(self.F0.size, dtype=bool)
        free[0:3] = False
        free[nP - 3 : nP] = False
        self.free = free
        self.zmap = np.full(self.F0.size, -1, dtype=np.int64)
        self.zmap[free] = np.arange(free.sum())
        self.nz = int(free.sum())
        self._sparsity()

    def _sparsity(self) -> None:
        """Rows/cols of every term's block (m rows x q residuals x k locals) and the CSR
        order of the entries."""
        rows_per = [len(t.idx) * t.q for t in self.terms]
        offsets = np.concatenate([[0], np.cumsum(rows_per)])
        Rs, Cs, self.masks = [], [], []
        for ti, t in enumerate(self.terms):
            m, k = t.idx.shape
            rows = offsets[ti] + np.arange(m)[:, None, None] * t.q + np.arange(t.q)[None, :, None]
            cols = np.broadcast_to(self.zmap[t.idx][:, None, :], (m, t.q, k))
            rows = np.broadcast_to(rows, (m, t.q, k))
            mk = cols >= 0
            Rs.append(rows[mk])
            Cs.append(cols[mk])
            self.masks.append(mk)
        self.R = np.concatenate(Rs)
        self.C = np.concatenate(Cs)
        self.nres = int(offsets[-1])
        order = csr_matrix(
            (np.arange(1, len(self.R) + 1, dtype=np.float64), (self.R, self.C)),
            shape=(self.nres, self.nz),
        )
        self.perm = order.data.astype(np.int64) - 1
        self.indices, self.indptr = order.indices.copy(), order.indptr.copy()

    def full(self, z: np.ndarray) -> np.ndarray:
        F = self.F0.copy()
        F[self.free] = z
        return F

    def fun(self, z: np.ndarray) -> np.ndarray:
        F = self.full(z)
        return np.concatenate([t.fn(F[t.idx], *t.aux).ravel() for t in self.terms])

    def jac(self, z: np.ndarray):
        """Forward differences of each block, all locals perturbed in one batched call."""
        F = self.full(z)
        h = FD_STEP
        vals = []
        for t, mk in zip(self.terms, self.masks, strict=True):
            L = F[t.idx]
            m, k = L.shape
            St = np.tile(L, (k + 1, 1)).reshape(k + 1, m, k)
            St[np.arange(1, k + 1), :, np.arange(k)] += h
            aux = [np.tile(a, (k + 1,) + (1,) * (a.ndim - 1)) for a in t.aux]
            f = t.fn(St.reshape(-1, k), *aux).reshape(k + 1, m, t.q)
            D = ((f[1:] - f[0]) / h).transpose(1, 2, 0)  # (m, q, k)
            vals.append(D[mk])
        data = np.concatenate(vals)
        if self.dense:
            J = np.zeros((self.nres, self.nz))
            J[self.R, self.C] = data
            return J
        return csr_matrix((data[self.perm], self.indices, self.indptr), shape=(self.nres, self.nz))

    def start_and_bounds(self, dt_ref_s: float):
        """(z0, lower, upper): the free variables' start, dT_i within [0.02, 20] dt_ref."""
        nz, nP, zmap = self.nz, self.nP, self.zmap
        lb = np.full(nz, -np.inf)
        ub = np.full(nz, np.inf)
        tz = zmap[nP:][zmap[nP:] >= 0]
        lb[tz] = DT_LOWER_FACTOR * dt_ref_s
        ub[tz] = DT_UPPER_FACTOR * dt_ref_s
        z0 = np.clip(self.F0[self.free], lb + 1e-9, ub - 1e-9)
        return z0, lb, ub


class TebPlanner:
    """Warm-started timed elastic band (see the module doc)."""

    def __init__(
        self,
        params: TebParams,
        circle_offsets_m: np.ndarray,
        circle_radius_m: float,
        person_radius_m: float = 0.0,
        person_lag_m: float = 0.0,
        arm_radius_m: float = 0.0,
        arm_lag_m: float = 0.0,
    ):
        self.p = params
        self.cx = np.asarray(circle_offsets_m, dtype=float)
        self.cr = float(circle_radius_m)
        self.person_radius_m = float(person_radius_m)
        self.person_lag_m = float(person_lag_m)  # D2 + D3: the person follows this far behind
        self.arm_radius_m = float(arm_radius_m)  # the arm's disc at the handle ...
        self.arm_lag_m = float(arm_lag_m)  # ... D2 of arc behind the base
        #: the guided system's trailing parts (name, radius [m], arc lag behind the base [m])
        self.trailing = [
            (name, r, lag)
            for name, r, lag in (
                ("arm", self.arm_radius_m, self.arm_lag_m),
                ("person", self.person_radius_m, self.person_lag_m),
            )
            if r > 0.0 and lag > 0.0
        ]
        self._trail: np.ndarray | None = None
        self.band: Band | None = None
        self._via_path: np.ndarray | None = None
        self._path_xy: np.ndarray | None = None

    def reset(self) -> None:
        self.band = None

    # ------------------------------------------------------------------ band management
    def _init_band(self, start: np.ndarray, path: np.ndarray) -> Band:
        """A band along ``path`` (M x 3) from the start pose at spacing v_max * dt_ref."""
        p = self.p
        pts = np.vstack([start[None, :2], path[:, :2]])
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        s = np.concatenate([[0.0], np.cumsum(seg)])
        spacing = max(p.max_vel_x_mps * p.dt_ref_s, 1e-3)
        n = int(np.clip(math.ceil(s[-1] / spacing) + 1, p.min_samples, p.max_samples))
        t = np.linspace(0.0, s[-1], n)
        x = np.interp(t, s, pts[:, 0])
        y = np.interp(t, s, pts[:, 1])
        yaw = np.unwrap(np.concatenate([[start[2]], path[:, 2]]))
        th = wrap_angle(np.interp(t, s, yaw), trig=True)
        th[0] = start[2]
        th[-1] = path[-1, 2]
        poses = np.column_stack([x, y, th])
        d = np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=1)
        dts = np.maximum(d / p.max_vel_x_mps, 0.5 * p.dt_ref_s)
        return Band(poses, dts)

    def _warm(self, start: np.ndarray, path: np.ndarray) -> Band:
        """Prune the last band to the robot's pose, set the new goal (or start over)."""
        b = self.band
        goal = path[-1]
        if b is None or not np.all(np.isfinite(b.poses)):
            return self._init_band(start, path)
        if (
            np.linalg.norm(b.poses[-1, :2] - goal[:2]) > REINIT_GOAL_SHIFT_M
            or np.linalg.norm(b.poses[0, :2] - start[:2]) > REINIT_START_SHIFT_M
        ):
            return self._init_band(start, path)
        # drop the poses the robot has passed (TEB's updateAndPruneTEB)
        dist = np.linalg.norm(b.poses[:, :2] - start[:2], axis=1)
        k = int(np.argmin(dist[:-1]))
        poses = b.poses[k:].copy()
        dts = b.dts[k:].copy()
        poses[0] = start
        poses[-1] = goal
        if len(poses) < 3:
            return self._init_band(start, path)
        via = np.vstack([start[None, :2], path[:, :2]])
        if float(np.min(path_progress(poses[1:, :2], via))) < -REINIT_BACKWARD_M:
            return self._init_band(start, path)
        return Band(poses, dts)

    def _resize(self, b: Band) -> Band:
        """Insert/remove poses so that dT stays near dt_ref (TEB's autoResize)."""
        p = self.p
        poses, dts = list(b.poses), list(b.dts)
        i = 0
        while i < len(dts):
            if dts[i] > p.dt_ref_s + p.dt_hysteresis_s and len(poses) < p.max_samples:
                a, c = poses[i], poses[i + 1]
                mid = np.array(
                    [
                        (a[0] + c[0]) / 2,
                        (a[1] + c[1]) / 2,
                        a[2] + 0.5 * wrap_angle(c[2] - a[2], trig=True),
                    ]
                )
                poses.insert(i + 1, mid)
                dts[i : i + 1] = [dts[i] / 2, dts[i] / 2]
                i += 2
            elif (
                dts[i] < p.dt_ref_s - p.dt_hysteresis_s
                and len(poses) > p.min_samples
                and i < len(dts) - 1
            ):
                dts[i + 1] += dts[i]
                del poses[i + 1]
                del dts[i]
            else:
                i += 1
        return Band(np.array(poses), np.array(dts))

    # ------------------------------------------------------------------ optimisation
    def plan(
        self,
        start: np.ndarray,
        start_vel: np.ndarray,
        path: np.ndarray,
        distance_fn: Callable[[np.ndarray], np.ndarray],
        dynamic: list[DynamicObstacle] | None = None,
        stop_at_goal: bool = True,
        trail_xy: np.ndarray | None = None,
    ) -> Band:
        """Optimise the band from ``start`` (x, y, yaw) with world velocity ``start_vel``
        (vx, vy, wz) along ``path`` ((M, 3) poses ahead, ending at the local goal).

        distance_fn(points (N, 2)) -> distance [m] to the nearest static obstacle.
        trail_xy: the base's past path (K, 2) [m], oldest first, up to the start: where the arm
        and the person are before they reach the band (for the band's people clearance in
        ``info``; None: straight behind the start).
        """
        p = self.p
        start = np.asarray(start, dtype=float)
        path = np.asarray(path, dtype=float).reshape(-1, 3)
        b = self._warm(start, path)
        self._trail = None if trail_xy is None else np.asarray(trail_xy, float).reshape(-1, 2)
        self._via_path = np.vstack([start[None, :2], path[:, :2]])
        dyn = []
        if p.include_dynamic_obstacles and dynamic:
            near = sorted(dynamic, key=lambda o: math.hypot(o.x - start[0], o.y - start[1]))
            dyn = [
                o
                for o in near
                if math.hypot(o.x - start[0], o.y - start[1]) <= p.dynamic_obstacle_range_m
            ][: p.max_dynamic_obstacles]
        nfev = 0
        with _one_blas_thread():
            for _ in range(p.no_outer_iterations):
                b = self._resize(b)
                b, ev = self._solve(b, np.asarray(start_vel, float), distance_fn, dyn, stop_at_goal)
                nfev += ev
        b.info.update(self.evaluate(b, distance_fn, dyn))
        b.info["nfev"] = nfev
        self.band = b
        return b

    def _solve(self, b: Band, v0: np.ndarray, distance_fn, dyn, stop_at_goal):
        """One inner solve (``no_inner_iterations``) of the band's least-squares problem with the
        moving obstacles' times t_i frozen (TEB's inner loop). Returns (band, nfev)."""
        p = self.p
        n = len(b.poses)
        self._poses_xy = b.poses[:, :2]
        self._path_xy = self._via_path
        terms = self._terms(n, b.times, v0, distance_fn, dyn, stop_at_goal)
        prob = _Problem(b, terms, dense=p.solver == "lm")
        z0, lb, ub = prob.start_and_bounds(p.dt_ref_s)
        if p.solver == "trf":
            sol = least_squares(
                prob.fun,
                z0,
                jac=prob.jac,
                bounds=(lb, ub),
                method="trf",
                tr_solver="lsmr",
                max_nfev=p.no_inner_iterations,
            )
            z, cost, nfev = sol.x, float(sol.cost), int(sol.nfev)
        else:
            z, cost, nfev = _levenberg_marquardt(
                prob.fun, prob.jac, z0, lb, ub, p.no_inner_iterations
            )
        F = prob.full(z)
        poses = F[: prob.nP].reshape(n, 3)
        poses[:, 2] = wrap_angle(poses[:, 2], trig=True)
        return Band(poses, F[prob.nP :].copy(), {"cost": cost}), nfev

    # ------------------------------------------------------------------ penalty terms
    def _terms(self, n, times, v0, distance_fn, dyn, stop_at_goal) -> list[_Term]:
        """Every residual block of the band (n poses, pose times ``times`` [s] frozen for the
        moving obstacles), in a fixed order (the order of the rows of the Jacobian)."""
        p = self.p
        weights = (
            "weight_max_vel",
            "weight_acc_lim",
            "weight_optimaltime",
            "weight_lateral",
            "weight_shortest_path",
            "weight_obstacle",
            "weight_dynamic_obstacle",
        )
        ctx = _TermContext(n, p.penalty_epsilon, {k: math.sqrt(getattr(p, k)) for k in weights})
        return [
            self._velocity_term(ctx),
            *self._acceleration_terms(ctx, np.asarray(v0, dtype=float), stop_at_goal),
            # TEB's time-optimal term: sum dT_i^2
            _Term(ctx.Ti(ctx.seg), 1, lambda L: ctx.sw["weight_optimaltime"] * L),
            self._smoothness_term(ctx),
            *self._via_terms(ctx),
            *self._static_obstacle_terms(ctx, distance_fn),
            *self._dynamic_obstacle_terms(ctx, times, dyn),
        ]

    def _velocity_term(self, ctx: _TermContext) -> _Term:
        """Velocity limits per axis in the frame of pose i (x forward/backward, y lateral, yaw):
        penalty(|v| - v_max) over (s_i, s_i+1, dT_i)."""
        p, eps, w = self.p, ctx.eps, ctx.sw["weight_max_vel"]

        def vel_fn(L):
            vx, vy, om = _local_velocity(L)
            return w * np.column_stack(
                [
                    _pen_asym(vx, p.max_vel_x_mps, p.max_vel_x_backwards_mps, eps),
                    _pen_sym(vy, p.max_vel_y_mps, eps),
                    _pen_sym(om, p.max_vel_theta_rps, eps),
                ]
            )

        return _Term(ctx.seg_idx, 3, vel_fn)

    def _acceleration_terms(
        self, ctx: _TermContext, v0w: np.ndarray, stop_at_goal: bool
    ) -> list[_Term]:
        """Acceleration limits (frame of the middle pose) over (s_i, s_i+1, s_i+2, dT_i,
        dT_i+1); from the robot's current world velocity ``v0w`` (vx, vy, wz) at the start and,
        at the final goal, to a stop."""
        pen = self._acc_penalty(ctx)
        terms: list[_Term] = []

        def acc_fn(L):
            # L: P_i, P_i+1, P_i+2, T_i, T_i+1 ; accelerations in the frame of pose i+1
            Ta, Tb = L[:, 9], L[:, 10]
            va = (L[:, 3:5] - L[:, 0:2]) / Ta[:, None]
            vb = (L[:, 6:8] - L[:, 3:5]) / Tb[:, None]
            dt = 0.5 * (Ta + Tb)
            a = (vb - va) / dt[:, None]
            ax, ay = _to_frame(a, L[:, 5])
            wa = wrap_angle(L[:, 5] - L[:, 2], trig=True) / Ta
            wb = wrap_angle(L[:, 8] - L[:, 5], trig=True) / Tb
            return pen(ax, ay, (wb - wa) / dt)

        n, Pi, Ti = ctx.n, ctx.Pi, ctx.Ti
        if n >= 3:
            i = np.arange(n - 2)
            terms.append(
                _Term(np.hstack([Pi(i), Pi(i + 1), Pi(i + 2), Ti(i), Ti(i + 1)]), 3, acc_fn)
            )

        def acc_start_fn(L):
            T = L[:, 6]
            v = (L[:, 3:5] - L[:, 0:2]) / T[:, None]
            a = (v - v0w[:2]) / T[:, None]
            ax, ay = _to_frame(a, L[:, 2])
            return pen(ax, ay, (wrap_angle(L[:, 5] - L[:, 2], trig=True) / T - v0w[2]) / T)

        terms.append(_Term(ctx.seg_idx[:1], 3, acc_start_fn))
        if stop_at_goal:

            def acc_goal_fn(L):
                T = L[:, 6]
                v = (L[:, 3:5] - L[:, 0:2]) / T[:, None]
                a = -v / T[:, None]
                ax, ay = _to_frame(a, L[:, 5])
                return pen(ax, ay, -(wrap_angle(L[:, 5] - L[:, 2], trig=True) / T) / T)

            terms.append(_Term(ctx.seg_idx[-1:], 3, acc_goal_fn))
        return terms

    def _acc_penalty(self, ctx: _TermContext):
        """(ax, ay, alpha) -> the weighted acceleration-limit residuals (m, 3)."""
        p, eps, w = self.p, ctx.eps, ctx.sw["weight_acc_lim"]

        def pen(ax, ay, al):
            return w * np.column_stack(
                [
                    _pen_sym(ax, p.acc_lim_x_mps2, eps),
                    _pen_sym(ay, p.acc_lim_y_mps2, eps),
                    _pen_sym(al, p.acc_lim_theta_rps2, eps),
                ]
            )

        return pen

    def _smoothness_term(self, ctx: _TermContext) -> _Term:
        """Lateral motion in the pose's frame (the person is behind: the base should move along
        its x) and the segment lengths (TEB's shortest path), over (s_i, s_i+1)."""
        w_lat, w_len = ctx.sw["weight_lateral"], ctx.sw["weight_shortest_path"]

        def smooth_fn(L):
            dx, dy = L[:, 3] - L[:, 0], L[:, 4] - L[:, 1]
            c, s = np.cos(L[:, 2]), np.sin(L[:, 2])
            return np.column_stack([w_lat * (-s * dx + c * dy), w_len * np.hypot(dx, dy)])

        return _Term(ctx.seg_idx[:, :6], 2, smooth_fn)

    def _via_terms(self, ctx: _TermContext) -> list[_Term]:
        """Via-points (TEB's weight_viapoint): each inner pose is drawn to the point of the
        global path closest to it at the start of this solve, so that the band stays near the
        planner's centred path instead of grazing corners at the minimum clearance."""
        p, n = self.p, ctx.n
        if not (p.weight_viapoint > 0.0 and self._path_xy is not None and n > 2):
            return []
        P = self._poses_xy[1:-1]
        d = np.linalg.norm(P[:, None, :] - self._path_xy[None, :, :], axis=2)
        via = self._path_xy[np.argmin(d, axis=1)]
        wv = math.sqrt(p.weight_viapoint)

        def via_fn(L, vx, vy):
            return wv * np.column_stack([L[:, 0] - vx, L[:, 1] - vy])

        ii = np.arange(1, n - 1)
        return [_Term(ctx.Pi(ii)[:, :2], 2, via_fn, (via[:, 0], via[:, 1]))]

    def _centres(self, L: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World x, y (m, nc) of the base circles of the poses L[:, 0:3]."""
        cx = self.cx
        c, s = np.cos(L[:, 2]), np.sin(L[:, 2])
        return (L[:, 0:1] + c[:, None] * cx[None, :]), (L[:, 1:2] + s[:, None] * cx[None, :])

    def _static_obstacle_terms(self, ctx: _TermContext, distance_fn) -> list[_Term]:
        """Clearance: the base circles of every inner pose keep ``min_obstacle_dist_m`` from
        the costmap's obstacles (distance field, bilinear)."""
        inner = ctx.inner
        if not len(inner):
            return []
        cr, nc = self.cr, len(self.cx)
        dmin = self.p.min_obstacle_dist_m + ctx.eps
        w = ctx.sw["weight_obstacle"]

        def obst_fn(L):
            X, Y = self._centres(L)
            d = distance_fn(np.column_stack([X.ravel(), Y.ravel()])).reshape(-1, nc) - cr
            return w * np.maximum(dmin - d, 0.0)

        return [_Term(ctx.Pi(inner), nc, obst_fn)]

    def _dynamic_obstacle_terms(self, ctx: _TermContext, times, dyn) -> list[_Term]:
        """Clearance from moving obstacles (people) predicted at constant velocity to each
        inner pose's time t_i = sum_{k<i} dT_k (TEB's include_dynamic_obstacles), their radii
        inflated by the prediction uncertainty at t_i: the base circles keep
        ``dynamic_obstacle_dist_m``, and so do the arm and the guided person at the band pose
        each reaches at t_i (see _trailing_terms)."""
        inner = ctx.inner
        if not (dyn and len(inner)):
            return []
        cr, nc = self.cr, len(self.cx)
        t_in = times[inner]
        ox, oy, orad = _predicted(dyn, t_in)  # (m, M) each
        ddmin = self.p.dynamic_obstacle_dist_m + ctx.eps
        w = ctx.sw["weight_dynamic_obstacle"]

        def dyn_fn(L, ox, oy, orad):
            X, Y = self._centres(L)  # (m, nc)
            dx = X[:, :, None] - ox[:, None, :]
            dy = Y[:, :, None] - oy[:, None, :]
            d = np.hypot(dx, dy) - cr - orad[:, None, :]
            pen = np.maximum(ddmin - d, 0.0).reshape(len(L), -1)
            return w * pen

        terms = [_Term(ctx.Pi(inner), nc * len(dyn), dyn_fn, (ox, oy, orad))]
        terms.extend(self._trailing_terms(ctx, ox, oy, orad, ddmin))
        return terms

    def _trailing_terms(self, ctx: _TermContext, ox, oy, orad, ddmin: float) -> list[_Term]:
        """The arm (a disc at the handle, D2 of arc behind the base) and the person (D2 + D3
        behind, as footprint.py and Algorithm 1 place them on the base's own path): when the
        base is at inner pose i (time t_i), the part is at arc s_i - lag of the band, between
        poses j-1 and j (interpolated, frac frozen in the solve); that point keeps
        ``dynamic_obstacle_dist_m`` from the people predicted at t_i. Parts still behind the
        band's start are on the robot's past path (no variables: only in :meth:`evaluate`)."""
        inner, n = ctx.inner, ctx.n
        arc = _arc(self._poses_xy)
        w = ctx.sw["weight_dynamic_obstacle"]
        terms = []
        for _name, pr, lag in self.trailing:
            a = arc[inner] - lag
            j = np.clip(np.searchsorted(arc, a), 1, n - 1)
            ok = a >= 0.0
            if not ok.any():
                continue
            seg = np.maximum(arc[j] - arc[j - 1], 1e-9)
            frac = np.clip((a - arc[j - 1]) / seg, 0.0, 1.0)[ok]
            jj = j[ok]

            def part_fn(L, frac, pox, poy, prad, pr=pr):
                px = L[:, 0] + frac * (L[:, 2] - L[:, 0])
                py = L[:, 1] + frac * (L[:, 3] - L[:, 1])
                d = np.hypot(px[:, None] - pox, py[:, None] - poy) - pr - prad
                return w * np.maximum(ddmin - d, 0.0)

            idx = np.hstack([ctx.Pi(jj - 1)[:, :2], ctx.Pi(jj)[:, :2]])
            aux = (frac, ox[ok], oy[ok], orad[ok])
            terms.append(_Term(idx, ox.shape[1], part_fn, aux))
        return terms

    # ------------------------------------------------------------------ diagnostics
    def evaluate(self, b: Band, distance_fn, dyn) -> dict:
        """Clearances of the band [m]: static (circles to the distance field), dynamic (the
        base circles to the obstacles' own radii) and the people clearance of the whole
        guided system (see :meth:`people_clearance`)."""
        c, s = np.cos(b.poses[:, 2]), np.sin(b.poses[:, 2])
        X = b.poses[:, 0:1] + c[:, None] * self.cx[None, :]
        Y = b.poses[:, 1:2] + s[:, None] * self.cx[None, :]
        d = distance_fn(np.column_stack([X.ravel(), Y.ravel()])).reshape(X.shape) - self.cr
        out = {"min_static_clearance_m": float(d[1:].min()) if len(d) > 1 else float("inf")}
        t = b.times
        dmin = float("inf")
        for o in dyn or []:
            ox, oy = o.x + o.vx * t, o.y + o.vy * t
            dd = np.hypot(X - ox[:, None], Y - oy[:, None]) - self.cr - o.radius
            dmin = min(dmin, float(dd[1:].min()))
        out["min_dynamic_clearance_m"] = dmin
        out.update(self.people_clearance(b, dyn))
        v = np.linalg.norm(np.diff(b.poses[:, :2], axis=0), axis=1) / b.dts
        out["max_speed_mps"] = float(v.max()) if len(v) else 0.0
        out["duration_s"] = float(b.dts.sum())
        return out

    def people_clearance(self, b: Band, dyn) -> dict:
        """Per band pose i (time t_i): the smallest clearance [m] of the base circles, the arm
        and the person (where each is at t_i: on the band, or still on the robot's past path,
        ``trail_xy`` of :meth:`plan`) to every obstacle's inflated disc at t_i. Returns
        ``people_clearance_m`` (n,) (inf without obstacles), ``people_clearance_id`` (n,) the
        obstacle's id and ``people_clearance_part`` (n,) "base" / "arm" / "person"."""
        n = len(b.poses)
        if not dyn:
            return {
                "people_clearance_m": np.full(n, np.inf),
                "people_clearance_id": np.full(n, -1),
                "people_clearance_part": [""] * n,
            }
        t = b.times
        ox, oy, orad = _predicted(dyn, t)  # (n, M)
        X, Y = self._centres(b.poses)  # (n, nc)
        parts = [
            np.hypot(X[:, :, None] - ox[:, None], Y[:, :, None] - oy[:, None]).min(1) - self.cr
        ]  # (n, M): nearest base circle to each obstacle
        names = ["base"]
        if self.trailing:
            xy, arc = self._trail_polyline(b)
            s_band = _arc(b.poses[:, :2])
            for name, pr, lag in self.trailing:
                px = np.interp(s_band - lag, arc, xy[:, 0])
                py = np.interp(s_band - lag, arc, xy[:, 1])
                parts.append(np.hypot(px[:, None] - ox, py[:, None] - oy) - pr)
                names.append(name)
        D = np.stack(parts) - orad[None]  # (parts, n, M)
        flat = D.transpose(1, 0, 2).reshape(n, -1)
        k = np.argmin(flat, axis=1)
        ids = np.array([o.id for o in dyn])
        M = len(dyn)
        return {
            "people_clearance_m": flat[np.arange(n), k],
            "people_clearance_id": ids[k % M],
            "people_clearance_part": [names[i] for i in k // M],
        }

    def _trail_polyline(self, b: Band) -> tuple[np.ndarray, np.ndarray]:
        """The robot's past path and the band as one polyline (xy (K, 2), arc (K,) [m], 0 at
        the band's start, negative behind it). Without a trail: straight behind the start
        along its heading, as far as the longest lag."""
        p0 = b.poses[0]
        back = max(lag for _n, _r, lag in self.trailing) + 1.0
        trail = self._trail
        if trail is not None:
            trail = trail[np.isfinite(trail).all(axis=1)]
        if trail is None or len(trail) == 0:
            trail = p0[None, :2] - back * np.array([[math.cos(p0[2]), math.sin(p0[2])]])
        # the trail's points up to (not at) the start, without repeats
        keep = np.concatenate([np.linalg.norm(np.diff(trail, axis=0), axis=1) > 1e-9, [True]])
        trail = trail[keep]
        if np.linalg.norm(trail[-1] - p0[:2]) <= 1e-9:
            trail = trail[:-1]
        xy = np.vstack([trail, b.poses[:, :2]])
        arc = _arc(xy)
        return xy, arc - arc[len(trail)]


def _arc(xy: np.ndarray) -> np.ndarray:
    """Cumulative arc length [m] along a polyline (K, 2), 0 at its first point."""
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])


def _predicted(dyn, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Obstacles at constant velocity at times t (m,) [s]: x, y and inflated radius, (m, M)."""
    obs = np.array([[o.x, o.y, o.vx, o.vy] for o in dyn])
    ox = obs[None, :, 0] + obs[None, :, 2] * t[:, None]
    oy = obs[None, :, 1] + obs[None, :, 3] * t[:, None]
    orad = np.column_stack([o.radius_at(t) for o in dyn])
    return ox, oy, orad
