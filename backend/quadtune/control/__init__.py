"""The cascaded PID controller (eq. 4–5), its 18-gain vector and Table 2's search box."""

from quadtune.control.pid import LOWER_BOUNDS, UPPER_BOUNDS, gains_from_any
from quadtune.names import AXES, GAIN_NAMES, N_GAINS, TERMS

__all__ = ["AXES", "GAIN_NAMES", "LOWER_BOUNDS", "N_GAINS", "TERMS", "UPPER_BOUNDS", "gains_from_any"]
