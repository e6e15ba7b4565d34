"""Stability-aware tuning: the per-axis hover test (quadtune.sim.hover) against quadtune.stability's
Jacobian and verdict, and the objective's rejection of unstable candidates."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from quadtune import Objective, QuadParams, simulate, stability, tune
from quadtune.analysis.stability import closed_loop_eigen, closed_loop_jacobian
from quadtune.control import UPPER_BOUNDS
from quadtune.sim.exits import ExitReason
from quadtune.sim.hover import block_matrices, hover_gate, hover_stability, phase_margins, pm_omega
from quadtune.tuning import DIVERGENCE_PENALTY, UNSTABLE_PENALTY

# The hover blocks' states in closed_loop_jacobian's order (eq. 2's states, then ∫e for x..psi).
BLOCK_STATES = ((6, 7, 2, 3, 12, 16), (8, 9, 0, 1, 13, 15), (10, 11, 14), (4, 5, 17))
# PSO seed 0 step-tuned (tests/test_stability.py), stable, and FPA seed 0's arbitrary yaw: unstable in psi only.
PSO_STEP = np.array([
    3.2097, 0.0, 2.6972, 3.2097, 0.0, 2.6972, 8.8549, 0.0002, 5.0, 3.0, 0.0, 0.609, 3.0, 0.0, 0.6114,
    2.1524, 1.9981, 0.8877,
])
YAW_UNSTABLE = PSO_STEP.copy()
YAW_UNSTABLE[15:18] = [0.1205, 0.9663, 0.659]


def random_vectors(n: int, seed: int) -> np.ndarray:
    """Inside Table 2's box, up to 2.5× beyond it, and around a tuned vector; 15 % of the gains
    exactly 0 (the lower bound tuners often return)."""
    rng = np.random.default_rng(seed)
    third = n // 3
    g = np.vstack([rng.random((third, 18)) * UPPER_BOUNDS, rng.random((third, 18)) * UPPER_BOUNDS * 2.5,
                   PSO_STEP * rng.uniform(0.3, 2.5, (n - 2 * third, 18))])
    g[rng.random(g.shape) < 0.15] = 0.0
    return g


@pytest.mark.parametrize("params", [QuadParams(), QuadParams(L=1.0, m=1.4, Ix=0.03, Kx=0.3, Kz=0.05)])
def test_blocks_are_the_jacobians_blocks_and_nothing_couples_them(params):
    """The per-axis maps, derived from the controller and RK4 by hand, equal the finite-difference
    Jacobian of the kernel's own loop body, block by block; every entry outside the blocks is 0."""
    for g in random_vectors(30, 1):
        jac = closed_loop_jacobian(g, params)
        mask = np.zeros_like(jac, dtype=bool)
        for mat, idx in zip(block_matrices(g, params, minimal=False), BLOCK_STATES):
            ref = jac[np.ix_(idx, idx)]
            np.testing.assert_allclose(mat, ref, rtol=0, atol=1e-10 * max(1.0, np.abs(ref).max()))
            mask[np.ix_(idx, idx)] = True
        assert np.abs(jac[~mask]).max() < 1e-12


def test_verdict_and_radius_agree_with_quadtune_stability_on_thousands_of_vectors():
    gains = random_vectors(3000, 2)
    stable, radius, _ = hover_stability(gains, all_radii=True, iterations=80)
    ref = np.array([np.abs(closed_loop_eigen(g, QuadParams(), 0.01)[0]).max() for g in gains])
    assert 0.02 < stable.mean() < 0.9  # both verdicts occur
    np.testing.assert_array_equal(stable, ref < 1.0)
    # the radius too (it is only the slope of a rejected candidate's cost), to 1e-4 where near-multiple
    # poles at z ≈ 1 make polynomial roots ill-conditioned, and to 1e-6 for almost all
    simple = np.abs(ref - 1.0) > 1e-12
    np.testing.assert_allclose(radius[simple], ref[simple], rtol=1e-4)
    assert np.mean(np.abs(radius[simple] / ref[simple] - 1) < 1e-6) > 0.99


@pytest.mark.parametrize("params", [QuadParams(rotors={"motor_time_constant": 0.03}),
                                    QuadParams(attitude_input="torque", dynamics="rigid-body")],
                         ids=["rotors-30ms", "torque-rigid-body"])
def test_verdict_agrees_with_quadtune_stability_for_the_vehicle_models(params):
    """The motors' lag as one state per block, RK4's stages reading the exactly integrated motor
    output: the same verdict as the kernel's own Jacobian, which carries the four rotors' thrusts."""
    gains = random_vectors(300, 9)
    stable, radius, _ = hover_stability(gains, params, all_radii=True, iterations=60)
    ref = np.array([np.abs(closed_loop_eigen(g, params, 0.01)[0]).max() for g in gains])
    np.testing.assert_array_equal(stable, ref < 1.0)
    np.testing.assert_allclose(radius, ref, rtol=1e-3)


def test_torque_reading_is_the_lever_reading_with_unit_arm():
    gains = random_vectors(300, 3)
    torque = QuadParams(L=1.0)
    ref = np.array([np.abs(closed_loop_eigen(g, torque, 0.01)[0]).max() < 1 for g in gains])
    np.testing.assert_array_equal(hover_stability(gains, torque)[0], ref)


def test_the_vehicle_models_choices_reach_the_gate():
    """The torque reading is the lever reading with a unit arm in the attitude channel; the rotors'
    motor time constant is the lag τ; the rigid-body dynamics linearise like eq. 1 at hover."""
    gains = random_vectors(200, 7)
    torque = QuadParams(attitude_input="torque")
    np.testing.assert_array_equal(hover_stability(gains, torque, all_radii=True)[1],
                                  hover_stability(gains, QuadParams(L=1.0), all_radii=True)[1])
    np.testing.assert_array_equal(hover_stability(gains, QuadParams(dynamics="rigid-body"), all_radii=True)[1],
                                  hover_stability(gains, all_radii=True)[1])
    rotors = QuadParams(rotors={"motor_time_constant": 0.05})
    np.testing.assert_array_equal(hover_stability(gains, rotors, all_radii=True)[1],
                                  hover_stability(gains, tau=0.05, all_radii=True)[1])


def test_a_slow_integrator_pole_keeps_its_digits():
    """ki_z = 1e-7: a genuine pole 1 − z ≈ dt·ki/kp, stable (``quadtune.stability`` agrees)."""
    g = PSO_STEP.copy()
    g[7] = 1e-7
    assert hover_stability(g)[0][0] and stability(g).stable
    g[7] = 0.0
    g[6] = 0.0  # kp_z = 0 with ki_z = 0: the altitude is marginal (z = 1), not stable
    assert not hover_stability(g)[0][0] and not stability(g).stable


def test_motor_lag_enters_as_a_parameter():
    """A lag adds one state per block (relaxing at e^(−dt/τ) with the loop opened) and, long
    enough, destabilises a vector that is stable with ideal actuators (τ = 0)."""
    mats0 = block_matrices(PSO_STEP)
    mats = block_matrices(PSO_STEP, tau=1e-3)
    assert [m.shape[0] for m in mats] == [m.shape[0] + 1 for m in mats0]
    radii = [hover_stability(PSO_STEP, tau=tau, all_radii=True, iterations=60)[1][0] for tau in (0.0, 1e-3, 0.5)]
    assert radii[0] < 1.0 and radii[1] < 1.0 and radii[2] > 1.0
    open_loop = block_matrices(np.zeros(18), tau=0.03)[3]
    assert open_loop[2, 2] == pytest.approx(np.exp(-0.01 / 0.03))


def test_phase_margins_match_quadtune_stability():
    margins = stability(PSO_STEP).margins
    out = np.full((1, 6), np.inf)
    p = QuadParams()
    phase_margins(PSO_STEP[None], p.to_array(), p.L, 0.01, 0.0, pm_omega(0.01), out)
    for i, axis in enumerate(("x", "y", "z", "phi", "theta", "psi")):
        ref = margins[axis]["phase_margin_deg"]
        if ref is None:
            assert np.isinf(out[0, i])
        else:
            assert out[0, i] == pytest.approx(ref, abs=0.5), axis


def test_gain_margin_floor_brackets_the_reported_margin():
    """PSO_STEP's least gain margin (x/y up, the attitude loops down) is a few dB: a floor below it
    lets the vector fly, one above rejects it as LOW_MARGIN."""
    m = stability(PSO_STEP).margins
    least = min(abs(v) for d in m.values() for v in (d["gain_margin_upper_db"], d["gain_margin_lower_db"])
                if v is not None)
    p = QuadParams()
    assert hover_gate(PSO_STEP[None], p, 0.01, min_gain_margin_db=least - 0.05).reason[0] == 0
    assert hover_gate(PSO_STEP[None], p, 0.01, min_gain_margin_db=least + 0.05).reason[0] == ExitReason.LOW_MARGIN
    assert hover_gate(YAW_UNSTABLE[None], p, 0.01, min_gain_margin_db=1.0).reason[0] == ExitReason.UNSTABLE


def test_a_yaw_unstable_vector_is_rejected_unflown_and_a_stable_one_keeps_its_cost():
    pop = np.vstack([PSO_STEP, YAW_UNSTABLE, np.zeros(18)])
    plain = Objective("step", require_stable=False).evaluate(pop)
    aware = Objective("step").evaluate(pop)
    # the yaw-unstable vector flies the step perfectly (yaw is never excited) …
    assert plain.cost[1] == plain.cost[0] and plain.cost[1] < 10
    # … and is rejected: cost in the unstable band, above every divergence penalty
    assert list(aware.rejected) == [0, ExitReason.UNSTABLE, ExitReason.UNSTABLE]
    assert aware.cost[0] == plain.cost[0]  # bit for bit
    assert np.all(aware.cost[1:] >= UNSTABLE_PENALTY) and np.all(aware.cost[1:] < 2 * UNSTABLE_PENALTY)
    assert UNSTABLE_PENALTY > 2 * DIVERGENCE_PENALTY
    assert aware.steps * 3 == plain.steps  # only the stable one flew
    # the slope: a faster-growing yaw costs more
    worse = YAW_UNSTABLE.copy()
    worse[16] *= 2
    c = Objective("step").evaluate(np.vstack([YAW_UNSTABLE, worse])).cost
    assert c[0] < c[1]


def test_the_kernel_never_sees_a_rejected_candidate_and_simulate_is_unchanged():
    """Stability-aware tuning changes the objective only: ``simulate`` flies an unstable vector as
    before (the yaw-unstable one completes the step with ψ ≡ 0)."""
    flight = simulate(YAW_UNSTABLE, "step")
    assert flight.exit_reason == ExitReason.COMPLETED and np.all(flight.attitude[:, 2] == 0.0)


@pytest.mark.parametrize("algorithm", ["fpa", "pso", "cmaes"])
def test_opt_out_is_the_plain_objective_and_the_default_returns_stable_gains(algorithm):
    kwargs = dict(population=40, iterations=12, seed=3, scenario="step", duration=2.0)
    plain = tune(algorithm, require_stable=False, **kwargs)
    again = tune(algorithm, require_stable=False, **kwargs)
    np.testing.assert_array_equal(plain.gains, again.gains)
    assert plain.best_history == again.best_history and plain.rejected == 0
    # the opt-out's costs are the objective without any gate: re-evaluated, bit for bit
    assert plain.cost == Objective("step", duration=2.0, require_stable=False)(plain.gains[None])[0]
    aware = tune(algorithm, **kwargs)
    assert aware.rejected > 0 and aware.config["objective"]["require_stable"] is True
    assert aware.cost < DIVERGENCE_PENALTY and stability(aware.gains).stable


def test_pruning_stays_exact_under_the_gate():
    kwargs = dict(population=40, iterations=10, seed=4, scenario=["step", "circle"], duration=2.0)
    pruned = tune("fpa", **kwargs)
    full = tune("fpa", prune=False, **kwargs)
    np.testing.assert_array_equal(pruned.gains, full.gains)
    assert pruned.best_history == full.best_history and pruned.mean_history == full.mean_history
    assert pruned.rejected == full.rejected > 0
    assert pruned.steps_simulated <= full.steps_simulated


def test_rejections_are_counted_per_iteration_and_survive_a_resume():
    seen = []
    kwargs = dict(population=12, iterations=6, seed=1, scenario="step", duration=3.0)
    full = tune("pso", callback=lambda info: seen.append((info.rejected, info.rejected_total)) and False, **kwargs)
    assert sum(r for r, _ in seen) == full.rejected == seen[-1][1]
    saved = {}

    def stop(info):
        if info.iteration == 2:
            saved["state"] = json.loads(json.dumps(info.optimizer.state_dict()))
            return True
        return False

    tune("pso", callback=stop, **kwargs)
    resumed = tune("pso", state=saved["state"], **kwargs)
    assert resumed.rejected == full.rejected and resumed.cost == full.cost


def test_margin_floors_are_validated():
    with pytest.raises(ValueError, match="min_phase_margin_deg"):
        Objective("step", min_phase_margin_deg=-1.0)
    with pytest.raises(ValueError, match="min_gain_margin_db"):
        Objective("step", min_gain_margin_db=float("nan"))


def test_cli_opt_out_and_bad_floor(tmp_path):
    out = tmp_path / "r.json"
    cmd = [sys.executable, "-m", "quadtune", "tune", "-n", "8", "-i", "2", "--duration", "1", "-q", "-o", str(out)]
    subprocess.run([*cmd, "--no-require-stable"], check=True, capture_output=True)
    doc = json.loads(out.read_text())
    assert doc["config"]["objective"]["require_stable"] is False and doc["rejected"] == 0
    bad = subprocess.run([*cmd, "--min-phase-margin", "-3"], capture_output=True, text=True)
    assert bad.returncode == 2 and "min_phase_margin_deg" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1


def test_gate_judges_the_model_the_run_flies():
    """The torque reading (L = 1 in the attitude channel) moves the attitude loops' gain by 4×, and
    with it the verdict of some vectors; the objective reads the run's own params."""
    gains = random_vectors(400, 5)
    lever = hover_stability(gains)[0]
    torque = hover_stability(gains, dataclasses.replace(QuadParams(), L=1.0))[0]
    assert (lever != torque).any()
    obj = Objective("step", params=QuadParams(L=1.0), duration=1.0)
    rej = obj.evaluate(gains[:50]).rejected != 0
    np.testing.assert_array_equal(rej, ~torque[:50])
