"""Monte Carlo robustness of a gain vector: perturbed vehicles under their own winds, one batch.

Each sample multiplies every physical parameter of the vehicle (Table 1: mass, arm length,
inertias, drag coefficients) by its own draw from U(1 − spread, 1 + spread), and with wind flies
under its own wind realisation. The controller keeps assuming the nominal vehicle (its m·g
feed-forward and eq. 4's g are not re-tuned to the sample): that is the question — do the gains
still work when the vehicle is not the model? All samples go through the simulator's kernel as
batches with per-flight parameter rows and force arrays, on the kernel entry point that accumulates
the metrics instead of recording the flights (``quadtune.sim.metrics_kernel``). docs/engine.md
("Monte Carlo robustness") states the design.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from quadtune.control.pid import gains_from_any
from quadtune.defaults import DT, ROBUSTNESS_SAMPLES, ROBUSTNESS_SCENARIO, ROBUSTNESS_SPREAD, SEED
from quadtune.errors import ConfigError
from quadtune.evaluation import METRIC_FIELDS, accumulated_metrics
from quadtune.model.params import QuadParams
from quadtune.model.wind import WindConfig, wind_forces_batch
from quadtune.rules import seed_errors
from quadtune.scenarios import Scenario
from quadtune.sim.core import prepare, threads_for
from quadtune.sim.metrics_kernel import run_metrics_batch

# The vehicle's physical parameters (Table 1). Not perturbed: gravity (not a property of the
# vehicle) and c_min (a constant of the thrust law, not of the airframe).
PERTURBED = ("m", "L", "Ix", "Iy", "Iz", "Kx", "Ky", "Kz")
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
MAX_SAMPLES = 5000
# Flights per kernel call: bounds the memory of the wind forces (72 kB per sample of a 30-s flight;
# nothing else is per flight but a row of accumulators) while keeping batches large enough for
# every numba thread (quadtune.sim.core.PARALLEL_MIN_BATCH).
CHUNK = 500
# The metric that ranks samples for the worst case; diverged samples rank worse than any.
WORST_BY = "itae"


@dataclass
class RobustnessResult:
    """``samples[i]``: the drawn vehicle of sample i (parameter -> value) and its ``wind_seed``;
    ``metrics[name][i]``: that sample's metric (NaN where undefined, e.g. a diverged flight or a
    step figure off a step); ``diverged[i]``: it did not finish."""

    scenario: str
    samples: list[dict[str, float]]
    wind_seeds: list[int | None]
    metrics: dict[str, np.ndarray]
    diverged: np.ndarray
    spread: dict[str, float]
    seed: int
    wind: WindConfig | None = field(repr=False)
    gains: np.ndarray = field(repr=False)

    @property
    def success_rate(self) -> float:
        """Fraction of samples that did not diverge."""
        return float(1.0 - self.diverged.mean()) if len(self.diverged) else math.nan

    def quantiles(self, name: str, qs=QUANTILES) -> dict[str, float | None]:
        """Quantiles of one metric over the samples where it is defined (None if nowhere)."""
        v = self.metrics[name]
        v = v[np.isfinite(v)]
        return {f"q{round(100 * q):02d}": (float(np.quantile(v, q)) if v.size else None) for q in qs}

    @property
    def worst(self) -> int:
        """Index of the worst sample: the first diverged one, else the largest ``WORST_BY``."""
        if self.diverged.any():
            return int(np.argmax(self.diverged))
        v = np.where(np.isfinite(self.metrics[WORST_BY]), self.metrics[WORST_BY], -np.inf)
        return int(np.argmax(v))

    def summary(self, names=("rmse", "mae", "iae", "itae")) -> dict:
        """JSON-able: success rate, quantiles of the main metrics, the worst case."""
        w = self.worst
        return {
            "scenario": self.scenario,
            "samples": len(self.samples),
            "seed": self.seed,
            "spread": self.spread,
            "wind": self.wind is not None,
            "success_rate": self.success_rate,
            "quantiles": {n: self.quantiles(n) for n in names},
            "worst": {
                "index": w,
                "diverged": bool(self.diverged[w]),
                "params": self.samples[w],
                "wind_seed": self.wind_seeds[w],
                "metrics": {n: _finite(self.metrics[n][w]) for n in names},
            },
        }

    def to_dict(self) -> dict:
        """``summary`` plus every sample's metrics and parameters (what the service stores)."""
        return {
            **self.summary(),
            "metrics": {n: [_finite(v) for v in self.metrics[n]] for n in self.metrics},
            "diverged": [bool(d) for d in self.diverged],
            "params": self.samples,
            "wind_seeds": self.wind_seeds,
        }


def _finite(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def spreads(spread: float | Mapping[str, float]) -> dict[str, float]:
    """Per-parameter half-widths: one number for all of ``PERTURBED``, or a dict (missing
    parameters stay nominal). Each must lie in [0, 1): a factor must stay positive."""
    if isinstance(spread, Mapping):
        unknown = set(spread) - set(PERTURBED)
        if unknown:
            names = ", ".join(sorted(unknown))
            raise ConfigError(f"spread: unknown parameter(s) {names}; known: {', '.join(PERTURBED)}")
        out = {k: float(spread.get(k, 0.0)) for k in PERTURBED}
    else:
        out = dict.fromkeys(PERTURBED, float(spread))
    for k, v in out.items():
        if not 0.0 <= v < 1.0:
            raise ConfigError(f"spread of {k} must be in [0, 1), got {v}")
    return out


def draw_vehicles(
    base: QuadParams, spread: dict[str, float], samples: int, rng: np.random.Generator
) -> list[QuadParams]:
    """``samples`` vehicles, each parameter of ``PERTURBED`` times U(1 − s, 1 + s); drawn in the
    order sample-major, parameter-minor, so the same seed gives the same vehicles."""
    factors = rng.uniform(-1.0, 1.0, size=(samples, len(PERTURBED)))
    half = np.array([spread[k] for k in PERTURBED])
    factors = 1.0 + factors * half
    nominal = base.to_dict()
    return [replace(base, **{k: nominal[k] * f for k, f in zip(PERTURBED, row)}) for row in factors]


def _wind_template(wind: bool | None | int | dict | WindConfig) -> WindConfig | None:
    """``True``: the paper's wind; a dict/WindConfig: that wind (its seed is replaced per sample)."""
    if wind is None or wind is False:
        return None
    if wind is True:
        return WindConfig()
    return WindConfig.coerce(wind)


def robustness(
    gains,
    scenario: str | dict | Scenario = ROBUSTNESS_SCENARIO,
    samples: int = ROBUSTNESS_SAMPLES,
    seed: int = SEED,
    spread: float | Mapping[str, float] = ROBUSTNESS_SPREAD,
    wind: bool | None | dict | WindConfig = True,
    params: QuadParams | dict | None = None,
    duration: float | None = None,
    dt: float = DT,
) -> RobustnessResult:
    """Fly ``samples`` perturbed vehicles (module docstring) with ``gains`` on ``scenario``.

    ``seed`` fixes everything: the vehicles come from one child of ``SeedSequence(seed)``, the
    per-sample wind seeds from another, so the same seed gives the same numbers and adding
    samples keeps the earlier ones' winds. ``wind``: True (the paper's eq. 18–20), a dict or
    WindConfig (its seed replaced per sample) or None/False. With spread 0 and no wind every
    sample is ``quadtune.simulate(gains, scenario)``."""
    g = gains_from_any(gains)
    if not np.all(np.isfinite(g)):
        raise ConfigError("gains must be finite")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or not 1 <= samples <= MAX_SAMPLES:
        raise ConfigError(f"samples must be an integer in [1, {MAX_SAMPLES}]")
    if problems := seed_errors(seed):
        raise ConfigError(problems[0])
    half = spreads(spread)
    template = _wind_template(wind)
    setup = prepare(scenario, duration, dt, None, params)
    vehicle_rng, wind_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(int(seed)).spawn(2))
    vehicles = draw_vehicles(setup.params, half, int(samples), vehicle_rng)
    if template is None:
        winds: list[WindConfig | None] = [None] * samples
    else:
        seeds = wind_rng.integers(0, 2**31 - 1, size=samples)
        winds = [replace(template, seed=int(s)) for s in seeds]
    metrics = {name: np.full(samples, np.nan) for name in METRIC_FIELDS}
    diverged = np.zeros(samples, dtype=bool)
    rows = np.stack([v.to_array() for v in vehicles])
    gain_rows = np.broadcast_to(g, (samples, g.size))
    for start in range(0, samples, CHUNK):
        idx = slice(start, min(start + CHUNK, samples))
        if template is None:
            forces = None  # the setup's (zero) force, shared
        else:
            chunk = [w for w in winds[idx] if w is not None]
            forces = wind_forces_batch(setup.t, chunk, setup.dt, threads=threads_for(len(chunk)))
        out = run_metrics_batch(setup, gain_rows[idx], params=rows[idx], forces=forces)
        chunk_metrics, diverged[idx] = accumulated_metrics(setup, out)
        for name, values in chunk_metrics.items():
            metrics[name][idx] = values
    return RobustnessResult(
        scenario=setup.scenario.name,
        samples=[{k: getattr(v, k) for k in PERTURBED} for v in vehicles],
        wind_seeds=[None if w is None else w.seed for w in winds],
        metrics=metrics,
        diverged=diverged,
        spread=half,
        seed=int(seed),
        wind=template,
        gains=g,
    )


__all__ = ["PERTURBED", "RobustnessResult", "draw_vehicles", "robustness", "spreads"]
