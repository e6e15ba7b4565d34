"""The cascaded PID controller (eq. 4–5) and the gain vector's conventions."""

from quadtune.control.pid import (
    AXES,
    GAIN_NAMES,
    LOWER_BOUNDS,
    N_GAINS,
    TERMS,
    UPPER_BOUNDS,
    gains_from_any,
    gains_to_dict,
)

__all__ = ["AXES", "GAIN_NAMES", "LOWER_BOUNDS", "N_GAINS", "TERMS", "UPPER_BOUNDS", "gains_from_any", "gains_to_dict"]
