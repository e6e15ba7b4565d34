"""Flower pollination algorithm, canonical (Yang 2012), vectorised over the population."""

from __future__ import annotations

import math

import numpy as np

from quadtune.optim.base import Optimizer


def mantegna_sigma(lam: float) -> float:
    """Standard deviation of u in Mantegna's algorithm for a Lévy-stable step of exponent λ."""
    num = math.gamma(1.0 + lam) * math.sin(math.pi * lam / 2.0)
    den = math.gamma((1.0 + lam) / 2.0) * lam * 2.0 ** ((lam - 1.0) / 2.0)
    return (num / den) ** (1.0 / lam)


def levy_steps(rng: np.random.Generator, shape: tuple[int, ...], lam: float) -> np.ndarray:
    """Mantegna's algorithm: L = u / |v|^(1/λ), u ~ N(0, σ²), v ~ N(0, 1) (Table 2's "L = 1.5" is λ)."""
    u = rng.standard_normal(shape) * mantegna_sigma(lam)
    v = rng.standard_normal(shape)
    return u / np.abs(v) ** (1.0 / lam)


def global_pollination(x: np.ndarray, best: np.ndarray, steps: np.ndarray, gamma: float) -> np.ndarray:
    """eq. 8 in Yang's canonical form: x + γ L ⊙ (g* − x). The paper prints L(x − g*), which moves
    away from the best; quadtune follows Yang (docs/engine.md, "Where quadtune differs")."""
    return x + gamma * steps * (best - x)


def local_pollination(x: np.ndarray, xj: np.ndarray, xk: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """Local (self-)pollination: x_i + ε (x_j − x_k), ε ~ U(0, 1)."""
    return x + eps * (xj - xk)


class FPA(Optimizer):
    """Global pollination with probability ``p``, local otherwise; greedy acceptance (≤).

    ``gamma`` scales the Lévy step. Yang's reference code uses 0.01, far too small at this budget;
    the default 1.0 comes from ``experiments/gamma_sweep.py`` (see README)."""

    name = "fpa"
    defaults = {"p": 0.8, "lam": 1.5, "gamma": 1.0}
    hyper_ranges = {"p": (0.0, 1.0), "lam": (0.1, 2.0), "gamma": (0.0, 100.0)}  # Mantegna needs 0 < λ ≤ 2
    step_sizes = ("gamma",)
    state_arrays = ("x", "fx")

    def _propose(self) -> np.ndarray:
        n, d = self.population, self.dim
        rng = self.rng
        best = self.best_x
        steps = levy_steps(rng, (n, d), self.params["lam"])
        is_global = rng.random(n) < self.params["p"]
        j = rng.integers(0, n, size=n)
        k = (j + rng.integers(1, n, size=n)) % n  # distinct from j
        eps = rng.random((n, 1))
        glob = global_pollination(self.x, best, steps, self.params["gamma"])
        loc = local_pollination(self.x, self.x[j], self.x[k], eps)
        return np.where(is_global[:, None], glob, loc)

    def reject_above(self):
        return self._greedy_reject_above()

    def _accept(self, x, f):
        return self._greedy_accept(x, f)
