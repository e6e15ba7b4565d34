"""quadtune.stability: the linearised closed loop at hover against hand-derived cases, python-control
and nonlinear flights."""

from __future__ import annotations

import importlib
import json

import control
import numpy as np
import pytest

from quadtune import QuadParams, simulate, stability
from quadtune.analysis.stability import loop_margins

# Best gains of two step-tuned runs (experiments/results/paper-full: PSO seed 0, FPA seed 0).
PSO_STEP = np.array([
    3.2097, 0.0, 2.6972, 3.2097, 0.0, 2.6972, 8.8549, 0.0002, 5.0, 3.0, 0.0, 0.609, 3.0, 0.0, 0.6114,
    2.1524, 1.9981, 0.8877,
])
FPA_STEP_ARBITRARY_YAW = PSO_STEP.copy()
FPA_STEP_ARBITRARY_YAW[15:18] = [0.1205, 0.9663, 0.659]  # FPA seed 0's yaw: never excited by a step
TWO_CM = {"type": "step", "target": [0.02, 0.02, 0.02]}
P = QuadParams()


def yaw_block(kp, ki, kd, dt, p=P):
    """The yaw loop by hand: psi'' = (L/Iz) U_psi, U_psi = −kp ψ + ki I' − kd ψ', I' = I − ψ dt, the
    control held over the step (RK4 is exact for a double integrator under a constant input).
    States (ψ, ψ', I). Returns (A₀, b, c): the loop opened at U_psi, closed loop A₀ + b c."""
    gain = p.L / p.Iz
    a0 = np.array([[1.0, dt, 0.0], [0.0, 1.0, 0.0], [-dt, 0.0, 1.0]])
    b = np.array([[dt * dt / 2 * gain], [dt * gain], [0.0]])
    c = np.array([[-kp - ki * dt, -kd, ki]])
    return a0, b, c


def _contains(haystack, needles, tol):
    for v in needles:
        assert np.min(np.abs(haystack - v)) < tol, (v, haystack)


def test_yaw_eigenvalues_match_the_hand_derived_discrete_loop(stable_gains):
    kp, ki, kd = 1.5, 0.4, 0.6
    g = stable_gains.copy()
    g[15:18] = [kp, ki, kd]
    a0, b, c = yaw_block(kp, ki, kd, 0.01)
    res = stability(g)
    _contains(res.eigenvalues, np.linalg.eigvals(a0 + b @ c), 1e-9)
    assert res.stable
    assert {m.axis for m in res.modes if np.min(np.abs(np.linalg.eigvals(a0 + b @ c) - m.z)) < 1e-9} == {"psi"}


@pytest.mark.parametrize("axis", ["psi", "z"])
def test_continuous_limit_matches_the_closed_form_polynomial(stable_gains, axis):
    """As dt → 0, ln(z)/dt tends to the roots of the continuous characteristic polynomial of a
    decoupled axis: (Iz/L) s³ + kd s² + kp s + ki for yaw, s³ + (kd + Kz/m) s² + kp s + ki for z."""
    g = stable_gains.copy()
    if axis == "psi":
        kp, ki, kd = g[15:18]
        poly = [P.Iz / P.L, kd, kp, ki]
    else:
        kp, ki, kd = g[6:9]
        poly = [1.0, kd + P.Kz / P.m, kp, ki]
    res = stability(g, dt=1e-3)
    roots = np.roots(poly)
    s = res.continuous_eigenvalues
    for root in roots:
        assert np.min(np.abs(s - root) / abs(root)) < 5e-3, (root, s)


def test_yaw_margins_match_python_control_on_the_hand_derived_loop(stable_gains):
    kp, ki, kd = 1.5, 0.4, 0.6
    g = stable_gains.copy()
    g[15:18] = [kp, ki, kd]
    a0, b, c = yaw_block(kp, ki, kd, 0.01)
    hand = control.ss(a0, b, -c, 0, 0.01)
    gm, pm, _sm, wpc, wgc, _ = control.stability_margins(control.tf(hand), method="poly")
    ours = stability(g).margins["psi"]
    assert ours["gain_margin_db"] == pytest.approx(20 * np.log10(gm), rel=1e-3)
    assert ours["phase_margin_deg"] == pytest.approx(pm, rel=1e-3)
    assert ours["phase_crossover_rad_s"] == pytest.approx(wpc, rel=1e-3)
    assert ours["gain_crossover_rad_s"] == pytest.approx(wgc, rel=1e-3)
    assert loop_margins(hand)["gain_margin_db"] == pytest.approx(ours["gain_margin_db"], rel=1e-6)


@pytest.mark.parametrize(("axis", "side"), [("x", "upper"), ("phi", "lower")])
def test_gain_margin_is_the_factor_that_puts_a_pole_on_the_unit_circle(axis, side):
    """Scaling an axis's three gains by its gain margin brings the loop to the boundary: beyond the
    upper margin (x) or below the lower one (the attitude loops need enough gain) it is unstable."""
    a = ["x", "y", "z", "phi", "theta", "psi"].index(axis)
    k = 10 ** (stability(PSO_STEP).margins[axis][f"gain_margin_{side}_db"] / 20)
    radii = []
    for factor in (0.97, 1.03):
        g = PSO_STEP.copy()
        g[3 * a : 3 * a + 3] *= k * factor
        radii.append(stability(g).spectral_radius)
    inside, outside = (radii[0], radii[1]) if side == "upper" else (radii[1], radii[0])
    assert inside < 1.0 < outside


def test_verdict_agrees_with_nonlinear_two_centimetre_steps():
    """Either side of the x loop's gain margin: the linear verdict and a nonlinear 2 cm step."""
    k = 10 ** (stability(PSO_STEP).margins["x"]["gain_margin_upper_db"] / 20)
    for factor, expect_stable in ((0.7, True), (1.4, False)):
        g = PSO_STEP.copy()
        g[0:3] *= k * factor
        verdict = stability(g)
        flight = simulate(g, TWO_CM, duration=10.0)
        err = np.abs(flight.error)
        settled = not flight.diverged and bool( err[-100:].max() < 0.1 * 0.02)
        assert verdict.stable is expect_stable
        assert settled is expect_stable, (factor, flight.diverged, err[-100:].max())


def test_attitude_kd_zero_with_integral_is_unstable_and_the_flight_diverges():
    g = PSO_STEP.copy()
    g[10], g[11], g[13], g[14] = 0.5, 0.0, 0.5, 0.0  # phi, theta: ki > 0, kd = 0 (s³ + kp s + ki)
    res = stability(g)
    assert not res.stable
    assert set(res.unstable_axes) & {"phi", "theta"}
    assert simulate(g, TWO_CM, duration=10.0).diverged


def test_step_tuned_gains_are_stable_and_an_unexcited_yaw_is_flagged():
    res = stability(PSO_STEP)
    assert res.stable and res.unstable_axes == ()
    assert res.spectral_radius < 1.0
    # A step never turns the yaw (psi_d = 0, no yaw torque), so a tuner leaves its gains
    # arbitrary; FPA seed 0's are unstable at hover although every simulated flight is perfect.
    bad = stability(FPA_STEP_ARBITRARY_YAW)
    assert not bad.stable and bad.unstable_axes == ("psi",)


def test_zero_integral_gains_are_dropped_and_tiny_ones_give_a_slow_stable_pole():
    res = stability(PSO_STEP)
    assert "int_x" not in res.states and "int_z" in res.states
    g = PSO_STEP.copy()
    g[7] = 1e-7  # ki_z: a genuine pole at s ≈ −ki/kp
    slow = stability(g)
    z = slow.eigenvalues[np.argmin(np.abs(slow.eigenvalues - (1 - 0.01 * 1e-7 / g[6])))]
    assert abs(z) < 1.0
    assert (1 - z.real) == pytest.approx(0.01 * 1e-7 / g[6], rel=1e-3)
    assert slow.stable


def test_summary_is_json_and_rejects_bad_gains():
    summary = stability(PSO_STEP).to_dict()
    json.dumps(summary, allow_nan=False)
    assert set(summary["margins"]) == {"x", "y", "z", "phi", "theta", "psi"}
    assert summary["discrete"] is True and summary["stable"] is True
    with pytest.raises(ValueError):
        stability([1.0] * 17)
    with pytest.raises(ValueError):
        stability([float("nan")] * 18)


def test_disturbance_gain_predicts_the_simulated_sinusoidal_error():
    """The linearised |E/F| at 0.7 rad/s times the deterministic wind's harmonic equals the 0.7 rad/s
    component of the error in a long simulated hover under that wind (no turbulence)."""
    from quadtune import simulate
    from quadtune.analysis.stability import disturbance_gain
    from quadtune.model.wind import WindConfig, deterministic_harmonic
    from tests.conftest import STABLE_GAINS

    predicted = disturbance_gain(STABLE_GAINS, 0.7) * deterministic_harmonic(0.7)
    res = simulate(STABLE_GAINS, "step", duration=120.0, wind=WindConfig(sigma_x=0.0, sigma_y=0.0, sigma_z=0.0))
    late = res.t >= 57.0  # the step's transient gone; 63 s ≈ the deterministic wind's 62.8-s period
    e = res.reference[late] - res.position[late]
    measured = np.abs(2 * np.mean(e * np.exp(-0.7j * res.t[late])[:, None], axis=0))
    assert measured == pytest.approx(predicted, rel=0.1)
    assert deterministic_harmonic(0.7)[1] == pytest.approx(0.5 * 1.225 * 0.05 * 2 * 1.2, rel=0.02)  # ρC_dA·V̄·1.2


@pytest.mark.parametrize("gains", [PSO_STEP, FPA_STEP_ARBITRARY_YAW], ids=["pso-step", "fpa-step"])
def test_fast_margins_are_python_controls_bit_for_bit(gains):
    """loop_response_data batches python-control's per-frequency solve and frd_margins evaluates its
    smooth FRD a grid at a time: the same response and the same crossings, to the last bit."""
    st = importlib.import_module("quadtune.analysis.stability")  # the package exports the function under that name

    keep = st._kept_states(gains)
    full = st.closed_loop_jacobian(gains)[np.ix_(keep, keep)]
    for axis in ("x", "z", "psi"):
        loop = st.axis_loop(full, st._opened_jacobian(gains, axis, None, 0.01)[np.ix_(keep, keep)], 0.01)
        omega = st.loop_omega(loop.dt)
        reference = control.frd(loop.to_control(), omega, smooth=True)
        data = st.loop_response_data(loop, omega)
        np.testing.assert_array_equal(data, reference.frdata)
        ours = st.frd_margins(omega, data[0, 0])
        theirs = control.stability_margins(reference, returnall=True)
        for a, b in zip(ours, theirs):
            assert np.shape(a) == np.shape(b)
            np.testing.assert_array_equal(a, b)
        assert sum(np.size(a) for a in ours) > 0
