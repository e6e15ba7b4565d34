"""Plain reference computations the tests check the product against (not used by the product).

Each restates, the simple way, something the product computes inside its kernel or scene: RK4 with
constant inputs (for the integrator's convergence order), the per-axis overshoot in metres that
eq. 6 uses (the kernel accumulates it in-loop), and rotation matrices from Euler angles and from a
quaternion (to check the viewer's poses).
"""

from __future__ import annotations

import numpy as np

from quadtune.jit import jit
from quadtune.model.dynamics import attitude_trig, rk4_step
from quadtune.sim.core import SimResult


@jit
def _rk4_array(s, u, f, p, dt, n):  # pragma: no cover - jitted
    x = (s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10], s[11])
    uu, ff = (u[0], u[1], u[2], u[3]), (f[0], f[1], f[2])
    for _ in range(n):
        x = rk4_step(x, attitude_trig(x), uu, ff, p, dt)
    out = np.empty(12)
    for i in range(12):
        out[i] = x[i]
    return out


def integrate_constant(state, controls, force, params: np.ndarray, dt: float, n_steps: int) -> np.ndarray:
    """The kernel's RK4 step, with the controls and force held, ``n_steps`` times ``dt``."""
    return _rk4_array(
        np.asarray(state, float), np.asarray(controls, float), np.asarray(force, float), params, float(dt), int(n_steps)
    )


def axis_overshoot_m(result: SimResult) -> np.ndarray:
    """Overshoot in metres per axis as eq. 6 uses it (docs/engine.md, "objective"): for a step, the largest
    excursion past the set-point in the step's direction (≥ 0); for a trajectory, max |e_i|."""
    d = result.scenario.step_direction()
    e = result.error
    directional = np.max(-d * e, axis=0, initial=0.0)
    return np.where(d == 0, np.max(np.abs(e), axis=0), np.maximum(directional, 0.0))


def rotation_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), body to world (eq. 1's convention), built from its three factors."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


def wxyz_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])
