"""Tracking metrics (eq. 13–17), step-response figures (Table 3) and control effort.

Integrals use the trapezoidal rule on the simulation grid (docs/engine.md). The error is the Euclidean
norm of eq. 13's 3-D error vector.
"""

from __future__ import annotations

import math

import numpy as np

from quadtune.names import AXIS_NAMES
from quadtune.sim.core import SimResult

# The Table 3 figures' definitions, shared with the Monte Carlo kernel (quadtune.sim.metrics_kernel).
SETTLING_BANDS = (0.02, 0.05)  # settling_time_s, settling_time_5pct_s: bands in fractions of |size|
RISE_LEVELS = (0.1, 0.9)  # rise_time_s: from the first 10 % to the first 90 % crossing


def _trapz(y: np.ndarray, t: np.ndarray) -> float:
    return float(np.trapezoid(y, t)) if len(t) > 1 else 0.0


def euclidean_error(result: SimResult) -> np.ndarray:
    """e(t) = sqrt(e_x² + e_y² + e_z²), eq. 13 and the definition under eq. 17."""
    return np.linalg.norm(result.error, axis=1)


def rmse_from(integral_e2: float, duration: float) -> float:
    """eq. 14 from its integral: sqrt(1/T ∫ e² dt)."""
    return math.sqrt(integral_e2 / duration) if duration > 0 else 0.0


def mean_from(integral: float, duration: float) -> float:
    """1/T ∫ y dt from the integral (eq. 15's MAE from eq. 16's IAE)."""
    return integral / float(duration) if duration > 0 else 0.0


def rmse(e: np.ndarray, t: np.ndarray) -> float:
    """eq. 14: sqrt(1/T ∫ e² dt)."""
    return rmse_from(_trapz(e * e, t), t[-1])


def mae(e: np.ndarray, t: np.ndarray) -> float:
    """eq. 15: 1/T ∫ |e| dt."""
    return mean_from(_trapz(np.abs(e), t), t[-1])


def iae(e: np.ndarray, t: np.ndarray) -> float:
    """eq. 16: ∫ |e| dt."""
    return _trapz(np.abs(e), t)


def itae(e: np.ndarray, t: np.ndarray) -> float:
    """eq. 17: ∫ t |e| dt."""
    return _trapz(t * np.abs(e), t)


def tracking_metrics(result: SimResult) -> dict[str, float]:
    """RMSE, MAE, IAE and ITAE of the 3-D Euclidean error (Table 4's columns)."""
    e, t = euclidean_error(result), result.t
    return {"rmse": rmse(e, t), "mae": mae(e, t), "iae": iae(e, t), "itae": itae(e, t)}


def control_effort(result: SimResult) -> float:
    """∫ (U_z − m g)² + U_phi² + U_theta² + U_psi² dt: the effort beyond hovering, with the
    controls held over each step (a sum, exactly, for a zero-order hold)."""
    u = result.control.copy()
    u[:, 0] -= result.params.m * result.params.g
    return float(np.sum(u * u) * result.dt)


def settling_time(t: np.ndarray, y: np.ndarray, final: float, size: float, band: float) -> float:
    """First time after which |y − final| stays within ``band``·|size| until the end; NaN if the
    response is still outside the band at the end. Times count from t = 0 (docs/engine.md, "Table 3 figures")."""
    outside = np.abs(y - final) > band * abs(size)
    return settling_from_last(t, int(np.nonzero(outside)[0][-1]) if outside.any() else -1)


def settling_from_last(t: np.ndarray, last: int) -> float:
    """The settling time from the last grid index outside the band (−1: never outside): the next
    grid time, or NaN when the response is outside at the end."""
    if last < 0:
        return 0.0
    if last == len(t) - 1:
        return math.nan
    return float(t[last + 1])


def crossing_time(t0: float, t1: float, f0: float, f1: float, level: float) -> float:
    """When the linear interpolation between (t0, f0) and (t1, f1) reaches ``level``."""
    return float(t0 + (level - f0) / (f1 - f0) * (t1 - t0))


def rise_time(
    t: np.ndarray, y: np.ndarray, y0: float, size: float, low: float = RISE_LEVELS[0], high: float = RISE_LEVELS[1]
) -> float:
    """Time from first reaching ``low`` to first reaching ``high`` of the step, linearly
    interpolated between samples; NaN if the response never reaches ``high``."""
    frac = (y - y0) / size

    def crossing(level: float) -> float:
        idx = np.nonzero(frac >= level)[0]
        if len(idx) == 0:
            return math.nan
        i = int(idx[0])
        if i == 0:
            return float(t[0])
        return crossing_time(t[i - 1], t[i], frac[i - 1], frac[i], level)

    return crossing(high) - crossing(low)


def overshoot_pct(y: np.ndarray, final: float, size: float) -> float:
    """Largest excursion past the set-point in the step's direction, in % of the step size."""
    return overshoot_from_max(np.max((y - final) / size))


def overshoot_from_max(largest: float) -> float:
    """Overshoot (%) from the largest (y − final)/size of the response."""
    return float(max(0.0, largest) * 100.0)


def step_metrics(result: SimResult) -> dict[str, dict[str, float]]:
    """Per axis x, y, z: overshoot (%), settling time (2 % and 5 % bands), 10–90 % rise time and
    steady-state error, with the initial value subtracted (docs/engine.md; python-control#554 gets this
    wrong when y(0) ≠ 0). Axes with a zero step are skipped."""
    out: dict[str, dict[str, float]] = {}
    pos, t = result.position, result.t
    final_ref = result.reference[-1]
    for a, name in enumerate(AXIS_NAMES):
        y = pos[:, a]
        y0, final = float(y[0]), float(final_ref[a])
        size = final - y0
        if size == 0.0:
            continue
        out[name] = {
            "overshoot_pct": overshoot_pct(y, final, size),
            "settling_time_s": settling_time(t, y, final, size, SETTLING_BANDS[0]),
            "settling_time_5pct_s": settling_time(t, y, final, size, SETTLING_BANDS[1]),
            "rise_time_s": rise_time(t, y, y0, size),
            "steady_state_error": float(abs(final - y[-1])),
        }
    return out
