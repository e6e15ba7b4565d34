"""eq. 13–17 and the step-response figures against hand-computable cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from quadtune import simulate, step_metrics, tracking_metrics
from quadtune.metrics import overshoot_pct, rise_time, settling_time
from quadtune.model import QuadParams
from quadtune.scenarios import Step
from quadtune.sim import SimResult
from quadtune.sim.exits import ExitReason

from .support.reference import axis_overshoot_m


def _fake(t, pos, ref, scenario=None) -> SimResult:
    n = len(t)
    return SimResult(
        t=t, state=_state(pos), reference=ref, reference_rate=np.zeros((n, 3)), control=np.zeros((n - 1, 4)),
        wind_force=np.zeros((n - 1, 3)), exit_reason=ExitReason.COMPLETED, gains=np.zeros(18),
        scenario=scenario or Step(), dt=float(t[1] - t[0]), duration=float(t[-1]), wind=None, params=QuadParams(),
    )


def _state(pos):
    s = np.zeros((len(pos), 12))
    s[:, [6, 8, 10]] = pos
    return s


def test_tracking_metrics_constant_error():
    """|e| = 0.5 constant over T = 10: RMSE = MAE = 0.5, IAE = 5, ITAE = 0.5·T²/2 = 25."""
    t = np.linspace(0, 10, 1001)
    ref = np.zeros((len(t), 3))
    pos = np.tile([0.3, 0.4, 0.0], (len(t), 1))  # Euclidean 0.5
    m = tracking_metrics(_fake(t, pos, ref))
    assert m == pytest.approx({"rmse": 0.5, "mae": 0.5, "iae": 5.0, "itae": 25.0})


def test_tracking_metrics_linear_error():
    """|e| = t: RMSE = T/√3, MAE = T/2, IAE = T²/2, ITAE = T³/3 (trapezoid is exact for IAE)."""
    t = np.linspace(0, 2, 2001)
    pos = np.zeros((len(t), 3))
    pos[:, 2] = t
    m = tracking_metrics(_fake(t, pos, np.zeros_like(pos)))
    assert m["iae"] == pytest.approx(2.0)
    assert m["mae"] == pytest.approx(1.0)
    assert m["rmse"] == pytest.approx(2 / math.sqrt(3), rel=1e-5)
    assert m["itae"] == pytest.approx(8 / 3, rel=1e-5)


def test_first_order_step_figures():
    tau = 0.5
    t = np.arange(0, 10.001, 0.001)
    y = 1 - np.exp(-t / tau)
    assert rise_time(t, y, 0.0, 1.0) == pytest.approx(tau * math.log(9), abs=1e-3)
    assert settling_time(t, y, 1.0, 1.0, 0.02) == pytest.approx(tau * math.log(50), abs=2e-3)
    assert settling_time(t, y, 1.0, 1.0, 0.05) == pytest.approx(tau * math.log(20), abs=2e-3)
    assert overshoot_pct(y, 1.0, 1.0) == 0.0


def test_second_order_overshoot_and_offset_start():
    """Underdamped step from y(0) = 0.5 to 1.5: overshoot exp(−ζπ/√(1−ζ²)) of the step size,
    with the initial value subtracted (python-control#554)."""
    zeta, wn = 0.3, 4.0
    t = np.arange(0, 15.0005, 0.0005)
    wd = wn * math.sqrt(1 - zeta**2)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t))
    pos = np.zeros((len(t), 3))
    pos[:, 0] = 0.5 + y
    ref = np.zeros_like(pos)
    ref[:, 0] = 1.5
    figs = step_metrics(_fake(t, pos, ref, Step(target=(1.5, 0, 0))))
    assert list(figs) == ["x"]  # zero steps on y and z are skipped
    expected = 100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
    assert figs["x"]["overshoot_pct"] == pytest.approx(expected, rel=1e-4)
    assert figs["x"]["steady_state_error"] < 1e-6
    assert 2.5 < figs["x"]["settling_time_s"] < 4.0  # ≈ 4/(ζ wn) = 3.3 s
    y_never = pos.copy()
    y_never[-1, 0] = 3.0
    assert math.isnan(step_metrics(_fake(t, y_never, ref, Step(target=(1.5, 0, 0))))["x"]["settling_time_s"])


def test_overshoot_in_metres_matches_kernel(stable_gains):
    from quadtune.sim import prepare, run_batch

    for scen in ("step", "circle"):
        res = simulate(stable_gains, scen)
        out, _, _ = run_batch(prepare(scen), stable_gains[None])
        np.testing.assert_allclose(out[0, 3:6], axis_overshoot_m(res), rtol=1e-12)
        e = np.abs(res.error)
        itae = np.trapezoid(res.t[:, None] * e, res.t, axis=0)
        np.testing.assert_allclose(out[0, 0:3], itae, rtol=1e-10)


def test_step_metrics_on_a_real_flight(stable_gains):
    figs = step_metrics(simulate(stable_gains, "step"))
    assert set(figs) == {"x", "y", "z"}
    for f in figs.values():
        assert f["overshoot_pct"] >= 0 and f["rise_time_s"] > 0 and f["settling_time_5pct_s"] <= f["settling_time_s"]
