"""Synthetic wind (eq. 18–20): sinusoidal mean wind plus Ornstein–Uhlenbeck turbulence.

Wind forces depend only on time (eq. 20 uses wind speed, not airspeed), so a whole run's forces
are computed up front with numpy and handed to the kernel as an array.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np


@dataclass(frozen=True)
class WindConfig:
    """Parameters of eq. 18–20 with the paper's values (section 4.5)."""

    seed: int = 0
    sigma_x: float = 1.2  # OU standard deviation [m/s]
    sigma_y: float = 1.2
    sigma_z: float = 0.5
    tau: float = 4.0  # OU correlation time [s], common to the three axes
    rho: float = 1.225  # air density [kg/m^3]
    cd: float = 1.0  # drag coefficient
    area: float = 0.05  # frontal area [m^2]
    scale: float = 1.0  # multiplies the whole wind speed: 0 turns it off, 2 doubles it

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def coerce(cls, wind: None | int | dict | WindConfig) -> WindConfig | None:
        """None (no wind), a seed, a dict of fields, or a WindConfig."""
        if wind is None or isinstance(wind, WindConfig):
            return wind
        if isinstance(wind, bool):
            raise TypeError("wind must be None, a seed, a dict or a WindConfig, not a bool")
        if isinstance(wind, (int, np.integer)):
            return cls(seed=int(wind))
        if isinstance(wind, dict):
            return cls(**wind)
        raise TypeError(f"wind must be None, a seed, a dict or a WindConfig, not {type(wind).__name__}")


def mean_wind(t: np.ndarray) -> np.ndarray:
    """eq. 18's deterministic part (and the paper's text for z): (N, 3) wind speeds in m/s."""
    return np.stack(
        [
            1.0 + np.sin(0.7 * t) + 0.5 * np.sin(0.5 * t),
            1.0 + 1.2 * np.sin(0.7 * t + np.pi / 3.0),
            np.sin(0.7 * t),
        ],
        axis=1,
    )


def ou_turbulence(n: int, dt: float, sigma: np.ndarray, tau: float, rng: np.random.Generator) -> np.ndarray:
    """eq. 19, the exact OU update X_k = a X_{k-1} + sigma sqrt(1 - a^2) eta_k, a = exp(-dt/tau).

    Starts from X_0 = 0 (the paper gives no initial value); (n, 3)."""
    return ou_recurrence(rng.standard_normal((n, 3)), dt, sigma, tau)


def ou_recurrence(eta: np.ndarray, dt: float, sigma: np.ndarray, tau: float) -> np.ndarray:
    """eq. 19's update driven by the normal draws ``eta`` (n, ...) along the first axis; ``sigma``
    broadcasts against one step ``eta[k]`` (many winds at once: ``wind_forces_batch``, with the same
    operations per element as one wind)."""
    a = np.exp(-dt / tau)
    out = np.zeros(eta.shape)
    gain = np.asarray(sigma) * np.sqrt(1.0 - a * a)
    for k in range(1, eta.shape[0]):
        out[k] = a * out[k - 1] + gain * eta[k]
    return out


def drag_force(v: np.ndarray, rho: float, cd: float, area: float) -> np.ndarray:
    """eq. 20, signed: F = 1/2 rho C_d A V |V| so that the force points along the wind."""
    return 0.5 * rho * cd * area * v * np.abs(v)


def wind_speed(t: np.ndarray, config: WindConfig, dt: float) -> np.ndarray:
    """Total wind speed (N, 3) at the times ``t`` (eq. 18 + eq. 19), seeded by ``config.seed``."""
    rng = np.random.default_rng(config.seed)
    sigma = np.array([config.sigma_x, config.sigma_y, config.sigma_z])
    return config.scale * (mean_wind(t) + ou_turbulence(len(t), dt, sigma, config.tau, rng))


def wind_forces(t: np.ndarray, config: WindConfig | None, dt: float) -> np.ndarray:
    """Forces (N, 3) in N at the times ``t``; zeros without wind."""
    if config is None:
        return np.zeros((len(t), 3))
    return drag_force(wind_speed(t, config, dt), config.rho, config.cd, config.area)


def wind_forces_batch(t: np.ndarray, configs: list[WindConfig], dt: float) -> np.ndarray:
    """``wind_forces`` of many winds that differ only in their seed, (len(configs), N, 3), equal
    element for element to calling ``wind_forces`` on each (Monte Carlo studies)."""
    if not configs:
        return np.zeros((0, len(t), 3))
    first = configs[0]
    if any(replace(c, seed=first.seed) != first for c in configs):
        raise ValueError("wind_forces_batch: the winds may differ in their seed only")
    # Time-major (N, samples, 3) so that each step of the recurrence works on one contiguous block.
    eta = np.empty((len(t), len(configs), 3))
    for i, c in enumerate(configs):
        eta[:, i] = np.random.default_rng(c.seed).standard_normal((len(t), 3))
    sigma = np.array([first.sigma_x, first.sigma_y, first.sigma_z])
    ou = ou_recurrence(eta.reshape(len(t), 1, -1), dt, np.tile(sigma, len(configs)), first.tau)
    ou = np.ascontiguousarray(ou.reshape(len(t), len(configs), 3).transpose(1, 0, 2))
    speed = first.scale * (mean_wind(t) + ou)
    return drag_force(speed, first.rho, first.cd, first.area)
