"""Physical parameters of the quadrotor (paper Table 1), the vehicle model's choices
(docs/engine.md, "The vehicle model") and the rotors (``RotorParams``).

The kernel reads one float array per vehicle (``QuadParams.to_array``): Table 1's ten numbers in
their old places, then the choices as flags and the rotors' constants, so that a Monte Carlo study
can give every flight its own row — rotor constants included — and one compiled kernel serves every
model (the flags are run-time values, not separate specialisations).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from enum import StrEnum
from typing import Any

import numpy as np

from quadtune.errors import ConfigError


class AttitudeInput(StrEnum):
    """How U_phi, U_theta, U_psi act on the body (docs/engine.md, "The vehicle model").

    ``lever``: eq. 1 as printed, the body moments are L·U (phi'' = L/I_x · U_phi + …). ``torque``:
    §3.1's words, U "correspond directly to the roll, pitch, and yaw control torques", so the
    moments are U (phi'' = U_phi / I_x + …); L then only places the rotors."""

    LEVER = "lever"
    TORQUE = "torque"


class Dynamics(StrEnum):
    """The rotational equations. ``paper``: eq. 1 exactly (Euler-angle accelerations stand in for
    body accelerations). ``rigid-body``: body rates p, q, r by Euler's equations
    I ω̇ = τ − ω × I ω and Z-Y-X Euler angles by their kinematics; translation as eq. 1 (world-frame
    linear drag and wind)."""

    PAPER = "paper"
    RIGID_BODY = "rigid-body"


class RotorLayout(StrEnum):
    """``+``: rotors on the body x and y axes; ``x``: rotated by 45°. Both at arm length L."""

    PLUS = "+"
    X = "x"


# Defaults of RotorParams, with their sources (docs/engine.md, "Rotors and motors").
# Thrust and drag-torque coefficients of RotorPy's "hummingbird" parameter set (RotorPy 3.0,
# rotorpy/vehicles/hummingbird_params.py), a ~0.5 kg quadrotor with 0.17 m arms: the paper gives
# no rotor data, and their ratio k_m/k_f = 0.024 m (the yaw torque per newton of thrust) is typical
# of 8–10-inch propellers.
THRUST_COEFFICIENT = 5.57e-06  # k_f [N/(rad/s)^2]: T = k_f ω²
DRAG_TORQUE_COEFFICIENT = 1.36e-07  # k_m [N m/(rad/s)^2]: Q = k_m ω²
# Maximum total thrust over weight. 2:1 is the usual design rule for multirotors that must keep
# attitude authority while climbing (e.g. PX4's and ArduPilot's tuning guides recommend at least 2);
# the RotorPy comparison of docs/engine.md flew at 2.47.
THRUST_TO_WEIGHT = 2.0
# First-order motor (ESC + motor + propeller) time constant. Brushless motors with 8–10-inch
# propellers measure tens of milliseconds; 30 ms is the value the RotorPy comparison in
# docs/engine.md used (RotorPy's own default, 5 ms, is a small racing motor's).
MOTOR_TIME_CONSTANT = 0.03  # [s]


@dataclass(frozen=True)
class RotorParams:
    """Four rotors and their motors: the controller's U_z and body moments are allocated to rotor
    thrusts (inverse mixing matrix), clipped to [0, T_max], lagged by a first-order motor, and mixed
    back into the thrust and moments the body feels (docs/engine.md, "Rotors and motors")."""

    layout: RotorLayout = RotorLayout.PLUS  # "+" or "x", rotors at arm length QuadParams.L
    thrust_coefficient: float = THRUST_COEFFICIENT  # k_f [N/(rad/s)^2]
    drag_torque_coefficient: float = DRAG_TORQUE_COEFFICIENT  # k_m [N m/(rad/s)^2]; yaw torque k_m/k_f per N
    thrust_to_weight: float = THRUST_TO_WEIGHT  # 4·T_max / (m g) when thrust_max is None
    thrust_max: float | None = None  # T_max per rotor [N]; None: thrust_to_weight · m g / 4
    motor_time_constant: float = MOTOR_TIME_CONSTANT  # tau [s]; 0: instant motors
    # Rotor drag [N/((m/s)(rad/s))]: each rotor spinning at ω feels −k_d ω v in the body's x-y plane
    # (blade flapping / induced drag, RotorPy's model). 0 (default): none; 3.8e-5 gives Table 1's
    # K = 0.1 N s/m at hover with the default k_f.
    rotor_drag: float = 0.0

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "layout", RotorLayout(self.layout))
        except ValueError:
            raise ConfigError(f"rotors.layout must be one of {[v.value for v in RotorLayout]}, "
                              f"not {self.layout!r}") from None
        checks = (
            ("thrust_coefficient", self.thrust_coefficient, False),
            ("drag_torque_coefficient", self.drag_torque_coefficient, False),
            ("thrust_to_weight", self.thrust_to_weight, False),
            ("motor_time_constant", self.motor_time_constant, True),
            ("rotor_drag", self.rotor_drag, True),
        )
        for name, value, zero_ok in checks:
            _check_number(f"rotors.{name}", value, zero_ok)
        if self.thrust_max is not None:
            _check_number("rotors.thrust_max", self.thrust_max, False)

    def max_thrust(self, m: float, g: float) -> float:
        """T_max per rotor [N] for a vehicle of mass ``m`` under gravity ``g``."""
        return float(self.thrust_max) if self.thrust_max is not None else self.thrust_to_weight * m * g / 4.0

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["layout"] = self.layout.value
        return d

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RotorParams:
        return cls(**_known(cls, data, "rotors"))


def _check_number(name: str, value: object, zero_ok: bool) -> None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(float(value))
    if not ok or float(value) < 0.0 or (float(value) == 0.0 and not zero_ok):  # type: ignore[arg-type]
        bound = "≥ 0" if zero_ok else "> 0"
        raise ConfigError(f"{name} must be a finite number {bound}, not {value!r}")


def _known(cls: type, data: dict[str, Any], where: str) -> dict[str, Any]:
    names = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise ConfigError(f"{where}: unknown field(s) {', '.join(unknown)}; known: {', '.join(sorted(names))}")
    return dict(data)


@dataclass(frozen=True)
class QuadParams:
    """Table 1 of the paper, plus the thrust tilt-compensation floor ``c_min`` (docs/engine.md,
    "thrust"), and the vehicle model's choices: ``attitude_input``, ``dynamics`` and ``rotors``
    (docs/engine.md, "The vehicle model"). The defaults are eq. 1 as printed with ideal actuators.

    Frozen so that one instance can be shared by the kernel, the objective and the store without
    anyone mutating it behind the others' backs; use ``dataclasses.replace`` to vary it.
    """

    m: float = 1.0  # total mass [kg]
    L: float = 0.25  # arm length, centre of mass to rotor [m]; under "lever" it also scales the moments
    g: float = 9.81  # gravitational acceleration [m/s^2]
    Ix: float = 0.02  # roll inertia [kg m^2]
    Iy: float = 0.02  # pitch inertia [kg m^2]
    Iz: float = 0.04  # yaw inertia [kg m^2]
    Kx: float = 0.1  # linear drag along x [N s/m]
    Ky: float = 0.1  # linear drag along y [N s/m]
    Kz: float = 0.2  # linear drag along z [N s/m]
    c_min: float = 0.1  # floor of cos(phi)cos(theta) in the thrust tilt compensation
    attitude_input: AttitudeInput = AttitudeInput.LEVER  # body moments L·U (eq. 1) or U (§3.1)
    dynamics: Dynamics = Dynamics.PAPER  # eq. 1's Euler-angle model or the rigid body
    rotors: RotorParams | None = field(default=None)  # None: ideal actuators (instant, unbounded)

    def __post_init__(self) -> None:
        for name, enum in (("attitude_input", AttitudeInput), ("dynamics", Dynamics)):
            try:
                object.__setattr__(self, name, enum(getattr(self, name)))
            except ValueError:
                raise ConfigError(f"{name} must be one of {[v.value for v in enum]}, "
                                  f"not {getattr(self, name)!r}") from None
        if isinstance(self.rotors, dict):
            object.__setattr__(self, "rotors", RotorParams.from_dict(self.rotors))
        elif self.rotors is not None and not isinstance(self.rotors, RotorParams):
            raise ConfigError(f"rotors must be null or an object of rotor fields, not {self.rotors!r}")
        if self.rotors is not None:
            t_max = self.rotors.max_thrust(self.m, self.g)
            if not 4.0 * t_max > self.m * self.g:
                raise ConfigError(
                    f"rotors: 4 × T_max = {4.0 * t_max:.4g} N cannot lift m·g = {self.m * self.g:.4g} N "
                    "(raise thrust_to_weight above 1 or thrust_max above m·g/4)")
            if self.L <= 0:
                raise ConfigError(f"L must be > 0 with rotors (it places them), not {self.L}")

    def to_array(self) -> np.ndarray:
        """The order the JIT kernel reads (``P_*`` below): m, L, g, Ix, Iy, Iz, Kx, Ky, Kz, c_min
        (Table 1, unchanged), then the flags and rotor constants, then the 4 × 4 mixing matrix
        (rotor thrusts → thrust, roll, pitch, yaw moments) and its inverse, the allocation."""
        head = [self.m, self.L, self.g, self.Ix, self.Iy, self.Iz, self.Kx, self.Ky, self.Kz, self.c_min]
        r = self.rotors
        mix = mixing_matrix(r.layout, self.L, r.drag_torque_coefficient / r.thrust_coefficient) if r else np.eye(4)
        flags = [
            1.0 if self.attitude_input is AttitudeInput.LEVER else 0.0,
            1.0 if self.dynamics is Dynamics.RIGID_BODY else 0.0,
            1.0 if r else 0.0,
            r.max_thrust(self.m, self.g) if r else math.inf,
            r.motor_time_constant if r else 0.0,
            r.rotor_drag if r else 0.0,
            r.thrust_coefficient if r else 1.0,
            self.L if self.attitude_input is AttitudeInput.LEVER and r is None else 1.0,
        ]
        return np.concatenate([np.array(head + flags, dtype=np.float64), mix.ravel(), allocation_matrix(mix).ravel()])

    def to_dict(self) -> dict[str, Any]:
        """Every field, JSON-able: the choices as their strings, ``rotors`` as a dict or None."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d["attitude_input"] = self.attitude_input.value
        d["dynamics"] = self.dynamics.value
        d["rotors"] = None if self.rotors is None else self.rotors.to_dict()
        return d

    @classmethod
    def from_dict(cls, data: dict[str, Any] | None) -> QuadParams:
        """The inverse of ``to_dict``; missing fields take their defaults (a config stored before the
        model choices existed is the paper model with the lever reading)."""
        return cls(**_known(cls, dict(data or {}), "vehicle"))

    @property
    def is_paper_model(self) -> bool:
        """eq. 1 as printed with ideal actuators (Table 1's numbers may still differ)."""
        return self.attitude_input is AttitudeInput.LEVER and self.dynamics is Dynamics.PAPER and self.rotors is None

    def describe(self) -> str:
        """One line naming the model, e.g. "paper dynamics, lever reading, ideal actuators"."""
        rot = "ideal actuators" if self.rotors is None else (
            f"rotors {self.rotors.layout.value} (T_max {self.rotors.max_thrust(self.m, self.g):.3g} N, "
            f"motor {1000 * self.rotors.motor_time_constant:.3g} ms)")
        return f"{self.dynamics.value} dynamics, {self.attitude_input.value} reading, {rot}"


def mixing_matrix(layout: RotorLayout, arm: float, yaw_per_thrust: float) -> np.ndarray:
    """M with (thrust, tau_x, tau_y, tau_z) = M · (T_1, T_2, T_3, T_4) for rotors at arm length
    ``arm``; rotor i's yaw reaction is ±``yaw_per_thrust``·T_i (k_m/k_f), rotors 1 and 3 turning
    one way, 2 and 4 the other. ``+``: rotor 1 on +x (front), 2 on +y (left), 3 on −x, 4 on −y;
    ``x``: rotor i at 45° + (i − 1)·90° from +x. A thrust T at (x, y) gives the moment (y T, −x T)."""
    angles = np.arange(4) * (math.pi / 2.0) + (math.pi / 4.0 if RotorLayout(layout) is RotorLayout.X else 0.0)
    x, y = arm * np.cos(angles), arm * np.sin(angles)
    x[np.abs(x) < 1e-15 * arm] = 0.0  # cos(π/2) is 6e-17, not 0
    y[np.abs(y) < 1e-15 * arm] = 0.0
    spin = np.array([1.0, -1.0, 1.0, -1.0])
    return np.array([np.ones(4), y, -x, spin * yaw_per_thrust])


def allocation_matrix(mix: np.ndarray) -> np.ndarray:
    """M⁻¹ of a mixing matrix whose rows are orthogonal (both layouts: Σx = Σy = Σxy = 0 and the
    spins cancel), as Mᵀ / |row|²: exact quarters in the thrust column, so that hover at m·g
    allocates exactly m·g/4 to each rotor."""
    return (mix / np.sum(mix * mix, axis=1)[:, None]).T


# Indices into QuadParams.to_array(), shared by the jitted functions. Table 1's ten first:
P_M, P_L, P_G, P_IX, P_IY, P_IZ, P_KX, P_KY, P_KZ, P_CMIN = range(10)
# then the choices (1.0/0.0 flags) and the rotor constants:
P_LEVER = 10  # 1: moments L·U (eq. 1 as printed), 0: moments U (the torque reading)
P_RIGID = 11  # 1: rigid-body rotational dynamics, 0: eq. 1's
P_ROTORS = 12  # 1: rotors and motors, 0: ideal actuators
P_TMAX = 13  # T_max per rotor [N] (+inf without rotors)
P_TAU = 14  # motor time constant [s] (0: instant)
P_RDRAG = 15  # rotor drag k_d [N/((m/s)(rad/s))]
P_KF = 16  # thrust coefficient k_f [N/(rad/s)^2]
# What multiplies U_phi, U_theta, U_psi in the dynamics: L (the lever reading with ideal
# actuators, eq. 1's L/I·U), else 1 (the torque reading, or rotors, whose mixed moments are torques).
# A value, not a select on the flag in the kernel: eq. 1's operations stay the very ones they were.
P_ARM = 17
P_MIX = 18  # 16 entries, row-major: the mixing matrix (rotor thrusts → thrust and moments)
P_ALLOC = P_MIX + 16  # 16 entries, row-major: its inverse (thrust and moments → rotor thrusts)
N_PARAMS = P_ALLOC + 16

# State indices, eq. 2's order. Under the rigid-body dynamics the kernel integrates the body rates
# p, q, r in the slots DPHI, DTHETA, DPSI; recorded states always hold the Euler-angle rates.
PHI, DPHI, THETA, DTHETA, PSI, DPSI, X, DX, Y, DY, Z, DZ = range(12)
STATE_NAMES = ("phi", "dphi", "theta", "dtheta", "psi", "dpsi", "x", "dx", "y", "dy", "z", "dz")
N_ROTORS = 4
