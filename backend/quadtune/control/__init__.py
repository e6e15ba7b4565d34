"""The cascaded PID controller (eq. 4–5, ``quadtune.control.pid``), its 18-gain vector and Table 2's
search box (``quadtune.control.gains``). Importing the package loads only the latter: no numba."""

from quadtune.control.gains import LOWER_BOUNDS, UPPER_BOUNDS, gains_from_any
from quadtune.names import AXES, GAIN_NAMES, N_GAINS, TERMS

__all__ = ["AXES", "GAIN_NAMES", "LOWER_BOUNDS", "N_GAINS", "TERMS", "UPPER_BOUNDS", "gains_from_any"]
