"""The batched, compiled simulation kernel: one population of gain vectors against one reference.

Each candidate's state lives in registers (tuples), nothing is allocated in the time loop, and a
candidate stops at once when it diverges — or, in tuning, as soon as its partial eq. 6 cost proves
that the optimizer will reject it (exact early abandoning, docs/engine.md). The kernel integrates,
accumulates ITAE and overshoot, and composes eq. 6 per flight (``eq6_cost``, the one home of that
sum, so that the partial cost it prunes on and the final cost the optimizer compares are the same
floating-point operations); the divergence penalty and the mean over flights stay in numpy
(``quadtune.tuning``). The same kernel serves tuning (no recording) and ``simulate`` (recording).

Two entry points share ``simulate_one``: ``simulate_batch_serial`` (one thread: single flights and
small batches) and ``simulate_batch_parallel`` (``prange`` over candidates; ``quadtune.sim.core``
picks the entry point and the schedule, see ``threads_for``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from quadtune.control.pid import cascaded_pid, gains_tuple
from quadtune.jit import jit
from quadtune.model.dynamics import (
    attitude_trig,
    hover_thrusts,
    observed_state,
    params_tuple,
    plant_step,
    rotor_constants,
)
from quadtune.model.params import PHI, THETA, X, Y, Z
from quadtune.sim.exits import ExitReason

# Columns of the kernel's per-candidate output.
OUT_ITAE = 0  # 3 columns: ∫ t |e_i| dt per axis (trapezoid)
OUT_OS = 3  # 3 columns: overshoot per axis in metres (docs/engine.md)
OUT_STEPS = 6  # RK4 steps integrated (N when the flight completed)
OUT_EXIT = 7  # ExitReason code of how the flight ended
OUT_COST = 8  # eq. 6 of the flight (``eq6_cost``); a lower bound of it when pruned
OUT_SATURATED = 9  # steps in which a rotor command was clipped to 0 or T_max (0 without rotors)
N_OUT = 10

# ExitReason codes as plain ints for the jitted code.
EXIT_COMPLETED = int(ExitReason.COMPLETED)
EXIT_NON_FINITE = int(ExitReason.NON_FINITE)
EXIT_TILT = int(ExitReason.TILT)
EXIT_TOO_FAR = int(ExitReason.TOO_FAR)
EXIT_PRUNED = int(ExitReason.PRUNED)

HALF_PI = math.pi / 2.0


@jit(inline="always")
def axis_overshoot(error, direction):  # pragma: no cover - jitted
    """Overshoot sample of one axis (docs/engine.md, "objective"): for a step (direction ±1) how far the position is
    past the set-point in the step's direction; for a trajectory (direction 0) |e|."""
    if direction == 0.0:
        return abs(error)
    return -direction * error


@jit(inline="always")
def accumulate(out, s, ref, k, t, w, os_dir):  # pragma: no cover - jitted
    """Add the sample at grid point ``k`` (time ``t``, trapezoid weight ``w``) to ITAE and the
    overshoot maxima of the three axes."""
    for a in range(3):
        e = ref[k, a] - s[X + 2 * a]  # x, y, z sit at 6, 8, 10
        out[OUT_ITAE + a] += w * t * abs(e)
        o = axis_overshoot(e, os_dir[a])
        if o > out[OUT_OS + a]:
            out[OUT_OS + a] = o


@jit(inline="always")
def divergence(s, ref, k, max_distance):  # pragma: no cover - jitted
    """The ExitReason code of a diverged state — non-finite, tilt past 90°, or farther than
    ``max_distance`` from the reference — or ``EXIT_COMPLETED`` (0) while it is fine."""
    for i in range(12):
        if not math.isfinite(s[i]):
            return EXIT_NON_FINITE
    if abs(s[PHI]) > HALF_PI or abs(s[THETA]) > HALF_PI:
        return EXIT_TILT
    dx, dy, dz = s[X] - ref[k, 0], s[Y] - ref[k, 1], s[Z] - ref[k, 2]
    if dx * dx + dy * dy + dz * dz > max_distance * max_distance:
        return EXIT_TOO_FAR
    return EXIT_COMPLETED


# Compiled WITHOUT fast-math and not inlined at numba level: fast-math flags are attached per
# instruction, so the kernel's ``contract`` cannot fuse α·OS + ITAE here. The partial cost that
# pruning compares and the final cost the optimizer receives both come from this one function
# (tests/test_prune.py checks it against Python's float arithmetic).
@jit(fastmath=False)
def eq6_cost(out, alpha):  # pragma: no cover - jitted
    """eq. 6 of one flight from its accumulators: J = (ITAE_x + ITAE_y) + ITAE_z
    + α·((OS_x + OS_y) + OS_z), in this order. Every accumulator only grows during a flight
    (ITAE adds t·|e|·w ≥ 0, OS is a running maximum from 0) and IEEE rounding is monotone, so for
    α ≥ 0 the value after any prefix of the flight never exceeds the value at its end."""
    itae = (out[OUT_ITAE] + out[OUT_ITAE + 1]) + out[OUT_ITAE + 2]
    overshoot = (out[OUT_OS] + out[OUT_OS + 1]) + out[OUT_OS + 2]
    return itae + alpha * overshoot


INF_BITS = 0x7FF0000000000000  # the bit pattern of +inf; non-negative floats order like their bits


@jit(fastmath=False)
def objective_bound(cost, prior, floor, n_flights):  # pragma: no cover - jitted
    """(prior + min(cost, floor)) / n_flights in plain IEEE operations: the same as numpy's
    ``quadtune.sim.core.Pruning.bound``."""
    return (prior + min(cost, floor)) / n_flights


@jit(fastmath=False)
def cost_limits(reject_above, prior, floor, n_flights, limits):  # pragma: no cover - jitted
    """Per candidate, the largest eq. 6 cost J of this flight that does not yet prove rejection:
    J > limit ⇔ objective_bound(J, …) > reject_above for every J ≥ 0. The bound is non-decreasing
    in J, so the proving J form [J*, ∞): bisection over the bit patterns finds J*, the limit is the
    float below it (a negative one when J* = 0: prune at once), +inf when no J proves it."""
    bits = np.zeros(1, dtype=np.int64)
    value = bits.view(np.float64)
    for i in range(limits.shape[0]):
        lo, hi = 0, INF_BITS
        # J* is usually within a few ulps of reject_above·n − prior: bracket it there first (a
        # bracket is only used once both ends are checked, so this only saves iterations).
        value[0] = reject_above[i] * n_flights - prior[i]
        if value[0] >= 0.0 and value[0] < math.inf:
            guess = bits[0]
            lo_try, hi_try = max(guess - 4096, 0), min(guess + 4096, INF_BITS)
            bits[0] = hi_try
            hi_ok = objective_bound(value[0], prior[i], floor, n_flights) > reject_above[i]
            bits[0] = lo_try - 1
            lo_ok = lo_try == 0 or not objective_bound(value[0], prior[i], floor, n_flights) > reject_above[i]
            if hi_ok and lo_ok:
                lo, hi = lo_try, hi_try
        while lo < hi:
            mid = lo + (hi - lo) // 2
            bits[0] = mid
            if objective_bound(value[0], prior[i], floor, n_flights) > reject_above[i]:
                hi = mid
            else:
                lo = mid + 1
        bits[0] = hi
        if not objective_bound(value[0], prior[i], floor, n_flights) > reject_above[i]:
            limits[i] = math.inf
        elif hi == 0:
            limits[i] = -5e-324  # the float below 0.0
        else:
            bits[0] = hi - 1
            limits[i] = value[0]


@jit(inline="always")
def loop_step(s, motors, integ, r, rdot, f, g, p, c, rc, dt):  # pragma: no cover - jitted
    """One step of the closed loop — the one loop body of every flight: tuning, recording, the
    Monte Carlo metrics and the hover linearisation (``quadtune.stability``).

    The controller (eq. 4–5, vehicle ``c`` assumed) reads the state in eq. 2's meaning
    (``observed_state``: Euler-angle rates from the body rates under the rigid body), and its
    controls are held through ``plant_step`` of the flying vehicle ``p`` (rotor constants ``rc``).
    Returns (state, motor thrusts, integrals, controls, 1 if a rotor saturated)."""
    trig = attitude_trig(s)
    u, integ = cascaded_pid(observed_state(s, trig, p), trig, r, rdot, g, integ, c, dt)
    s, motors, sat = plant_step(s, motors, trig, u, f, p, c, rc, dt)
    return s, motors, integ, u, sat


@jit
def simulate_one(
    ga, ref, refdot, force, pa, ca, dt, os_dir, max_distance, alpha, cost_limit, record, states, controls, motors_rec,
    out
):  # pragma: no cover - jitted
    """Fly one gain vector from the zero state (paper section 3.3) over the grid of ``ref``.

    ``pa`` is the vehicle that flies (eq. 1 or the model it chooses), ``ca`` the vehicle the
    controller assumes (its m·g feed-forward, eq. 4's g and its rotor allocation): the same in
    tuning, different in a Monte Carlo study. With rotors the motors start at hover thrust; with
    ``record`` their thrusts go to ``motors_rec`` (N+1, 4), and recorded states hold Euler-angle
    rates whatever the dynamics (``observed_state``).

    After each grid point's sample the flight stops as pruned once its partial eq. 6 cost exceeds
    ``cost_limit`` (+inf: never; ``quadtune.sim.core.Pruning`` derives it exactly from the
    optimizer's threshold). The final grid point is not checked: a flight that reaches it is
    complete and its cost exact."""
    n_steps = ref.shape[0] - 1
    # Tuples, not arrays: loop-invariant values the compiler can keep in registers and hoist.
    p, c, g = params_tuple(pa), params_tuple(ca), gains_tuple(ga)
    rc = rotor_constants(pa, ca, dt)
    s = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    integ = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    motors = hover_thrusts(p)
    saturated = 0
    for j in range(out.shape[0]):
        out[j] = 0.0
    if record:
        for i in range(12):
            states[0, i] = 0.0
        for i in range(4):
            motors_rec[0, i] = motors[i]
    steps = n_steps
    for k in range(n_steps):
        accumulate(out, s, ref, k, k * dt, 0.5 * dt if k == 0 else dt, os_dir)
        # Checked even with cost_limit = +inf: one code path, so a pruned run and a full run
        # execute the same instructions up to the point where the pruned one stops.
        if eq6_cost(out, alpha) > cost_limit:
            steps = k
            out[OUT_EXIT] = EXIT_PRUNED
            break
        s, motors, integ, u, sat = loop_step(
            s, motors, integ, (ref[k, 0], ref[k, 1], ref[k, 2]), (refdot[k, 0], refdot[k, 1], refdot[k, 2]),
            (force[k, 0], force[k, 1], force[k, 2]), g, p, c, rc, dt,
        )
        saturated += sat
        if record:
            for i in range(4):
                controls[k, i] = u[i]
        reason = divergence(s, ref, k + 1, max_distance)
        if reason != EXIT_COMPLETED:
            steps = k
            out[OUT_EXIT] = reason
            break
        if record:
            seen = observed_state(s, attitude_trig(s), p)
            for i in range(12):
                states[k + 1, i] = seen[i]
            for i in range(4):
                motors_rec[k + 1, i] = motors[i]
    if out[OUT_EXIT] == EXIT_COMPLETED:
        accumulate(out, s, ref, n_steps, n_steps * dt, 0.5 * dt, os_dir)
    out[OUT_STEPS] = steps
    out[OUT_COST] = eq6_cost(out, alpha)
    out[OUT_SATURATED] = saturated


@jit(inline="always")
def _fly(
    i, j, gains, ref, refdot, force, p, cp, dt, os_dir, max_distance, alpha, limits, record, states, controls, motors,
    out
):  # pragma: no cover - jitted
    """Candidate ``i``, recording into row ``j`` of ``states``/``controls``. ``p`` (m, N_PARAMS) and
    ``force`` (m, N+1, 3) hold one vehicle and one wind per flight (m = n) or one shared by all
    (m = 1): Monte Carlo studies fly perturbed vehicles in one batch; ``cp`` (N_PARAMS,) is the vehicle
    the controller assumes."""
    simulate_one(
        gains[i], ref, refdot, force[i % force.shape[0]], p[i % p.shape[0]], cp, dt, os_dir, max_distance, alpha,
        limits[i],
        record, states[j], controls[j], motors[j], out[i],
    )


@jit
def simulate_batch_serial(
    gains, ref, refdot, force, p, cp, dt, os_dir, max_distance, alpha, limits, record, states, controls, motors, out
):  # pragma: no cover - jitted
    """Simulate ``gains`` (n, 18) one after the other on the calling thread: a single flight, or a
    batch too small to pay for threads. Arguments as ``simulate_batch_parallel``."""
    for i in range(gains.shape[0]):
        _fly(i, i * record, gains, ref, refdot, force, p, cp, dt, os_dir, max_distance, alpha, limits, record,
             states, controls, motors, out)


@jit(parallel=True)
def simulate_batch_parallel(
    gains, ref, refdot, force, p, cp, dt, os_dir, max_distance, alpha, limits, record, states, controls, motors, out
):  # pragma: no cover - jitted
    """Simulate ``gains`` (n, 18) on the reference grid ``ref``/``refdot`` (N+1, 3) with per-step
    external forces ``force`` (1 or n, N+1, 3), vehicle parameters ``p`` (1 or n, N_PARAMS: one row
    shared by every candidate, or one per candidate; ``QuadParams.to_array``), the controller's
    model of the vehicle ``cp``
    (N_PARAMS,) and eq. 6 weight ``alpha``. ``limits`` (n,) holds each candidate's eq. 6 cost limit for
    this flight (see ``simulate_one``). Writes ``out``
    (n, N_OUT) and, if ``record``, ``states`` (n, N+1, 12), ``controls`` (n, N, 4) and ``motors``
    (n, N+1, 4).

    ``prange`` over candidates; the caller sets numba's thread count and chunk size."""
    for i in prange(gains.shape[0]):
        # without recording, every candidate shares the 1-row dummy arrays
        _fly(i, i * record, gains, ref, refdot, force, p, cp, dt, os_dir, max_distance, alpha, limits, record,
             states, controls, motors, out)
