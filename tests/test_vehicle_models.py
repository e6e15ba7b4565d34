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
from quadtune.model.params import N_PARAMS, P_ALLOC, P_MIX, mixing_matrix

from .conftest import STABLE_GAINS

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
    t = tune("fpa", "step", population=8, iterations=3, seed=0)
    assert [float(t.cost).hex()] + _hex(t.gains) == GOLDEN["tune_fpa"]
    t = tune("pso", "circle", population=8, iterations=2, seed=1, duration=5.0)
    assert [float(t.cost).hex()] + _hex(t.gains) == GOLDEN["tune_pso"]
    rb = robustness(STABLE_GAINS, samples=4, seed=0, duration=4.0)
    assert {k: _hex(v) for k, v in rb.metrics.items()} == GOLDEN["robust"]
    assert float(stability(STABLE_GAINS).spectral_radius).hex() == GOLDEN["stab"]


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
