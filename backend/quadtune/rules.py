"""The validity rules of a tuning set-up, written once and called by each front door: the optimizers
(``Optimizer.__init__``, for Python callers), the API's schemas and the paper protocol's config.

Each function returns one-line messages (empty when all is well), so a caller can raise the first
(``ConfigError``), collect them all (the protocol file), or attach them to a field (the API).
Hyper-parameters have their own single rule, ``quadtune.optim.base.validate_hyper``.
"""

from __future__ import annotations

from collections.abc import Sequence

POPULATION_MIN = 4  # the smallest population every optimizer here accepts
ITERATIONS_MIN = 1


def budget_errors(population: int, iterations: int) -> list[str]:
    out = []
    if int(population) < POPULATION_MIN:
        out.append(f"population must be at least {POPULATION_MIN}")
    if int(iterations) < ITERATIONS_MIN:
        out.append(f"iterations must be at least {ITERATIONS_MIN}")
    return out


def bounds_errors(lower: Sequence[float], upper: Sequence[float], names: Sequence[str] | None = None) -> list[str]:
    """lower < upper for every gain; ``names`` name the offending ones (default: their indices)."""
    if len(lower) != len(upper):
        return ["lower and upper bounds must have the same length"]
    bad = [(names[i] if names is not None and i < len(names) else str(i))
           for i in range(len(lower)) if not float(lower[i]) < float(upper[i])]
    if not bad:
        return []
    return [f"every lower bound must be below its upper bound (not so for {', '.join(bad)})"]
