"""The plant: parameters (Table 1), dynamics (eq. 1) and wind (eq. 18–20)."""

from quadtune.model.params import STATE_NAMES, QuadParams
from quadtune.model.wind import WindConfig, wind_forces

__all__ = ["QuadParams", "STATE_NAMES", "WindConfig", "wind_forces"]
