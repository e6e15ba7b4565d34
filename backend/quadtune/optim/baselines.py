"""Baselines a reviewer asks for, at the same evaluation budget: differential evolution and
uniform random search."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from quadtune.optim.base import Optimizer


class DifferentialEvolution(Optimizer):
    """DE/rand/1/bin (Storn & Price 1997): mutant x_r1 + F (x_r2 − x_r3), binomial crossover with
    rate CR and one forced dimension, greedy selection (≤)."""

    name = "de"
    defaults = {"F": 0.5, "CR": 0.9}
    hyper_ranges = {"F": (0.0, 2.0), "CR": (0.0, 1.0)}
    step_sizes = ("F",)
    state_arrays = ("x", "fx")

    def _propose(self):
        n, d = self.population, self.dim
        keys = self.rng.random((n, n))
        np.fill_diagonal(keys, 2.0)  # never pick oneself
        r = np.argsort(keys, axis=1)[:, :3]
        mutant = self.x[r[:, 0]] + self.params["F"] * (self.x[r[:, 1]] - self.x[r[:, 2]])
        cross = self.rng.random((n, d)) < self.params["CR"]
        cross[np.arange(n), self.rng.integers(0, d, size=n)] = True
        return np.where(cross, mutant, self.x)

    def reject_above(self):
        return self._greedy_reject_above()

    def _accept(self, x, f):
        return self._greedy_accept(x, f)


class RandomSearch(Optimizer):
    """Uniform samples in the bounds, population by population: the floor every tuner must beat.

    It keeps only the best sample, so its "population mean" (``mean_history``) is that best cost:
    the mean of the samples' costs would depend on trials it discards (and which exact pruning
    does not fly to the end)."""

    name = "random"
    defaults: ClassVar[dict[str, float]] = {}

    def _propose(self):
        return self._uniform(self.population)

    def reject_above(self):
        """Only a sample below the best so far changes anything (``tell`` takes f < best_f): a
        sample is discarded once its cost reaches best_f, i.e. is above the float just below it."""
        if self.iteration == 0:
            return None
        return np.full(self.population, np.nextafter(self.best_f, -np.inf))

    def _accept(self, x, f):
        return float(min(self.best_f, np.min(f)))
