"""The batched, compiled simulation kernel: one population of gain vectors against one reference.

``prange`` over candidates; each candidate's state lives in registers (tuples), nothing is
allocated in the time loop, and a candidate that diverges stops at once. The kernel only
integrates and accumulates; costs are composed from its outputs in numpy (``quadtune.tuning``),
so the same kernel serves tuning (no recording) and ``simulate`` (recording).
"""

from __future__ import annotations

import math

from numba import prange

from quadtune.control.pid import cascaded_pid
from quadtune.jit import jit
from quadtune.model.dynamics import attitude_trig, rk4_step
from quadtune.model.params import PHI, THETA, X, Y, Z

# Columns of the kernel's per-candidate output.
OUT_ITAE = 0  # 3 columns: ∫ t |e_i| dt per axis (trapezoid)
OUT_OS = 3  # 3 columns: overshoot per axis in metres (DESIGN.md)
OUT_STEPS = 6  # steps completed before divergence (N when it did not diverge)
OUT_DIVERGED = 7  # 1.0 if the candidate diverged
N_OUT = 8

HALF_PI = math.pi / 2.0


@jit(inline="always")
def axis_overshoot(error, direction):  # pragma: no cover - jitted
    """Overshoot sample of one axis (DESIGN.md): for a step (direction ±1) how far the position is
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
def diverged(s, ref, k, max_distance):  # pragma: no cover - jitted
    """Non-finite state, tilt past 90°, or farther than ``max_distance`` from the reference."""
    for i in range(12):
        if not math.isfinite(s[i]):
            return True
    if abs(s[PHI]) > HALF_PI or abs(s[THETA]) > HALF_PI:
        return True
    dx, dy, dz = s[X] - ref[k, 0], s[Y] - ref[k, 1], s[Z] - ref[k, 2]
    return dx * dx + dy * dy + dz * dz > max_distance * max_distance


@jit
def simulate_one(ga, ref, refdot, force, pa, dt, os_dir, max_distance, record, states, controls, out):
    """Fly one gain vector from the zero state (paper section 3.3) over the grid of ``ref``."""
    n_steps = ref.shape[0] - 1
    # Tuples, not arrays: loop-invariant values the compiler can keep in registers and hoist.
    p = (pa[0], pa[1], pa[2], pa[3], pa[4], pa[5], pa[6], pa[7], pa[8], pa[9])
    g = (
        ga[0], ga[1], ga[2], ga[3], ga[4], ga[5], ga[6], ga[7], ga[8],
        ga[9], ga[10], ga[11], ga[12], ga[13], ga[14], ga[15], ga[16], ga[17],
    )
    s = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    integ = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for j in range(out.shape[0]):
        out[j] = 0.0
    if record:
        for i in range(12):
            states[0, i] = 0.0
    steps = n_steps
    for k in range(n_steps):
        accumulate(out, s, ref, k, k * dt, 0.5 * dt if k == 0 else dt, os_dir)
        trig = attitude_trig(s)
        u, integ = cascaded_pid(
            s, trig, (ref[k, 0], ref[k, 1], ref[k, 2]), (refdot[k, 0], refdot[k, 1], refdot[k, 2]), g, integ, p, dt
        )
        s = rk4_step(s, trig, u, (force[k, 0], force[k, 1], force[k, 2]), p, dt)
        if record:
            for i in range(4):
                controls[k, i] = u[i]
        if diverged(s, ref, k + 1, max_distance):
            steps = k
            out[OUT_DIVERGED] = 1.0
            break
        if record:
            for i in range(12):
                states[k + 1, i] = s[i]
    if out[OUT_DIVERGED] == 0.0:
        accumulate(out, s, ref, n_steps, n_steps * dt, 0.5 * dt, os_dir)
    out[OUT_STEPS] = steps


@jit(parallel=True)
def simulate_batch_kernel(
    gains, ref, refdot, force, p, dt, os_dir, max_distance, record, states, controls, out
):  # pragma: no cover - jitted
    """Simulate ``gains`` (n, 18) on the reference grid ``ref``/``refdot`` (N+1, 3) with per-step
    external forces ``force`` (N+1, 3). Writes ``out`` (n, N_OUT) and, if ``record``, ``states``
    (n, N+1, 12) and ``controls`` (n, N, 4)."""
    n = gains.shape[0]
    for i in prange(n):
        j = i * record  # without recording, every candidate shares the 1-row dummy arrays
        simulate_one(
            gains[i], ref, refdot, force, p, dt, os_dir, max_distance, record, states[j], controls[j], out[i]
        )
