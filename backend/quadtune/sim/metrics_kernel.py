"""Flights that return their metrics instead of their trajectory: the Monte Carlo kernel.

A robustness study (``quadtune.robustness``) needs, per flight, the numbers of
``quadtune.evaluation.flat_metrics`` — eq. 14–17 of the Euclidean error, the control effort and on a
step the Table 3 figures — and never the trajectory. Recording (N+1, 12) states per flight and
reducing them in numpy cost more than the flight itself, so this entry point accumulates, at every
grid point, exactly the quantities those metrics are finished from (``quadtune.metrics``'s
``*_from`` helpers) into extra output columns, and records nothing.

It flies with the same compiled loop body as the tuning kernel (``loop_step``, ``divergence``)
under the same fast-math flags, so each flight's states are the bit-identical states
``simulate_one`` records (tests/test_robustness.py compares final positions); the tuning path pays
nothing for it. The accumulation
(``track_point``, ``step_point``, ``add_effort``) is compiled without fast-math and not inlined at numba level, so
each operation is the IEEE operation numpy performs on the recorded arrays: every step figure and
the Euclidean error itself are bit-identical. Only the order of the sums differs (numpy's pairwise
summation against a running sum here), which the Neumaier-compensated running sums make nearly
correctly rounded: the integrals agree to a few ulps (docs/engine.md, "Monte Carlo robustness").
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from quadtune.control.pid import gains_tuple
from quadtune.jit import jit
from quadtune.metrics import RISE_LEVELS, SETTLING_BANDS
from quadtune.model.dynamics import hover_thrusts, params_tuple, rotor_constants
from quadtune.model.params import X
from quadtune.sim.core import MAX_DISTANCE_M, SimSetup, dispatch, per_flight
from quadtune.sim.kernel import EXIT_COMPLETED, divergence, loop_step

# Columns of the per-flight output. A compensated sum S occupies two columns: S and its
# running compensation c (the sum is S + c).
M_STEPS = 0  # RK4 steps integrated (N when the flight completed)
M_EXIT = 1  # ExitReason code of how the flight ended
M_E2 = 2  # ∫ e² dt (trapezoid of the squared Euclidean error), compensated: 2 columns
M_E1 = 4  # ∫ |e| dt, compensated: 2 columns
M_TE1 = 6  # ∫ t |e| dt, compensated: 2 columns
M_EFFORT = 8  # Σ over steps of (U_z − m g)² + U_phi² + U_theta² + U_psi², compensated: 2 columns
M_AXIS = 10  # 3 × N_AXIS columns: the step quantities of axis x, y, z (offsets below)
A_LAST_2 = 0  # last grid index with |y − final| > 2 % of |size| (−1: never)
A_LAST_5 = 1  # the same for the 5 % band
A_OS = 2  # max over the flight of (y − final) / size
A_RISE = 3  # 2 × 3 columns, for the 10 % then the 90 % level: the first grid index i with
#             (y − y0)/size ≥ level (−1: not yet), and that fraction at i − 1 and at i
A_FRAC = 9  # (y − y0) / size at the previous grid point
A_Y = 10  # y at the latest grid point: at the end, the final position
N_AXIS = 11
M_SATURATED = M_AXIS + 3 * N_AXIS  # steps in which a rotor command was clipped (0 without rotors)
N_METRIC_OUT = M_SATURATED + 1


@jit(fastmath=False)
def compensated_add(total, comp, x):  # pragma: no cover - jitted
    """Neumaier's compensated summation: (total, comp) + x, the sum being total + comp. Plain IEEE
    operations (no fast-math: reassociation would cancel the compensation)."""
    t = total + x
    if abs(total) >= abs(x):
        comp += (total - t) + x
    else:
        comp += (x - t) + total
    return t, comp


@jit(fastmath=False)
def track_point(acc, s, ref, k, dt):  # pragma: no cover - jitted
    """Add grid point ``k`` (state ``s``) to the tracking accumulators ``acc`` = (∫e², its
    compensation, ∫|e|, …, ∫t|e|, …, e and t·e at the previous point) and return them, with numpy's
    operations on the recorded arrays: e = √((e_x² + e_y²) + e_z²) (``np.linalg.norm``), the
    trapezoid term d·(y_k + y_{k−1})/2.0 with d = t_k − t_{k−1} (``np.trapezoid``), t_k = k·dt
    (``setup.t``). A tuple, not the output row: the accumulators stay in registers."""
    e2, c2, e1, c1, te1, cte1, prev_e, prev_te = acc
    t = k * dt
    ex = ref[k, 0] - s[X]
    ey = ref[k, 1] - s[X + 2]
    ez = ref[k, 2] - s[X + 4]
    e = math.sqrt((ex * ex + ey * ey) + ez * ez)
    te = t * e
    if k > 0:
        d = t - (k - 1) * dt
        e2, c2 = compensated_add(e2, c2, d * (e * e + prev_e * prev_e) / 2.0)
        e1, c1 = compensated_add(e1, c1, d * (e + prev_e) / 2.0)
        te1, cte1 = compensated_add(te1, cte1, d * (te + prev_te) / 2.0)
    return e2, c2, e1, c1, te1, cte1, e, te


@jit(fastmath=False)
def step_point(out, s, k, final, size):  # pragma: no cover - jitted
    """Per axis with a step: the last grid index outside each settling band, the overshoot maximum
    and the samples around the first 10 %/90 % crossings, from which ``quadtune.metrics`` finishes
    the Table 3 figures (y0 = 0: every flight starts from the zero state), with its operations."""
    for a in range(3):
        if size[a] == 0.0:
            continue  # no step on this axis (step_metrics skips it; numba would raise on the division)
        c = M_AXIS + N_AXIS * a
        y = s[X + 2 * a]
        if abs(y - final[a]) > SETTLING_BANDS[0] * abs(size[a]):
            out[c + A_LAST_2] = k
        if abs(y - final[a]) > SETTLING_BANDS[1] * abs(size[a]):
            out[c + A_LAST_5] = k
        o = (y - final[a]) / size[a]
        if o > out[c + A_OS]:
            out[c + A_OS] = o
        frac = (y - 0.0) / size[a]
        for j in range(2):
            r = c + A_RISE + 3 * j
            if out[r] < 0.0 and frac >= RISE_LEVELS[j]:
                out[r] = k
                out[r + 1] = out[c + A_FRAC]
                out[r + 2] = frac
        out[c + A_FRAC] = frac
        out[c + A_Y] = y


@jit(fastmath=False)
def add_effort(effort, comp, u, mg):  # pragma: no cover - jitted
    """Add one step's ((U_z − m g)² + U_phi²) + U_theta²) + U_psi² (``quadtune.metrics.control_effort``,
    m g of the vehicle that flies) to the compensated effort sum (each step's four terms are summed
    plainly first: positive terms, so that costs at most an ulp or two of the total)."""
    uz = u[0] - mg
    return compensated_add(effort, comp, ((uz * uz + u[1] * u[1]) + u[2] * u[2]) + u[3] * u[3])


@jit
def simulate_metrics_one(
    ga, ref, refdot, force, pa, ca, dt, max_distance, final, size, step, out
):  # pragma: no cover - jitted
    """Fly one gain vector like ``kernel.simulate_one`` (vehicle ``pa`` flies, the controller
    assumes ``ca``; no pruning, no recording) and leave its metric accumulators in ``out``
    (N_METRIC_OUT,). ``final``/``size`` (3,): the reference's final value and the step size per
    axis (used with ``step`` only)."""
    n_steps = ref.shape[0] - 1
    p, c, g = params_tuple(pa), params_tuple(ca), gains_tuple(ga)
    rc = rotor_constants(pa, ca, dt)
    motors = hover_thrusts(p)
    saturated = 0
    mg = pa[0] * pa[2]
    for j in range(out.shape[0]):
        out[j] = 0.0
    for a in range(3):
        col = M_AXIS + N_AXIS * a
        out[col + A_LAST_2] = -1.0
        out[col + A_LAST_5] = -1.0
        out[col + A_OS] = -math.inf
        out[col + A_RISE] = -1.0
        out[col + A_RISE + 3] = -1.0
    s = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    integ = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    acc = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    effort, effort_comp = 0.0, 0.0
    steps = n_steps
    for k in range(n_steps):
        acc = track_point(acc, s, ref, k, dt)
        if step:
            step_point(out, s, k, final, size)
        s, motors, integ, u, sat = loop_step(
            s, motors, integ, (ref[k, 0], ref[k, 1], ref[k, 2]), (refdot[k, 0], refdot[k, 1], refdot[k, 2]),
            (force[k, 0], force[k, 1], force[k, 2]), g, p, c, rc, dt,
        )
        saturated += sat
        effort, effort_comp = add_effort(effort, effort_comp, u, mg)
        reason = divergence(s, ref, k + 1, max_distance)
        if reason != EXIT_COMPLETED:
            steps = k
            out[M_EXIT] = reason
            break
    if out[M_EXIT] == EXIT_COMPLETED:
        acc = track_point(acc, s, ref, n_steps, dt)
        if step:
            step_point(out, s, n_steps, final, size)
    out[M_E2], out[M_E2 + 1], out[M_E1], out[M_E1 + 1], out[M_TE1], out[M_TE1 + 1] = acc[:6]
    out[M_EFFORT], out[M_EFFORT + 1] = effort, effort_comp
    out[M_STEPS] = steps
    out[M_SATURATED] = saturated


@jit
def metrics_batch_serial(
    gains, ref, refdot, force, p, cp, dt, max_distance, final, size, step, out
):  # pragma: no cover - jitted
    """``metrics_batch_parallel`` on the calling thread (small batches, saturated cores)."""
    for i in range(gains.shape[0]):
        simulate_metrics_one(gains[i], ref, refdot, force[i % force.shape[0]], p[i % p.shape[0]], cp, dt,
                             max_distance, final, size, step, out[i])


@jit(parallel=True)
def metrics_batch_parallel(
    gains, ref, refdot, force, p, cp, dt, max_distance, final, size, step, out
):  # pragma: no cover - jitted
    """Fly ``gains`` (n, 18) with per-flight forces ``force`` and vehicles ``p`` (1 or n rows, as
    ``kernel.simulate_batch_parallel``), writing each flight's accumulators to ``out`` (n,
    N_METRIC_OUT). ``prange`` over flights; the caller sets numba's threads and chunk size."""
    for i in prange(gains.shape[0]):
        simulate_metrics_one(gains[i], ref, refdot, force[i % force.shape[0]], p[i % p.shape[0]], cp, dt,
                             max_distance, final, size, step, out[i])


def run_metrics_batch(
    setup: SimSetup,
    gains: np.ndarray,
    *,
    params: np.ndarray | None = None,
    forces: np.ndarray | None = None,
    threads: int | None = None,
) -> np.ndarray:
    """Fly a population (n, 18) on ``setup`` (per-flight ``params`` (n, 10) and ``forces``
    (n, N+1, 3) as ``quadtune.sim.core.run_batch``) and return its (n, N_METRIC_OUT)
    accumulators; ``quadtune.metrics.metrics_from_accumulators`` finishes them. Threads follow
    ``run_batch``'s rule."""
    gains = np.ascontiguousarray(np.atleast_2d(gains), dtype=np.float64)
    n = gains.shape[0]
    out = np.zeros((n, N_METRIC_OUT))
    final = np.ascontiguousarray(setup.reference[-1], dtype=np.float64)
    size = final - 0.0  # y0 = 0: every flight starts from the zero state
    args = (
        gains, setup.reference, setup.reference_rate, per_flight(forces, setup.force, n, "forces"),
        per_flight(params, setup.param_array, n, "params"), setup.param_array, setup.dt, MAX_DISTANCE_M,
        final, size, setup.scenario.kind == "step", out,
    )
    dispatch(metrics_batch_serial, metrics_batch_parallel, args, n, threads)
    return out
