"""A tuning run's set-up: its whole configuration except the seed (docs/api.md "Comparison").

Runs with one set-up and different seeds are repeats of one experiment, the samples a comparison
draws its statistics from; runs with different set-ups never pool. The set-up has two parts:

- the **problem**: what was minimised — the tuning scenarios, wind seeds, α, bounds, duration, the
  evaluation flights, the vehicle model, objective options, and the engine version (the version of
  the numbers, ``quadtune.version.ENGINE_VERSION``);
- the **tuner**: what minimised it — the algorithm, its hyper-parameters, population and iterations.

The problem is generic over the config: every key that is neither the seed nor a tuner key is part
of it, so a field another change adds to the job config (a vehicle model, a stability-aware flag)
separates set-ups without a change here. A config stored before such a field existed is read with
the value it ran with (``ABSENT_FIELDS``), so an old job and a new job at the default share a
problem. Tuners are compared on one problem at equal evaluation budgets (population × iterations).
"""

from __future__ import annotations

import hashlib
import json
from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from quadtune.model.params import QuadParams
from quadtune.scenarios import get_scenario

SEED_FIELD = "seed"
TUNER_FIELDS = ("algorithm", "hyper", "population", "iterations")
ENGINE_FIELD = "engine_version"

# The value a job ran with when its stored config predates the field: a config lacking the key is
# read with this value. A change that adds a config field whose absent value is not "the same as
# before" registers it here (e.g. a model choice whose default is the paper's model).
# A job stored before jobs had a vehicle flew the paper model (eq. 1 as printed, lever reading,
# ideal actuators, Table 1).
ABSENT_FIELDS: dict[str, Any] = {ENGINE_FIELD: 1, "vehicle": QuadParams().to_dict(),
                                 # stability-aware tuning (docs/engine.md): a job stored before it ran plain eq. 6
                                 "require_stable": False, "min_gain_margin_db": None, "min_phase_margin_deg": None}


def _canonical(value: Any) -> str:
    """One text per value: JSON with sorted keys, so equal configs give equal keys."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)


def _leaves(prefix: str, value: Any) -> Iterable[tuple[str, Any]]:
    """A config value as dotted leaves ("vehicle.rotors.tau" → 0.03); lists stay whole."""
    if isinstance(value, Mapping) and value:
        for k in sorted(value):
            yield from _leaves(f"{prefix}.{k}", value[k])
    else:
        yield prefix, value


@dataclass(frozen=True)
class Problem:
    """What a run minimised: every config field but the seed and the tuner's, as sorted
    (key, canonical JSON) pairs, and its scenario label ("step", "step+circle", "step+wind")."""

    fields: tuple[tuple[str, str], ...]
    scenario_label: str

    @property
    def key(self) -> str:
        """A short stable id of the problem (a hash of its fields)."""
        return hashlib.sha1(_canonical(self.fields).encode()).hexdigest()[:10]

    def value(self, name: str) -> Any:
        return json.loads(dict(self.fields)[name]) if name in dict(self.fields) else None

    def leaves(self) -> dict[str, Any]:
        """Dotted leaf → value, the units a difference is named by ("alpha", "vehicle.dynamics")."""
        out: dict[str, Any] = {}
        for k, v in self.fields:
            out.update(_leaves(k, json.loads(v)))
        return out

    def as_dict(self) -> dict[str, Any]:
        return {k: json.loads(v) for k, v in self.fields}


@dataclass(frozen=True)
class Tuner:
    """What minimised it: the algorithm, its hyper-parameters and its budget's two factors."""

    algorithm: str
    population: int
    iterations: int
    hyper: tuple[tuple[str, float], ...] = ()

    @property
    def budget(self) -> int:
        """Objective evaluations of a run: population × iterations (the fair unit across tuners)."""
        return self.population * self.iterations

    def leaves(self) -> dict[str, Any]:
        return {"size": f"{self.population} × {self.iterations}", **{f"hyper.{k}": v for k, v in self.hyper}}

    def as_dict(self) -> dict[str, Any]:
        return {"algorithm": self.algorithm, "population": self.population, "iterations": self.iterations,
                "budget": self.budget, "hyper": dict(self.hyper)}


@dataclass(frozen=True)
class Setup:
    """A run's whole configuration except its seed."""

    problem: Problem
    tuner: Tuner

    @property
    def key(self) -> str:
        text = _canonical([self.problem.fields, self.tuner.as_dict()])
        return hashlib.sha1(text.encode()).hexdigest()[:10]


def scenario_label(scenarios: Iterable[Any], wind_seeds: Iterable[int] = ()) -> str:
    """The scenario names joined by "+", and "+wind" when tuned under wind (robust tuning)."""
    name = "+".join(get_scenario(s).name for s in scenarios)
    return f"{name}+wind" if list(wind_seeds) else name


def setup_of(config: Mapping[str, Any], engine_version: int | None = None) -> Setup:
    """The set-up of a job from its stored config and engine version (absent: ``ABSENT_FIELDS``)."""
    fields = {k: v for k, v in config.items() if k != SEED_FIELD and k not in TUNER_FIELDS}
    for k in ("scenarios", "eval_scenarios"):  # read by today's code: a spec field added since gets its default
        if k in fields:
            fields[k] = [get_scenario(s).to_dict() for s in fields[k]]
    for k, v in ABSENT_FIELDS.items():
        fields.setdefault(k, v)
    if engine_version is not None:
        fields[ENGINE_FIELD] = int(engine_version)
    problem = Problem(tuple(sorted((k, _canonical(v)) for k, v in fields.items())),
                      scenario_label(config.get("scenarios") or (), config.get("wind_seeds") or ()))
    hyper = tuple(sorted((str(k), float(v)) for k, v in (config.get("hyper") or {}).items()))
    tuner = Tuner(str(config["algorithm"]), int(config["population"]), int(config["iterations"]), hyper)
    return Setup(problem, tuner)


# -- names that show only what differs (as MLflow's compare view) --------------------------------

_SHORT = {"alpha": "α", "wind_seeds": "wind", "engine_version": "engine", "duration": "duration"}


def _show(leaf: str, value: Any) -> str:
    if leaf == "size":
        return str(value)
    if leaf == "scenarios":
        return "+".join(get_scenario(s).name for s in value)
    label = _SHORT.get(leaf, leaf.split(".")[-1])
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, list) and len(value) > 4:
        return f"{label} [{len(value)} values]"
    text = value if isinstance(value, str) else _canonical(value)
    return f"{label} {text}"


def _differences(items: list[dict[str, Any]], every: bool = False) -> list[list[str]]:
    """Per item, the texts of its leaves whose value is not the most common one among the items
    (ties: the first item's; ``every``: all values), for the leaves that vary at all."""
    keys = sorted({k for d in items for k in d})
    out: list[list[str]] = [[] for _ in items]
    for k in keys:
        texts = [_canonical(d.get(k)) for d in items]
        if len(set(texts)) < 2:
            continue
        counts = Counter(texts)
        top = max(counts.values())
        mode = next(t for t in texts if counts[t] == top)
        for i, d in enumerate(items):
            if (every or texts[i] != mode) and k in d:
                out[i].append(_show(k, d[k]))
            elif every or texts[i] != mode:
                out[i].append(f"no {_SHORT.get(k, k.split('.')[-1])}")
    return out


def _beyond_scenarios(p: Problem) -> dict[str, Any]:
    """A problem's leaves other than those its scenario label already says."""
    return {k: v for k, v in p.leaves().items() if k not in ("scenarios", "wind_seeds")}


def problem_labels(problems: list[Problem]) -> dict[Problem, str]:
    """A distinct label per problem: its scenario label, then what differs from the usual value of
    each other field ("step", "step · α 5")."""
    diffs = _differences([_beyond_scenarios(p) for p in problems])
    labels = {p: " · ".join([p.scenario_label, *d]) for p, d in zip(problems, diffs, strict=True)}
    return _disambiguate(labels, lambda p: p.leaves())


def setup_names(setups: list[Setup]) -> dict[Setup, str]:
    """A distinct name per set-up: the algorithm, then only what differs among the set-ups compared
    ("fpa", "fpa · 16 × 8", "fpa · α 5", "pso · circle"): never a bare "fpa" that hides two set-ups.
    Hyper-parameters are compared among set-ups of one algorithm only (each has its own)."""
    setups = list(dict.fromkeys(setups))
    problems = list(dict.fromkeys(s.problem for s in setups))
    several_labels = len({p.scenario_label for p in problems}) > 1
    prob_diffs = dict(zip(problems, _differences([_beyond_scenarios(p) for p in problems]), strict=True))
    size = _differences([{"size": s.tuner.leaves()["size"]} for s in setups])
    hyper: dict[Setup, list[str]] = {}
    for alg in dict.fromkeys(s.tuner.algorithm for s in setups):
        mine = [s for s in setups if s.tuner.algorithm == alg]
        for s, d in zip(mine, _differences([{k: v for k, v in s.tuner.leaves().items() if k != "size"}
                                            for s in mine]), strict=True):
            hyper[s] = d
    names = {}
    for s, sz in zip(setups, size, strict=True):
        parts = [s.tuner.algorithm, *sz, *hyper[s]]
        if several_labels:
            parts.append(s.problem.scenario_label)
        parts += prob_diffs[s.problem]
        names[s] = " · ".join(parts)
    return _disambiguate(names, lambda s: {**s.problem.leaves(), **s.tuner.leaves()})


def _disambiguate(names: dict, leaves) -> dict:
    """Names that came out equal (two problems whose scenario labels say "step+wind" for different
    wind seeds) get what differs among just those appended."""
    by_name: dict[str, list] = {}
    for item, name in names.items():
        by_name.setdefault(name, []).append(item)
    out = dict(names)
    for name, items in by_name.items():
        if len(items) > 1:
            diffs = _differences([{k: v for k, v in leaves(i).items() if k != "scenarios"} for i in items], every=True)
            for item, d in zip(items, diffs, strict=True):
                out[item] = " · ".join([name, *d])
    return out


def problem_difference(a: Problem, b: Problem) -> str:
    """What differs between two problems, for a "not comparable" reason ("alpha 10 vs 5")."""
    la, lb = a.leaves(), b.leaves()
    parts = []
    for k in sorted(set(la) | set(lb)):
        if _canonical(la.get(k)) != _canonical(lb.get(k)):
            parts.append(f"{k} {_canonical(la.get(k))} vs {_canonical(lb.get(k))}")
    text = "; ".join(parts)
    return text if len(text) <= 200 else text[:197] + "…"


def not_comparable_reason(a: Setup, b: Setup) -> str | None:
    """Why two set-ups' runs must not be compared (None: they may): a different problem, or a
    different evaluation budget (population × iterations)."""
    if a.problem != b.problem:
        return f"different problems ({problem_difference(a.problem, b.problem)})"
    if a.tuner.budget != b.tuner.budget:
        return (f"different budgets: {a.tuner.budget} vs {b.tuner.budget} evaluations "
                f"({a.tuner.population} × {a.tuner.iterations} vs {b.tuner.population} × {b.tuner.iterations})")
    return None
