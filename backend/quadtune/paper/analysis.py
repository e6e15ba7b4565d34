"""The report's "beyond the paper" section: the tuners' gains on stability margins at hover and on
a Monte Carlo study of perturbed vehicles under wind (docs/engine.md, "Stability at hover" and
"Monte Carlo robustness"). Does the paper's "FPA is more robust" hold?

Margins: every step-tuned best gain vector of every seed (``quadtune.stability``). Monte Carlo:
each algorithm's best step-tuned vector (lowest J over its seeds) flies the same ``samples``
vehicles under the same winds (common random numbers: one seed for every algorithm), so the
per-vehicle RMSE differences are paired and a Wilcoxon signed-rank test compares two tuners.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import combinations

import numpy as np
from scipy import stats as sps

from quadtune.analysis import robustness, stability
from quadtune.comparison import JobOutcome
from quadtune.defaults import ROBUSTNESS_SAMPLES, ROBUSTNESS_SCENARIO, ROBUSTNESS_SPREAD, SEED
from quadtune.paper.tables import Table, fmt, fmt_p

SETUP = "step"  # the paper's tuning scenario; every algorithm has one
STUDY_SCENARIO = ROBUSTNESS_SCENARIO
STUDY_SEED = SEED
LOOPS = ("x", "y", "z", "phi", "theta")  # psi is reported apart: no scenario excites the nominal yaw


def _step_outcomes(outcomes: Sequence[JobOutcome], algorithm: str) -> list[JobOutcome]:
    return [o for o in outcomes if o.algorithm == algorithm and o.tuning_scenario == SETUP]


def margins_table(outcomes: Sequence[JobOutcome], algorithms: Sequence[str]) -> Table:
    """Per algorithm over its step-tuned seeds: how many are stable at hover, how many only lack a
    stable yaw, and the median upper gain margin and phase margin of each loop."""
    header = ["algorithm", "stable k/n", "unstable only in yaw", *(f"{a}: GM↑ dB / PM °" for a in LOOPS)]
    rows = []
    for alg in algorithms:
        runs = _step_outcomes(outcomes, alg)
        if not runs:
            continue
        res = [stability(o.gains) for o in runs]
        cells = [alg, f"{sum(r.stable for r in res)}/{len(res)}",
                 f"{sum((not r.stable) and r.unstable_axes == ('psi',) for r in res)}/{len(res)}"]
        for axis in LOOPS:
            gm = [r.margins[axis]["gain_margin_upper_db"] for r in res]
            pm = [r.margins[axis]["phase_margin_deg"] for r in res]
            cells.append(f"{_median(gm)} / {_median(pm)}")
        rows.append(cells)
    note = ("Discrete closed loop at hover (dt = 0.01 s); each loop broken at its PID output with the others "
            "closed; medians over the seeds (∞: no phase crossover). On the nominal vehicle no scenario excites "
            "the yaw (ψ_d = 0, no yaw torque, Ix = Iy), so tuners leave its gains arbitrary: a yaw-unstable "
            "vector flies every scenario perfectly — until a vehicle with Ix ≠ Iy couples roll and pitch "
            "rates into it (the Monte Carlo study below).")
    return Table(f"Stability margins of the step-tuned gains ({SETUP} set-up)", header, rows, note)


def _median(values: list[float | None]) -> str:
    finite = [v for v in values if v is not None]
    if len(finite) < len(values) / 2:  # most are infinite: the median is infinite too
        return "∞"
    return fmt(float(np.median([np.inf if v is None else v for v in values])), 3)


def robustness_table(outcomes: Sequence[JobOutcome], algorithms: Sequence[str], samples: int = ROBUSTNESS_SAMPLES,
                     spread: float = ROBUSTNESS_SPREAD) -> Table:
    """Each algorithm's best step-tuned gains on ``samples`` vehicles (±``spread`` on every Table 1
    parameter) under wind on the circle; paired Wilcoxon tests of per-vehicle RMSE between tuners."""
    studies = {}
    for alg in algorithms:
        runs = _step_outcomes(outcomes, alg)
        if runs:
            best = min(runs, key=lambda o: o.cost)
            studies[alg] = (best, robustness(best.gains, STUDY_SCENARIO, samples=samples, seed=STUDY_SEED,
                                             spread=spread, wind=True))
    header = ["algorithm", "seed", "success", "RMSE median [m]", "RMSE 95 % [m]", "ITAE median [m s²]",
              "ITAE 95 % [m s²]", "worst RMSE [m]"]
    rows = []
    for alg, (best, st) in studies.items():
        rmse, itae = st.quantiles("rmse"), st.quantiles("itae")
        worst = st.summary()["worst"]
        rows.append([alg, str(best.seed), f"{st.success_rate:.1%}", fmt(rmse["q50"]), fmt(rmse["q95"]),
                     fmt(itae["q50"]), fmt(itae["q95"]),
                     "diverged" if worst["diverged"] else fmt(worst["metrics"]["rmse"])])
    verdicts = []
    for a, b in combinations(studies, 2):
        ra, rb = studies[a][1].metrics["rmse"], studies[b][1].metrics["rmse"]
        both = np.isfinite(ra) & np.isfinite(rb)
        if both.sum() < 10:
            continue
        p = float(sps.wilcoxon(ra[both], rb[both]).pvalue)
        wins = float(np.mean(ra[both] < rb[both]))
        verdicts.append(f"{a} vs {b}: {a} has the lower RMSE on {wins:.0%} of the {int(both.sum())} vehicles "
                        f"both finished (paired Wilcoxon p {fmt_p(p)})")
    note = (f"{samples} vehicles, each physical parameter × U({1 - spread:g}, {1 + spread:g}), each under its own "
            f"wind (eq. 18–20), the same vehicles and winds for every algorithm (seed {STUDY_SEED}); the controller "
            "keeps the nominal model. " + ("; ".join(verdicts) + "." if verdicts else ""))
    return Table(f"Monte Carlo robustness of each algorithm's best step-tuned gains ({STUDY_SCENARIO}, wind, "
                 f"±{spread:.0%})", header, rows, note)


def _require_stable(o: JobOutcome) -> bool:
    return bool(o.the_setup().problem.value("require_stable"))


def stable_table(outcomes: Sequence[JobOutcome], algorithms: Sequence[str]) -> Table | None:
    """Stability-aware tuning beside the reproduction: per tuning scenario that was also tuned with
    ``require_stable`` (the protocol's ``stable_scenarios``) and algorithm, how many tuned vectors are
    stable at hover under each objective and their median final J (None when none was)."""
    twins = sorted({o.tuning_scenario for o in outcomes if _require_stable(o)})
    if not twins:
        return None
    header = ["tuned on", "algorithm", "plain eq. 6: stable k/n", "median J", "stability-aware: stable k/n",
              "median J", "J ratio"]
    rows = []
    for setup in twins:
        for alg in algorithms:
            mine = [o for o in outcomes if o.algorithm == alg and o.tuning_scenario == setup]
            aware = [o for o in mine if _require_stable(o)]
            if not aware:
                continue
            cells = [setup, alg]
            medians: list[float | None] = []
            for runs in ([o for o in mine if not _require_stable(o)], aware):
                if not runs:
                    cells += ["–", "–"]
                    medians.append(None)
                    continue
                stable = sum(stability(o.gains).stable for o in runs)
                med = float(np.median([o.cost for o in runs]))
                medians.append(med)
                cells += [f"{stable}/{len(runs)}", fmt(med)]
            m_plain, m_aware = medians
            cells.append(fmt(m_aware / m_plain, 3) if m_plain is not None and m_aware is not None else "–")
            rows.append(cells)
    note = ("The reproduction tables tune the paper's own objective, plain eq. 6, which cannot see the yaw "
            "(no scenario excites it). The stability-aware set-ups (\"· require_stable true\") tune the same "
            "scenarios with candidates unstable at hover rejected unflown (docs/engine.md, \"Stability-aware "
            "tuning\"), so every vector they return with a cost below the penalties (< 1e6) is stable. "
            "J ratio: stability-aware median over plain median.")
    return Table("Stability-aware tuning beside the paper's objective", header, rows, note)


def analysis_tables(outcomes: Sequence[JobOutcome], algorithms: Sequence[str], samples: int = ROBUSTNESS_SAMPLES,
                    spread: float = ROBUSTNESS_SPREAD) -> list[Table]:
    """The section's tables (empty when no algorithm was tuned on the step)."""
    out = []
    if any(_step_outcomes(outcomes, a) for a in algorithms):
        out.append(margins_table(outcomes, algorithms))
        if samples > 0:
            out.append(robustness_table(outcomes, algorithms, samples, spread))
    if (stable := stable_table(outcomes, algorithms)) is not None:
        out.append(stable)
    return out
