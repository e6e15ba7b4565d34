"""Inertia-weight particle swarm optimisation (eq. 9), synchronous and vectorised."""

from __future__ import annotations

import numpy as np

from quadtune.optim.base import Optimizer


def pso_velocity(v, x, pbest, gbest, w, c1, c2, r1, r2):
    """eq. 9: v ← w v + c1 r1 (p_i − x) + c2 r2 (g − x)."""
    return w * v + c1 * r1 * (pbest - x) + c2 * r2 * (gbest - x)


class PSO(Optimizer):
    """Table 2: w = 0.7, c1 = 1.7, c2 = 1.5. Velocities are clamped per dimension to
    ``vmax`` × (ub − lb); positions are clipped to the bounds and the clipped velocity component is
    zeroed (docs/engine.md; not PySwarms' periodic wrap).

    ``mean_history`` is the mean of the personal-best costs (what the swarm remembers), not of the
    current positions' costs: a position that does not improve its particle's memory is discarded,
    and exact pruning does not fly it to the end."""

    name = "pso"
    defaults = {"w": 0.7, "c1": 1.7, "c2": 1.5, "vmax": 0.2}
    hyper_ranges = {"w": (0.0, 2.0), "c1": (0.0, 10.0), "c2": (0.0, 10.0), "vmax": (0.0, 1.0)}
    step_sizes = ("vmax",)
    state_arrays = ("x", "v", "pbest", "pbest_f")

    def _vlimit(self):
        return self.params["vmax"] * (self.upper - self.lower)

    def _initial(self):
        x = self._uniform(self.population)
        vl = self._vlimit()
        self.v = (2.0 * self.rng.random(x.shape) - 1.0) * vl
        self.x = x
        return x.copy()

    def _propose(self):
        n, d = self.population, self.dim
        r1 = self.rng.random((n, d))
        r2 = self.rng.random((n, d))
        p = self.params
        vl = self._vlimit()
        v = np.clip(pso_velocity(self.v, self.x, self.pbest, self.best_x, p["w"], p["c1"], p["c2"], r1, r2), -vl, vl)
        x = self.x + v
        clipped = (x < self.lower) | (x > self.upper)
        v[clipped] = 0.0
        self.x = np.clip(x, self.lower, self.upper)
        self.v = v
        return self.x.copy()

    def reject_above(self):
        """A particle's memory changes only when f < pbest_f, and the global best is never above
        pbest_f, so a position is discarded once its cost reaches pbest_f — above the float just
        below it."""
        if self.iteration == 0:
            return None
        return np.nextafter(self.pbest_f, -np.inf)

    def _accept(self, x, f):
        if self.iteration == 0:
            self.pbest, self.pbest_f = x.copy(), f.copy()
        else:
            better = f < self.pbest_f
            self.pbest[better] = x[better]
            self.pbest_f[better] = f[better]
        return float(np.mean(self.pbest_f))
