"""Analysis of tuned gains beyond the paper: stability at hover and Monte Carlo robustness."""

from quadtune.analysis.robustness import RobustnessResult, robustness
from quadtune.analysis.stability import StabilityResult, stability

__all__ = ["RobustnessResult", "StabilityResult", "robustness", "stability"]
