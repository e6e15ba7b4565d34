"""quadtune: tune a quadrotor's cascaded PID gains with metaheuristics and compare tuners honestly.

The public names below load on first use (PEP 562), so importing a light part — ``quadtune.store``,
``quadtune.errors``, ``quadtune.names`` — does not compile the numba kernel.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from quadtune.version import __version__, code_version

_LAZY = {
    "RobustnessResult": "quadtune.analysis", "StabilityResult": "quadtune.analysis",
    "robustness": "quadtune.analysis", "stability": "quadtune.analysis",
    "CrosscheckResult": "quadtune.external", "crosscheck": "quadtune.external",
    "control_effort": "quadtune.metrics", "step_metrics": "quadtune.metrics", "tracking_metrics": "quadtune.metrics",
    "QuadParams": "quadtune.model", "RotorParams": "quadtune.model", "WindConfig": "quadtune.model",
    "get_scenario": "quadtune.scenarios",
    "SimResult": "quadtune.sim", "simulate": "quadtune.sim",
    "Objective": "quadtune.tuning", "TuneResult": "quadtune.tuning", "tune": "quadtune.tuning",
}

__all__ = [
    "CrosscheckResult", "Objective", "QuadParams", "RobustnessResult", "RotorParams", "SimResult", "StabilityResult",
    "TuneResult", "WindConfig", "__version__", "code_version", "control_effort", "crosscheck", "get_scenario",
    "robustness", "simulate", "stability", "step_metrics", "tracking_metrics", "tune",
]

if TYPE_CHECKING:
    from quadtune.analysis import RobustnessResult, StabilityResult, robustness, stability
    from quadtune.external import CrosscheckResult, crosscheck
    from quadtune.metrics import control_effort, step_metrics, tracking_metrics
    from quadtune.model import QuadParams, RotorParams, WindConfig
    from quadtune.scenarios import get_scenario
    from quadtune.sim import SimResult, simulate
    from quadtune.tuning import Objective, TuneResult, tune


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'quadtune' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
