"""References of eq. 10–12 and the user-defined scenarios: values and analytic rates."""

from __future__ import annotations

import numpy as np
import pytest

from quadtune.scenarios import SCENARIOS, Helix, Lemniscate, Lissajous, Waypoints, get_scenario


def test_paper_references_at_known_times():
    t = np.array([0.0, np.pi])  # circle: w t = 0 and pi/2
    pos, _ = get_scenario("circle").reference(t)
    np.testing.assert_allclose(pos, [[1, 0, 1], [0, 1, 1]], atol=1e-15)
    pos, _ = get_scenario("lemniscate").reference(np.array([0.0, 2 * np.pi]))  # 0.25 t = 0, pi/2
    np.testing.assert_allclose(pos, [[1, 0, 1], [0, 0, 1]], atol=1e-15)
    pos, vel = get_scenario("step").reference(np.array([0.0, 5.0]))
    np.testing.assert_array_equal(pos, [[1, 0.5, 1], [1, 0.5, 1]])
    assert np.all(vel == 0)
    assert get_scenario("step").default_duration == 10 and get_scenario("circle").default_duration == 30


@pytest.mark.parametrize(
    "scenario",
    ["circle", "lemniscate", Helix(), Lissajous(), Waypoints(), {"type": "lemniscate", "radius": 2.0, "omega": 0.4}],
    ids=str,
)
def test_rates_match_finite_differences(scenario):
    scen = get_scenario(scenario)
    t = np.linspace(0.5, 19.5, 3801)
    h = 1e-5
    pos_p, _ = scen.reference(t + h)
    pos_m, _ = scen.reference(t - h)
    _, vel = scen.reference(t)
    np.testing.assert_allclose(vel, (pos_p - pos_m) / (2 * h), atol=1e-6)


def test_waypoints_pass_through_points_with_continuous_rate():
    wp = Waypoints(times=(0, 4, 8), points=((0, 0, 1), (1, 2, 1), (2, 0, 1.5)))
    pos, vel = wp.reference(np.array([0.0, 4.0, 8.0, 9.0]))
    np.testing.assert_allclose(pos[:3], wp.points, atol=1e-12)
    np.testing.assert_allclose(vel[[0, 2, 3]], 0.0, atol=1e-12)  # clamped ends, held after
    t = np.linspace(3.999, 4.001, 3)
    _, v = wp.reference(t)
    assert np.max(np.abs(v[0] - v[2])) < 1e-2  # no jump in the rate at a waypoint
    assert wp.default_duration == 8.0
    with pytest.raises(ValueError, match="increase"):
        Waypoints(times=(0, 0), points=((0, 0, 0), (1, 1, 1)))


def test_specs_round_trip_and_errors():
    for cls in SCENARIOS.values():
        s = cls()
        assert get_scenario(s.to_dict()) == s
    with pytest.raises(ValueError, match="unknown scenario"):
        get_scenario("square")
    with pytest.raises(ValueError, match="no parameter"):
        get_scenario({"type": "circle", "radius": 1, "colour": "red"})


def test_lemniscate_is_eq12():
    t = np.linspace(0, 30, 301)
    pos, _ = Lemniscate().reference(t)
    s, c = np.sin(0.25 * t), np.cos(0.25 * t)
    np.testing.assert_allclose(pos[:, 0], c / (1 + s**2))
    np.testing.assert_allclose(pos[:, 1], c * s / (1 + s**2))
