"""Cross-checking tuned gains in an independent simulator: RotorPy (UPenn's multirotor simulator).

``crosscheck(gains, scenario, sim="rotorpy", mode=...)`` flies the gains with quadtune's own
controller — ``quadtune.control.pid.cascaded_pid``, the function the kernel inlines, called here
once per 10-ms step — as RotorPy's collective-thrust-and-body-moments controller (its ``cmd_ctbm``
control abstraction) on a RotorPy ``Multirotor`` built from Table 1 (``QuadParams``) plus the rotor
constants of ``rotor_constants`` (a ``quadtune.RotorParams``), and flies the same gains in quadtune
beside it (docs/engine.md, "Cross-checking in RotorPy").

The controller reads what it reads in quadtune: Z-Y-X Euler angles from RotorPy's quaternion (yaw
unwrapped, so that a turning vehicle's yaw error stays continuous), Euler-angle rates from its body
rates, and the position and velocity; its U_z is the collective thrust and its U_φ, U_θ, U_ψ give the
body moments L·U under eq. 1's lever reading, U under §3.1's torque reading (``QuadParams.attitude_input``). The
command is held over each step, as quadtune's kernel holds it.

Two modes:

- ``ideal``: everything the paper's model lacks is off — instant motors (the rotors spin at their
  command from the start of each step), no speed limits (a rotor may even push downwards, as the
  paper's unbounded U allows), no aerodynamics — and the paper's world-frame linear drag −K·v and
  its wind force are added. RotorPy cannot express those three, so ``PaperMultirotor`` overrides
  ``Multirotor._s_dot_fn`` (a private method: the extra pins rotorpy == ``ROTORPY_VERSION``). What
  is left differs from eq. 1 only by the attitude dynamics (body rates with Euler's equations, not
  Euler-angle accelerations), which is the rigid-body model's: this mode proves the adapter.
- ``full``: RotorPy's model with the vehicle's rotors — first-order motors, per-rotor speed limits
  [0, ω_max] (ω_max gives T_max), rotor drag (standing in for Table 1's horizontal drag; sized to it
  at hover for a vehicle without rotors of its own), plus the linear vertical drag and the same
  wind force.

A flight "survives" when it flies its whole duration without any of the kernel's exit reasons,
judged by the kernel's own check (``quadtune.sim.kernel.divergence``, the same limits), and its
metrics are quadtune's (``quadtune.metrics.tracking_metrics`` on the same grid).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from quadtune.control.pid import cascaded_pid, gains_from_any, gains_tuple
from quadtune.defaults import DT
from quadtune.errors import ConfigError
from quadtune.external.modes import ROTORPY_VERSION, CrosscheckMode, Simulator, rotorpy_available
from quadtune.metrics import tracking_metrics
from quadtune.model.dynamics import attitude_trig, params_tuple
from quadtune.model.params import AttitudeInput, QuadParams, RotorLayout, RotorParams
from quadtune.model.wind import WindConfig
from quadtune.scenarios import Scenario
from quadtune.sim.core import MAX_DISTANCE_M, SimResult, SimSetup, prepare, simulate
from quadtune.sim.exits import ExitReason
from quadtune.sim.kernel import divergence

# scipy's solve_ivp settings for RotorPy's step: DOP853 at these tolerances is deterministic and far
# below the 1e-7 m the ideal mode is held to (RotorPy's default RK45 moved positions by ~4e-7 m).
INTEGRATOR = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12}


def hover_speed(params: QuadParams, rotors: RotorParams) -> float:
    """ω at hover in rad/s: four rotors lift m g."""
    return math.sqrt(params.m * params.g / (4.0 * rotors.thrust_coefficient))


def speed_max(params: QuadParams, rotors: RotorParams) -> float:
    """ω_max in rad/s: the speed at which a rotor gives its T_max."""
    return math.sqrt(rotors.max_thrust(params.m, params.g) / rotors.thrust_coefficient)


def hover_rotor_drag(params: QuadParams, rotors: RotorParams) -> float:
    """The rotor drag k_d at which four rotors at hover drag like Table 1's K_x, K_y (their mean):
    4·ω_hover·k_d = K."""
    return 0.5 * (params.Kx + params.Ky) / (4.0 * hover_speed(params, rotors))


def rotor_constants(params: QuadParams) -> RotorParams:
    """The rotors RotorPy flies for the vehicle ``params``: its own (``QuadParams.rotors``), or, for
    a vehicle with ideal actuators, ``quadtune.RotorParams``'s defaults with rotor drag sized to
    Table 1's drag at hover (``hover_rotor_drag``). The one place the cross-check reads them."""
    if params.rotors is not None:
        return params.rotors
    base = RotorParams()
    return replace(base, rotor_drag=hover_rotor_drag(params, base))


def moment_arm(params: QuadParams) -> float:
    """The factor from the controller's U_φ, U_θ, U_ψ to body moments in N·m: L under eq. 1's lever
    reading (φ̈ = L·U_φ/I_x), 1 under §3.1's torque reading."""
    return params.L if params.attitude_input is AttitudeInput.LEVER else 1.0


@dataclass(frozen=True)
class FlightSummary:
    """One flight of a cross-check: in RotorPy or quadtune's own prediction of it."""

    survived: bool  # flew the whole duration without any of the kernel's exit reasons
    exit_reason: ExitReason
    exit_time_s: float  # when it ended: the duration when it survived, else the first diverged state's time
    rmse: float
    mae: float
    iae: float
    itae: float
    saturated_fraction: float | None  # steps with a rotor commanded past its limits; None: no rotors

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["exit_reason"] = self.exit_reason.label
        return d


@dataclass(frozen=True)
class CrosscheckResult:
    """A cross-check of one gain vector on one scenario: RotorPy's flight and quadtune's beside it."""

    sim: Simulator
    mode: CrosscheckMode
    scenario: dict
    duration: float
    dt: float
    wind: dict | None
    params: dict
    gains: list[float]
    rotorpy: FlightSummary
    quadtune: FlightSummary
    max_gap_m: float  # the largest position difference of the two flights while both flew
    wall_s: float  # RotorPy's flight, wall-clock seconds
    simulator_version: str

    @property
    def rmse_ratio(self) -> float | None:
        """RotorPy's RMSE over quadtune's, when both survived (the transfer table's ratio)."""
        return _ratio(self.rotorpy.rmse, self.quadtune.rmse) if self.rotorpy.survived and self.quadtune.survived \
            else None

    @property
    def itae_ratio(self) -> float | None:
        return _ratio(self.rotorpy.itae, self.quadtune.itae) if self.rotorpy.survived and self.quadtune.survived \
            else None

    def to_dict(self) -> dict[str, Any]:
        return {
            "sim": self.sim.value, "mode": self.mode.value, "scenario": self.scenario,
            "duration": self.duration, "dt": self.dt, "wind": self.wind, "params": self.params,
            "gains": self.gains, "rotorpy": self.rotorpy.to_dict(), "quadtune": self.quadtune.to_dict(),
            "max_gap_m": self.max_gap_m, "rmse_ratio": self.rmse_ratio, "itae_ratio": self.itae_ratio,
            "wall_s": self.wall_s, "simulator_version": self.simulator_version,
        }


def _ratio(a: float, b: float) -> float | None:
    return a / b if b > 0 and math.isfinite(a) and math.isfinite(b) else None


def _vehicle_params(params: QuadParams, rotors: RotorParams, mode: CrosscheckMode) -> dict[str, Any]:
    """RotorPy's ``quad_params`` dictionary for Table 1's vehicle with ``rotors``: rotor 1 on +x
    ("+") or at 45° ("x"), counter-clockwise, alternating spin, as ``quadtune.model.params.mixing_matrix``."""
    full = mode == CrosscheckMode.FULL
    angles = np.arange(4) * (math.pi / 2.0) + (math.pi / 4.0 if rotors.layout is RotorLayout.X else 0.0)
    x, y = params.L * np.cos(angles), params.L * np.sin(angles)
    x[np.abs(x) < 1e-15 * params.L] = 0.0
    y[np.abs(y) < 1e-15 * params.L] = 0.0
    return {
        "mass": params.m, "Ixx": params.Ix, "Iyy": params.Iy, "Izz": params.Iz, "Ixy": 0.0, "Ixz": 0.0, "Iyz": 0.0,
        "num_rotors": 4,
        "rotor_pos": {f"r{i + 1}": np.array([x[i], y[i], 0.0]) for i in range(4)},
        "rotor_directions": np.array([1, -1, 1, -1]),
        "rotor_speed_min": 0.0 if full else -math.inf,
        "rotor_speed_max": speed_max(params, rotors) if full else math.inf,
        "k_eta": rotors.thrust_coefficient, "k_m": rotors.drag_torque_coefficient,
        # RotorPy's H-force −ω·k_d·v per rotor in the rotor plane (RotorParams.rotor_drag); no inflow
        "k_d": rotors.rotor_drag if full else 0.0, "k_z": 0.0,
        "k_h": 0.0, "k_flap": 0.0, "c_Dx": 0.0, "c_Dy": 0.0, "c_Dz": 0.0,
        "tau_m": rotors.motor_time_constant, "motor_noise_std": 0.0,
    }


def _paper_multirotor_class():
    """``PaperMultirotor``, defined on first use so that quadtune imports without rotorpy."""
    global _PAPER_MULTIROTOR
    if _PAPER_MULTIROTOR is not None:
        return _PAPER_MULTIROTOR
    from rotorpy.vehicles.multirotor import Multirotor

    class PaperMultirotor(Multirotor):
        """RotorPy's multirotor with what it cannot express: the paper's world-frame linear drag
        −K·v and an external force held over the step (the wind, eq. 20), and optionally instant
        motors with signed rotor thrust (the paper's unbounded actuators). Overrides the private
        ``Multirotor._s_dot_fn`` of rotorpy ``ROTORPY_VERSION``."""

        def __init__(self, quad_params, params: QuadParams, ideal: bool, **kwargs):
            super().__init__(quad_params, **kwargs)
            self.g = params.g
            self.weight = np.array([0.0, 0.0, -params.m * params.g])
            self.ideal = ideal
            # Rotor drag, where there is any, stands in for Table 1's horizontal drag (it is sized to
            # it at hover: ``hover_rotor_drag``); the vertical drag stays linear
            rotor_drag = not ideal and quad_params["k_d"] > 0
            self.linear_drag = np.array([0.0 if rotor_drag else params.Kx, 0.0 if rotor_drag else params.Ky,
                                         params.Kz])
            self.external_force = np.zeros(3)  # N, world frame, set before each step

        def _s_dot_fn(self, t, s, cmd_rotor_speeds):
            if self.ideal:  # instant motors: the rotors spin at their command all step long
                s = s.copy()
                s[16:] = cmd_rotor_speeds
            s_dot = super()._s_dot_fn(t, s, cmd_rotor_speeds)
            R = None
            if self.ideal:
                s_dot[16:] = 0.0
                backwards = np.maximum(-cmd_rotor_speeds, 0.0)
                if backwards.any():
                    # RotorPy's thrust k_eta·ω² cannot push downwards; its wrench is linear in ω²
                    # with aerodynamics off, so removing twice the reversed rotors' share gives the
                    # signed thrust k_eta·ω·|ω|
                    from scipy.spatial.transform import Rotation

                    R = Rotation.from_quat(s[6:10]).as_matrix()
                    force_b, moment_b = self.compute_body_wrench(s[10:13], backwards, np.zeros(3))
                    s_dot[3:6] -= 2.0 * (R @ force_b) / self.mass
                    s_dot[10:13] -= 2.0 * (self.inv_inertia @ moment_b)
            s_dot[3:6] += (self.external_force - self.linear_drag * s[3:6]) / self.mass
            return s_dot

    _PAPER_MULTIROTOR = PaperMultirotor
    return PaperMultirotor


_PAPER_MULTIROTOR: Any = None


def euler_state(x, v, q, w, psi_previous: float) -> tuple[float, ...]:
    """quadtune's 12-state (eq. 2's order) from RotorPy's position, velocity, quaternion [i, j, k, w]
    and body rates: Z-Y-X Euler angles (yaw unwrapped next to ``psi_previous``) and their rates by
    the Z-Y-X kinematics φ̇ = p + (q sin φ + r cos φ) tan θ, θ̇ = q cos φ − r sin φ,
    ψ̇ = (q sin φ + r cos φ) / cos θ."""
    from scipy.spatial.transform import Rotation

    psi, theta, phi = Rotation.from_quat(q).as_euler("ZYX")
    psi = psi_previous + (psi - psi_previous + math.pi) % (2.0 * math.pi) - math.pi
    p, qq, r = w
    sphi, cphi, cth = math.sin(phi), math.cos(phi), math.cos(theta)
    turn = qq * sphi + r * cphi
    return (
        float(phi), float(p + turn * math.tan(theta)), float(theta), float(qq * cphi - r * sphi),
        float(psi), float(turn / cth), float(x[0]), float(v[0]), float(x[1]), float(v[1]), float(x[2]), float(v[2]),
    )


def _summary(result: SimResult, saturated: float | None) -> FlightSummary:
    reason = result.exit_reason
    steps = len(result.t) - 1
    m = tracking_metrics(result)
    return FlightSummary(
        survived=reason == ExitReason.COMPLETED,
        exit_reason=reason,
        exit_time_s=result.duration if reason == ExitReason.COMPLETED else (steps + 1) * result.dt,
        rmse=m["rmse"], mae=m["mae"], iae=m["iae"], itae=m["itae"], saturated_fraction=saturated,
    )


def fly_rotorpy(setup: SimSetup, gains: np.ndarray, mode: CrosscheckMode,
                rotors: RotorParams | None = None) -> tuple[SimResult, float]:
    """Fly ``gains`` in RotorPy on ``setup``'s grid, reference and wind force; returns the flight as a
    ``SimResult`` (Euler-angle states, cut where it ended, like the kernel's) and the fraction of
    steps in which a rotor was commanded past its speed limits."""
    params = setup.params
    rotors = rotor_constants(params) if rotors is None else rotors
    cls = _paper_multirotor_class()
    ideal = mode == CrosscheckMode.IDEAL
    quad = _vehicle_params(params, rotors, mode)
    hover = hover_speed(params, rotors)
    start = {"x": np.zeros(3), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]), "w": np.zeros(3),
             "wind": np.zeros(3), "rotor_speeds": np.full(4, hover)}
    vehicle = cls(quad, params, ideal, initial_state=start, control_abstraction="cmd_ctbm", aero=not ideal,
                  enable_ground=False, integrator_kwargs=dict(INTEGRATOR))
    state = {k: np.array(v, dtype=float) for k, v in start.items()}
    g, c = gains_tuple(gains), params_tuple(setup.param_array)
    arm = moment_arm(params)
    n = setup.n_steps
    states = np.zeros((n + 1, 12))
    controls = np.zeros((n, 4))
    s = euler_state(state["x"], state["v"], state["q"], state["w"], 0.0)
    integ = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    ref, rate, force = setup.reference, setup.reference_rate, setup.force
    steps, reason, saturated = n, ExitReason.COMPLETED, 0
    for k in range(n):
        u, integ = cascaded_pid(s, attitude_trig(s), (ref[k, 0], ref[k, 1], ref[k, 2]),
                                (rate[k, 0], rate[k, 1], rate[k, 2]), g, integ, c, setup.dt)
        controls[k] = u
        control = {"cmd_thrust": u[0], "cmd_moment": arm * np.array([u[1], u[2], u[3]])}
        cmd = vehicle.get_cmd_motor_speeds(state, control)
        if np.any(cmd < quad["rotor_speed_min"]) or np.any(cmd > quad["rotor_speed_max"]):
            saturated += 1
        vehicle.external_force = force[k]
        code = int(ExitReason.COMPLETED)
        try:
            with np.errstate(all="ignore"):
                state = vehicle.step(state, control, setup.dt)
        except (ValueError, FloatingPointError, np.linalg.LinAlgError):
            code = int(ExitReason.NON_FINITE)  # the integrator gave up on a blown-up state
        if ideal:
            state["rotor_speeds"] = cmd
        if code == ExitReason.COMPLETED:
            packed = np.concatenate([state["x"], state["v"], state["q"], state["w"]])
            if not np.all(np.isfinite(packed)):
                code = int(ExitReason.NON_FINITE)
            else:
                s = euler_state(state["x"], state["v"], state["q"], state["w"], s[4])
                code = int(divergence(s, ref, k + 1, MAX_DISTANCE_M))
        if code != ExitReason.COMPLETED:
            steps, reason = k, ExitReason(code)
            break
        states[k + 1] = s
    result = SimResult(
        t=setup.t[: steps + 1].copy(), state=states[: steps + 1], reference=ref[: steps + 1].copy(),
        reference_rate=rate[: steps + 1].copy(), control=controls[:steps], wind_force=force[:steps].copy(),
        exit_reason=reason, gains=gains, scenario=setup.scenario, dt=setup.dt, duration=setup.duration,
        wind=setup.wind, params=params,
    )
    return result, saturated / max(steps + (reason != ExitReason.COMPLETED), 1)


def crosscheck(
    gains,
    scenario: str | dict | Scenario = "step",
    sim: str | Simulator = Simulator.ROTORPY,
    mode: str | CrosscheckMode = CrosscheckMode.FULL,
    params: QuadParams | dict | None = None,
    wind: None | int | dict | WindConfig = None,
    duration: float | None = None,
    dt: float = DT,
) -> CrosscheckResult:
    """Fly ``gains`` on ``scenario`` in RotorPy (``mode`` "ideal" or "full", module docstring) and
    in quadtune, under the same vehicle ``params``, wind (a seed, a dict or a ``WindConfig``) and grid."""
    try:
        sim = Simulator(sim)
    except ValueError:
        raise ConfigError(f"sim must be one of {[s.value for s in Simulator]}, not {sim!r}") from None
    try:
        mode = CrosscheckMode(mode)
    except ValueError:
        raise ConfigError(f"mode must be one of {[m.value for m in CrosscheckMode]}, not {mode!r}") from None
    if (missing := rotorpy_available()) is not None:
        raise ConfigError(missing)
    g = gains_from_any(gains)
    if not np.all(np.isfinite(g)):
        raise ConfigError("gains must be finite numbers")
    setup = prepare(scenario, duration, dt, wind, params)
    started = time.perf_counter()
    flown, saturated = fly_rotorpy(setup, g, mode)
    wall = time.perf_counter() - started
    predicted = simulate(g, setup.scenario, setup.duration, setup.dt, setup.wind, setup.params)
    common = min(len(flown.t), len(predicted.t))
    gap = float(np.max(np.linalg.norm(flown.position[:common] - predicted.position[:common], axis=1)))
    return CrosscheckResult(
        sim=sim, mode=mode, scenario=setup.scenario.to_dict(), duration=setup.duration, dt=setup.dt,
        wind=None if setup.wind is None else setup.wind.to_dict(), params=setup.params.to_dict(),
        gains=[float(v) for v in g], rotorpy=_summary(flown, saturated), quadtune=_summary(predicted, None),
        max_gap_m=gap, wall_s=wall, simulator_version=ROTORPY_VERSION,
    )
