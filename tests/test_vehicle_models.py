"""The vehicle model as a choice (docs/engine.md, "The vehicle model"): the paper model stays bit for
bit what it was, the choices validate and round-trip, and the rich models obey their physics."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

import quadtune
from quadtune import QuadParams, RotorParams, robustness, simulate, stability, tune
from quadtune.errors import ConfigError
from quadtune.model import AttitudeInput, Dynamics, RotorLayout
from quadtune.model.params import DPHI, DPSI, DTHETA, DZ, N_PARAMS, P_ALLOC, P_MIX, PHI, PSI, THETA, mixing_matrix
from quadtune.scenarios import Circle, Step

from .conftest import STABLE_GAINS
from .support.reference import plant_steps, rigid_body_loop, rotation_matrix

GOLDEN = json.loads((Path(__file__).parent / "support" / "paper_model_70c1952.json").read_text())


def _hex(values) -> list[str]:
    return [float(v).hex() for v in np.ravel(values)]


# --- the paper model, bit for bit -------------------------------------------------------------------


def test_paper_model_is_bit_identical():
    """Flights, tunings, a Monte Carlo study and the hover linearisation of the default model give
    exactly the floats they gave before the model became a choice (tests/support/paper_model_70c1952.json)."""
    assert _hex(simulate(STABLE_GAINS, "step").state[-1]) == GOLDEN["step"]
    assert _hex(simulate(STABLE_GAINS, "circle", wind=0).state[-1]) == GOLDEN["circle_wind"]
    assert _hex(simulate(STABLE_GAINS, "lemniscate", duration=8.0).state[-1]) == GOLDEN["lemniscate"]
    # the paper's plain eq. 6 (stability-aware tuning, the default since, is another objective)
    t = tune("fpa", "step", population=8, iterations=3, seed=0, require_stable=False)
    assert [float(t.cost).hex()] + _hex(t.gains) == GOLDEN["tune_fpa"]
    t = tune("pso", "circle", population=8, iterations=2, seed=1, duration=5.0, require_stable=False)
    assert [float(t.cost).hex()] + _hex(t.gains) == GOLDEN["tune_pso"]
    rb = robustness(STABLE_GAINS, samples=4, seed=0, duration=4.0)
    assert {k: _hex(v) for k, v in rb.metrics.items()} == GOLDEN["robust"]
    assert float(stability(STABLE_GAINS).spectral_radius).hex() == GOLDEN["stab"]
    # Table 1's m = 1 and L = 0.25 make divisions by m and products with L exact whatever the
    # compiler does with them: a vehicle off those numbers shows any change of operations.
    odd = QuadParams(m=1.13, L=0.27, Ix=0.021, Iy=0.019, Iz=0.043, Kx=0.11, Ky=0.09, Kz=0.23, g=9.79)
    assert _hex(simulate(STABLE_GAINS, "step", params=odd).state[-1]) == GOLDEN["perturbed_step"]
    assert _hex(simulate(STABLE_GAINS, "circle", wind=3, duration=12.0, params=odd).state[-1]) == GOLDEN[
        "perturbed_circle_wind"]


# --- the choices: names, validation, round trip ----------------------------------------------------


def test_defaults_are_the_paper_model():
    p = QuadParams()
    assert p.attitude_input is AttitudeInput.LEVER and p.dynamics is Dynamics.PAPER and p.rotors is None
    assert p.is_paper_model
    assert quadtune.RotorParams is RotorParams


def test_choices_accept_their_strings_and_reject_others():
    p = QuadParams(attitude_input="torque", dynamics="rigid-body", rotors={"layout": "x"})
    assert p.attitude_input is AttitudeInput.TORQUE and p.dynamics is Dynamics.RIGID_BODY
    assert p.rotors == RotorParams(layout=RotorLayout.X)
    with pytest.raises(ConfigError, match="attitude_input"):
        QuadParams(attitude_input="moment")
    with pytest.raises(ConfigError, match="dynamics"):
        QuadParams(dynamics="quaternion")
    with pytest.raises(ConfigError, match="rotors.layout"):
        RotorParams(layout="h")
    with pytest.raises(ConfigError, match="rotors.motor_time_constant"):
        RotorParams(motor_time_constant=-0.01)
    with pytest.raises(ConfigError, match="rotors.thrust_coefficient"):
        RotorParams(thrust_coefficient=0.0)
    with pytest.raises(ConfigError, match="unknown field"):
        QuadParams.from_dict({"mass": 2.0})
    with pytest.raises(ConfigError, match="unknown field"):
        RotorParams.from_dict({"tau": 0.02})


def test_a_vehicle_that_cannot_hover_is_refused():
    with pytest.raises(ConfigError, match="cannot lift"):
        QuadParams(rotors=RotorParams(thrust_to_weight=1.0))
    with pytest.raises(ConfigError, match="cannot lift"):
        QuadParams(m=2.0, rotors=RotorParams(thrust_max=4.0))  # 16 N < 19.62 N
    assert QuadParams(rotors=RotorParams(thrust_to_weight=1.01)).rotors is not None


def test_round_trip_of_every_field():
    for p in (QuadParams(), QuadParams(attitude_input="torque"),
              QuadParams(m=1.3, dynamics="rigid-body",
                         rotors=RotorParams(layout="x", thrust_max=5.0, motor_time_constant=0.02, rotor_drag=3e-5))):
        d = p.to_dict()
        assert json.loads(json.dumps(d)) == d  # JSON-able as is
        assert QuadParams.from_dict(d) == p
        assert QuadParams.from_dict(json.loads(json.dumps(d))) == p
    assert QuadParams.from_dict({"m": 1.0, "L": 0.25}) == QuadParams()  # a config from before the choices


def test_to_array_keeps_table1_first_and_carries_the_choices():
    a = QuadParams().to_array()
    assert a.shape == (N_PARAMS,)
    assert a[:10].tolist() == [1.0, 0.25, 9.81, 0.02, 0.02, 0.04, 0.1, 0.1, 0.2, 0.1]
    r = QuadParams(rotors=RotorParams(layout="x"), attitude_input="torque").to_array()
    mix = r[P_MIX:P_MIX + 16].reshape(4, 4)
    alloc = r[P_ALLOC:P_ALLOC + 16].reshape(4, 4)
    np.testing.assert_allclose(alloc @ mix, np.eye(4), atol=1e-12)
    assert np.all(alloc[:, 0] == 0.25)  # hover allocates exactly m·g/4 to each rotor


@pytest.mark.parametrize("layout", ["+", "x"])
def test_mixing_matrix_geometry(layout):
    """A rotor at (x, y) lifting T gives roll moment y·T and pitch moment −x·T; the yaw reactions
    of the four rotors cancel at equal thrust."""
    m = mixing_matrix(RotorLayout(layout), 0.25, 0.02)
    t = np.array([1.0, 0.0, 0.0, 0.0])
    x, y = (0.25, 0.0) if layout == "+" else (0.25 / math.sqrt(2), 0.25 / math.sqrt(2))
    np.testing.assert_allclose(m @ t, [1.0, y, -x, 0.02], atol=1e-15)
    np.testing.assert_allclose(m @ np.ones(4), [4.0, 0.0, 0.0, 0.0], atol=1e-15)


def test_replace_keeps_validation():
    """T_max follows the mass through thrust_to_weight, but a fixed thrust_max does not."""
    assert dataclasses.replace(QuadParams(rotors=RotorParams()), m=10.0).rotors is not None
    with pytest.raises(ConfigError, match="cannot lift"):
        dataclasses.replace(QuadParams(rotors=RotorParams(thrust_max=3.0)), m=2.0)  # 12 N < 19.62 N


# --- physics of the rich models ----------------------------------------------------------------------

TORQUE = QuadParams(attitude_input="torque")
RIGID = QuadParams(dynamics="rigid-body")


@pytest.mark.parametrize("dynamics", ["paper", "rigid-body"])
def test_torque_reading_is_the_lever_reading_with_unit_arm(dynamics):
    """φ'' = U/I (torque) and φ'' = L/I·U (lever) are the same operations when L = 1: bit for bit."""
    torque = QuadParams(attitude_input="torque", dynamics=dynamics)
    a = simulate(STABLE_GAINS, "circle", wind=0, duration=10.0, params=torque)
    b = simulate(STABLE_GAINS, "circle", wind=0, duration=10.0, params=QuadParams(L=1.0, dynamics=dynamics))
    assert np.array_equal(a.state, b.state) and np.array_equal(a.control, b.control)
    c = simulate(STABLE_GAINS, "circle", wind=0, duration=10.0, params=QuadParams(dynamics=dynamics))
    assert np.max(np.abs(a.state - c.state)) > 1e-3  # and the reading matters at L = 0.25


def test_rigid_body_meets_the_paper_model_at_small_angles():
    """The rigid body and eq. 1 differ by terms of second order in the angles and rates, which move
    the positions at third order: a 10× smaller step shrinks the difference about 1000×."""
    gaps = []
    for size in (1.0, 0.1):
        target = (size, 0.5 * size, size)
        a = simulate(STABLE_GAINS, Step(target=target), params=RIGID)
        b = simulate(STABLE_GAINS, Step(target=target))
        gaps.append(np.max(np.abs(a.position - b.position)))
    assert gaps[1] > 0.0
    assert 500 < gaps[0] / gaps[1] < 2000, gaps


def test_rigid_body_differs_at_large_tilt():
    """Launched from the origin onto a fast circle the vehicle tilts past 50°, where the Euler-angle
    accelerations of eq. 1 are no longer the body's: the flights part by decimetres."""
    scen = Circle(radius=4.0, omega=1.0)
    a = simulate(STABLE_GAINS, scen, duration=6.0, params=RIGID)
    b = simulate(STABLE_GAINS, scen, duration=6.0)
    assert not a.diverged and not b.diverged
    assert np.degrees(np.max(np.abs(b.attitude[:, :2]))) > 50
    assert np.max(np.abs(a.position - b.position)) > 0.1  # measured: 0.94 m


@pytest.mark.parametrize("scenario,reading", [(Step(), "lever"), (Circle(), "torque")])
def test_rigid_body_against_an_independent_reference(scenario, reading):
    """The kernel's rigid body (RK4 at dt = 0.01 s) against a plain numpy/scipy copy of the loop
    integrated by DOP853 at rtol 1e-11 (tests/support/reference.py): the same flight to ~1e-7 m
    (measured 5e-10 m on the step, 2.4e-9 m on the circle)."""
    params = QuadParams(dynamics="rigid-body", attitude_input=reading)
    res = simulate(STABLE_GAINS, scenario, duration=6.0, params=params)
    ref = rigid_body_loop(STABLE_GAINS, params, res.reference, res.reference_rate, res.dt)
    gap = np.max(np.abs(res.position - ref))
    assert gap < 1e-7, gap


def _momentum_energy(states, quad):
    inertia = np.array([quad.Ix, quad.Iy, quad.Iz])
    omega = states[:, [DPHI, DTHETA, DPSI]]  # the kernel's own states: body rates under the rigid body
    world = np.array([rotation_matrix(s[PHI], s[THETA], s[PSI]) @ (inertia * w) for s, w in zip(states, omega)])
    energy = 0.5 * np.sum(inertia * omega * omega, axis=1)
    return world, energy


def test_torque_free_rotation_conserves_momentum_and_energy():
    """No torque: the world-frame angular momentum R·I·ω and the energy ½ ωᵀ I ω are invariants of
    Euler's equations; RK4 keeps them to its truncation error, 16× less at half the step."""
    quad = QuadParams(dynamics="rigid-body", Ix=0.02, Iy=0.03, Iz=0.05)
    s0 = np.zeros(12)
    s0[[DPHI, DTHETA, DPSI]] = (0.4, -0.3, 1.5)
    errors = []
    for n in (100, 200):
        states, _, _ = plant_steps(s0, np.zeros(4), np.zeros(4), np.zeros(3), quad.to_array(), 1.0 / n, n)
        h, e = _momentum_energy(states, quad)
        errors.append((np.max(np.abs(h - h[0])) / np.linalg.norm(h[0]), np.max(np.abs(e - e[0])) / e[0]))
    assert max(errors[0]) < 1e-7, errors
    assert 8 < errors[0][0] / errors[1][0] < 40, errors  # fourth order
    assert 8 < errors[0][1] / errors[1][1] < 40, errors


ROTORS = QuadParams(rotors=RotorParams())


@pytest.mark.parametrize("layout", ["+", "x"])
def test_hover_at_rotor_thrust_stays_put(layout):
    quad = QuadParams(rotors=RotorParams(layout=layout), dynamics="rigid-body")
    res = simulate(STABLE_GAINS, Step(target=(0.0, 0.0, 0.0)), duration=5.0, params=quad)
    assert not res.diverged and res.saturated_steps == 0
    assert np.max(np.abs(res.state)) < 1e-12
    np.testing.assert_allclose(res.rotor_thrust, quad.m * quad.g / 4, rtol=1e-14)  # Σ of 4 quarters rounds


def test_motor_step_reaches_63_percent_at_tau():
    """A held command: each motor closes 1 − e⁻¹ of the gap in one time constant, exactly."""
    quad = QuadParams(rotors=RotorParams(motor_time_constant=0.03))
    hover = quad.m * quad.g / 4
    u = np.array([1.5 * quad.m * quad.g, 0.0, 0.0, 0.0])  # each rotor commanded to 1.5 × hover thrust
    states, motors, sat = plant_steps(np.zeros(12), np.full(4, hover), u, np.zeros(3), quad.to_array(), 0.01, 3)
    assert sat == 0
    fraction = (motors[3] - hover) / (0.5 * hover)
    np.testing.assert_allclose(fraction, 1 - math.exp(-1), rtol=1e-12)
    assert np.all(np.diff(motors[:, 0]) > 0)
    # the body feels the lag: less climb than with instant motors
    instant, _, _ = plant_steps(np.zeros(12), np.full(4, hover), u, np.zeros(3),
                                QuadParams(rotors=RotorParams(motor_time_constant=0.0)).to_array(), 0.01, 3)
    assert 0 < states[3, DZ] < instant[3, DZ]


def test_saturated_rotor_clips_and_the_flight_says_so():
    quad = QuadParams(rotors=RotorParams(thrust_to_weight=1.3, motor_time_constant=0.01))
    res = simulate(STABLE_GAINS, Step(target=(1.0, 0.5, 2.0)), duration=5.0, params=quad)
    t_max = quad.rotors.max_thrust(quad.m, quad.g)
    assert res.saturated_steps > 0
    assert np.all(res.rotor_thrust >= 0.0) and np.all(res.rotor_thrust <= t_max)
    assert np.isclose(res.rotor_thrust.max(), t_max, rtol=1e-6)
    assert simulate(STABLE_GAINS, "step", params=ROTORS).saturated_steps < res.saturated_steps


def test_instant_ideal_rotors_match_ideal_actuators():
    """Rotors that never saturate, with instant motors, apply the controller's thrust and moments:
    the flight is ideal actuators' up to the rounding of mixing and allocation."""
    quad = QuadParams(rotors=RotorParams(thrust_to_weight=50.0, motor_time_constant=0.0))
    a = simulate(STABLE_GAINS, "step", params=quad)
    b = simulate(STABLE_GAINS, "step")
    assert a.saturated_steps == 0
    np.testing.assert_allclose(a.state, b.state, atol=1e-11)


def test_stability_linearises_the_chosen_model():
    """At hover the rigid body and eq. 1 agree to first order, so their linearisations do; lagged
    motors add four states, and a slow enough motor destabilises gains that fly ideal actuators —
    as the flight itself shows."""
    paper = stability(STABLE_GAINS)
    rigid = stability(STABLE_GAINS, params=RIGID)
    np.testing.assert_allclose(np.sort_complex(rigid.eigenvalues), np.sort_complex(paper.eigenvalues), atol=1e-8)
    lag = stability(STABLE_GAINS, params=ROTORS)
    assert len(lag.eigenvalues) == len(paper.eigenvalues) + 4
    assert "thrust_1" in lag.states and lag.stable
    slow = QuadParams(rotors=RotorParams(motor_time_constant=0.2))
    assert not stability(STABLE_GAINS, params=slow).stable  # measured: |z| = 1.003
    assert simulate(STABLE_GAINS, "step", params=slow).diverged
    assert not simulate(STABLE_GAINS, "step", params=ROTORS).diverged


# --- the choices where users make them ----------------------------------------------------------------


def test_cli_flies_the_chosen_vehicle(tmp_path, capsys):
    from quadtune.cli import main

    rotors = tmp_path / "rotors.json"
    rotors.write_text(json.dumps({"layout": "x", "motor_time_constant": 0.02}))
    out = tmp_path / "tuned.json"
    flags = ["--attitude-input", "torque", "--dynamics", "rigid-body", "--rotors", str(rotors)]
    assert main(["tune", "-a", "pso", "-n", "8", "-i", "2", "-q", "-o", str(out), *flags]) == 0
    doc = json.loads(out.read_text())
    vehicle = QuadParams(attitude_input="torque", dynamics="rigid-body",
                         rotors=RotorParams(layout="x", motor_time_constant=0.02))
    assert QuadParams.from_dict(doc["vehicle"]) == vehicle
    expected = tune("pso", "step", 8, 2, 0, params=vehicle)
    assert doc["cost"] == expected.cost and doc["gains"] == expected.gains.tolist()
    capsys.readouterr()
    assert main(["evaluate", str(out), "-s", "step", "--json", *flags]) == 0
    rows = json.loads(capsys.readouterr().out)
    direct = simulate(expected.gains, "step", params=vehicle)
    assert rows[0]["rmse"] == pytest.approx(float(np.sqrt(np.trapezoid(np.sum(direct.error ** 2, axis=1),
                                                                      direct.t) / direct.t[-1])), rel=1e-9)
    assert main(["analyze", str(out), "--samples", "0", "--json", *flags]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["vehicle"] == vehicle.to_dict() and "thrust_1" in doc["stability"]["states"]


def test_cli_refuses_a_vehicle_that_cannot_hover(tmp_path):
    from tests.test_cli import run

    rotors = tmp_path / "weak.json"
    rotors.write_text(json.dumps({"thrust_to_weight": 0.9}))
    gains = tmp_path / "gains.json"
    gains.write_text(json.dumps(STABLE_GAINS.tolist()))
    r = run("evaluate", str(gains), "--rotors", str(rotors))
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "cannot lift" in r.stderr and "weak.json" in r.stderr
    r = run("analyze", str(gains), "--attitude-input", "moment")
    assert r.returncode == 2 and "--attitude-input" in r.stderr
