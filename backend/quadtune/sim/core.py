"""The public simulation API: ``prepare`` a reference grid once, run populations on it, or
``simulate`` one gain vector and get its whole trajectory back."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from quadtune.control.pid import gains_from_any
from quadtune.errors import ConfigError
from quadtune.model.params import PHI, PSI, THETA, QuadParams, X, Y, Z
from quadtune.model.wind import WindConfig, wind_forces
from quadtune.scenarios import Scenario, get_scenario
from quadtune.sim.kernel import N_OUT, OUT_DIVERGED, OUT_STEPS, simulate_batch_kernel

# A candidate farther than this from its reference is taken as diverged (DESIGN.md).
MAX_DISTANCE_M = 20.0


@dataclass(frozen=True)
class SimSetup:
    """Everything a run needs that depends only on time: computed once, shared by a population."""

    scenario: Scenario
    dt: float
    duration: float
    wind: WindConfig | None
    params: QuadParams
    t: np.ndarray = field(repr=False)
    reference: np.ndarray = field(repr=False)
    reference_rate: np.ndarray = field(repr=False)
    force: np.ndarray = field(repr=False)
    param_array: np.ndarray = field(repr=False)
    os_dir: np.ndarray = field(repr=False)

    @property
    def n_steps(self) -> int:
        return len(self.t) - 1


def prepare(
    scenario: str | dict | Scenario = "step",
    duration: float | None = None,
    dt: float = 0.01,
    wind: None | int | dict | WindConfig = None,
    params: QuadParams | dict | None = None,
) -> SimSetup:
    """Sample the reference, its rate and the wind forces on the grid t_k = k·dt, k = 0..N."""
    scen = get_scenario(scenario)
    if not dt > 0:
        raise ConfigError("dt must be positive")
    duration = float(scen.default_duration if duration is None else duration)
    if not duration > 0:
        raise ConfigError("duration must be positive")
    n_steps = int(round(duration / dt))
    if n_steps < 1:
        raise ConfigError("duration must cover at least one step")
    if isinstance(params, dict) or params is None:
        params = QuadParams.from_dict(params)
    wind_cfg = WindConfig.coerce(wind)
    t = np.arange(n_steps + 1) * dt
    ref, rate = scen.reference(t)
    return SimSetup(
        scenario=scen,
        dt=float(dt),
        duration=n_steps * dt,
        wind=wind_cfg,
        params=params,
        t=t,
        reference=np.ascontiguousarray(ref, dtype=np.float64),
        reference_rate=np.ascontiguousarray(rate, dtype=np.float64),
        force=np.ascontiguousarray(wind_forces(t, wind_cfg, dt)),
        param_array=params.to_array(),
        os_dir=scen.step_direction().astype(np.float64),
    )


def run_batch(setup: SimSetup, gains: np.ndarray, record: bool = False):
    """Run a population (n, 18) on ``setup``; returns (out, states, controls).

    ``out`` (n, N_OUT) holds the kernel's accumulators (see ``quadtune.sim.kernel``)."""
    gains = np.ascontiguousarray(np.atleast_2d(gains), dtype=np.float64)
    n = gains.shape[0]
    out = np.zeros((n, N_OUT))
    if record:
        states = np.full((n, setup.n_steps + 1, 12), np.nan)
        controls = np.full((n, setup.n_steps, 4), np.nan)
    else:
        states = np.zeros((1, 1, 12))
        controls = np.zeros((1, 1, 4))
    simulate_batch_kernel(
        gains, setup.reference, setup.reference_rate, setup.force, setup.param_array, setup.dt,
        setup.os_dir, MAX_DISTANCE_M, int(record), states, controls, out,
    )
    return out, states, controls


@dataclass
class SimResult:
    """One simulated flight. Arrays end where the flight ended: a diverged run is cut at its last
    valid state, so every array is finite."""

    t: np.ndarray  # (N+1,)
    state: np.ndarray  # (N+1, 12), eq. 2's order
    reference: np.ndarray  # (N+1, 3)
    reference_rate: np.ndarray  # (N+1, 3)
    control: np.ndarray  # (N, 4): U_z, U_phi, U_theta, U_psi, held over each step
    wind_force: np.ndarray  # (N, 3): F_x, F_y, F_z held over each step
    diverged: bool
    gains: np.ndarray
    scenario: Scenario
    dt: float
    duration: float
    wind: WindConfig | None
    params: QuadParams

    @property
    def position(self) -> np.ndarray:
        return self.state[:, [X, Y, Z]]

    @property
    def attitude(self) -> np.ndarray:
        """(N+1, 3): roll, pitch, yaw in radians."""
        return self.state[:, [PHI, THETA, PSI]]

    @property
    def error(self) -> np.ndarray:
        """eq. 13: reference minus position, (N+1, 3)."""
        return self.reference - self.position


def simulate(
    gains,
    scenario: str | dict | Scenario = "step",
    duration: float | None = None,
    dt: float = 0.01,
    wind: None | int | dict | WindConfig = None,
    params: QuadParams | dict | None = None,
) -> SimResult:
    """Fly one gain vector (18 values, ``[kp, ki, kd]`` for x, y, z, phi, theta, psi) on a scenario."""
    setup = prepare(scenario, duration, dt, wind, params)
    g = gains_from_any(gains)
    out, states, controls = run_batch(setup, g[None, :], record=True)
    steps = int(out[0, OUT_STEPS])
    diverged = bool(out[0, OUT_DIVERGED])
    n_pts = steps + 1
    return SimResult(
        t=setup.t[:n_pts].copy(),
        state=states[0, :n_pts],
        reference=setup.reference[:n_pts].copy(),
        reference_rate=setup.reference_rate[:n_pts].copy(),
        control=controls[0, :steps],
        wind_force=setup.force[:steps].copy(),
        diverged=diverged,
        gains=g,
        scenario=setup.scenario,
        dt=setup.dt,
        duration=setup.duration,
        wind=setup.wind,
        params=setup.params,
    )
