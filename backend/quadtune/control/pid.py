"""The cascaded PID controller (eq. 4–5) with the readings of docs/engine.md ("Where quadtune differs from the paper").

Gain vector order (everywhere): ``[kp, ki, kd]`` for x, y, z, phi, theta, psi — 18 values.
"""

from __future__ import annotations

from quadtune.control.gains import LOWER_BOUNDS, UPPER_BOUNDS, gains_from_any
from quadtune.jit import jit
from quadtune.model.params import (
    DPHI,
    DPSI,
    DTHETA,
    DX,
    DY,
    DZ,
    P_CMIN,
    P_G,
    P_M,
    PHI,
    PSI,
    THETA,
    X,
    Y,
    Z,
)
from quadtune.names import AXES, N_GAINS, TERMS

__all__ = ["AXES", "LOWER_BOUNDS", "N_GAINS", "TERMS", "UPPER_BOUNDS", "attitude_reference", "cascaded_pid",
           "gains_from_any", "gains_tuple", "pid_term", "thrust"]


@jit(inline="always")
def gains_tuple(ga):  # pragma: no cover - jitted
    """The 18 gains of the array ``ga`` (``quadtune.names.GAIN_NAMES`` order) as a tuple,
    loop-invariant in a flight like ``quadtune.model.dynamics.params_tuple``."""
    return (
        ga[0], ga[1], ga[2], ga[3], ga[4], ga[5], ga[6], ga[7], ga[8],
        ga[9], ga[10], ga[11], ga[12], ga[13], ga[14], ga[15], ga[16], ga[17],
    )


@jit(inline="always")
def pid_term(gains, axis, error, integral, rate_error):  # pragma: no cover - jitted
    """eq. 5 for one axis: Kp e + Ki ∫e dt + Kd ė.

    ``rate_error`` is r_dot − v (derivative on measurement with reference-rate feed-forward), so a
    step in the reference causes no derivative kick."""
    return gains[3 * axis] * error + gains[3 * axis + 1] * integral + gains[3 * axis + 2] * rate_error


@jit(inline="always")
def attitude_reference(ux, uy, cp, sp, g):  # pragma: no cover - jitted
    """eq. 4 with the sign of the standard small-angle inversion of eq. 1 (docs/engine.md, "roll reference"):
    phi_d = (Ux sin psi − Uy cos psi)/g, theta_d = (Ux cos psi + Uy sin psi)/g; ``cp``, ``sp`` are
    cos psi and sin psi.

    The paper prints phi_d = (Uy cos psi − Ux sin psi)/g, which makes y unstable under eq. 1."""
    return (ux * sp - uy * cp) / g, (ux * cp + uy * sp) / g


@jit(inline="always")
def thrust(uz_virtual, cphi, ctheta, p):  # pragma: no cover - jitted
    """Total thrust U_z = m (g + u_z) / max(cos phi cos theta, c_min): gravity feed-forward with tilt
    compensation, quadtune's reading of "U_z directly regulates the altitude"."""
    c = cphi * ctheta
    if c < p[P_CMIN]:
        c = p[P_CMIN]
    return p[P_M] * (p[P_G] + uz_virtual) / c


@jit(inline="always")
def cascaded_pid(s, trig, r, rdot, gains, integ, p, dt):  # pragma: no cover - jitted
    """One controller evaluation (held through the RK4 stages, docs/engine.md).

    Position loop → (phi_d, theta_d) by eq. 4, altitude loop → U_z, attitude loop (psi_d = 0) →
    (U_phi, U_theta, U_psi). ``s`` is the 12-tuple state and ``trig`` its ``attitude_trig``,
    ``r``/``rdot`` the 3-tuple reference and its rate, ``integ`` the 6-tuple of error integrals
    (x, y, z, phi, theta, psi), advanced by e·dt here, once per step.
    Returns (controls 4-tuple, new integrals 6-tuple)."""
    ex = r[0] - s[X]
    ey = r[1] - s[Y]
    ez = r[2] - s[Z]
    ix = integ[0] + ex * dt
    iy = integ[1] + ey * dt
    iz = integ[2] + ez * dt
    ux = pid_term(gains, 0, ex, ix, rdot[0] - s[DX])
    uy = pid_term(gains, 1, ey, iy, rdot[1] - s[DY])
    uz = pid_term(gains, 2, ez, iz, rdot[2] - s[DZ])
    phi_d, theta_d = attitude_reference(ux, uy, trig[4], trig[5], p[P_G])
    psi_d = 0.0
    ephi = phi_d - s[PHI]
    etheta = theta_d - s[THETA]
    epsi = psi_d - s[PSI]
    iphi = integ[3] + ephi * dt
    itheta = integ[4] + etheta * dt
    ipsi = integ[5] + epsi * dt
    u = (
        thrust(uz, trig[0], trig[2], p),
        pid_term(gains, 3, ephi, iphi, -s[DPHI]),
        pid_term(gains, 4, etheta, itheta, -s[DTHETA]),
        pid_term(gains, 5, epsi, ipsi, -s[DPSI]),
    )
    return u, (ix, iy, iz, iphi, itheta, ipsi)
