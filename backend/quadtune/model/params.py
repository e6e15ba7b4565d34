"""Physical parameters of the quadrotor (paper Table 1) and of the wind drag (eq. 20)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class QuadParams:
    """Table 1 of the paper, plus the thrust tilt-compensation floor ``c_min`` (docs/engine.md, "thrust").

    Frozen so that one instance can be shared by the kernel, the objective and the store without
    anyone mutating it behind the others' backs; use ``dataclasses.replace`` to vary it.
    """

    m: float = 1.0  # total mass [kg]
    L: float = 0.25  # arm length, centre of mass to rotor [m]
    g: float = 9.81  # gravitational acceleration [m/s^2]
    Ix: float = 0.02  # roll inertia [kg m^2]
    Iy: float = 0.02  # pitch inertia [kg m^2]
    Iz: float = 0.04  # yaw inertia [kg m^2]
    Kx: float = 0.1  # linear drag along x [N s/m]
    Ky: float = 0.1  # linear drag along y [N s/m]
    Kz: float = 0.2  # linear drag along z [N s/m]
    c_min: float = 0.1  # floor of cos(phi)cos(theta) in the thrust tilt compensation

    def to_array(self) -> np.ndarray:
        """The order the JIT kernel reads: m, L, g, Ix, Iy, Iz, Kx, Ky, Kz, c_min."""
        return np.array(
            [self.m, self.L, self.g, self.Ix, self.Iy, self.Iz, self.Kx, self.Ky, self.Kz, self.c_min],
            dtype=np.float64,
        )

    def to_dict(self) -> dict[str, float]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, float] | None) -> QuadParams:
        return cls(**(data or {}))


# Indices into QuadParams.to_array(), shared by the jitted functions.
P_M, P_L, P_G, P_IX, P_IY, P_IZ, P_KX, P_KY, P_KZ, P_CMIN = range(10)

# State indices, eq. 2's order.
PHI, DPHI, THETA, DTHETA, PSI, DPSI, X, DX, Y, DY, Z, DZ = range(12)
STATE_NAMES = ("phi", "dphi", "theta", "dtheta", "psi", "dpsi", "x", "dx", "y", "dy", "z", "dz")
