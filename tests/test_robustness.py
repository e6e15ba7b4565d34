"""quadtune.robustness: Monte Carlo over perturbed vehicles and winds, batched in the kernel."""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest

from quadtune import QuadParams, robustness, simulate
from quadtune.analysis.robustness import draw_vehicles, spreads
from quadtune.errors import ConfigError
from quadtune.evaluation import accumulated_metrics, flat_metrics
from quadtune.model.wind import WindConfig, wind_forces, wind_forces_batch
from quadtune.sim.core import flight_result, prepare, run_batch
from quadtune.sim.kernel import OUT_EXIT, OUT_STEPS
from quadtune.sim.metrics_kernel import A_Y, M_AXIS, M_EXIT, M_STEPS, N_AXIS, run_metrics_batch
from tests.test_stability import PSO_STEP

# The integrals (RMSE, MAE, IAE, ITAE, control effort) are running compensated sums in the
# Monte Carlo kernel and numpy's pairwise sums on the recorded flight: they differ by a few ulps
# (at most 6.3e-16 relative over 900 perturbed, windy flights of six scenarios). Everything else —
# the states, the exit, the Euclidean error, every step figure — is bit-identical.
INTEGRALS = ("rmse", "mae", "iae", "itae", "control_effort")
RTOL = 1e-14


# Monte Carlo's batches of different sizes and its metrics kernel beside the recording one agree to
# the last bits, not bit for bit, since the kernel's loop body serves every vehicle model: LLVM fuses
# multiply-adds differently where it is inlined (docs/engine.md, "Exactness"; issue 23 restores it)
LAST_BITS = 1e-13


def _same(name: str, sample: float, reference: float | None) -> bool:
    if reference is None:
        return math.isnan(sample)
    if name in INTEGRALS:
        return abs(sample - reference) <= RTOL * abs(reference)
    return abs(sample - reference) <= LAST_BITS * abs(reference)  # step figures: see LAST_BITS


@pytest.mark.parametrize("scenario", ["circle", "step"])
def test_zero_spread_without_wind_is_simulate(scenario):
    res = robustness(PSO_STEP, scenario, samples=5, spread=0.0, wind=None, duration=6.0)
    ref = flat_metrics(simulate(PSO_STEP, scenario, duration=6.0))
    assert any(v is not None for k, v in ref.items() if k not in INTEGRALS) == (scenario == "step")
    for name, value in ref.items():
        assert all(_same(name, v, value) for v in res.metrics[name]), name
    assert res.success_rate == 1.0
    assert all(s == {k: getattr(QuadParams(), k) for k in s} for s in res.samples)


def test_each_sample_flies_its_own_wind_seed():
    res = robustness(PSO_STEP, "circle", samples=3, spread=0.0, wind=True, duration=4.0)
    assert len(set(res.wind_seeds)) == 3
    for i, seed in enumerate(res.wind_seeds):
        ref = flat_metrics(simulate(PSO_STEP, "circle", duration=4.0, wind=seed))
        assert _same("rmse", res.metrics["rmse"][i], ref["rmse"])
        assert _same("itae", res.metrics["itae"][i], ref["itae"])


@pytest.mark.parametrize("scenario", ["step", "lissajous"])
def test_accumulated_metrics_are_the_recorded_flights_metrics(scenario):
    """Perturbed vehicles under their own winds, some of them diverging: the kernel that accumulates
    the metrics flies the very states the recording kernel records (same final position, same exit),
    and its metrics are ``flat_metrics`` of the recorded flight (the integrals to RTOL)."""
    setup = prepare(scenario, duration=5.0)
    n = 12
    rng = np.random.default_rng(7)
    vehicles = draw_vehicles(setup.params, spreads(0.3), n, rng)
    rows = np.stack([v.to_array() for v in vehicles])
    forces = wind_forces_batch(setup.t, [WindConfig(seed=s, scale=2.0) for s in range(n)], setup.dt)
    gains = PSO_STEP * rng.uniform(0.5, 1.5, (n, 18))
    gains[:2, 11] = gains[:2, 14] = 0.0  # attitude kd = 0: these two diverge
    acc = run_metrics_batch(setup, gains, params=rows, forces=forces)
    metrics, diverged = accumulated_metrics(setup, acc)
    out, states, controls = run_batch(setup, gains, record=True, params=rows, forces=forces)
    assert acc[:, M_STEPS].tolist() == out[:, OUT_STEPS].tolist()
    assert acc[:, M_EXIT].tolist() == out[:, OUT_EXIT].tolist()
    assert diverged[:2].all() and not diverged[2:].all()
    for i in range(n):
        flight = flight_result(setup, gains[i], out[i], states[i], controls[i], forces[i], None, vehicles[i])
        assert diverged[i] == flight.diverged
        if flight.diverged:
            assert all(math.isnan(metrics[name][i]) for name in metrics)
            continue
        if scenario == "step":
            final = np.array([acc[i, M_AXIS + N_AXIS * a + A_Y] for a in range(3)])
            # to the last bits since the kernel serves every vehicle model (docs/engine.md, "Exactness")
            assert np.allclose(final, flight.position[-1], rtol=LAST_BITS, atol=0.0)
        for name, value in flat_metrics(flight).items():
            assert _same(name, metrics[name][i], value), (i, name)


def test_batched_wind_equals_one_wind_at_a_time():
    t = np.arange(501) * 0.01
    winds = [WindConfig(seed=s, sigma_z=0.7) for s in (3, 1, 4)]
    batch = wind_forces_batch(t, winds, 0.01)
    for w, forces in zip(winds, batch):
        assert np.array_equal(forces, wind_forces(t, w, 0.01))
    assert np.array_equal(batch, wind_forces_batch(t, winds, 0.01, threads=2))
    with pytest.raises(ValueError):
        wind_forces_batch(t, [WindConfig(seed=1), WindConfig(seed=2, tau=3.0)], 0.01)


def test_the_evaluation_wind_is_the_numbers_it_always_was():
    """The evaluation wind (seed 0, 30 s) as the all-numpy implementation computed it before the
    recurrence was compiled: stored results and the paper's figures depend on these numbers."""
    forces = wind_forces(np.arange(3001) * 0.01, WindConfig(seed=0), 0.01)
    assert forces[[1, 1500, 3000]].tolist() == [
        [0.03176173763211061, 0.12225618630884827, 1.1967805353233569e-05],
        [0.015706460711936338, -2.290139029661792e-05, -0.005269520549300898],
        [0.6430747038273427, 0.0019505633815652226, 0.10590284680826458],
    ]
    assert float(forces.sum()) == float.fromhex("0x1.771085eb22ce0p+8")


def test_same_seed_same_numbers_and_seeds_matter():
    a = robustness(PSO_STEP, "circle", samples=6, seed=3, spread=0.2, wind=True, duration=3.0)
    b = robustness(PSO_STEP, "circle", samples=6, seed=3, spread=0.2, wind=True, duration=3.0)
    c = robustness(PSO_STEP, "circle", samples=6, seed=4, spread=0.2, wind=True, duration=3.0)
    assert a.samples == b.samples and a.wind_seeds == b.wind_seeds
    assert np.array_equal(a.metrics["rmse"], b.metrics["rmse"])
    assert a.samples != c.samples and not np.array_equal(a.metrics["rmse"], c.metrics["rmse"])
    for s in a.samples:
        for k, v in s.items():
            assert 0.8 * getattr(QuadParams(), k) <= v <= 1.2 * getattr(QuadParams(), k)
    json.dumps(a.to_dict(), allow_nan=False)
    q = a.summary()["quantiles"]["rmse"]
    assert q["q05"] <= q["q50"] <= q["q95"]
    assert a.metrics["itae"][a.worst] == np.nanmax(a.metrics["itae"])


def test_batches_and_threads_do_not_change_the_numbers(monkeypatch):
    """Batches of 2 (a wind per batch) and the parallel entry point give the same numbers as one
    batch on one thread: nothing depends on how the samples are split."""
    one = robustness(PSO_STEP, "step", samples=5, seed=2, spread=0.2, wind=True, duration=2.0)
    monkeypatch.setattr(sys.modules["quadtune.analysis.robustness"], "CHUNK", 2)
    split = robustness(PSO_STEP, "step", samples=5, seed=2, spread=0.2, wind=True, duration=2.0)
    for name in one.metrics:  # to the last bits (docs/engine.md, "Exactness")
        assert np.allclose(one.metrics[name], split.metrics[name], rtol=LAST_BITS, atol=0.0, equal_nan=True), name
    setup = prepare("step", duration=2.0)
    gains = PSO_STEP * np.random.default_rng(0).uniform(0.8, 1.2, (9, 18))
    serial = run_metrics_batch(setup, gains, threads=1)
    assert np.array_equal(serial, run_metrics_batch(setup, gains, threads=2), equal_nan=True)


def test_per_parameter_spreads_leave_the_others_nominal():
    res = robustness(PSO_STEP, "step", samples=4, spread={"m": 0.3}, wind=None, duration=2.0)
    nominal = QuadParams()
    assert len({s["m"] for s in res.samples}) == 4
    assert all(s["Ix"] == nominal.Ix and s["Kz"] == nominal.Kz for s in res.samples)


def test_a_heavier_vehicle_sags_by_the_feed_forward_error():
    """The controller keeps assuming the nominal mass: with ki_z = 0 a vehicle 20 % heavier hovers
    below the set-point by g·(m/m₀ − 1)/kp_z (u_z = kp_z e_z must supply the missing thrust)."""
    g = PSO_STEP.copy()
    g[7] = 0.0
    setup = prepare("step", duration=20.0)
    rows = np.stack([QuadParams().to_array(), QuadParams(m=1.2).to_array()])
    out, states, _ = run_batch(setup, np.tile(g, (2, 1)), record=True, params=rows)
    assert out[:, OUT_STEPS].tolist() == [setup.n_steps] * 2
    z_err = setup.reference[-1, 2] - states[:, -1, 10]
    assert abs(z_err[0]) < 1e-4
    assert z_err[1] == pytest.approx(9.81 * 0.2 / g[6], rel=1e-3)


def test_diverging_samples_count_as_failures_with_undefined_metrics():
    g = PSO_STEP.copy()
    g[10], g[11], g[13], g[14] = 0.5, 0.0, 0.5, 0.0  # attitude kd = 0: unstable
    res = robustness(g, "step", samples=4, spread=0.1, wind=None, duration=10.0)
    assert res.success_rate == 0.0 and res.diverged.all()
    assert np.isnan(res.metrics["rmse"]).all()
    assert res.summary()["worst"]["diverged"] is True


@pytest.mark.parametrize(
    "kwargs",
    [{"samples": 0}, {"samples": 2.5}, {"spread": 1.0}, {"spread": -0.1}, {"spread": {"mass": 0.1}}],
)
def test_bad_input_is_a_config_error(kwargs):
    with pytest.raises(ConfigError):
        robustness(PSO_STEP, "step", duration=1.0, **{"samples": 2, **kwargs})
