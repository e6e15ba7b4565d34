"""Synthetic wind (eq. 18–20): sinusoidal mean wind plus Ornstein–Uhlenbeck turbulence.

Wind forces depend only on time (eq. 20 uses wind speed, not airspeed), so a whole run's forces
are computed up front with numpy and handed to the kernel as an array.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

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
    a = np.exp(-dt / tau)
    eta = rng.standard_normal((n, 3))
    out = np.zeros((n, 3))
    gain = np.asarray(sigma) * np.sqrt(1.0 - a * a)
    for k in range(1, n):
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
