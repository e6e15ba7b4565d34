"""The quadrotor's pose at a playback time, from a stored :class:`Trajectory`.

Pure numpy so the scene can be checked without a browser. The attitude is eq. 2's Euler angles
(roll phi, pitch theta, yaw psi) and the body-to-world rotation is the one behind eq. 1's
translational terms, R = Rz(psi) Ry(theta) Rx(phi): its third column
(cphi sth cpsi + sphi spsi, cphi sth spsi - sphi cpsi, cphi cth) is the thrust direction there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadtune.sim.trajectory import Trajectory


def euler_to_wxyz(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of R = Rz(yaw) Ry(pitch) Rx(roll), body to world (eq. 1's
    convention), in viser's order."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.array([
        cy * cp * cr + sy * sp * sr,
        cy * cp * sr - sy * sp * cr,
        cy * sp * cr + sy * cp * sr,
        sy * cp * cr - cy * sp * sr,
    ])


@dataclass(frozen=True)
class BodyPose:
    """What the scene shows for one run at one time."""

    t: float
    position: np.ndarray  # (3,) m
    attitude: np.ndarray  # (3,) roll, pitch, yaw in rad
    wxyz: np.ndarray  # (4,) body-to-world quaternion
    reference: np.ndarray  # (3,) r(t)
    wind_force: np.ndarray  # (3,) N, world frame

    @property
    def error(self) -> np.ndarray:
        """Position error r(t) - p(t), as in the tracking metrics (eq. 13-17)."""
        return self.reference - self.position

    @property
    def error_norm(self) -> float:
        return float(np.linalg.norm(self.error))


def pose_at(trajectory: Trajectory, t: float) -> BodyPose:
    """Interpolated pose of ``trajectory`` at time ``t`` (clipped to the flight)."""
    tc = float(np.clip(t, trajectory.t[0], trajectory.t[-1]))
    pos, att, force = trajectory.at(tc)
    ref = np.array([np.interp(tc, trajectory.t, trajectory.reference[:, i]) for i in range(3)])
    return BodyPose(tc, pos, att, euler_to_wxyz(*att), ref, force)


def time_range(trajectories: list[Trajectory]) -> tuple[float, float]:
    """The common playback span of runs overlaid in sync: the longest flight wins (shorter or
    diverged ones hold their last state)."""
    if not trajectories:
        return 0.0, 1.0
    return float(min(tr.t[0] for tr in trajectories)), float(max(tr.t[-1] for tr in trajectories))
