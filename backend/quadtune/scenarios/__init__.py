"""Reference scenarios: the paper's step, circle and lemniscate, and user-defined ones."""

from quadtune.scenarios.base import (
    PAPER_SCENARIOS,
    SCENARIOS,
    Circle,
    Helix,
    Lemniscate,
    Lissajous,
    Scenario,
    Step,
    Waypoints,
    get_scenario,
)

__all__ = [
    "PAPER_SCENARIOS", "SCENARIOS", "Circle", "Helix", "Lemniscate", "Lissajous", "Scenario", "Step",
    "Waypoints", "get_scenario",
]
