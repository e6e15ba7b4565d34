"""Physics of eq. 1 and its RK4 integration; the wind model of eq. 18–20."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from quadtune import simulate
from quadtune.model import QuadParams, WindConfig, wind_forces
from quadtune.model.dynamics import derivative
from quadtune.model.params import DZ, Z
from quadtune.model.wind import drag_force, mean_wind, ou_turbulence
from quadtune.scenarios import Circle, Step

from .support.reference import integrate_constant

P = QuadParams()


def test_table1_parameters():
    assert dataclasses.astuple(P)[:9] == (1.0, 0.25, 9.81, 0.02, 0.02, 0.04, 0.1, 0.1, 0.2)


def test_hover_is_an_equilibrium(stable_gains):
    """Started on a constant reference with zero error, the vehicle stays exactly there."""
    res = simulate(stable_gains, Step(target=(0.0, 0.0, 0.0)), duration=5.0)
    assert not res.diverged
    assert np.max(np.abs(res.state)) < 1e-12
    np.testing.assert_allclose(res.control[:, 0], P.m * P.g)


def test_free_fall_at_g():
    """Zero thrust: z̈ = −g (no drag at rest), and RK4 reproduces the drag-damped fall exactly."""
    d = derivative(np.zeros(12), np.zeros(4), np.zeros(3), P.to_array())
    assert d[DZ] == pytest.approx(-P.g)
    assert np.all(d[:DZ] == 0)
    T = 2.0
    s = integrate_constant(np.zeros(12), np.zeros(4), np.zeros(3), P.to_array(), 0.01, 200)
    k = P.Kz / P.m
    v = -P.g / k * (1 - math.exp(-k * T))
    z = -P.g / k * (T - (1 - math.exp(-k * T)) / k)
    assert s[DZ] == pytest.approx(v, abs=1e-9)
    assert s[Z] == pytest.approx(z, abs=1e-9)
    no_drag = dataclasses.replace(P, Kz=0.0).to_array()
    s = integrate_constant(np.zeros(12), np.zeros(4), np.zeros(3), no_drag, 0.01, 200)
    assert s[Z] == pytest.approx(-0.5 * P.g * T * T, abs=1e-12)


def test_rk4_is_fourth_order():
    """Halving dt divides the global error by about 2^4 = 16."""
    s0 = np.array([0.1, 0.5, -0.2, -0.3, 0.3, 0.8, 0, 0.5, 0, -0.2, 1, 0.1])
    u = np.array([11.0, 0.02, -0.03, 0.01])
    f = np.array([0.1, -0.2, 0.05])
    p = P.to_array()
    T = 2.0
    ref = integrate_constant(s0, u, f, p, T / 3200, 3200)
    errs = [np.max(np.abs(integrate_constant(s0, u, f, p, T / n, n) - ref)) for n in (25, 50, 100)]
    ratios = [errs[0] / errs[1], errs[1] / errs[2]]
    assert all(13 < r < 19 for r in ratios), ratios


def test_circle_mirror_symmetry(stable_gains):
    """eq. 1 and the controller are symmetric under y → −y (phi, psi → −phi, −psi): the circle flown
    clockwise is the mirror image of the one flown counter-clockwise."""
    a = simulate(stable_gains, Circle(omega=0.5))
    b = simulate(stable_gains, Circle(omega=-0.5))
    np.testing.assert_allclose(b.position[:, 0], a.position[:, 0], atol=1e-9)
    np.testing.assert_allclose(b.position[:, 1], -a.position[:, 1], atol=1e-9)
    np.testing.assert_allclose(b.position[:, 2], a.position[:, 2], atol=1e-9)
    np.testing.assert_allclose(b.attitude[:, 0], -a.attitude[:, 0], atol=1e-9)


@pytest.mark.parametrize("target", [(0.0, 1.0, 0.0), (0.0, -1.0, 0.5), (1.0, 0.0, 0.0)])
def test_lateral_steps_are_tracked(stable_gains, target):
    """The roll sign of eq. 4 as docs/engine.md reads it: a y step (either way) is tracked, not run away from."""
    res = simulate(stable_gains, Step(target=target), duration=15.0)
    assert not res.diverged
    np.testing.assert_allclose(res.position[-1], target, atol=0.02)


def test_paper_roll_sign_would_diverge(stable_gains):
    """The sign printed in the paper's eq. 4 (phi_d = (Uy cos psi − Ux sin psi)/g) makes y unstable:
    flipping roll's sign is the same as flipping the y loop's gain sign, which runs away."""
    g = stable_gains.copy()
    g[3:6] *= -1  # −Kp_y: exactly what the paper's sign does at psi = 0
    res = simulate(g, Step(target=(0.0, 0.5, 0.0)), duration=10.0)
    assert res.diverged or abs(res.position[-1, 1]) > 5


def test_wind_eq18_20():
    cfg = WindConfig(seed=3)
    t = np.arange(2001) * 0.01
    f1, f2 = wind_forces(t, cfg, 0.01), wind_forces(t, cfg, 0.01)
    np.testing.assert_array_equal(f1, f2)
    assert not np.array_equal(f1, wind_forces(t, WindConfig(seed=4), 0.01))
    # at t = 0 the turbulence is zero: the force is the mean wind's
    v0 = np.array([1.0, 1.0 + 1.2 * math.sin(math.pi / 3), 0.0])
    np.testing.assert_allclose(f1[0], 0.5 * 1.225 * 1.0 * 0.05 * v0 * np.abs(v0))
    np.testing.assert_allclose(mean_wind(np.array([0.0]))[0], v0)
    # signed drag: points along the wind
    assert drag_force(np.array([-2.0]), 1.225, 1.0, 0.05)[0] == pytest.approx(-0.5 * 1.225 * 0.05 * 4)
    assert np.all(wind_forces(t, None, 0.01) == 0)


def test_ou_turbulence_statistics():
    """Exact OU update: stationary standard deviation sigma and correlation exp(−lag/tau)."""
    rng = np.random.default_rng(0)
    x = ou_turbulence(400_000, 0.01, np.array([1.2, 1.2, 0.5]), 4.0, rng)[20_000:]
    np.testing.assert_allclose(x.std(axis=0), [1.2, 1.2, 0.5], rtol=0.1)
    lag = 400  # 4 s = tau
    c = np.corrcoef(x[:-lag, 0], x[lag:, 0])[0, 1]
    assert c == pytest.approx(math.exp(-1), abs=0.1)


def test_wind_pushes_the_vehicle(stable_gains):
    calm = simulate(stable_gains, "circle")
    windy = simulate(stable_gains, "circle", wind=0)
    assert windy.wind_force.shape == (3000, 3)
    assert np.max(np.abs(windy.position - calm.position)) > 1e-3
