"""Plain reference computations the tests check the product against (not used by the product).

Each restates, the simple way, something the product computes inside its kernel or scene: RK4 with
constant inputs (for the integrator's convergence order), the per-axis overshoot in metres that
eq. 6 uses (the kernel accumulates it in-loop), and rotation matrices from Euler angles and from a
quaternion (to check the viewer's poses).
"""

from __future__ import annotations

import numpy as np

from quadtune.jit import jit
from quadtune.model.dynamics import attitude_trig, params_tuple, plant_step, rk4_step, rotor_constants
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


def rigid_body_loop(gains, params, reference, reference_rate, dt: float, rtol: float = 1e-11) -> np.ndarray:
    """An independent rigid-body copy of quadtune's closed loop, written plainly in numpy and
    integrated by scipy's DOP853 between controller updates: the rotation matrix R = Rz Ry Rx, body
    rates by Euler's equations I ω̇ = τ − ω × I ω with τ = U (torque reading) or L·U (lever), Euler
    angles by W(φ, θ)·ω, thrust R e3 U_z, world-frame linear drag. The controller restates eq. 4–5
    as docs/engine.md reads them (derivative on measurement with the Euler-angle rates, attitude
    references by the small-angle inversion, tilt-compensated thrust), each evaluated once a step
    and held. Ideal actuators, no wind. Returns the (N+1, 3) positions."""
    from scipy.integrate import solve_ivp

    g = np.asarray(gains, float).reshape(6, 3)
    q = params
    inertia = np.array([q.Ix, q.Iy, q.Iz])
    lever = q.L if q.attitude_input == "lever" else 1.0
    drag = np.array([q.Kx, q.Ky, q.Kz])

    def euler_matrix(phi, theta):
        return np.array([
            [1.0, np.sin(phi) * np.tan(theta), np.cos(phi) * np.tan(theta)],
            [0.0, np.cos(phi), -np.sin(phi)],
            [0.0, np.sin(phi) / np.cos(theta), np.cos(phi) / np.cos(theta)],
        ])

    def rhs(_t, y, thrust, torque):
        ang, omega, vel = y[0:3], y[3:6], y[9:12]
        r = rotation_matrix(*ang)
        domega = (torque - np.cross(omega, inertia * omega)) / inertia
        acc = (r[:, 2] * thrust - drag * vel) / q.m - np.array([0.0, 0.0, q.g])
        return np.concatenate([euler_matrix(ang[0], ang[1]) @ omega, domega, vel, acc])

    y = np.zeros(12)  # phi, theta, psi, p, q, r, x, y, z, vx, vy, vz
    integ = np.zeros(6)
    out = [y[6:9].copy()]
    for k in range(len(reference) - 1):
        ang, pos, vel = y[0:3], y[6:9], y[9:12]
        rates = euler_matrix(ang[0], ang[1]) @ y[3:6]
        e = reference[k] - pos
        integ[:3] += e * dt
        u = g[:3, 0] * e + g[:3, 1] * integ[:3] + g[:3, 2] * (reference_rate[k] - vel)
        cp, sp = np.cos(ang[2]), np.sin(ang[2])
        att_ref = np.array([(u[0] * sp - u[1] * cp) / q.g, (u[0] * cp + u[1] * sp) / q.g, 0.0])
        ea = att_ref - ang
        integ[3:] += ea * dt
        ua = g[3:, 0] * ea + g[3:, 1] * integ[3:] + g[3:, 2] * (-rates)
        tilt = max(np.cos(ang[0]) * np.cos(ang[1]), q.c_min)
        thrust = q.m * (q.g + u[2]) / tilt
        sol = solve_ivp(rhs, (0.0, dt), y, method="DOP853", rtol=rtol, atol=rtol * 1e-2,
                        args=(thrust, lever * ua))
        y = sol.y[:, -1]
        out.append(y[6:9].copy())
    return np.array(out)


@jit
def _plant_steps(s, m, u, f, pa, ca, dt, n):  # pragma: no cover - jitted
    x = (s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10], s[11])
    mot = (m[0], m[1], m[2], m[3])
    uu, ff = (u[0], u[1], u[2], u[3]), (f[0], f[1], f[2])
    p, c = params_tuple(pa), params_tuple(ca)
    rc = rotor_constants(pa, ca, dt)
    states = np.empty((n + 1, 12))
    motors = np.empty((n + 1, 4))
    sat = 0
    for i in range(12):
        states[0, i] = x[i]
    for i in range(4):
        motors[0, i] = mot[i]
    for k in range(n):
        x, mot, clipped = plant_step(x, mot, attitude_trig(x), uu, ff, p, c, rc, dt)
        sat += clipped
        for i in range(12):
            states[k + 1, i] = x[i]
        for i in range(4):
            motors[k + 1, i] = mot[i]
    return states, motors, sat


def plant_steps(state, motors, controls, force, params: np.ndarray, dt: float, n_steps: int):
    """The kernel's ``plant_step`` (rotors, motors and the chosen dynamics) with the controls and
    force held, ``n_steps`` times: (states (n+1, 12) as the kernel integrates them, motor thrusts
    (n+1, 4), steps with a clipped rotor)."""
    return _plant_steps(np.asarray(state, float), np.asarray(motors, float), np.asarray(controls, float),
                        np.asarray(force, float), params, params, float(dt), int(n_steps))
