"""Constant-velocity Kalman filter on the person's position Sigma_H (beyond the paper).

State (x, y, vx, vy) in the base frame [m, m/s]; white-acceleration process noise. A
constant-velocity model follows a walking person without the lag of a moving average.
"""

from __future__ import annotations

import numpy as np


class ConstantVelocityFilter:
    """x_k+1 = F x_k + w, z = H x + v (discrete white-noise acceleration model)."""

    def __init__(self, accel_std_mps2: float, meas_std_m: float, max_speed_mps: float):
        self.q = accel_std_mps2**2
        self.r = meas_std_m**2
        self.max_speed_mps = max_speed_mps
        self.x = np.zeros(4)
        self.P = np.eye(4)
        self.initialized = False

    def reset(self, position: np.ndarray, velocity: np.ndarray | None = None) -> None:
        self.x = np.r_[position, velocity if velocity is not None else np.zeros(2)].astype(float)
        self.P = np.diag([self.r, self.r, 1.0, 1.0])
        self.initialized = True

    @property
    def position(self) -> np.ndarray:
        return self.x[:2].copy()

    @property
    def velocity(self) -> np.ndarray:
        return self.x[2:].copy()

    def predicted(self, dt_s: float) -> np.ndarray:
        """The position dt_s ahead, without changing the state [m]."""
        return self.x[:2] + self.x[2:] * dt_s

    def predict(self, dt_s: float) -> None:
        if dt_s <= 0.0:
            return
        F = np.eye(4)
        F[0, 2] = F[1, 3] = dt_s
        dt2, dt3, dt4 = dt_s**2, dt_s**3 / 2.0, dt_s**4 / 4.0
        Q1 = np.array([[dt4, dt3], [dt3, dt2]]) * self.q
        Q = np.zeros((4, 4))
        Q[np.ix_([0, 2], [0, 2])] = Q1
        Q[np.ix_([1, 3], [1, 3])] = Q1
        self.x = F @ self.x
        self.P = F @ self.P @ F.T + Q

    def update(self, z: np.ndarray, meas_std_factor: float = 1.0) -> None:
        R = np.eye(2) * self.r * meas_std_factor**2
        S = self.P[:2, :2] + R
        K = self.P[:, :2] @ np.linalg.inv(S)
        self.x = self.x + K @ (np.asarray(z, dtype=float) - self.x[:2])
        H = np.eye(2, 4)
        self.P = (np.eye(4) - K @ H) @ self.P
        speed = float(np.hypot(*self.x[2:]))
        if speed > self.max_speed_mps:  # a walking person, not a teleport
            self.x[2:] *= self.max_speed_mps / speed
