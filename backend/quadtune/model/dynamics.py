"""The nonlinear 12-state quadrotor model (eq. 1, or the rigid body), its rotors and motors, and the
RK4 integrator (docs/engine.md, "The vehicle model").

States, controls and forces travel as tuples of floats: numba keeps them in registers and
inlines the small functions, which made the kernel about three times faster than passing arrays.
"""

from __future__ import annotations

import math

import numpy as np

from quadtune.jit import jit
from quadtune.model.params import (
    DPHI,
    DPSI,
    DTHETA,
    P_ALLOC,
    P_ARM,
    P_G,
    P_IX,
    P_IY,
    P_IZ,
    P_KF,
    P_KX,
    P_KY,
    P_KZ,
    P_L,
    P_LEVER,
    P_M,
    P_MIX,
    P_RDRAG,
    P_RIGID,
    P_ROTORS,
    P_TAU,
    P_TMAX,
)


@jit(inline="always")
def params_tuple(pa):  # pragma: no cover - jitted
    """The scalar vehicle parameters of the array ``pa`` (``QuadParams.to_array`` order, up to the
    matrices) as a tuple: a flight's loop-invariant values, which the compiler keeps in registers
    and hoists."""
    return (pa[0], pa[1], pa[2], pa[3], pa[4], pa[5], pa[6], pa[7], pa[8], pa[9],
            pa[10], pa[11], pa[12], pa[13], pa[14], pa[15], pa[16], pa[17])


@jit(inline="always")
def attitude_trig(s):  # pragma: no cover - jitted
    """(cos phi, sin phi, cos theta, sin theta, cos psi, sin psi) of the state ``s``."""
    return math.cos(s[0]), math.sin(s[0]), math.cos(s[2]), math.sin(s[2]), math.cos(s[4]), math.sin(s[4])


@jit(inline="always")
def _sincos_small(h):  # pragma: no cover - jitted
    """(cos h, sin h): Taylor to h⁸/h⁹ for |h| ≤ 0.05 (truncation below 1e-17), libm beyond."""
    if abs(h) > 0.05:
        return math.cos(h), math.sin(h)
    h2 = h * h
    c = 1.0 - h2 / 2.0 * (1.0 - h2 / 12.0 * (1.0 - h2 / 30.0 * (1.0 - h2 / 56.0)))
    sn = h * (1.0 - h2 / 6.0 * (1.0 - h2 / 20.0 * (1.0 - h2 / 42.0 * (1.0 - h2 / 72.0))))
    return c, sn


@jit(inline="always")
def _rotate(c, sn, dc, ds):  # pragma: no cover - jitted
    """(cos(a + h), sin(a + h)) from (cos a, sin a) and (cos h, sin h)."""
    return c * dc - sn * ds, sn * dc + c * ds


@jit(inline="always")
def shifted_trig(trig, hphi, htheta, hpsi):  # pragma: no cover - jitted
    """``attitude_trig`` of the angles moved by small increments, by the angle-addition formulas.

    An RK4 stage moves each angle by (dt/2)·rate, a few hundredths of a radian: this is exact to
    rounding and saves three of RK4's four sets of libm sines and cosines, which bound the
    kernel's speed."""
    c1, s1 = _sincos_small(hphi)
    c2, s2 = _sincos_small(htheta)
    c3, s3 = _sincos_small(hpsi)
    cphi, sphi = _rotate(trig[0], trig[1], c1, s1)
    cth, sth = _rotate(trig[2], trig[3], c2, s2)
    cpsi, spsi = _rotate(trig[4], trig[5], c3, s3)
    return cphi, sphi, cth, sth, cpsi, spsi


@jit
def euler_rates(s, trig):  # pragma: no cover - jitted
    """Z-Y-X Euler-angle rates from the body rates p, q, r held in the slots DPHI, DTHETA, DPSI:
    phi' = p + tan(theta)(q sin phi + r cos phi), theta' = q cos phi − r sin phi,
    psi' = (q sin phi + r cos phi) / cos theta (singular at theta = ±90°, where flights stop)."""
    cphi, sphi, cth, sth = trig[0], trig[1], trig[2], trig[3]
    sec = 1.0 / cth
    w = s[DTHETA] * sphi + s[DPSI] * cphi
    return s[DPHI] + w * sth * sec, s[DTHETA] * cphi - s[DPSI] * sphi, w * sec


@jit(inline="always")
def observed_state(s, trig, p):  # pragma: no cover - jitted
    """The state in eq. 2's meaning (Euler angles and their rates), what the controller reads and
    flights record: ``s`` itself under eq. 1, the body rates turned into Euler rates under the
    rigid body."""
    if p[P_RIGID] == 0.0:
        return s
    dphi, dtheta, dpsi = euler_rates(s, trig)
    return (s[0], dphi, s[2], dtheta, s[4], dpsi, s[6], s[7], s[8], s[9], s[10], s[11])


@jit(inline="always")
def translation(trig, v, uz, f, p):  # pragma: no cover - jitted
    """eq. 1's translational accelerations (ẍ, ÿ, z̈) for the velocity ``v`` = (ẋ, ẏ, ż): thrust
    ``uz`` along the body z axis (the third column of R = Rz Ry Rx), linear drag and the external
    force ``f`` in the world frame, gravity."""
    cphi, sphi, cth, sth, cpsi, spsi = trig
    m = p[P_M]
    return (
        (cphi * sth * cpsi + sphi * spsi) / m * uz - p[P_KX] * v[0] / m + f[0] / m,
        (cphi * sth * spsi - sphi * cpsi) / m * uz - p[P_KY] * v[1] / m + f[1] / m,
        cphi * cth / m * uz - p[P_KZ] * v[2] / m - p[P_G] + f[2] / m,
    )


@jit(inline="always")
def state_derivative(s, trig, a, f, p):  # pragma: no cover - jitted
    """eq. 1: ds/dt for the state ``s`` (12-tuple, eq. 2's order) whose ``attitude_trig`` is
    ``trig``, the applied input ``a`` = (thrust U_z, U_phi, U_theta, U_psi, rotor drag Σ k_d ω_i),
    the external force ``f`` = (F_x, F_y, F_z) in N and the parameters ``p`` (``QuadParams.to_array``
    order): phi'' = (I_y − I_z)/I_x theta' psi' + L/I_x U_phi, with L → 1 under the torque reading or
    with rotors (their mixed moments are torques already; ``P_ARM``) — ``1.0 / I * U`` then, the
    same operations as eq. 1's with L = 1. The rigid body and rotor drag: ``rich_derivative``."""
    dphi, dtheta, dpsi = s[1], s[3], s[5]
    ix, iy, iz = p[P_IX], p[P_IY], p[P_IZ]
    lev = p[P_ARM]
    acc = translation(trig, (s[7], s[9], s[11]), a[0], f, p)
    return (
        dphi,
        (iy - iz) / ix * dtheta * dpsi + lev / ix * a[1],
        dtheta,
        (iz - ix) / iy * dphi * dpsi + lev / iy * a[2],
        dpsi,
        (ix - iy) / iz * dphi * dtheta + lev / iz * a[3],
        s[7], acc[0], s[9], acc[1], s[11], acc[2],
    )


@jit(inline="always")
def rich_derivative(s, trig, a, f, p):  # pragma: no cover - jitted
    """ds/dt under the rigid body and/or with rotor drag (arguments as ``state_derivative``; the
    rate slots hold the body rates p, q, r under the rigid body; ``a[4]`` = Σ k_d ω_i).

    Rotation: eq. 1's, or under the rigid body the Z-Y-X Euler-angle rates (``euler_rates``) and
    Euler's equations I ω̇ = τ − ω × I ω for a diagonal I. Translation: eq. 1's (``translation``),
    plus the rotors' drag −Σ k_d ω_i (v − (b3·v) b3), opposite the velocity across the rotor plane
    (b3 = R e3, the thrust axis)."""
    cphi, sphi, cth, sth, cpsi, spsi = trig
    v = (s[7], s[9], s[11])
    if p[P_RDRAG] != 0.0:
        bx, by, bz = cphi * sth * cpsi + sphi * spsi, cphi * sth * spsi - sphi * cpsi, cphi * cth
        along = bx * v[0] + by * v[1] + bz * v[2]
        f = (f[0] - a[4] * (v[0] - along * bx), f[1] - a[4] * (v[1] - along * by), f[2] - a[4] * (v[2] - along * bz))
    acc = translation(trig, v, a[0], f, p)
    ix, iy, iz = p[P_IX], p[P_IY], p[P_IZ]
    lev = p[P_ARM]
    w1, w2, w3 = s[DPHI], s[DTHETA], s[DPSI]  # body rates (rigid body) or Euler-angle rates (eq. 1)
    if p[P_RIGID] != 0.0:
        dphi, dtheta, dpsi = euler_rates(s, trig)
    else:
        dphi, dtheta, dpsi = w1, w2, w3
    return (
        dphi,
        (iy - iz) / ix * w2 * w3 + lev / ix * a[1],
        dtheta,
        (iz - ix) / iy * w1 * w3 + lev / iy * a[2],
        dpsi,
        (ix - iy) / iz * w1 * w2 + lev / iz * a[3],
        v[0], acc[0], v[1], acc[1], v[2], acc[2],
    )


@jit(inline="always")
def axpy12(s, h, k):  # pragma: no cover - jitted
    """s + h·k for 12-tuples (an RK4 stage)."""
    return (
        s[0] + h * k[0], s[1] + h * k[1], s[2] + h * k[2], s[3] + h * k[3],
        s[4] + h * k[4], s[5] + h * k[5], s[6] + h * k[6], s[7] + h * k[7],
        s[8] + h * k[8], s[9] + h * k[9], s[10] + h * k[10], s[11] + h * k[11],
    )


@jit(inline="always")
def rk4_combine(s, h, k1, k2, k3, k4):  # pragma: no cover - jitted
    """s + h/6 (k1 + 2 k2 + 2 k3 + k4) for 12-tuples."""
    w = h / 6.0
    return (
        s[0] + w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        s[1] + w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        s[2] + w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
        s[3] + w * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
        s[4] + w * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]),
        s[5] + w * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5]),
        s[6] + w * (k1[6] + 2.0 * k2[6] + 2.0 * k3[6] + k4[6]),
        s[7] + w * (k1[7] + 2.0 * k2[7] + 2.0 * k3[7] + k4[7]),
        s[8] + w * (k1[8] + 2.0 * k2[8] + 2.0 * k3[8] + k4[8]),
        s[9] + w * (k1[9] + 2.0 * k2[9] + 2.0 * k3[9] + k4[9]),
        s[10] + w * (k1[10] + 2.0 * k2[10] + 2.0 * k3[10] + k4[10]),
        s[11] + w * (k1[11] + 2.0 * k2[11] + 2.0 * k3[11] + k4[11]),
    )


def _rk4(derivative):
    """The classical fourth-order Runge–Kutta step over ``derivative``, compiled once per model
    family: eq. 1's (``state_derivative``, the paper path, free of the rich models' branches) and
    ``rich_derivative``'s. The applied input is ``a0`` at the step's start, ``ah`` at its midpoint
    (stages 2 and 3) and ``a1`` at its end (stage 4): exact evaluation of a known input at the stage
    times keeps RK4's order (the motors' exact lag, ``plant_step``). The external force is held over
    the step. ``trig`` is ``attitude_trig(s)``; the stages move it by the angle-addition formulas."""

    @jit(inline="always")
    def stages(s, trig, a0, ah, a1, f, p, dt):  # pragma: no cover - jitted
        h = 0.5 * dt
        k1 = derivative(s, trig, a0, f, p)
        k2 = derivative(axpy12(s, h, k1), shifted_trig(trig, h * k1[0], h * k1[2], h * k1[4]), ah, f, p)
        k3 = derivative(axpy12(s, h, k2), shifted_trig(trig, h * k2[0], h * k2[2], h * k2[4]), ah, f, p)
        k4 = derivative(axpy12(s, dt, k3), shifted_trig(trig, dt * k3[0], dt * k3[2], dt * k3[4]), a1, f, p)
        return rk4_combine(s, dt, k1, k2, k3, k4)

    return stages


rk4_stages = _rk4(state_derivative)
rich_rk4_stages = _rk4(rich_derivative)


@jit(inline="always")
def rk4_step(s, trig, u, f, p, dt):  # pragma: no cover - jitted
    """Classical fourth-order Runge–Kutta step of eq. 1 with ideal actuators (the paper's
    integrator, dt = 0.01 s; the lever or the torque reading by ``P_ARM``).

    ``trig`` is ``attitude_trig(s)`` (the controller needs it too). Controls and force are held
    constant over the step (zero-order hold, docs/engine.md), as a digital controller holds them."""
    a = (u[0], u[1], u[2], u[3], 0.0)
    return rk4_stages(s, trig, a, a, a, f, p, dt)


@jit(inline="always")
def matrix_tuple(pa, start):  # pragma: no cover - jitted
    """The 4 × 4 matrix stored row-major at ``pa[start:start + 16]`` as a 16-tuple."""
    return (
        pa[start], pa[start + 1], pa[start + 2], pa[start + 3],
        pa[start + 4], pa[start + 5], pa[start + 6], pa[start + 7],
        pa[start + 8], pa[start + 9], pa[start + 10], pa[start + 11],
        pa[start + 12], pa[start + 13], pa[start + 14], pa[start + 15],
    )


@jit(inline="always")
def mat4_vec(mat, v):  # pragma: no cover - jitted
    """``mat`` (16-tuple, row-major) times the 4-tuple ``v``."""
    return (
        mat[0] * v[0] + mat[1] * v[1] + mat[2] * v[2] + mat[3] * v[3],
        mat[4] * v[0] + mat[5] * v[1] + mat[6] * v[2] + mat[7] * v[3],
        mat[8] * v[0] + mat[9] * v[1] + mat[10] * v[2] + mat[11] * v[3],
        mat[12] * v[0] + mat[13] * v[1] + mat[14] * v[2] + mat[15] * v[3],
    )


@jit(inline="always")
def rotor_constants(pa, ca, dt):  # pragma: no cover - jitted
    """A flight's loop-invariant rotor values: the allocation of the vehicle the controller assumes
    (``ca``: its mixer knows the nominal geometry), the mixing of the vehicle that flies (``pa``),
    and the motor's decay over a whole and a half step, exp(−dt/tau) and exp(−dt/(2 tau))."""
    tau = pa[P_TAU]
    if tau > 0.0:
        decay, decay_half = math.exp(-dt / tau), math.exp(-0.5 * dt / tau)
    else:
        decay, decay_half = 0.0, 0.0
    return matrix_tuple(ca, P_ALLOC), matrix_tuple(pa, P_MIX), decay, decay_half


@jit(inline="always")
def hover_thrusts(p):  # pragma: no cover - jitted
    """The motors' state at the start of a flight: each rotor at m·g/4, the vehicle hovering (the
    paper's flights start at rest)."""
    t = p[P_M] * p[P_G] / 4.0
    return t, t, t, t


@jit(inline="always")
def clip_thrust(v, t_max):  # pragma: no cover - jitted
    """(v clipped to [0, t_max], 1 if it was clipped else 0)."""
    if v < 0.0:
        return 0.0, 1
    if v > t_max:
        return t_max, 1
    return v, 0


@jit(inline="always")
def allocate(u, c, alloc, t_max):  # pragma: no cover - jitted
    """Rotor thrust commands for the controls ``u``: the desired thrust and body moments (L_c·U
    under the lever reading, U under the torque reading; ``c`` the controller's vehicle) through
    the allocation ``alloc``, each clipped to [0, ``t_max``] (the flying rotors' limit). Returns
    (commands, 1 if any was clipped else 0)."""
    lev = c[P_L] if c[P_LEVER] != 0.0 else 1.0
    t = mat4_vec(alloc, (u[0], lev * u[1], lev * u[2], lev * u[3]))
    t0, s0 = clip_thrust(t[0], t_max)
    t1, s1 = clip_thrust(t[1], t_max)
    t2, s2 = clip_thrust(t[2], t_max)
    t3, s3 = clip_thrust(t[3], t_max)
    return (t0, t1, t2, t3), max(max(s0, s1), max(s2, s3))


@jit(inline="always")
def motor_lag(t, cmd, decay):  # pragma: no cover - jitted
    """The first-order motor T' = (T_cmd − T)/tau solved exactly with the command held:
    T(t0 + h) = T_cmd + (T(t0) − T_cmd)·exp(−h/tau), ``decay`` = exp(−h/tau)."""
    return (
        cmd[0] + (t[0] - cmd[0]) * decay, cmd[1] + (t[1] - cmd[1]) * decay,
        cmd[2] + (t[2] - cmd[2]) * decay, cmd[3] + (t[3] - cmd[3]) * decay,
    )


@jit(inline="always")
def rotor_input(t, mix, p):  # pragma: no cover - jitted
    """The applied input of rotor thrusts ``t``: (thrust, tau_x, tau_y, tau_z) = M·t and the rotor
    drag coefficient k_d Σ ω_i with ω_i = √(T_i / k_f)."""
    w = mat4_vec(mix, t)
    kd = p[P_RDRAG]
    drag = 0.0
    if kd != 0.0:
        kf = p[P_KF]
        drag = kd * (math.sqrt(t[0] / kf) + math.sqrt(t[1] / kf) + math.sqrt(t[2] / kf) + math.sqrt(t[3] / kf))
    return w[0], w[1], w[2], w[3], drag


@jit(inline="always")
def plant_step(s, motors, trig, u, f, p, c, rc, dt):  # pragma: no cover - jitted
    """One step of the vehicle under the controls ``u`` held over it: (next state, next motor
    thrusts, 1 if a rotor command was clipped else 0).

    eq. 1 with ideal actuators (either reading) takes ``rk4_step``, the paper's integrator exactly
    as it was; every richer model takes ``rich_plant_step``, an ordinary compiled function, so that
    the paper path keeps its instructions (bit for bit, tests/test_vehicle_models.py) and its
    speed, and the kernel compiles the rich models once."""
    if p[P_RIGID] == 0.0 and p[P_ROTORS] == 0.0 and p[P_RDRAG] == 0.0:
        return rk4_step(s, trig, u, f, p, dt), motors, 0
    return rich_plant_step(s, motors, trig, u, f, p, c, rc, dt)


@jit
def rich_plant_step(s, motors, trig, u, f, p, c, rc, dt):  # pragma: no cover - jitted
    """``plant_step`` of the rigid body and/or rotors (``rich_derivative``).

    Ideal actuators: the controls held, as eq. 1's step. Rotors: ``allocate`` the controls
    (controller's vehicle ``c``), then the motors follow their held command exactly
    (``motor_lag``), and RK4 integrates the body with the thrust the exact lag gives at each stage
    time — T(t_k) for stage 1, T(t_k + dt/2) for stages 2 and 3, T(t_k + dt) for stage 4 — mixed by
    the flying vehicle's matrix (``rc`` from ``rotor_constants``). The motor states themselves are
    exact (not RK4's approximation of them), so any tau > 0 is stable at any dt (RK4 on the lag
    alone needs dt/tau ≤ 2.785), and the body sees the thrust its motors really give: RK4's order
    is kept because that input is a known, smooth function of time over the step."""
    if p[P_ROTORS] == 0.0:
        a0 = (u[0], u[1], u[2], u[3], 0.0)
        return rich_rk4_stages(s, trig, a0, a0, a0, f, p, dt), motors, 0
    alloc, mix, decay, decay_half = rc
    cmd, sat = allocate(u, c, alloc, p[P_TMAX])
    if p[P_TAU] > 0.0:
        start, mid, end = motors, motor_lag(motors, cmd, decay_half), motor_lag(motors, cmd, decay)
    else:  # instant motors: the clipped command, held like ideal controls
        start, mid, end = cmd, cmd, cmd
    a0, ah, a1 = rotor_input(start, mix, p), rotor_input(mid, mix, p), rotor_input(end, mix, p)
    return rich_rk4_stages(s, trig, a0, ah, a1, f, p, dt), end, sat


@jit
def _derivative_array(s, u, f, p):  # pragma: no cover - jitted
    x = (s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10], s[11])
    a, ff = (u[0], u[1], u[2], u[3], 0.0), (f[0], f[1], f[2])
    if p[P_RIGID] == 0.0:
        d = state_derivative(x, attitude_trig(x), a, ff, p)
    else:
        d = rich_derivative(x, attitude_trig(x), a, ff, p)
    out = np.empty(12)
    for i in range(12):
        out[i] = d[i]
    return out


def derivative(state, controls, force, params: np.ndarray) -> np.ndarray:
    """ds/dt on plain arrays with ideal actuators (tests, notebooks): eq. 1, or the rigid body if
    ``params`` (``QuadParams.to_array``) chooses it (body rates in the rate slots)."""
    return _derivative_array(np.asarray(state, float), np.asarray(controls, float), np.asarray(force, float), params)
