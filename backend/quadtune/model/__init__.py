"""The plant: parameters (Table 1) and the vehicle model's choices, dynamics (eq. 1 or the rigid
body, rotors and motors) and wind (eq. 18–20).

The wind module compiles a numba loop, so it loads on first use: the service's process reads
``QuadParams`` (job configs, set-ups) and must not import the JIT (tests/test_imports.py)."""

from typing import Any

from quadtune.model.params import STATE_NAMES, AttitudeInput, Dynamics, QuadParams, RotorLayout, RotorParams

__all__ = ["AttitudeInput", "Dynamics", "QuadParams", "RotorLayout", "RotorParams", "STATE_NAMES", "WindConfig",
           "wind_forces"]


def __getattr__(name: str) -> Any:
    if name in ("WindConfig", "wind_forces"):
        from quadtune.model import wind

        return getattr(wind, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
