"""The public simulation API: ``prepare`` a reference grid once, run populations on it, or
``simulate`` one gain vector and get its whole trajectory back."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field

import numba
import numpy as np

from quadtune.control.pid import gains_from_any
from quadtune.defaults import DT
from quadtune.errors import ConfigError
from quadtune.model.params import PHI, PSI, THETA, QuadParams, X, Y, Z
from quadtune.model.wind import WindConfig, wind_forces
from quadtune.scenarios import Scenario, get_scenario
from quadtune.sim.exits import ExitReason
from quadtune.sim.kernel import (
    N_OUT,
    OUT_EXIT,
    OUT_SATURATED,
    OUT_STEPS,
    simulate_batch_parallel,
    simulate_batch_serial,
)
from quadtune.sim.kernel import cost_limits as kernel_cost_limits

# A candidate farther than this from its reference is taken as diverged (docs/engine.md).
MAX_DISTANCE_M = 20.0
# The longest flight prepare() samples: 10,000 s at the paper's 10 ms (a waypoint course's times
# reach ±10,000 s). Its grid, reference and wind arrays alone take ~100 MB; a duration of 1e9 s
# asked numpy for 745 GiB and died with a MemoryError.
FLIGHT_STEPS_MAX = 1_000_000

# The threading rule (measured: docs/engine.md, "Threads"). Below PARALLEL_MIN_BATCH candidates a
# batch runs on the calling thread: waking numba's pool costs more than it saves, and one flight
# under load was ~20× slower through the parallel path. Larger batches use every numba thread
# with a dynamic schedule of PARALLEL_CHUNK candidates per grab, because diverging and pruned
# flights make flight lengths very unequal and a static split leaves a core idle — but only
# while the cores have room: when the 1-minute load average already exceeds the cores (+ half a
# core of slack for this process's own threads), threads only wait for each other and the batch
# runs on the calling thread too. Results never depend on the choice.
PARALLEL_MIN_BATCH = 128
PARALLEL_CHUNK = 4
LOAD_SLACK = 0.5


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
    dt: float = DT,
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
    steps = duration / dt
    if not math.isfinite(steps) or round(steps) > FLIGHT_STEPS_MAX:
        raise ConfigError(f"duration must be at most {FLIGHT_STEPS_MAX:,} steps of dt = {dt:g} s "
                          f"({FLIGHT_STEPS_MAX * dt:g} s), not {duration:g} s")
    n_steps = int(round(steps))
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


def cores_saturated() -> bool:
    """The 1-minute load average is above the cores this process may use (+ LOAD_SLACK)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1
    try:
        return os.getloadavg()[0] > cores + LOAD_SLACK
    except OSError:  # no load average on this platform
        return False


def threads_for(n: int) -> int:
    """How many threads a batch of ``n`` flights runs on: 1 below ``PARALLEL_MIN_BATCH`` (and for
    a single flight, always) or while the cores are saturated, else numba's current thread count
    (which a worker process may have lowered with ``numba.set_num_threads``)."""
    if n < PARALLEL_MIN_BATCH:
        return 1
    threads = numba.get_num_threads()
    return 1 if threads > 1 and cores_saturated() else threads


def dispatch(serial: Callable[..., None], parallel: Callable[..., None], args: tuple, n: int,
             threads: int | None = None) -> None:
    """Run a batch of ``n`` flights through a kernel's serial or ``prange`` entry point by the
    threading rule (``threads_for``; ``threads`` overrides it). The parallel one runs on that many
    numba threads with a dynamic schedule of ``PARALLEL_CHUNK`` flights per grab, and numba's
    thread count is restored afterwards. Every batched kernel (tuning, Monte Carlo metrics) goes
    through here, so they share one rule."""
    nthreads = threads_for(n) if threads is None else int(threads)
    if nthreads <= 1:
        serial(*args)
        return
    previous = numba.get_num_threads()
    numba.set_num_threads(min(nthreads, numba.config.NUMBA_NUM_THREADS))
    try:
        with numba.parallel_chunksize(PARALLEL_CHUNK):
            parallel(*args)
    finally:
        numba.set_num_threads(previous)


@dataclass(frozen=True)
class Pruning:
    """Per-candidate exact early abandoning for one batch (docs/engine.md, "Exact early
    abandoning"). Candidate i is certainly rejected once

        bound_i(J) = (prior_i + min(J, floor)) / n_flights > reject_above_i,

    J being its eq. 6 cost on this flight so far (numpy's operations, in this order, give its
    final objective from its final J; needs ``alpha`` ≥ 0)."""

    reject_above: np.ndarray  # (n,): +inf never prunes
    prior: np.ndarray  # (n,): the sum of the candidate's costs on earlier flights of the objective
    floor: float  # the smallest divergence penalty: a flight that diverges later costs at least this
    n_flights: int  # flights the objective averages over

    def bound(self, cost: np.ndarray) -> np.ndarray:
        return (np.asarray(self.prior, dtype=np.float64) + np.minimum(cost, self.floor)) / self.n_flights

    def cost_limits(self) -> np.ndarray:
        """Per candidate, a limit L on this flight's J ≥ 0 with J > L ⇔ bound(J) > reject_above, so
        the kernel's hot loop makes one comparison and no division (``kernel.cost_limits``: an exact
        bisection over float bit patterns, compiled, about a microsecond per candidate)."""
        reject = np.ascontiguousarray(self.reject_above, dtype=np.float64)
        limits = np.empty_like(reject)
        kernel_cost_limits(reject, np.ascontiguousarray(self.prior, dtype=np.float64), float(self.floor),
                           float(self.n_flights), limits)
        return limits


def per_flight(rows: np.ndarray | None, shared: np.ndarray, n: int, name: str) -> np.ndarray:
    """The kernel's per-flight array: ``rows`` (one per flight) or ``shared`` as a single row."""
    if rows is None:
        return np.ascontiguousarray(shared[None], dtype=np.float64)
    rows = np.ascontiguousarray(rows, dtype=np.float64)
    if rows.shape != (n, *shared.shape):
        raise ValueError(f"{name} must have shape {(n, *shared.shape)}, not {rows.shape}")
    return rows


def run_batch(
    setup: SimSetup,
    gains: np.ndarray,
    record: bool = False,
    *,
    alpha: float = math.nan,
    pruning: Pruning | None = None,
    threads: int | None = None,
    params: np.ndarray | None = None,
    forces: np.ndarray | None = None,
    motors: np.ndarray | None = None,
):
    """Run a population (n, 18) on ``setup``; returns (out, states, controls).

    ``out`` (n, N_OUT) holds the kernel's accumulators, steps, ExitReason code and eq. 6 cost with
    weight ``alpha`` (NaN when no alpha is given; see ``quadtune.sim.kernel``). ``pruning`` (needs
    a finite ``alpha`` ≥ 0) lets the kernel abandon flights the optimizer will certainly reject.
    ``threads`` overrides the threading rule (``threads_for``). ``params`` (n, N_PARAMS, in
    ``QuadParams.to_array`` order) and ``forces`` (n, N+1, 3) give each flight its own vehicle and
    external force instead of the setup's (Monte Carlo robustness, ``quadtune.robustness``); the
    controller keeps assuming the setup's vehicle. With ``record``, ``motors`` (n, N+1, 4), if
    given, receives each flight's rotor thrusts (the motor states; NaN after a flight ends)."""
    gains = np.ascontiguousarray(np.atleast_2d(gains), dtype=np.float64)
    n = gains.shape[0]
    out = np.zeros((n, N_OUT))
    if record:
        states = np.full((n, setup.n_steps + 1, 12), np.nan)
        controls = np.full((n, setup.n_steps, 4), np.nan)
        if motors is None:
            motors = np.full((n, setup.n_steps + 1, 4), np.nan)
        elif motors.shape != (n, setup.n_steps + 1, 4) or motors.dtype != np.float64 or not motors.flags.c_contiguous:
            raise ValueError(f"motors must be a C-contiguous float64 array of shape {(n, setup.n_steps + 1, 4)}")
    else:
        states = np.zeros((1, 1, 12))
        controls = np.zeros((1, 1, 4))
        motors = np.zeros((1, 1, 4))
    if pruning is None:
        limits = np.full(n, math.inf)
    else:
        if not (alpha >= 0.0 and len(pruning.reject_above) == n):
            raise ValueError("pruning needs alpha >= 0 and one threshold per candidate")
        limits = np.ascontiguousarray(pruning.cost_limits())
    args = (
        gains, setup.reference, setup.reference_rate, per_flight(forces, setup.force, n, "forces"),
        per_flight(params, setup.param_array, n, "params"), setup.param_array, setup.dt,
        setup.os_dir, MAX_DISTANCE_M, float(alpha), limits, int(record), states, controls, motors, out,
    )
    dispatch(simulate_batch_serial, simulate_batch_parallel, args, n, threads)
    return out, states, controls


@dataclass
class SimResult:
    """One simulated flight. Arrays end where the flight ended: a diverged run is cut at its last
    valid state, so every array is finite."""

    t: np.ndarray  # (N+1,)
    state: np.ndarray  # (N+1, 12), eq. 2's order (Euler-angle rates under every dynamics)
    reference: np.ndarray  # (N+1, 3)
    reference_rate: np.ndarray  # (N+1, 3)
    control: np.ndarray  # (N, 4): U_z, U_phi, U_theta, U_psi, held over each step
    wind_force: np.ndarray  # (N, 3): F_x, F_y, F_z held over each step
    exit_reason: ExitReason  # how the flight ended (never PRUNED: simulate does not prune)
    gains: np.ndarray
    scenario: Scenario
    dt: float
    duration: float
    wind: WindConfig | None
    params: QuadParams
    # (N+1, 4): each rotor's thrust [N] (the motor states) with rotors, None with ideal actuators
    rotor_thrust: np.ndarray | None = None
    saturated_steps: int = 0  # steps in which a rotor command was clipped to 0 or T_max

    @property
    def diverged(self) -> bool:
        """Non-finite state, tilt past 90° or too far from the reference (``exit_reason``)."""
        return self.exit_reason.diverged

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
    dt: float = DT,
    wind: None | int | dict | WindConfig = None,
    params: QuadParams | dict | None = None,
) -> SimResult:
    """Fly one gain vector (18 values, ``[kp, ki, kd]`` for x, y, z, phi, theta, psi) on a scenario."""
    setup = prepare(scenario, duration, dt, wind, params)
    g = gains_from_any(gains)
    motors = np.full((1, setup.n_steps + 1, 4), np.nan)
    out, states, controls = run_batch(setup, g[None, :], record=True, motors=motors)
    return flight_result(setup, g, out[0], states[0], controls[0], motors=motors[0])


def flight_result(
    setup: SimSetup,
    gains: np.ndarray,
    out: np.ndarray,
    states: np.ndarray,
    controls: np.ndarray,
    force: np.ndarray | None = None,
    wind: WindConfig | None = None,
    params: QuadParams | None = None,
    motors: np.ndarray | None = None,
) -> SimResult:
    """The SimResult of one recorded flight of a batch (its ``out`` row, ``states``,
    ``controls`` and ``motors``), cut where it ended. ``force``/``wind``/``params`` override the setup's for a
    flight that had its own (``run_batch(..., params=, forces=)``)."""
    steps = int(out[OUT_STEPS])
    n_pts = steps + 1
    vehicle = setup.params if params is None else params
    return SimResult(
        t=setup.t[:n_pts].copy(),
        state=states[:n_pts],
        reference=setup.reference[:n_pts].copy(),
        reference_rate=setup.reference_rate[:n_pts].copy(),
        control=controls[:steps],
        wind_force=(setup.force if force is None else force)[:steps].copy(),
        exit_reason=ExitReason(int(out[OUT_EXIT])),
        gains=gains,
        scenario=setup.scenario,
        dt=setup.dt,
        duration=setup.duration,
        wind=setup.wind if force is None else wind,
        params=vehicle,
        rotor_thrust=None if vehicle.rotors is None or motors is None else motors[:n_pts],
        saturated_steps=int(out[OUT_SATURATED]),
    )
