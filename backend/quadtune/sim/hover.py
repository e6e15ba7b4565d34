"""Per-axis stability at hover, fast enough to judge every candidate of a tuning run.

``quadtune.stability`` linearises the simulator's closed-loop step by finite differences of the
compiled loop body and takes the eigenvalues of the 18 × 18 Jacobian (~75 µs, plus LAPACK's
per-call overhead): exact and general, but it would add more than the whole flight costs to a
tuning run. At hover the loop decouples into four small blocks, derived here from the controller
as the kernel runs it (``quadtune.control.pid.cascaded_pid``: derivative on measurement, the
integral advanced by e·dt once per step and read after the advance, controls held through one
RK4 step of eq. 1). With b = L/I (lever reading) or 1/I (torque reading):

- x: ẍ = g·θ − (Kx/m)·ẋ, θ̈ = b_θ·U_θ, U_x → θ_d = U_x/g (eq. 4 at ψ = 0), states
  (x, ẋ, θ, θ̇[, lag], ∫e_x, ∫e_θ);
- y: ÿ = −g·φ − (Ky/m)·ẏ, φ̈ = b_φ·U_φ, φ_d = −U_y/g, states (y, ẏ, φ, φ̇[, lag], ∫e_y, ∫e_φ);
- z: z̈ = u_z − (Kz/m)·ż (the thrust law m(g + u_z)/(cos φ cos θ) makes it exactly linear);
- ψ: ψ̈ = b_ψ·U_ψ.

Every other term of eq. 1 (the gyroscopic products, cos ψ, sin ψ, the thrust's tilt) is of second
order at hover, so ``closed_loop_jacobian`` is block-diagonal in these states
(``tests/test_hover.py`` checks each block against it). A first-order actuator lag of time
constant τ (a motor model) enters as one more state per block: the actuator's output
a(t) = u + (a₀ − u)·e^{−t/τ} over the step with the command u held, the body's RK4 stages reading
a at t = 0, dt/2, dt/2, dt; τ = 0 is the ideal actuator.

The test per block (``block_stable``): the characteristic polynomial q(w) = det(wI − (M − I)) of
the block's one-step map M, in w = z − 1 (so that an integrator's slow pole, 1 − z ≈ dt·ki/kp,
keeps its digits, as ``quadtune.stability`` keeps them with eig(J − I)), through the bilinear map
w = 2s/(1 − s) (|z| < 1 ⇔ Re s < 0) to a polynomial in s, then the Routh–Hurwitz array: stable iff
its first column is positive — the discrete Jury/Schur–Cohn criterion, in a form whose constant
term is det(M − I) itself. An integrator whose ki is exactly 0 is never read (``quadtune.stability``
drops it from its minimal realisation): its state is replaced by a pole at z = 0 here. Rejected
candidates also get their spectral radius (bisection on the radius r of the disc that holds every
root), the slope that leads the optimizers back to stability (``quadtune.tuning``).

Margin floors (``margin_ok``): a gain-margin floor of G dB means every one of the six loops stays
stable with its three gains scaled by 10^(±G/20) — scaling a loop's gains by k is scaling its open
loop by k (docs/engine.md, "Stability at hover"), so that is a floor on both the upper and the
lower gain margin; a phase-margin floor of P degrees is read from each loop's frequency response
L(z) = q_closed(z)/q_open(z) − 1 (the matrix determinant lemma) on a ``PM_GRID``-point grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from quadtune.jit import jit
from quadtune.model.params import AttitudeInput, QuadParams
from quadtune.sim.exits import ExitReason

# Blocks of the decoupled hover loop and their sizes without lag.
BLOCK_X, BLOCK_Y, BLOCK_Z, BLOCK_PSI = 0, 1, 2, 3
N_BLOCKS = 4
BLOCK_AXES = (("x", "theta"), ("y", "phi"), ("z",), ("psi",))
MAX_N = 7  # lateral block with a lag state
# Bisection steps of an unstable block's spectral radius, on ln r between 0 and ln(Cauchy's bound,
# about 3 for these blocks): 20 give ln ρ to ~3e-6, enough for the optimizers' slope; the radius
# bisection is most of a rejected candidate's check (experiments/README.md).
RADIUS_ITERATIONS = 20
PM_GRID = 400  # frequencies of the phase-margin floor's grid, log-spaced from PM_OMEGA_MIN to π/dt
PM_OMEGA_MIN = 1e-2  # rad/s


@jit(inline="always")
def _rk4_linear(a, b, n, dt, alpha_half, alpha_end, phi, gam0, gamu):  # pragma: no cover - jitted
    """One RK4 step of ẋ = A x + B·a(t) for the n plant states, a(t) = α(t)·a₀ + (1 − α(t))·u with
    α = 1 at t = 0, ``alpha_half`` at dt/2 and ``alpha_end`` at dt (α ≡ 0: the ideal actuator,
    a = u). Writes x⁺ = Φ x + γ₀ a₀ + γ_u u."""
    h = 0.5 * dt
    # Columns: n states, then a0, then u (n + 2 inputs); ki rows (n, n + 2) per stage.
    m = n + 2
    k1 = np.zeros((n, m))
    k2 = np.zeros((n, m))
    k3 = np.zeros((n, m))
    k4 = np.zeros((n, m))
    base = np.zeros((n, m))
    for i in range(n):
        base[i, i] = 1.0
    # a(t) rows over (x, a0, u)
    for stage in range(4):
        if stage == 0:
            aw0, awu, src, hs, dst = 1.0, 0.0, k1, 0.0, k1
        elif stage == 1:
            aw0, awu, src, hs, dst = alpha_half, 1.0 - alpha_half, k1, h, k2
        elif stage == 2:
            aw0, awu, src, hs, dst = alpha_half, 1.0 - alpha_half, k2, h, k3
        else:
            aw0, awu, src, hs, dst = alpha_end, 1.0 - alpha_end, k3, dt, k4
        for i in range(n):
            for c in range(m):
                acc = 0.0
                for j in range(n):
                    arg = base[j, c] + (hs * src[j, c] if stage > 0 else 0.0)
                    acc += a[i, j] * arg
                dst[i, c] = acc
            dst[i, n] += b[i] * aw0
            dst[i, n + 1] += b[i] * awu
    w = dt / 6.0
    for i in range(n):
        for c in range(n):
            phi[i, c] = base[i, c] + w * (k1[i, c] + 2.0 * k2[i, c] + 2.0 * k3[i, c] + k4[i, c])
        gam0[i] = w * (k1[i, n] + 2.0 * k2[i, n] + 2.0 * k3[i, n] + k4[i, n])
        gamu[i] = w * (k1[i, n + 1] + 2.0 * k2[i, n + 1] + 2.0 * k3[i, n + 1] + k4[i, n + 1])


@jit
def plant_steps(p, lever, dt, tau, plant):  # pragma: no cover - jitted
    """The plant part of each hover block's step (independent of the gains: computed once per
    population): ``plant[block]`` (4, 6) holds Φ in its first n_p columns, then γ₀ and γ_u of
    x⁺ = Φ x + γ₀ a₀ + γ_u u (``_rk4_linear``) for the block's n_p plant states; ``p`` the vehicle
    (``QuadParams.to_array``), ``lever`` the factor of the attitude moments (L or 1), ``tau`` the
    actuator lag (0: none)."""
    m_, grav = p[0], p[2]
    if tau > 0.0:
        alpha_half, alpha_end = math.exp(-0.5 * dt / tau), math.exp(-dt / tau)
    else:
        alpha_half, alpha_end = 0.0, 0.0
    for block in range(N_BLOCKS):
        lateral = block <= BLOCK_Y
        np_ = 4 if lateral else 2
        a = np.zeros((np_, np_))
        bvec = np.zeros(np_)
        a[0, 1] = 1.0
        if block == BLOCK_X:
            a[1, 1], a[1, 2], bvec[3] = -p[6] / m_, grav, lever / p[4]  # ẍ = g θ − (Kx/m) ẋ, θ̈ = b U_θ
        elif block == BLOCK_Y:
            a[1, 1], a[1, 2], bvec[3] = -p[7] / m_, -grav, lever / p[3]  # ÿ = −g φ − (Ky/m) ẏ
        elif block == BLOCK_Z:
            a[1, 1], bvec[1] = -p[8] / m_, 1.0  # u_z is an acceleration: the thrust law divides out m and the tilt
        else:
            bvec[1] = lever / p[5]
        if lateral:
            a[2, 3] = 1.0
        phi = np.zeros((np_, np_))
        gam0 = np.zeros(np_)
        gamu = np.zeros(np_)
        _rk4_linear(a, bvec, np_, dt, alpha_half, alpha_end, phi, gam0, gamu)
        for r in range(np_):
            for c in range(np_):
                plant[block, r, c] = phi[r, c]
            plant[block, r, np_] = gam0[r]
            plant[block, r, np_ + 1] = gamu[r]


@jit(inline="always")
def block_matrix(block, g, scale_outer, scale_inner, plant, grav, dt, alpha_end, minimal, rows,
                 mat):  # pragma: no cover - jitted
    """The one-step map M of hover block ``block`` (BLOCK_X, BLOCK_Y, BLOCK_Z, BLOCK_PSI) for the
    18 gains ``g``, its outer loop's three gains scaled by ``scale_outer`` and (x, y) its attitude
    loop's by ``scale_inner``; ``plant`` from ``plant_steps``, ``alpha_end`` = e^(−dt/τ) of the
    actuator lag (0: no lag state), ``rows`` (3, ≥ n) scratch. Writes the top-left n × n of ``mat``
    and returns n. With ``minimal``, an integrator whose ki is 0 (never read) becomes a pole at
    z = 0, as ``quadtune.stability`` drops it; without, it keeps its row (the realisation the
    margins compare an opened loop in)."""
    lateral = block <= BLOCK_Y
    if block == BLOCK_X:
        outer, inner, sign = 0, 4, 1.0
    elif block == BLOCK_Y:
        outer, inner, sign = 1, 3, -1.0
    elif block == BLOCK_Z:
        outer, inner, sign = 2, 2, 1.0
    else:
        outer, inner, sign = 5, 5, 1.0
    kp, ki, kd = g[3 * outer] * scale_outer, g[3 * outer + 1] * scale_outer, g[3 * outer + 2] * scale_outer
    np_ = 4 if lateral else 2
    lag = alpha_end > 0.0
    n_lag = 1 if lag else 0
    n = np_ + n_lag + (2 if lateral else 1)
    ia = np_ + n_lag  # the outer integrator's index; the inner's follows it
    # The controller's output as a row over the block's states (cascaded_pid at hover, r = ṙ = 0):
    # e = −position, ∫e advanced by e·dt before it is read, derivative on measurement.
    for c in range(n):
        rows[0, c] = 0.0
        rows[1, c] = 0.0
        rows[2, c] = 0.0
    row_outer, u, e_in = rows[0], rows[1], rows[2]
    row_outer[0] = -(kp + ki * dt)
    row_outer[1] = -kd
    row_outer[ia] = ki
    kii = 0.0
    if lateral:
        kpi, kii, kdi = g[3 * inner] * scale_inner, g[3 * inner + 1] * scale_inner, g[3 * inner + 2] * scale_inner
        for c in range(n):
            e_in[c] = sign * row_outer[c] / grav  # the attitude reference of eq. 4 at ψ = 0 …
        e_in[2] -= 1.0  # … minus the angle
        for c in range(n):
            u[c] = (kpi + kii * dt) * e_in[c]
        u[3] -= kdi
        u[ia + 1] += kii
    else:
        for c in range(n):
            u[c] = row_outer[c]
    for r in range(n):
        for c in range(n):
            mat[r, c] = 0.0
    # Plant rows: x⁺ = Φ x + γ₀ a₀ + γ_u u (a₀ = u when there is no lag).
    for r in range(np_):
        for c in range(np_):
            mat[r, c] = plant[block, r, c]
        g0, gu = plant[block, r, np_], plant[block, r, np_ + 1]
        if lag:
            mat[r, np_] += g0
            for c in range(n):
                mat[r, c] += gu * u[c]
        else:
            for c in range(n):
                mat[r, c] += (g0 + gu) * u[c]
    if lag:
        for c in range(n):
            mat[np_, c] = (1.0 - alpha_end) * u[c]
        mat[np_, np_] += alpha_end
    # Integrators: i⁺ = i + e·dt.
    if ki != 0.0 or not minimal:
        mat[ia, ia] = 1.0
        mat[ia, 0] = -dt
    if lateral and (kii != 0.0 or not minimal):
        for c in range(n):
            mat[ia + 1, c] = dt * e_in[c]
        mat[ia + 1, ia + 1] += 1.0
    return n


@jit(inline="always")
def _hessenberg(h, n):  # pragma: no cover - jitted
    """Reduce the top-left n × n of ``h`` in place to upper Hessenberg form by stabilised
    elementary similarity transformations (Wilkinson; EISPACK's elmhes): the same eigenvalues."""
    for mcol in range(1, n - 1):
        piv, best = mcol, 0.0
        for i in range(mcol, n):
            if abs(h[i, mcol - 1]) > best:
                best, piv = abs(h[i, mcol - 1]), i
        if piv != mcol:
            for j in range(n):
                h[piv, j], h[mcol, j] = h[mcol, j], h[piv, j]
            for i in range(n):
                h[i, piv], h[i, mcol] = h[i, mcol], h[i, piv]
        x = h[mcol, mcol - 1]
        if x != 0.0:
            for i in range(mcol + 1, n):
                y = h[i, mcol - 1]
                if y != 0.0:
                    y /= x
                    h[i, mcol - 1] = 0.0
                    for j in range(mcol, n):
                        h[i, j] -= y * h[mcol, j]
                    for j in range(n):
                        h[j, mcol] += y * h[j, i]


@jit(inline="always")
def charpoly_shifted(mat, n, work, pk, q):  # pragma: no cover - jitted
    """q[0..n]: the coefficients (lowest order first, q[n] = 1) of det(wI − (M − I)) for the n × n
    map ``mat``, by a Hessenberg reduction and La Budde's recurrence on it. ``work`` (≥ n × n) and
    ``pk`` (≥ (n + 1) × (n + 1)) are scratch."""
    for i in range(n):
        for j in range(n):
            work[i, j] = mat[i, j]
        work[i, i] -= 1.0
    _hessenberg(work, n)
    for i in range(n + 1):
        for j in range(n + 1):
            pk[i, j] = 0.0
    pk[0, 0] = 1.0
    for k in range(1, n + 1):
        hk = work[k - 1, k - 1]
        # (w − h_kk)·p_{k−1}
        for j in range(k + 1):
            v = -hk * pk[k - 1, j]
            if j > 0:
                v += pk[k - 1, j - 1]
            pk[k, j] = v
        beta = 1.0
        for i in range(k - 1, 0, -1):
            beta *= work[i, i - 1]
            coef = work[i - 1, k - 1] * beta
            if coef != 0.0:
                for j in range(i):
                    pk[k, j] -= coef * pk[i - 1, j]
    for j in range(n + 1):
        q[j] = pk[n, j]


@jit(inline="always")
def _hurwitz(r, n, row0, row1):  # pragma: no cover - jitted
    """Routh–Hurwitz: True iff every root of Σ r[j] s^j (degree n, r[n] ≠ 0) has Re s < 0 (a zero
    in the first column — a root on the axis or a symmetric pair — counts as not stable)."""
    lead = r[n]
    if not (lead != 0.0) or not math.isfinite(lead):
        return False
    for j in range(n + 1):
        if not math.isfinite(r[j]) or not (r[j] * lead > 0.0):
            return False
    if n <= 2:
        return True  # all coefficients of one sign suffice up to degree 2
    width = n // 2 + 1
    for j in range(width + 1):
        row0[j] = 0.0
        row1[j] = 0.0
    for j in range(width):
        if n - 2 * j >= 0:
            row0[j] = r[n - 2 * j] / lead
        if n - 1 - 2 * j >= 0:
            row1[j] = r[n - 1 - 2 * j] / lead
    for _ in range(n - 1):
        piv = row1[0]
        if not (piv > 0.0):
            return False
        ratio = row0[0] / piv
        for j in range(width):
            nxt = row0[j + 1] - ratio * row1[j + 1]
            row0[j] = row1[j]
            row1[j] = nxt
        row0[width] = 0.0
        row1[width] = 0.0
    return row1[0] > 0.0


def _tables() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Constant coefficient tables (compiled into the jitted code), indexed [degree n, …]:
    ``BILINEAR_W[n, m, k]`` = 2^k·C(n−k, m−k)·(−1)^(m−k), the s^m coefficient of (2s)^k (1 − s)^(n−k);
    ``BILINEAR_Z[n, j, m]`` the s^m coefficient of (1 + s)^j (1 − s)^(n−j); ``TAYLOR[k, j]`` =
    C(k, j)·(−1)^(k−j), the z^j coefficient of (z − 1)^k."""
    size = MAX_N + 1
    w = np.zeros((size, size, size))
    z = np.zeros((size, size, size))
    taylor = np.zeros((size, size))
    for k in range(size):
        for j in range(k + 1):
            taylor[k, j] = math.comb(k, j) * (-1.0) ** (k - j)
    for n in range(size):
        for k in range(n + 1):
            for m in range(k, n + 1):
                w[n, m, k] = 2.0**k * math.comb(n - k, m - k) * (-1.0) ** (m - k)
        for j in range(n + 1):
            for a in range(j + 1):
                for b in range(n - j + 1):
                    z[n, j, a + b] += math.comb(j, a) * math.comb(n - j, b) * (-1.0) ** b
    return w, z, taylor


BILINEAR_W, BILINEAR_Z, TAYLOR = _tables()


@jit(inline="always")
def shifted_stable(q, n, rpoly, row0, row1):  # pragma: no cover - jitted
    """Schur stability (every |z| < 1) from q(w), w = z − 1: w = 2s/(1 − s) gives
    R(s) = Σ_k q_k 2^k s^k (1 − s)^(n−k), Hurwitz iff the map is Schur stable."""
    for mdeg in range(n + 1):
        acc = 0.0
        for k in range(mdeg + 1):
            acc += q[k] * BILINEAR_W[n, mdeg, k]
        rpoly[mdeg] = acc
    return _hurwitz(rpoly, n, row0, row1)


@jit(inline="always")
def _radius_stable(pz, n, radius, rpoly, row0, row1):  # pragma: no cover - jitted
    """True iff every root of Σ pz[j] z^j lies inside |z| < radius: ζ = z/radius, then the bilinear
    map ζ = (1 + s)/(1 − s): R(s) = Σ_j pz_j radius^j (1 + s)^j (1 − s)^(n−j)."""
    for mdeg in range(n + 1):
        rpoly[mdeg] = 0.0
    rp = 1.0
    for j in range(n + 1):
        cj = pz[j] * rp
        rp *= radius
        for mdeg in range(n + 1):
            rpoly[mdeg] += cj * BILINEAR_Z[n, j, mdeg]
    return _hurwitz(rpoly, n, row0, row1)


@jit(inline="always")
def spectral_radius_from(q, n, lo, iterations, pz, rpoly, row0, row1):  # pragma: no cover - jitted
    """max |z| over the roots of q(z − 1) = 0, by bisection on the disc's radius between ``lo``
    (known not to hold every root; 0 or 1) and Cauchy's bound 1 + max |p_j|."""
    for j in range(n + 1):
        acc = 0.0
        for k in range(j, n + 1):
            acc += q[k] * TAYLOR[k, j]
        pz[j] = acc
    hi = 0.0
    for j in range(n):
        hi = max(hi, abs(pz[j]))
    hi = 1.0 + hi
    if not math.isfinite(hi):
        return math.inf
    if lo == 0.0:  # a stable block: every root is inside the unit disc, bisect [0, 1]
        hi = 1.0
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            if _radius_stable(pz, n, mid, rpoly, row0, row1):
                hi = mid
            else:
                lo = mid
        return hi
    # an unstable one: bisect ln r on [0, ln bound] (relative precision, whatever the bound)
    llo, lhi = 0.0, math.log(hi)
    for _ in range(iterations):
        mid = 0.5 * (llo + lhi)
        if _radius_stable(pz, n, math.exp(mid), rpoly, row0, row1):
            lhi = mid
        else:
            llo = mid
    return math.exp(lhi)


@jit
def hover_check(gains, p, lever, dt, tau, all_radii, iterations, stable, radius,
                block_radius):  # pragma: no cover - jitted
    """Per candidate (rows of ``gains``, (n, 18)): ``stable[i]`` (every block Schur stable),
    ``radius[i]`` its spectral radius at hover and ``block_radius[i, b]`` each block's — computed
    for unstable candidates only (NaN for stable ones) unless ``all_radii``."""
    plant = np.zeros((N_BLOCKS, 4, 6))
    plant_steps(p, lever, dt, tau, plant)
    alpha_end = math.exp(-dt / tau) if tau > 0.0 else 0.0
    grav = p[2]
    rows = np.zeros((3, MAX_N))
    mat = np.zeros((MAX_N, MAX_N))
    work = np.zeros((MAX_N, MAX_N))
    pk = np.zeros((MAX_N + 1, MAX_N + 1))
    q = np.zeros(MAX_N + 1)
    pz = np.zeros(MAX_N + 1)
    rpoly = np.zeros(MAX_N + 1)
    row0 = np.zeros(MAX_N + 2)
    row1 = np.zeros(MAX_N + 2)
    for i in range(gains.shape[0]):
        ok = True
        worst = 0.0
        for blk in range(N_BLOCKS):
            n = block_matrix(blk, gains[i], 1.0, 1.0, plant, grav, dt, alpha_end, True, rows, mat)
            charpoly_shifted(mat, n, work, pk, q)
            good = shifted_stable(q, n, rpoly, row0, row1)
            ok = ok and good
            if all_radii or not good:
                rad = spectral_radius_from(q, n, 0.0 if good else 1.0, iterations, pz, rpoly, row0, row1)
                block_radius[i, blk] = rad
                worst = max(worst, rad)
            else:
                block_radius[i, blk] = math.nan
        stable[i] = ok
        radius[i] = worst if (all_radii or not ok) else math.nan


@jit
def gain_margin_ok(gains, p, lever, dt, tau, factor, ok):  # pragma: no cover - jitted
    """``ok[i]``: every one of the six loops of candidate i stays stable with its three gains
    scaled by ``factor`` and by 1/``factor`` (a gain-margin floor of 20·log10(factor) dB, up and
    down). Candidates already false are skipped."""
    plant = np.zeros((N_BLOCKS, 4, 6))
    plant_steps(p, lever, dt, tau, plant)
    alpha_end = math.exp(-dt / tau) if tau > 0.0 else 0.0
    grav = p[2]
    rows = np.zeros((3, MAX_N))
    mat = np.zeros((MAX_N, MAX_N))
    work = np.zeros((MAX_N, MAX_N))
    pk = np.zeros((MAX_N + 1, MAX_N + 1))
    q = np.zeros(MAX_N + 1)
    rpoly = np.zeros(MAX_N + 1)
    row0 = np.zeros(MAX_N + 2)
    row1 = np.zeros(MAX_N + 2)
    for i in range(gains.shape[0]):
        if not ok[i]:
            continue
        good = True
        for blk in range(N_BLOCKS):
            loops = 2 if blk <= BLOCK_Y else 1
            for loop in range(loops):
                for s in (factor, 1.0 / factor):
                    so, si = (s, 1.0) if loop == 0 else (1.0, s)
                    n = block_matrix(blk, gains[i], so, si, plant, grav, dt, alpha_end, True, rows, mat)
                    charpoly_shifted(mat, n, work, pk, q)
                    if not shifted_stable(q, n, rpoly, row0, row1):
                        good = False
                        break
                if not good:
                    break
            if not good:
                break
        ok[i] = good


@jit
def phase_margins(gains, p, lever, dt, tau, omega, out):  # pragma: no cover - jitted
    """``out[i, l]``: the phase margin in degrees of loop l (x, y, z, phi, theta, psi) of candidate
    i, the least over the gain crossovers |L| = 1 found on the grid ``omega`` (rad/s, ascending),
    each located by linear interpolation of log|L| between neighbours; +inf with no crossover.
    L(z) = q_closed(z)/q_open(z) − 1, q_open the characteristic polynomial with that loop's three
    gains at 0 (negative-feedback convention, ``quadtune.analysis.stability.axis_loop``)."""
    plant = np.zeros((N_BLOCKS, 4, 6))
    plant_steps(p, lever, dt, tau, plant)
    alpha_end = math.exp(-dt / tau) if tau > 0.0 else 0.0
    grav = p[2]
    rows = np.zeros((3, MAX_N))
    mat = np.zeros((MAX_N, MAX_N))
    work = np.zeros((MAX_N, MAX_N))
    pk = np.zeros((MAX_N + 1, MAX_N + 1))
    qc = np.zeros(MAX_N + 1)
    qo = np.zeros(MAX_N + 1)
    nw = omega.shape[0]
    wre = np.empty(nw)
    wim = np.empty(nw)
    for f in range(nw):
        th = omega[f] * dt
        sh = math.sin(0.5 * th)
        wre[f] = -2.0 * sh * sh  # e^{jθ} − 1 without cancellation
        wim[f] = math.sin(th)
    loop_index = ((0, 4), (1, 3), (2, 2), (5, 5))
    for i in range(gains.shape[0]):
        for blk in range(N_BLOCKS):
            loops = 2 if blk <= BLOCK_Y else 1
            n = block_matrix(blk, gains[i], 1.0, 1.0, plant, grav, dt, alpha_end, False, rows, mat)
            charpoly_shifted(mat, n, work, pk, qc)
            for loop in range(loops):
                so, si = (0.0, 1.0) if loop == 0 else (1.0, 0.0)
                no = block_matrix(blk, gains[i], so, si, plant, grav, dt, alpha_end, False, rows, mat)
                charpoly_shifted(mat, no, work, pk, qo)
                best = math.inf
                prev_mag = 0.0
                prev_ph = 0.0
                for f in range(nw):
                    # Horner in complex w for qc and qo
                    cr, ci = qc[n], 0.0
                    for j in range(n - 1, -1, -1):
                        cr, ci = cr * wre[f] - ci * wim[f] + qc[j], cr * wim[f] + ci * wre[f]
                    orr, oi = qo[no], 0.0
                    for j in range(no - 1, -1, -1):
                        orr, oi = orr * wre[f] - oi * wim[f] + qo[j], orr * wim[f] + oi * wre[f]
                    den = orr * orr + oi * oi
                    lr = (cr * orr + ci * oi) / den - 1.0
                    li = (ci * orr - cr * oi) / den
                    mag = math.log(math.hypot(lr, li))
                    ph = math.atan2(li, lr)
                    if f > 0 and (prev_mag > 0.0) != (mag > 0.0) and math.isfinite(mag) and math.isfinite(prev_mag):
                        t = prev_mag / (prev_mag - mag)
                        dph = ph - prev_ph
                        if dph > math.pi:
                            dph -= 2.0 * math.pi
                        elif dph < -math.pi:
                            dph += 2.0 * math.pi
                        phc = prev_ph + t * dph
                        # PM = 180° + arg L, wrapped to (−180°, 180°]
                        pm = math.degrees(phc) + 180.0
                        pm = pm - 360.0 * math.floor((pm + 180.0) / 360.0)
                        if abs(pm) < abs(best):
                            best = pm
                    prev_mag, prev_ph = mag, ph
                out[i, loop_index[blk][loop]] = best


def attitude_lever(params: QuadParams) -> float:
    """The factor of the attitude moments in eq. 1: L under the lever reading (eq. 1 as printed),
    1 under the torque reading (``QuadParams.attitude_input``)."""
    return 1.0 if params.attitude_input is AttitudeInput.TORQUE else float(params.L)


def actuator_lag(params: QuadParams) -> float:
    """The motors' first-order time constant τ in s of the vehicle model (``RotorParams
    .motor_time_constant``; 0 with ideal actuators). Rotor saturation is not a hover question
    (at hover each rotor gives m·g/4, inside [0, T_max])."""
    return 0.0 if params.rotors is None else float(params.rotors.motor_time_constant)


@jit
def _all_blocks(g, p, lever, dt, tau, minimal, out, sizes):  # pragma: no cover - jitted
    plant = np.zeros((N_BLOCKS, 4, 6))
    plant_steps(p, lever, dt, tau, plant)
    alpha_end = math.exp(-dt / tau) if tau > 0.0 else 0.0
    rows = np.zeros((3, MAX_N))
    for blk in range(N_BLOCKS):
        sizes[blk] = block_matrix(blk, g, 1.0, 1.0, plant, p[2], dt, alpha_end, minimal, rows, out[blk])


def block_matrices(gains, params: QuadParams | None = None, dt: float = 0.01, tau: float | None = None,
                   minimal: bool = True) -> list[np.ndarray]:
    """The four hover blocks' one-step maps (x, y, z, psi) as numpy arrays, in the state orders of
    the module docstring: for tests and notebooks."""
    quad = params or QuadParams()
    g = np.ascontiguousarray(gains, dtype=np.float64)
    lag = actuator_lag(quad) if tau is None else float(tau)
    out = np.zeros((N_BLOCKS, MAX_N, MAX_N))
    sizes = np.zeros(N_BLOCKS, dtype=np.int64)
    _all_blocks(g, quad.to_array(), attitude_lever(quad), float(dt), lag, bool(minimal), out, sizes)
    return [out[b, : sizes[b], : sizes[b]].copy() for b in range(N_BLOCKS)]


def hover_stability(gains, params: QuadParams | None = None, dt: float = 0.01, tau: float | None = None,
                    all_radii: bool = False, iterations: int = RADIUS_ITERATIONS,
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For a population (n, 18): (stable (n,) bool, spectral radius (n,), per-block radii (n, 4)).
    Radii are computed for unstable candidates only (NaN elsewhere) unless ``all_radii``."""
    quad = params or QuadParams()
    g = np.ascontiguousarray(np.atleast_2d(gains), dtype=np.float64)
    n = g.shape[0]
    stable = np.zeros(n, dtype=np.bool_)
    radius = np.full(n, np.nan)
    blocks = np.full((n, N_BLOCKS), np.nan)
    lag = actuator_lag(quad) if tau is None else float(tau)
    hover_check(g, quad.to_array(), attitude_lever(quad), float(dt), lag, bool(all_radii), int(iterations), stable,
                radius, blocks)
    return stable, radius, blocks


@dataclass(frozen=True)
class HoverGate:
    """What stability-aware tuning decides per candidate before it flies (``hover_gate``)."""

    reason: np.ndarray  # (n,) int8: 0 (fly it), ExitReason.UNSTABLE or ExitReason.LOW_MARGIN
    radius: np.ndarray  # (n,) spectral radius at hover of an unstable candidate (NaN elsewhere)
    excess: np.ndarray  # (n,) Σ over the unstable blocks of ln ρ_block ≥ 0 (NaN for a stable candidate)
    phase_margin_deg: np.ndarray  # (n,) least phase margin over the six loops (NaN unless a PM floor applies)


def hover_gate(population, params: QuadParams, dt: float, min_gain_margin_db: float | None = None,
               min_phase_margin_deg: float | None = None) -> HoverGate:
    """Judge a population (n, 18) at hover for the model ``params`` flies: UNSTABLE when any block
    is not Schur stable, else LOW_MARGIN when a floor is set and some loop's gain margin (up or
    down, ``gain_margin_ok``) or phase margin (``phase_margins``) is below it."""
    stable, radius, blocks = hover_stability(population, params, dt)
    with np.errstate(invalid="ignore"):
        excess = np.where(stable, np.nan, np.nansum(np.log(np.maximum(blocks, 1.0)), axis=1))
    reason = np.where(stable, 0, int(ExitReason.UNSTABLE)).astype(np.int8)
    pm_least = np.full(len(reason), np.nan)
    g = np.ascontiguousarray(np.atleast_2d(population), dtype=np.float64)
    p, lever, lag = params.to_array(), attitude_lever(params), actuator_lag(params)
    if min_gain_margin_db is not None and min_gain_margin_db > 0:
        ok = stable.copy()
        gain_margin_ok(g, p, lever, float(dt), lag, 10.0 ** (min_gain_margin_db / 20.0), ok)
        reason[stable & ~ok] = int(ExitReason.LOW_MARGIN)
    if min_phase_margin_deg is not None and min_phase_margin_deg > 0:
        fly = np.flatnonzero(reason == 0)
        pms = np.full((len(fly), 6), np.inf)
        phase_margins(g[fly], p, lever, float(dt), lag, pm_omega(dt), pms)
        least = pms.min(axis=1)
        pm_least[fly] = least
        reason[fly[least < min_phase_margin_deg]] = int(ExitReason.LOW_MARGIN)
    return HoverGate(reason, radius, excess, pm_least)


def pm_omega(dt: float) -> np.ndarray:
    """The phase-margin floor's frequency grid: ``PM_GRID`` log-spaced points from PM_OMEGA_MIN
    rad/s to just below the Nyquist frequency π/dt."""
    return np.geomspace(PM_OMEGA_MIN, math.pi / dt, PM_GRID, endpoint=False)
