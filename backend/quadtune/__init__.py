"""quadtune: tune a quadrotor's cascaded PID gains with metaheuristics and compare tuners honestly."""

from quadtune.analysis import RobustnessResult, StabilityResult, robustness, stability
from quadtune.metrics import control_effort, step_metrics, tracking_metrics
from quadtune.model import QuadParams, WindConfig
from quadtune.scenarios import get_scenario
from quadtune.sim import SimResult, simulate
from quadtune.tuning import Objective, TuneResult, tune
from quadtune.version import __version__, code_version

__all__ = [
    "Objective", "QuadParams", "RobustnessResult", "SimResult", "StabilityResult", "TuneResult", "WindConfig",
    "__version__", "code_version", "control_effort", "get_scenario", "robustness", "simulate", "stability",
    "step_metrics", "tracking_metrics", "tune",
]
