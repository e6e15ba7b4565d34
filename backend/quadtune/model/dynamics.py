"""The nonlinear 12-state quadrotor model (eq. 1) and its RK4 integrator.

States, controls and forces travel as tuples of floats: numba keeps them in registers and
inlines the small functions, which made the kernel about three times faster than passing arrays.
"""

from __future__ import annotations

import math

import numpy as np

from quadtune.jit import jit
from quadtune.model.params import P_G, P_IX, P_IY, P_IZ, P_KX, P_KY, P_KZ, P_L, P_M


@jit(inline="always")
def params_tuple(pa):  # pragma: no cover - jitted
    """The 10 vehicle parameters of the array ``pa`` (``QuadParams.to_array`` order) as a tuple: a
    flight's loop-invariant values, which the compiler keeps in registers and hoists."""
    return (pa[0], pa[1], pa[2], pa[3], pa[4], pa[5], pa[6], pa[7], pa[8], pa[9])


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


@jit(inline="always")
def state_derivative(s, trig, u, f, p):  # pragma: no cover - jitted
    """eq. 1: ds/dt for the state ``s`` (12-tuple, eq. 2's order) whose ``attitude_trig`` is
    ``trig``, the controls ``u`` = (U_z, U_phi, U_theta, U_psi), the external force
    ``f`` = (F_x, F_y, F_z) in N and the parameters ``p`` (``QuadParams.to_array`` order)."""
    dphi, dtheta, dpsi = s[1], s[3], s[5]
    dx, dy, dz = s[7], s[9], s[11]
    m, L = p[P_M], p[P_L]
    ix, iy, iz = p[P_IX], p[P_IY], p[P_IZ]
    cphi, sphi, cth, sth, cpsi, spsi = trig
    uz = u[0]
    return (
        dphi,
        (iy - iz) / ix * dtheta * dpsi + L / ix * u[1],
        dtheta,
        (iz - ix) / iy * dphi * dpsi + L / iy * u[2],
        dpsi,
        (ix - iy) / iz * dphi * dtheta + L / iz * u[3],
        dx,
        (cphi * sth * cpsi + sphi * spsi) / m * uz - p[P_KX] * dx / m + f[0] / m,
        dy,
        (cphi * sth * spsi - sphi * cpsi) / m * uz - p[P_KY] * dy / m + f[1] / m,
        dz,
        cphi * cth / m * uz - p[P_KZ] * dz / m - p[P_G] + f[2] / m,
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


@jit(inline="always")
def rk4_step(s, trig, u, f, p, dt):  # pragma: no cover - jitted
    """Classical fourth-order Runge–Kutta step of eq. 1 (the paper's integrator, dt = 0.01 s).

    ``trig`` is ``attitude_trig(s)`` (the controller needs it too). Controls and force are held
    constant over the step (zero-order hold, docs/engine.md), as a digital controller holds them."""
    h = 0.5 * dt
    k1 = state_derivative(s, trig, u, f, p)
    k2 = state_derivative(axpy12(s, h, k1), shifted_trig(trig, h * k1[0], h * k1[2], h * k1[4]), u, f, p)
    k3 = state_derivative(axpy12(s, h, k2), shifted_trig(trig, h * k2[0], h * k2[2], h * k2[4]), u, f, p)
    k4 = state_derivative(axpy12(s, dt, k3), shifted_trig(trig, dt * k3[0], dt * k3[2], dt * k3[4]), u, f, p)
    return rk4_combine(s, dt, k1, k2, k3, k4)


@jit
def _derivative_array(s, u, f, p):  # pragma: no cover - jitted
    x = (s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10], s[11])
    d = state_derivative(x, attitude_trig(x), (u[0], u[1], u[2], u[3]), (f[0], f[1], f[2]), p)
    out = np.empty(12)
    for i in range(12):
        out[i] = d[i]
    return out


def derivative(state, controls, force, params: np.ndarray) -> np.ndarray:
    """eq. 1 on plain arrays (tests, notebooks)."""
    return _derivative_array(np.asarray(state, float), np.asarray(controls, float), np.asarray(force, float), params)
