"""The plant: parameters (Table 1) and the vehicle model's choices, dynamics (eq. 1 or the rigid
body, rotors and motors) and wind (eq. 18–20)."""

from quadtune.model.params import STATE_NAMES, AttitudeInput, Dynamics, QuadParams, RotorLayout, RotorParams
from quadtune.model.wind import WindConfig, wind_forces

__all__ = ["AttitudeInput", "Dynamics", "QuadParams", "RotorLayout", "RotorParams", "STATE_NAMES", "WindConfig",
           "wind_forces"]
