"""Every default a user can see, in one place (numba-free): Table 2's budget, the integrator step,
eq. 6's overshoot weight, the evaluation wind, and the one colour palette.

Signatures (``tune``, the optimizers, ``simulate``, ``evaluate_gains``, ``stability``...), the CLI's
argparse defaults, the API's schemas and ``/api/meta``, the paper protocol, the report's prose,
the viewer and the dashboard (through ``/api/meta``) all read these names; none repeats a literal.
The scenarios' durations are each scenario class's ``default_duration`` (``/api/meta`` lists them
as ``scenario_durations``).
"""

from __future__ import annotations

POPULATION = 200  # Table 2: candidates per iteration
ITERATIONS = 300  # Table 2: iterations per run (200 × 300 = 60,000 simulated flights)
SEED = 0
DT = 0.01  # s: the paper's fixed RK4 step (eq. 1); the kernel, the metrics and the linearisation use it
ALPHA = 10.0  # eq. 6's overshoot weight, per metre of overshoot (docs/engine.md)
# Stability-aware tuning (docs/engine.md, "Stability-aware tuning"): the objective rejects, unflown,
# every candidate whose closed loop at hover is unstable in any axis. False: the paper's plain eq. 6.
REQUIRE_STABLE = True
WIND_SEED = 0  # the wind realisation of every "with wind" evaluation unless told otherwise
ALGORITHM = "fpa"
SCENARIO = "step"
PAPER_SEEDS = 10  # seeds per algorithm in the paper protocol (seeds 0..9)
# The paper protocol's robust row (docs/paper.md, "Robust row"): tuned on the step under these wind
# seeds, then compared with the step-tuned gains under the unseen ones (never a tuning seed; WIND_SEED
# among them), where a disturbed step counts as settled into a band only with ROBUST_HOLD_S of the
# flight left inside it.
ROBUST_WIND_SEEDS = (1, 2, 3)
ROBUST_EVAL_WIND_SEEDS = (0, 4, 5, 6, 7)
ROBUST_HOLD_S = 2.0
# Monte Carlo robustness studies (quadtune.robustness, `quadtune analyze`, the service, the report):
# vehicles flown and each Table 1 parameter's relative spread, U(1 − spread, 1 + spread).
# The kernel's throughput before any job has been measured on this machine: simulated flight-seconds
# of a tuning run per second of the tuning loop, one job on the 2-core machine (paper-scale FPA,
# 200 × 300 on the 30-s circle = 1.8 M flight-seconds, took 10–20 s: experiments/README.md). Only a
# fallback: the service's time estimates use the jobs it has run (quadtune.jobs.estimate).
FLIGHT_SECONDS_PER_S = 100_000.0
JOB_OVERHEAD_S = 2.0  # a tiny job's wall time beyond its tuning loop (dispatch, evaluation flights): same source
ROBUSTNESS_SAMPLES = 500
ROBUSTNESS_SCENARIO = "circle"  # the flight each vehicle flies: the paper's wind test flies the circle
ROBUSTNESS_SPREAD = 0.2

# One palette for every series, everywhere (report figures, the 3-D viewer, the dashboard):
# matplotlib's "tab10" order. Each algorithm keeps its colour in every view.
PALETTE: tuple[str, ...] = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
                            "#7f7f7f")
ALGORITHM_COLOURS: dict[str, str] = {"fpa": PALETTE[0], "pso": PALETTE[1], "cmaes": PALETTE[2], "de": PALETTE[3],
                                     "random": PALETTE[4]}


def algorithm_colour(name: str, index: int = 0) -> str:
    """The colour of a series named after an algorithm (``"pso"``, ``"pso@circle"``, a comparison's
    set-up name ``"pso · 16 × 8"``); any other name gets the palette entry at ``index``."""
    head = name.split("@", 1)[0].split(" ", 1)[0]
    return ALGORITHM_COLOURS.get(head.lower(), PALETTE[index % len(PALETTE)])


def rgb(hex_colour: str) -> tuple[int, int, int]:
    h = hex_colour.lstrip("#")
    return int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16)
