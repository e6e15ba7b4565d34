"""Synthetic wind (eq. 18–20): sinusoidal mean wind plus Ornstein–Uhlenbeck turbulence.

Wind forces depend only on time (eq. 20 uses wind speed, not airspeed), so a whole run's forces
are computed up front and handed to the kernel as an array: numpy for the elementwise parts, one
small compiled loop for eq. 19's recurrence (sequential in time, so numpy would need a Python loop
over the steps).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, replace

import numpy as np

from quadtune.defaults import WIND_SEED
from quadtune.errors import ConfigError
from quadtune.jit import jit
from quadtune.rules import seed_errors


@dataclass(frozen=True)
class WindConfig:
    """Parameters of eq. 18–20 with the paper's values (section 4.5)."""

    seed: int = WIND_SEED
    sigma_x: float = 1.2  # OU standard deviation [m/s]
    sigma_y: float = 1.2
    sigma_z: float = 0.5
    tau: float = 4.0  # OU correlation time [s], common to the three axes
    rho: float = 1.225  # air density [kg/m^3]
    cd: float = 1.0  # drag coefficient
    area: float = 0.05  # frontal area [m^2]
    scale: float = 1.0  # multiplies the whole wind speed: 0 turns it off, 2 doubles it

    def __post_init__(self) -> None:
        problems = seed_errors(self.seed, "wind seed")
        if problems:
            raise ConfigError(problems[0])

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
    """eq. 19's update driven by the normal draws ``eta`` (n, m) along the first axis; ``sigma``
    broadcasts against one step ``eta[k]`` (m,)."""
    out = np.array(eta, dtype=np.float64)  # a copy: the recurrence runs in place
    a, gain = ou_coefficients(dt, sigma, tau, out.shape[1])
    ou_in_place(out[None], a, gain)
    return out


def ou_coefficients(dt: float, sigma: np.ndarray, tau: float, m: int) -> tuple[float, np.ndarray]:
    """eq. 19's a = exp(−dt/tau) and the per-component gain sigma·sqrt(1 − a²), (m,)."""
    a = np.exp(-dt / tau)
    gain = np.broadcast_to(np.asarray(sigma, dtype=np.float64) * np.sqrt(1.0 - a * a), (m,))
    return float(a), np.ascontiguousarray(gain)


@jit(fastmath=False)
def ou_in_place(x, a, gain):  # pragma: no cover - jitted
    """Overwrite the normal draws ``x`` (S, n, m) with S OU sequences along axis 1: X_0 = 0,
    X_k = a·X_{k−1} + gain·eta_k, each operation the IEEE one numpy would do (no fast-math)."""
    for i in range(x.shape[0]):
        for j in range(x.shape[2]):
            x[i, 0, j] = 0.0
        for k in range(1, x.shape[1]):
            for j in range(x.shape[2]):
                x[i, k, j] = a * x[i, k - 1, j] + gain[j] * x[i, k, j]


def drag_force(v: np.ndarray, rho: float, cd: float, area: float, out: np.ndarray | None = None) -> np.ndarray:
    """eq. 20, signed: F = 1/2 rho C_d A V |V| so that the force points along the wind. ``out=v``
    computes it in place (the same operations: (c·V)·|V| with c = 1/2 rho C_d A)."""
    c = 0.5 * rho * cd * area
    if out is None:
        return c * v * np.abs(v)
    magnitude = np.abs(v)
    np.multiply(v, c, out=out)
    out *= magnitude
    return out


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


def wind_forces_batch(t: np.ndarray, configs: list[WindConfig], dt: float, threads: int = 1) -> np.ndarray:
    """``wind_forces`` of many winds that differ only in their seed, (len(configs), N, 3), equal
    element for element to calling ``wind_forces`` on each (Monte Carlo studies). ``threads`` > 1
    draws the normals on that many threads (numpy releases the GIL while it fills an ``out=``
    array: its documented "Multithreaded generation" pattern); each wind has its own generator
    and block, so the numbers do not depend on it."""
    if not configs:
        return np.zeros((0, len(t), 3))
    first = configs[0]
    if any(replace(c, seed=first.seed) != first for c in configs):
        raise ValueError("wind_forces_batch: the winds may differ in their seed only")
    # Sample-major (samples, N, 3), the kernel's layout: each wind's draws fill its own contiguous
    # block (the same numbers as drawing (N, 3) at once), the recurrence and eq. 18/20 run in place.
    out = np.empty((len(configs), len(t), 3))

    def draw(i: int) -> None:
        np.random.default_rng(configs[i].seed).standard_normal(out=out[i])

    if threads > 1 and len(configs) > 1:
        with ThreadPoolExecutor(min(threads, len(configs))) as pool:
            list(pool.map(draw, range(len(configs))))
    else:
        for i in range(len(configs)):
            draw(i)
    sigma = np.array([first.sigma_x, first.sigma_y, first.sigma_z])
    a, gain = ou_coefficients(dt, sigma, first.tau, 3)
    ou_in_place(out, a, gain)
    out += mean_wind(t)  # mean + OU, per element (as wind_speed)
    out *= first.scale
    return drag_force(out, first.rho, first.cd, first.area, out=out)


def deterministic_harmonic(omega: float, config: WindConfig | None = None) -> np.ndarray:
    """Amplitude [N] per axis of the ``omega`` rad/s component of the drag (eq. 20) of eq. 18's
    deterministic wind (no turbulence): the part of the wind force that repeats in every
    realisation. Eq. 18's frequencies (0.5 and 0.7 rad/s) are multiples of 0.1 rad/s, so one
    62.8-s period gives its Fourier coefficient exactly (up to the grid)."""
    c = config or WindConfig()
    period = 2.0 * np.pi / 0.1
    t = np.linspace(0.0, period, 62_832, endpoint=False)
    force = drag_force(c.scale * mean_wind(t), c.rho, c.cd, c.area)
    return np.abs(2.0 * np.mean(force * np.exp(-1j * omega * t)[:, None], axis=0))
