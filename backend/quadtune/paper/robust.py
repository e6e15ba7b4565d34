"""The robust row against the step-tuned gains under winds no tuning saw (docs/paper.md, "Robust row").

Every step-tuned and robust-tuned gain vector flies the step under each of the robust row's
``eval_wind_seeds`` (all unseen in tuning) and without wind, from the stored gains. Under a
persistent disturbance a step response never settles in the textbook sense, so the table uses the
criterion a control engineer would accept for a disturbed flight:

- **settled into a band**: inside it from the settling time to the end of the flight, with at least
  ``hold_s`` seconds of flight left (a flight that enters the band just before it ends has shown
  nothing), counted k/n over seeds × winds;
- **the band it holds**: the largest |e| over the last ``hold_s`` seconds, in centimetres — the
  band in which it does settle;
- **the floor**: the error amplitude eq. 18's deterministic 0.7 rad/s sinusoid alone forces on the
  linearised loop (``quadtune.analysis.stability.disturbance_gain``), a band no flight under that
  wind can beat with these gains, turbulence aside.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from quadtune.analysis.stability import disturbance_gain
from quadtune.comparison import JobOutcome
from quadtune.metrics import settling_time, step_metrics, tracking_metrics
from quadtune.model.wind import deterministic_harmonic
from quadtune.names import AXIS_NAMES
from quadtune.paper.tables import Table, fmt
from quadtune.scenarios import get_scenario
from quadtune.sim.core import SimResult, flight_result, prepare, run_batch

WIND_OMEGA = 0.7  # rad/s: eq. 18's sinusoid on x and y (and z)
BANDS = (0.02, 0.05)  # the step figures' bands, as in Table 3


def held_settling_time(result: SimResult, axis: int, band: float, hold_s: float) -> float:
    """Settling time into ``band`` of the step on ``axis`` that leaves at least ``hold_s`` of flight
    inside the band; NaN when the flight never settles that early (or diverged)."""
    if result.diverged:
        return math.nan
    y, t = result.position[:, axis], result.t
    final, size = float(result.reference[-1, axis]), float(result.reference[-1, axis] - y[0])
    ts = settling_time(t, y, final, size, band)
    return ts if ts <= t[-1] - hold_s + 1e-9 else math.nan


def held_band(result: SimResult, axis: int, hold_s: float) -> float:
    """The largest |e| on ``axis`` over the last ``hold_s`` seconds [m] (inf for a diverged flight)."""
    if result.diverged:
        return math.inf
    t = result.t
    tail = t >= t[-1] - hold_s - 1e-9
    return float(np.max(np.abs(result.reference[tail, axis] - result.position[tail, axis])))


@dataclass(frozen=True)
class Flights:
    """One tuner's gain vectors (one per seed) flown under each unseen wind and without wind."""

    windy: list[SimResult]  # seeds × winds
    calm: list[SimResult]  # one per seed
    floor: np.ndarray  # (seeds, 3): the sinusoid-forced error amplitude per position axis [m]


def fly(gains: Sequence[Sequence[float]], scenario: str, wind_seeds: Sequence[int]) -> Flights:
    """Each gain vector on ``scenario`` under every wind seed (one batch per wind) and without wind."""
    g = np.asarray(gains, dtype=float)

    def batch(wind: int | None) -> list[SimResult]:
        setup = prepare(scenario, None, wind=wind)
        out, states, controls = run_batch(setup, g, record=True)
        return [flight_result(setup, g[i], out[i], states[i], controls[i]) for i in range(len(g))]

    windy = [r for w in wind_seeds for r in batch(w)]
    force = deterministic_harmonic(WIND_OMEGA)
    floor = np.array([disturbance_gain(row, WIND_OMEGA) * force for row in g])
    return Flights(windy, batch(None), floor)


def _k_of_n(times: list[float]) -> str:
    done = [v for v in times if math.isfinite(v)]
    if not done:
        return f"0/{len(times)}"
    return f"{len(done)}/{len(times)}: {fmt(float(np.median(done)), 3)} s"


def _median_worst(values: list[float], scale: float = 1.0, missing: str = "diverged") -> str:
    """"median (worst)" of the finite values; where some are not finite the worst is ``missing`` k/n
    (a diverged flight, or a settling time the flight never reached)."""
    finite = [v * scale for v in values if math.isfinite(v)]
    if not finite:
        return f"— ({missing} {len(values)}/{len(values)})"
    lost = len(values) - len(finite)
    worst = f"{missing} {lost}/{len(values)}" if lost else fmt(max(finite), 3)
    return f"{fmt(float(np.median(finite)), 3)} ({worst})"


def _cells(f: Flights, hold_s: float) -> list[tuple[str, str]]:
    """(quantity, cell) rows of one tuner, in table order."""
    rows = []
    for k, axis in enumerate(AXIS_NAMES):
        size = abs(float(f.windy[0].reference[-1, k] - f.windy[0].position[0, k])) if f.windy else 0.0
        for band in BANDS:
            rows.append((f"{axis} settled in {band:.0%} (±{band * size * 100:.3g} cm), ≥ {hold_s:g} s held: k/n, "
                         "median time", _k_of_n([held_settling_time(r, k, band, hold_s) for r in f.windy])))
        rows.append((f"{axis} band held over the last {hold_s:g} s [cm]: median (worst)",
                     _median_worst([held_band(r, k, hold_s) for r in f.windy], 100.0)))
        rows.append((f"{axis} floor: ±cm the {WIND_OMEGA:g} rad/s sinusoid alone forces (linearised)",
                     _median_worst(list(f.floor[:, k]), 100.0)))
        rows.append((f"{axis} overshoot [%]: median (worst)",
                     _median_worst([step_metrics(r)[axis]["overshoot_pct"] for r in f.windy])))
    rows.append(("ITAE [m s²] (3-D): median (worst)", _median_worst([tracking_metrics(r)["itae"] for r in f.windy])))
    return rows


def _calm_cells(f: Flights) -> list[tuple[str, str]]:
    rows = []
    for axis in AXIS_NAMES:
        figs = [step_metrics(r)[axis] for r in f.calm]
        rows.append((f"{axis} settling time (2 %) [s]: median (worst)",
                     _median_worst([m["settling_time_s"] for m in figs], missing="never settled")))
        rows.append((f"{axis} overshoot [%]: median (worst)", _median_worst([m["overshoot_pct"] for m in figs])))
    rows.append(("ITAE [m s²] (3-D): median (worst)", _median_worst([tracking_metrics(r)["itae"] for r in f.calm])))
    return rows


def robust_wind_table(outcomes: Sequence[JobOutcome], algorithms: Sequence[str], robust, base_setup: str = "step"
                      ) -> Table | None:
    """The robust row (``robust``: the protocol's ``RobustRow``) beside the ``base_setup``-tuned gains,
    per algorithm that has both, under the row's unseen ``eval_wind_seeds`` and without wind."""
    robust_setup = robust.setup
    flights: dict[tuple[str, str], Flights] = {}
    for alg in algorithms:
        runs = {s: sorted((o for o in outcomes if o.algorithm == alg and o.tuning_scenario == s), key=lambda o: o.seed)
                for s in (base_setup, robust_setup)}
        if all(runs.values()):
            for s, rs in runs.items():
                flights[(alg, s)] = fly([o.gains for o in rs], robust.scenario, robust.eval_wind_seeds)
    if not flights:
        return None
    header = ["flight", "quantity"] + [f"{a.upper()} tuned on {s}" for a, s in flights]
    rows: list[list[str]] = []
    winds = ", ".join(map(str, robust.eval_wind_seeds))
    for label, maker in ((f"under wind (seeds {winds})", lambda f: _cells(f, robust.hold_s)),
                         ("no wind", _calm_cells)):
        columns = [maker(f) for f in flights.values()]
        for i, (quantity, _) in enumerate(columns[0]):
            rows.append([label, quantity] + [col[i][1] for col in columns])
    n_seeds = len(next(iter(flights.values())).calm)
    note = (f"{robust_setup}: eq. 6 averaged over wind seeds {list(robust.wind_seeds)} during tuning. Every flight "
            f"here under wind uses one of the seeds {list(robust.eval_wind_seeds)}, which no tuning saw: "
            f"k/n counts {n_seeds} tuning seeds × {len(robust.eval_wind_seeds)} winds. Settled: inside the band from "
            f"the settling time to the end of the {get_scenario(robust.scenario).default_duration:g}-s flight with at "
            f"least {robust.hold_s:g} s of it left. Band held: the largest |e| over the last {robust.hold_s:g} s, the "
            "band in which the flight does settle. Floor: the error amplitude eq. 18's deterministic "
            f"{WIND_OMEGA:g} rad/s sinusoid alone forces on the linearised closed loop with these gains; where it "
            "exceeds a band, no flight under this wind settles into it (docs/paper.md, \"Robust row\"). The no-wind "
            "rows are the price of robustness.")
    return Table(f"Robust tuning under unseen winds: {base_setup}-tuned vs {robust_setup}-tuned", header, rows, note)
