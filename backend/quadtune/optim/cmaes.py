"""CMA-ES (Hansen's covariance matrix adaptation evolution strategy) through the ``cma`` package
(pycma, the reference implementation), behind the same ask/tell protocol as FPA and PSO.

Why these choices (docs/engine.md "CMA-ES"):

- **Normalised box.** pycma searches u ∈ [0, 1]^d with its own bound handling (``BoundTransform``,
  a smooth, deterministic map into the box); the optimizer hands out x = lb + u (ub − lb), so every
  candidate respects Table 2's bounds and one step size σ0 suits all 18 gains whatever their ranges.
  σ0 = 0.3 (of the box) by default; the initial mean is drawn uniformly in the box from the seed.
- **A private generator.** pycma samples through its ``randn`` option, whose default is numpy's
  global ``np.random.randn`` (and its ``seed`` option seeds that global state). Two runs in one
  process would then share one stream and a checkpoint could not capture it. Each run gets its own
  ``numpy.random.Generator`` (seeded like the other optimizers) wrapped as ``randn``.
- **Exact checkpoints.** The JSON state holds, besides the common fields, a base64 pickle of the
  whole pycma object — its mean, covariance, paths, step size, archive of sent solutions and the
  private generator — so a resumed run continues bit for bit. Pickles run code when loaded: a state
  is only ever loaded from this process's own checkpoints (the job store), never from user input.
- **A fixed budget.** Like the others it runs ``population × iterations`` evaluations with
  ``popsize = population``. pycma's own termination criteria are not used to end the run early;
  when they fire (``es.stop()``), the remaining generations keep sampling around the converged mean.
"""

from __future__ import annotations

import base64
import pickle
import warnings
from typing import Any

import numpy as np

from quadtune.defaults import ITERATIONS, POPULATION, SEED
from quadtune.errors import ConfigError
from quadtune.optim.base import Optimizer


def _cma():
    """The ``cma`` module, imported on first use: it pulls in scipy.stats (~2 s of CPU under load),
    which every process that imports ``quadtune.optim`` would pay for otherwise — each worker of a
    paper protocol that runs FPA and PSO only, for one."""
    with warnings.catch_warnings():  # pycma warns once that matplotlib (its plotting) is absent
        warnings.simplefilter("ignore")
        import cma
    return cma


class PrivateRandn:
    """pycma's ``randn(*shape)`` drawn from one run's own generator instead of numpy's global state."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng

    def __call__(self, *shape: int) -> np.ndarray:
        return self.rng.standard_normal(shape)


def finite_for_cma(f: np.ndarray) -> np.ndarray:
    """pycma ranks costs but also reads their spread: +inf (a non-finite cost, see ``Optimizer.tell``)
    becomes one more than the worst finite cost, so such candidates rank last without inf arithmetic."""
    finite = np.isfinite(f)
    worst = float(np.max(f[finite])) if finite.any() else 0.0
    return np.where(finite, f, worst + 1.0 + abs(worst))


class CMAES(Optimizer):
    """CMA-ES via pycma in the normalised box [0, 1]^d; ``sigma0`` is the initial step size in
    units of each gain's range.

    No exact-pruning threshold (``reject_above`` stays the base class's None, i.e. +inf): CMA-ES
    ranks and weights every candidate of a generation, so each needs its exact cost."""

    name = "cmaes"
    defaults = {"sigma0": 0.3}

    def __init__(self, lower, upper, population: int = POPULATION, iterations: int = ITERATIONS,
                 seed: int = SEED, **hyper: float):
        super().__init__(lower, upper, population=population, iterations=iterations, seed=seed, **hyper)
        x0 = self.rng.random(self.dim)
        opts = {
            "popsize": self.population,
            "bounds": [0.0, 1.0],
            "randn": PrivateRandn(self.rng),
            "seed": float("nan"),  # never touch numpy's global state
            "maxiter": np.inf,
            "maxfevals": np.inf,
            "verbose": -9,
            "verb_disp": 0,
            "verb_log": 0,
        }
        self.es = _cma().CMAEvolutionStrategy(x0, self.params["sigma0"], opts)
        self._asked: list[np.ndarray] = []

    @classmethod
    def check_hyper(cls, params: dict[str, float]) -> None:
        if not 0.0 < params.get("sigma0", cls.defaults["sigma0"]) <= 1.0:
            raise ConfigError("cmaes sigma0 must be in (0, 1] (a fraction of each gain's range)", field="sigma0")

    def _scale(self, u: np.ndarray) -> np.ndarray:
        return self.lower + u * (self.upper - self.lower)

    def _propose(self) -> np.ndarray:
        self._asked = self.es.ask()
        return self._scale(np.asarray(self._asked, dtype=float))

    def _initial(self) -> np.ndarray:
        return self._propose()

    def _accept(self, x: np.ndarray, f: np.ndarray) -> float:
        # pycma recognises its own (normalised, pre-scaling) solutions: tell it those, not x.
        self.es.tell(self._asked, finite_for_cma(f).tolist())
        self._asked = []  # told: no longer part of the state
        return float(np.mean(f))

    def stopped_by(self) -> dict[str, Any]:
        """pycma's own termination criteria that have fired (empty while it is still adapting)."""
        return dict(self.es.stop())

    def state_dict(self) -> dict[str, Any]:
        state = super().state_dict()
        state["cma"] = base64.b64encode(pickle.dumps((self.es, self._asked))).decode("ascii")
        return state

    def load_state_dict(self, state: dict[str, Any]) -> None:
        super().load_state_dict(state)
        _cma()  # unpickling imports it: under the warnings filter
        self.es, self._asked = pickle.loads(base64.b64decode(state["cma"]))
        # one generator for the run: the restored pycma object's, whose state equals state["rng"]
        self.rng = self.es.opts["randn"].rng
