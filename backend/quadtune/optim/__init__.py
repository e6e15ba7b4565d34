"""Population optimizers behind one small ask/tell protocol, and functional shortcuts."""

from __future__ import annotations

from quadtune.defaults import ITERATIONS, POPULATION, SEED
from quadtune.errors import ConfigError
from quadtune.optim.base import Optimizer, OptimizeResult, run_optimizer
from quadtune.optim.baselines import DifferentialEvolution, RandomSearch
from quadtune.optim.cmaes import CMAES
from quadtune.optim.fpa import FPA
from quadtune.optim.pso import PSO

OPTIMIZERS: dict[str, type[Optimizer]] = {c.name: c for c in (FPA, PSO, CMAES, DifferentialEvolution, RandomSearch)}


def get_optimizer(
    name: str, lower, upper, population: int = POPULATION, iterations: int = ITERATIONS,
    seed: int = SEED, **hyper
) -> Optimizer:
    """An optimizer by name: ``fpa``, ``pso``, ``cmaes``, ``de`` or ``random``."""
    try:
        cls = OPTIMIZERS[name]
    except KeyError:
        raise ConfigError(f"unknown algorithm {name!r}; known: {', '.join(OPTIMIZERS)}") from None
    return cls(lower, upper, population=population, iterations=iterations, seed=seed, **hyper)


def _functional(name: str):
    def run(
        objective, lower, upper, population: int = POPULATION, iterations: int = ITERATIONS,
        seed: int = SEED, callback=None, **hyper
    ) -> OptimizeResult:
        opt = get_optimizer(name, lower, upper, population, iterations, seed, **hyper)
        return run_optimizer(opt, objective, callback)

    run.__name__ = name
    run.__doc__ = f"Minimise a vectorised ``objective`` (n, d) → (n,) with {OPTIMIZERS[name].__name__}."
    return run


fpa = _functional("fpa")
pso = _functional("pso")
cmaes = _functional("cmaes")
de = _functional("de")
random_search = _functional("random")

__all__ = [
    "CMAES", "DifferentialEvolution", "FPA", "OPTIMIZERS", "OptimizeResult", "Optimizer", "PSO", "RandomSearch",
    "cmaes", "de", "fpa", "get_optimizer", "pso", "random_search", "run_optimizer",
]
