"""The 18-gain vector and Table 2's search box, numba-free: the service, the store and the CLI read
them without loading the kernel (``quadtune.control.pid`` holds the jitted controller).

Gain vector order (everywhere): ``[kp, ki, kd]`` for x, y, z, phi, theta, psi — 18 values.
"""

from __future__ import annotations

import numpy as np

from quadtune.errors import ConfigError
from quadtune.names import AXES, N_GAINS, TERMS

# Table 2 search space: lower bound 0, upper bounds [kp, ki, kd] per axis.
UPPER_BOUNDS = np.array(
    [8, 4, 3, 8, 4, 3, 12, 4, 5, 3, 2, 3, 3, 2, 3, 4, 2, 2], dtype=np.float64
)
LOWER_BOUNDS = np.zeros(N_GAINS)


def gains_from_any(value) -> np.ndarray:
    """Accept a flat list of 18, a {axis: {kp, ki, kd}} dict or a {"gains": ...} wrapper."""
    if isinstance(value, dict):
        if "gains" in value:
            if value["gains"] is None:  # a job object saved from the API before the job succeeded
                raise ConfigError("its gains are null: a job has gains only once it has succeeded")
            return gains_from_any(value["gains"])
        try:
            return np.array([float(value[a][t]) for a in AXES for t in TERMS])
        except KeyError as exc:
            raise ConfigError(f"gains dict lacks {exc}") from None
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (ValueError, TypeError) as exc:
        raise ConfigError(f"gains must be numbers: {exc}") from None
    if arr.shape != (N_GAINS,):
        raise ConfigError(f"expected {N_GAINS} gains, got {arr.size}")
    return arr
