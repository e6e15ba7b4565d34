"""quadtune.crosscheck: the tuned gains flown in RotorPy (the ``rotorpy`` extra, which ``make test``
installs) beside quadtune's own prediction, and ``quadtune crosscheck`` on the command line.

Flights are a few seconds long; RotorPy integrates each 10-ms step with DOP853 (~0.25 s of CPU per
flown second)."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from quadtune import QuadParams, RotorParams, simulate, stability
from quadtune.cli import main
from quadtune.errors import ConfigError
from quadtune.external import (
    ROTORPY_VERSION,
    CrosscheckMode,
    crosscheck,
    rotor_constants,
    rotorpy_available,
)
from quadtune.sim.exits import ExitReason
from tests.test_stability import PSO_STEP

# eq. 1's Euler-angle attitude dynamics against RotorPy's body rates: the gap grows with the cube of
# the step (docs/engine.md, "Cross-checking in RotorPy"). Measured with PSO_STEP over 3 s: 3.9e-3 m
# on the paper's step, ~4e-6 m on one ten times smaller; against an independent rigid-body model
# (below) the adapter agrees to ~2e-9 m.
PAPER_STEP_GAP_M = 1e-2
SMALL_STEP = {"type": "step", "target": [0.1, 0.05, 0.1]}
SMALL_STEP_GAP_M = 2e-5
# A yaw no step excites in quadtune (ψ ≡ 0) but unstable at hover: kp_ψ = 4, ki_ψ = 2, kd_ψ = 0, inside
# Table 2's box, on PSO_STEP's other loops. On a step to (2, 2, 1) m, RotorPy's rotor drag turns the
# pitching-and-rolling vehicle a little, the yaw grows, its moment saturates the rotors and the
# vehicle flips (tilt at 4.9 s); PSO_STEP itself, whose yaw is stable, flies the same step.
YAW_UNSTABLE = PSO_STEP.copy()
YAW_UNSTABLE[15:18] = [4.0, 2.0, 0.0]
WIDE_STEP = {"type": "step", "target": [2.0, 2.0, 1.0]}


def test_rotorpy_is_installed_at_the_pinned_version():
    assert rotorpy_available() is None, "make test installs quadtune[rotorpy]"
    from importlib.metadata import version

    assert version("rotorpy") == ROTORPY_VERSION


def test_the_rotor_constants_are_the_vehicles_own_or_rotorparams_defaults():
    p = QuadParams()
    rc = rotor_constants(p)  # ideal actuators: RotorParams' defaults, rotor drag sized to Table 1's K
    assert replace(rc, rotor_drag=0.0) == RotorParams()
    omega_hover = math.sqrt(p.m * p.g / (4 * rc.thrust_coefficient))
    assert 4 * omega_hover * rc.rotor_drag == pytest.approx(p.Kx, rel=1e-12)
    own = RotorParams(thrust_to_weight=3.0, motor_time_constant=0.01)
    assert rotor_constants(QuadParams(rotors=own)) is own


@pytest.mark.parametrize(("scenario", "tolerance"), [("step", PAPER_STEP_GAP_M), (SMALL_STEP, SMALL_STEP_GAP_M)])
def test_ideal_mode_agrees_with_quadtunes_prediction(scenario, tolerance):
    res = crosscheck(PSO_STEP, scenario, mode="ideal", duration=3.0)
    assert res.mode == CrosscheckMode.IDEAL and res.rotorpy.survived and res.quadtune.survived
    assert res.rotorpy.exit_reason == ExitReason.COMPLETED and res.rotorpy.exit_time_s == 3.0
    assert res.rotorpy.saturated_fraction == 0.0  # no limits in the ideal mode
    assert 0 < res.max_gap_m < tolerance, res.max_gap_m
    for name in ("rmse", "mae", "iae", "itae"):
        assert getattr(res.rotorpy, name) == pytest.approx(getattr(res.quadtune, name), rel=1e-3, abs=tolerance)
    # the prediction beside it is quadtune's own flight of the same gains
    ours = simulate(PSO_STEP, scenario, duration=3.0)
    assert res.quadtune.rmse == pytest.approx(float(np.sqrt(np.trapezoid(
        np.sum(ours.error ** 2, axis=1), ours.t) / 3.0)), rel=1e-12)


def _euler_rates(phi, theta, p, q, r):
    turn = q * math.sin(phi) + r * math.cos(phi)
    return p + turn * math.tan(theta), q * math.cos(phi) - r * math.sin(phi), turn / math.cos(theta)


def _rigid_body_derivative(y, u, f, P):
    """An independent rigid-body model of the paper's loop (not RotorPy's code, not the kernel's):
    Z-Y-X Euler angles by their kinematics, body rates by Euler's equations with the lever
    reading's moments L·U, eq. 1's translation (world-frame linear drag, external force)."""
    phi, theta, psi, p, q, r, _, _, _, vx, vy, vz = y
    dphi, dtheta, dpsi = _euler_rates(phi, theta, p, q, r)
    dp = (P.L * u[1] - (P.Iz - P.Iy) * q * r) / P.Ix
    dq = (P.L * u[2] - (P.Ix - P.Iz) * p * r) / P.Iy
    dr = (P.L * u[3] - (P.Iy - P.Ix) * p * q) / P.Iz
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return np.array([
        dphi, dtheta, dpsi, dp, dq, dr, vx, vy, vz,
        (cf * st * cp + sf * sp) * u[0] / P.m - P.Kx * vx / P.m + f[0] / P.m,
        (cf * st * sp - sf * cp) * u[0] / P.m - P.Ky * vy / P.m + f[1] / P.m,
        cf * ct * u[0] / P.m - P.Kz * vz / P.m - P.g + f[2] / P.m,
    ])


def _rigid_body_positions(gains, setup):
    """Fly ``gains`` on ``setup`` in that model with classical RK4 at the kernel's 10 ms, the same
    PID (``cascaded_pid``) reading Euler-angle rates, the command held over each step."""
    from quadtune.control.pid import cascaded_pid, gains_tuple
    from quadtune.model.dynamics import attitude_trig, params_tuple

    P, dt = setup.params, setup.dt
    y, integ = np.zeros(12), (0.0,) * 6
    g, c = gains_tuple(gains), params_tuple(setup.param_array)
    out = [y[6:9].copy()]
    for k in range(setup.n_steps):
        phi, theta, psi, p, q, r = y[:6]
        dphi, dtheta, dpsi = _euler_rates(phi, theta, p, q, r)
        s = (phi, dphi, theta, dtheta, psi, dpsi, y[6], y[9], y[7], y[10], y[8], y[11])
        u, integ = cascaded_pid(s, attitude_trig(s), tuple(setup.reference[k]), tuple(setup.reference_rate[k]), g,
                                integ, c, dt)
        f = setup.force[k]
        k1 = _rigid_body_derivative(y, u, f, P)
        k2 = _rigid_body_derivative(y + dt / 2 * k1, u, f, P)
        k3 = _rigid_body_derivative(y + dt / 2 * k2, u, f, P)
        k4 = _rigid_body_derivative(y + dt * k3, u, f, P)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(y[6:9].copy())
    return np.array(out)


@pytest.mark.parametrize(("scenario", "wind"), [("step", None), ("circle", 3)])
def test_ideal_mode_agrees_with_an_independent_rigid_body_model_to_1e7_m(scenario, wind):
    """The adapter's proof: the ideal mode against the rigid-body loop above (measured 1.7e-9 m on
    the step, 1.6e-9 m on the circle's aggressive start over 3 s: RK4's truncation at 10 ms; 7e-12 m
    with 2.5-ms substeps), so the Euler-angle model is all that separates it from eq. 1."""
    from quadtune.external.flight import fly_rotorpy
    from quadtune.sim.core import prepare

    setup = prepare(scenario, 3.0, wind=wind)
    flown, _ = fly_rotorpy(setup, PSO_STEP, CrosscheckMode.IDEAL)
    assert flown.exit_reason == ExitReason.COMPLETED and len(flown.t) == setup.n_steps + 1
    gap = np.max(np.linalg.norm(flown.position - _rigid_body_positions(PSO_STEP, setup), axis=1))
    assert gap < 1e-7, gap


def test_the_gap_shrinks_with_the_cube_of_the_step():
    """The paper's step against one ten times smaller: what is left is the Euler-angle model (third
    order in the angles), not the adapter, which would leave a gap proportional to the step."""
    big = crosscheck(PSO_STEP, "step", mode="ideal", duration=1.0).max_gap_m
    small = crosscheck(PSO_STEP, SMALL_STEP, mode="ideal", duration=1.0).max_gap_m
    assert 300 < big / small < 3000, (big, small)


def test_ideal_mode_carries_the_paper_wind_force_and_drag():
    calm = crosscheck(PSO_STEP, SMALL_STEP, mode="ideal", duration=2.0)
    windy = crosscheck(PSO_STEP, SMALL_STEP, mode="ideal", duration=2.0, wind=3)
    assert windy.wind is not None and windy.wind["seed"] == 3
    # the same force reaches both simulators: the wind moves the vehicle far more than they differ
    moved = abs(windy.quadtune.rmse - calm.quadtune.rmse)
    assert windy.max_gap_m < 1e-4 and moved > 10 * windy.max_gap_m, (windy.max_gap_m, moved)


def test_full_mode_flight_of_a_yaw_unstable_vector_fails_where_quadtune_sees_nothing():
    assert stability(YAW_UNSTABLE).unstable_axes == ("psi",)
    res = crosscheck(YAW_UNSTABLE, WIDE_STEP, mode="full", duration=6.0)
    assert res.quadtune.survived and res.quadtune.exit_reason == ExitReason.COMPLETED
    assert not res.rotorpy.survived
    assert res.rotorpy.exit_reason == ExitReason.TILT, res.rotorpy
    assert 3.0 < res.rotorpy.exit_time_s < 6.0
    assert res.rotorpy.saturated_fraction > 0.3  # the turning vehicle's rotors sit at their limits
    assert res.rmse_ratio is None and res.itae_ratio is None  # ratios are for survivors
    d = res.to_dict()
    assert d["rotorpy"]["exit_reason"] == "tilt" and d["quadtune"]["exit_reason"] == "completed"
    json.dumps(d, allow_nan=False)
    # the same gains with a stable yaw fly the same step in the same model
    twin = crosscheck(PSO_STEP, WIDE_STEP, mode="full", duration=6.0)
    assert twin.rotorpy.survived and twin.rotorpy.saturated_fraction < 0.2


def test_full_mode_keeps_the_motors_and_a_stable_vector_transfers():
    res = crosscheck(PSO_STEP, "step", mode="full", duration=3.0)
    assert res.rotorpy.survived and res.quadtune.survived
    assert 0 <= res.rotorpy.saturated_fraction < 0.2  # tuned for the paper model, it rarely meets the limits
    assert 1.0 < res.rmse_ratio < 1.1 and res.itae_ratio is not None
    ideal = crosscheck(PSO_STEP, "step", mode="ideal", duration=3.0)
    assert res.max_gap_m > 3 * ideal.max_gap_m  # the 30-ms motors and rotor drag are there


def test_attitude_loops_without_damping_tilt_in_rotorpy_too():
    g = PSO_STEP.copy()
    g[10], g[11], g[13], g[14] = 0.5, 0.0, 0.5, 0.0  # attitude kd = 0 with an integral: unstable
    res = crosscheck(g, "step", mode="full", duration=3.0)
    assert res.rotorpy.exit_reason == ExitReason.TILT and res.quadtune.exit_reason == ExitReason.TILT
    assert res.rotorpy.exit_time_s < 3.0 and math.isfinite(res.rotorpy.rmse)


@pytest.mark.parametrize(("kwargs", "word"), [({"sim": "gazebo"}, "sim"), ({"mode": "real"}, "mode"),
                                              ({"duration": -1.0}, "duration")])
def test_bad_arguments_are_config_errors(kwargs, word):
    with pytest.raises(ConfigError, match=word):
        crosscheck(PSO_STEP, "step", **kwargs)
    with pytest.raises(ConfigError, match="18 gains"):
        crosscheck([1.0, 2.0], "step")


def test_cli_prints_both_flights_and_exits_2_on_bad_input(tmp_path, capsys):
    path = tmp_path / "gains.json"
    path.write_text(json.dumps({"gains": PSO_STEP.tolist()}))
    assert main(["crosscheck", str(path), "--sim", "rotorpy", "--mode", "full", "--duration", "0.5"]) == 0
    out = capsys.readouterr().out
    assert "rotorpy" in out and "quadtune" in out and "completed" in out
    assert main(["crosscheck", str(path), "--mode", "ideal", "--duration", "0.5", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["mode"] == "ideal" and doc["rotorpy"]["survived"] and doc["max_gap_m"] < 1e-3
    (tmp_path / "bad.json").write_text("[1, 2, 3]")
    assert main(["crosscheck", str(tmp_path / "bad.json")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "18 gains" in err
    assert main(["crosscheck", str(path), "--duration", "0"]) == 2
    with pytest.raises(SystemExit) as exc:
        main(["crosscheck", str(path), "--mode", "real"])
    assert exc.value.code == 2


def test_transfer_rows_group_by_algorithm_setup_and_model():
    from quadtune.transfer import TransferEntry, flight_scenario, transfer_rows

    def entry(alg, setup, seed, survived, ratio, model="paper", reason="completed"):
        return TransferEntry(alg, setup, model, seed, None, survived, reason if not survived else "completed",
                             ratio if survived else None, ratio if survived else None)

    rows = transfer_rows([entry("fpa", "step", 0, True, 1.02), entry("fpa", "step", 1, False, None, reason="tilt"),
                          entry("fpa", "step", 2, True, 1.06), entry("pso", "step", 0, True, 1.01),
                          entry("fpa", "step", 3, True, 1.5, model="rigid-body")])
    assert [(r.algorithm, r.setup, r.model, r.survived, r.seeds) for r in rows] == [
        ("fpa", "step", "paper", 2, 3), ("pso", "step", "paper", 1, 1), ("fpa", "step", "rigid-body", 1, 1)]
    assert rows[0].rmse_ratio_median == pytest.approx(1.04) and rows[0].rmse_ratio_max == 1.06
    assert rows[0].failures == {"tilt": 1} and rows[0].survival == pytest.approx(2 / 3)
    from quadtune.comparison import JobOutcome

    def outcome(setup, config=None):
        return JobOutcome(1, "fpa", setup, 0, 1.0, (), extra={} if config is None else {"config": config})

    assert flight_scenario(outcome("step+circle+wind")) == "step"
    wide = {"type": "step", "target": [2, 2, 1]}
    assert flight_scenario(outcome("step", {"scenarios": [wide, "circle"]})) == wide
