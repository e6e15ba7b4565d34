"""Flying tuned gains in an independent simulator (RotorPy): ``quadtune.crosscheck`` lives here.

``crosscheck(...)`` (also ``quadtune.crosscheck``) and its result types live in
``quadtune.external.flight`` (which loads the kernel, and rotorpy on first flight); the modes, the
pinned RotorPy version and the availability check in ``quadtune.external.modes`` (plain Python, for
the store, the API and the CLI's parser).
The public names load on first use (PEP 562).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from quadtune.external.modes import ROTORPY_VERSION, CrosscheckMode, Simulator, rotorpy_available

_LAZY = {name: "quadtune.external.flight" for name in (
    "CrosscheckResult", "FlightSummary", "crosscheck", "fly_rotorpy", "hover_rotor_drag", "rotor_constants")}

__all__ = ["ROTORPY_VERSION", "CrosscheckMode", "CrosscheckResult", "FlightSummary", "Simulator", "crosscheck",
           "fly_rotorpy", "hover_rotor_drag", "rotor_constants", "rotorpy_available"]

if TYPE_CHECKING:
    from quadtune.external.flight import (
        CrosscheckResult,
        FlightSummary,
        crosscheck,
        fly_rotorpy,
        hover_rotor_drag,
        rotor_constants,
    )


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'quadtune.external' has no attribute {name!r}")
