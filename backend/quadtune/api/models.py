"""Response models (``*Public``): what each route answers, as OpenAPI documents it (docs/api.md has
the prose). They describe the shapes ``quadtune.store.serialize``, ``quadtune.comparison.compare``,
the analyses and the routers build. Every model allows extra keys, so a field added to a shape later
is passed through (and should be added here). Where keys are data (metric names, tuner names, axes) a model is a
``dict[str, SubModel]``; non-finite floats are written as ``null`` (``float | None``).

``ERRORS``/``responses(...)`` document every status a route can answer besides its success: the
front door's (``quadtune.api.guards``: 403, 413, 415, 421), the token's 401, validation's 422, the
store's 503, and per route 404/409.
"""

from __future__ import annotations

from enum import StrEnum
from typing import TYPE_CHECKING, Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, WithJsonSchema, create_model

from quadtune.api.schemas import Algorithm, NamedScenario, ScenarioSpecModel, VehicleSpec
from quadtune.names import GAIN_NAMES, METRIC_FIELDS
from quadtune.sim.exits import EXIT_LABELS
from quadtune.store.status import JobStatus

if TYPE_CHECKING:
    FlightExit = str
else:
    FlightExit = StrEnum("FlightExit", {label: label for label in EXIT_LABELS}, module=__name__)
    FlightExit.__doc__ = "How a flight ended (quadtune.sim.exits.ExitReason's labels)."

# ISO 8601 UTC as the store writes it (``"2025-01-01T12:00:00.123456+00:00"``), typed as a
# date-time so a generated client parses it
Timestamp = Annotated[str, WithJsonSchema({"type": "string", "format": "date-time"})]


class _Public(BaseModel):
    model_config = ConfigDict(extra="allow")


class ErrorPublic(_Public):
    detail: str = Field(description="one line saying what went wrong")


class FieldErrorPublic(_Public):
    type: str
    loc: list[str | int] = Field(description='where: ["body", "lower", 3], ["query", "jobs"], ...')
    msg: str


class ValidationErrorPublic(_Public):
    detail: list[FieldErrorPublic]


class JobConfigPublic(_Public):
    """A job's full, explicit configuration (``quadtune.jobs.config.normalize_config``): what it
    tuned, with every default filled in, and how it is evaluated. It decides the result; the job's
    set-up for comparisons is this less the seed (docs/api.md "Comparison")."""

    algorithm: Algorithm
    scenarios: list[ScenarioSpecModel] = Field(description="the tuning scenarios (the objective averages them)")
    population: int
    iterations: int
    seed: int
    wind_seeds: list[int] = Field(description="tuning winds ([]: none)")
    alpha: float = Field(description="eq. 6's overshoot weight")
    duration: float | None = Field(None, description="the tuning flights' length in s (null: each scenario's own)")
    hyper: dict[str, float] = Field(description="the optimizer's hyper-parameters, defaults filled in")
    lower: list[float] = Field(description="the 18 gains' lower search bounds")
    upper: list[float] = Field(description="the 18 gains' upper search bounds")
    eval_scenarios: list[ScenarioSpecModel] | None = Field(
        None, description="the evaluation flights' scenarios (null for older jobs: the paper's)")
    eval_wind_seed: int | None = Field(None, description="the wind of the evaluation flights with wind")
    vehicle: VehicleSpec | None = Field(
        None, description="the vehicle model it flew: Table 1 and the model's choices (docs/api.md, \"vehicle\"); "
                          "jobs stored before the choice existed carry the paper model")
    require_stable: bool = Field(
        False, description="stability-aware tuning: candidates unstable at hover were rejected unflown "
                           "(false: the paper's plain eq. 6, as every job stored before the option ran)")
    min_gain_margin_db: float | None = Field(None, description="the gain-margin floor of stability-aware tuning (dB)")
    min_phase_margin_deg: float | None = Field(
        None, description="the phase-margin floor of stability-aware tuning (degrees)")


class JobPublic(_Public):
    id: int
    experiment_id: int | None = None
    label: str
    tags: list[str] = Field(default_factory=list, description="short labels, each once ([] when none)")
    notes: str = Field("", description="free text (\"\" when none)")
    status: JobStatus
    algorithm: Algorithm
    scenario: NamedScenario = Field(description="the type of its first tuning scenario")
    scenarios: list[ScenarioSpecModel] = Field(description="its tuning scenarios as full specs")
    population: int
    iterations: int
    seed: int
    wind_seeds: list[int]
    alpha: float
    duration: float | None = None
    hyper: dict[str, float]
    lower: list[float]
    upper: list[float]
    created_at: Timestamp | None = None
    started_at: Timestamp | None = None
    finished_at: Timestamp | None = None
    iteration: int | None = None
    evaluations: int | None = None
    elapsed_s: float | None = Field(None, description="wall time from the job's start to its end (to now while "
                                    "it runs): start-up, tuning, evaluation flights and analyses")
    tuning_s: float | None = Field(None, description="time inside the tuning loop alone (the optimizer's clock)")
    steps_simulated: int | None = None
    eta_s: float | None = None
    best_cost: float | None = None
    gains: list[float] | None = None
    error: str | None = None
    code_version: str | None = None
    engine_version: int = Field(1, description="quadtune.version.ENGINE_VERSION of the code that made the job: "
                                "the version of the numbers (1 for jobs stored before it was recorded)")
    attempts: int | None = None
    config: JobConfigPublic


class JobListPublic(_Public):
    items: list[JobPublic]
    total: int
    limit: int
    offset: int


class ConvergenceRowPublic(_Public):
    iteration: int
    best_cost: float | None = None
    mean_cost: float | None = None
    evaluations: int | None = None
    elapsed_s: float | None = None


def _nullable_floats(names: tuple[str, ...]) -> dict[str, Any]:
    """``create_model`` fields: each name a number, null where undefined or not yet known."""
    return {name: (float | None, None) for name in names}


class _JobExportRow(_Public):
    id: int
    experiment_id: int | None = None
    label: str
    tags: list[str]
    notes: str
    status: JobStatus
    algorithm: Algorithm
    scenario: NamedScenario
    scenarios: list[str] = Field(description="the tuning scenarios' names")
    scenario_specs: list[dict[str, Any]] = Field(description="the tuning scenarios' full specs")
    population: int
    iterations: int
    seed: int
    alpha: float
    wind_seeds: list[int]
    created_at: Timestamp | None = None
    started_at: Timestamp | None = None
    finished_at: Timestamp | None = None
    elapsed_s: float | None = Field(None, description="wall time, start to end")
    tuning_s: float | None = Field(None, description="the tuning loop's own time")
    evaluations: int | None = None
    best_cost: float | None = None
    code_version: str | None = None
    engine_version: int = 1


JobExportRowPublic = create_model(
    "JobExportRowPublic", __base__=_JobExportRow,
    __doc__="One row of GET /api/export/jobs.json: the job, its 18 gains as columns (null before it succeeded).",
    **_nullable_floats(GAIN_NAMES))


class _Whose(_Public):
    """Whose an exported row is (``export.WHOSE``)."""

    job_id: int
    label: str
    algorithm: Algorithm
    seed: int
    tuning_scenario: str = Field(description="the tuning scenarios' names, '+'-joined (step+circle)")


class ConvergenceExportRowPublic(ConvergenceRowPublic, _Whose):
    """One row of GET /api/export/convergence.json: an iteration, with whose it is."""


class _EvaluationRow(_Public):
    scenario: NamedScenario
    wind: bool
    wind_seed: int | None = None
    diverged: bool
    exit_reason: FlightExit | None = Field(None, description="null for jobs stored before it was recorded")


# One evaluation flight's metrics (``metric_fields`` of /api/meta, each ``null`` where undefined:
# a step figure off a step, a diverged flight's value); the metric fields come from quadtune.names.
EvaluationRowPublic = create_model(
    "EvaluationRowPublic", __base__=_EvaluationRow, __doc__="One evaluation flight of a job's best gains.",
    **_nullable_floats(METRIC_FIELDS))


class TrajectoryPublic(_Public):
    """One stored flight (``quadtune.sim.trajectory.Trajectory``): N steps of 10 ms, N + 1 samples."""

    job_id: int
    scenario: NamedScenario
    wind: bool
    t: list[float] = Field(description="the N + 1 sample times, s")
    position: list[list[float]] = Field(description="N + 1 × [x, y, z], m")
    reference: list[list[float]] = Field(description="N + 1 × the reference [x, y, z], m")
    attitude: list[list[float]] = Field(description="N + 1 × [roll, pitch, yaw], rad")
    wind_force: list[list[float]] = Field(description="N × [Fx, Fy, Fz], N (held over each step)")
    control: list[list[float]] = Field(description="N × [U_z, U_phi, U_theta, U_psi]")
    diverged: bool


class ExperimentPublic(_Public):
    id: int
    name: str
    preset: str | None = None
    created_at: Timestamp | None = None
    config: dict[str, Any]
    job_ids: list[int]
    status_counts: dict[str, int]
    notes: str = Field("", description="free text (\"\" when none)")


class ExperimentDetailPublic(ExperimentPublic):
    """One experiment with its jobs (``POST /api/experiments``, ``GET /api/experiments/{id}``); the
    list and ``PATCH`` answer the experiment alone."""

    jobs: list[JobPublic]


# -- the comparison (``quadtune.comparison.compare``; docs/api.md "Comparison") ---------------------
# Non-finite numbers are ``null`` in the JSON (pydantic writes NaN/inf as null), hence ``float | None``.


class SampleValuePublic(_Public):
    job_id: int
    seed: int
    value: float | None = Field(description="null where undefined (a diverged flight, a step figure off a step)")


class SummaryPublic(_Public):
    """``quadtune.stats.summarize`` over the finite values, and every value in job order."""

    n: int = Field(description="how many values are finite")
    mean: float | None
    std: float | None
    best: float | None = Field(description="the minimum: every metric is lower-is-better")
    median: float | None
    worst: float | None
    values: list[SampleValuePublic]


class BestJobPublic(_Public):
    job_id: int
    seed: int
    gains: list[float]


class CostSummaryPublic(SummaryPublic):
    best_job: BestJobPublic = Field(description="the lowest cost (ties: lowest seed); its gains draw the figures")


class TunerInfoPublic(_Public):
    """One set-up of the comparison (``quadtune.setups``): its tuner part, its problem's label."""

    algorithm: str
    tuning_setup: str = Field(description="its problem's label (``problems[].label``), e.g. \"step · α 5\"")
    setup_key: str = Field("", description="a stable id of the whole set-up (configuration except the seed)")
    problem_key: str = Field("", description="a stable id of its problem (``problems[].key``)")
    population: int = 0
    iterations: int = 0
    budget: int = Field(0, description="objective evaluations of a run: population × iterations")
    hyper: dict[str, float] = Field(default_factory=dict)
    job_ids: list[int] = Field(default_factory=list, description="the jobs counted (repeats left out)")
    seeds: list[int] = Field(default_factory=list)


class ProblemPublic(_Public):
    """What a set-up minimised: every config field but the seed and the tuner's."""

    key: str
    label: str = Field(description="its scenario label, then what differs from the other problems")
    fields: dict[str, Any]
    tuners: list[str] = Field(description="the set-ups (``tuners``) tuned on it")


class DuplicatePublic(_Public):
    """A (set-up, seed) run more than once: the earliest job counts, the others do not."""

    setup: str
    setup_key: str
    seed: int
    kept: int
    dropped: list[int]


class NotComparablePublic(_Public):
    a: str
    b: str
    reason: str = Field(description="different problems (which fields) or different budgets")


class GroupPublic(_Public):
    """One tuner × evaluation scenario × wind."""

    tuner: str
    algorithm: str
    tuning_scenario: str
    scenario: str
    wind: bool
    job_ids: list[int]
    seeds: list[int]
    diverged: int = Field(description="how many of the group's flights diverged")
    metrics: dict[str, SummaryPublic] = Field(description="metric name (``metrics``) → its summary")
    paper: dict[str, float] = Field(description="the paper's value per metric ({} where it has none, and under wind)")


class MedianDiffPublic(_Public):
    diff: float | None = Field(description="median(a) − median(b)")
    hl: float | None = Field(None, description="the Hodges–Lehmann shift: the median of the differences aᵢ − bⱼ")
    low: float | None = Field(description="the Hodges–Lehmann interval (inverting the rank-sum test)")
    high: float | None
    confidence: float | None = Field(None, description="the level the interval reaches (0.95, or less with few seeds)")


class PairStatsPublic(_Public):
    """``quadtune.stats.compare_samples`` of tuner ``a`` against ``b`` (lower is better)."""

    a: str
    b: str
    p: float | None = Field(description="two-sided rank-sum p-value; null when undefined")
    n: list[int] = Field(description="finite values of a, of b")
    min_p: float | None = Field(description="the smallest p these sample sizes allow")
    warning: str | None = Field(None, description="set when n is too small for any p below 0.05")
    a_lower: float | None = Field(description="Vargha-Delaney A = P(a lower) + 1/2 P(tie)")
    magnitude: str
    median_diff: MedianDiffPublic


class MetricPairPublic(PairStatsPublic):
    scenario: str
    wind: bool
    metric: str


class DunnPairPublic(_Public):
    a: str
    b: str
    z: float
    p: float
    p_holm: float = Field(description="Holm-adjusted over the pairs of this test")


class KruskalPublic(_Public):
    """Three or more set-ups on one problem at one budget: Kruskal–Wallis, then Dunn's pairs."""

    problem: str
    budget: int
    metric: str = Field(description="\"cost\" (final J) or a metric name")
    scenario: str | None = Field(description="the flight's scenario (null for the cost)")
    wind: bool | None
    h: float
    p: float
    df: int
    n: dict[str, int]
    mean_ranks: dict[str, float]
    dunn: list[DunnPairPublic]


class FriedmanPublic(_Public):
    """Tuners across problems (the blocks) at one budget, on each set-up's median final J."""

    budget: int
    tuners: list[str]
    problems: list[str]
    values: list[list[float]] = Field(description="median final J, problems × tuners")
    chi2: float
    df: int
    p: float
    n_blocks: int
    k: int
    mean_ranks: dict[str, float] = Field(description="1 = best")
    cd: float = Field(description="Nemenyi's critical difference of mean ranks (Demšar 2006)")
    alpha: float
    cliques: list[list[str]] = Field(description="runs of tuners whose mean ranks differ by less than cd")


class EcdfPublic(_Public):
    evaluations: list[float]
    fraction: list[float] = Field(description="of (run, target) pairs reached within that many evaluations")


class AnytimeSetupPublic(_Public):
    runs: int
    evaluations: list[float] = Field(description="objective evaluations after each iteration")
    median: list[float | None] = Field(description="median over runs of the best J so far")
    q25: list[float | None]
    q75: list[float | None]
    hits: list[list[float | None]] = Field(description="per run, per target: evaluations at the first J ≤ target")
    ecdf: EcdfPublic
    ert: list[float | None] = Field(description="per target: expected running time (null: never reached)")
    successes: list[int] = Field(description="per target: runs that reached it")


class AnytimePublic(_Public):
    """Anytime performance on one problem (COCO / IOHprofiler style)."""

    problem: str
    j_best: float | None = Field(description="the best final J any compared run found on the problem")
    target_exponents: list[int]
    targets: list[float] = Field(description="J_best·(1 + 10^-k) for k in target_exponents")
    setups: dict[str, AnytimeSetupPublic]


class CurvePublic(_Public):
    job_id: int
    seed: int
    best_cost: list[float | None]
    mean_cost: list[float | None]
    evaluations: list[int] = Field(default_factory=list, description="objective evaluations after each iteration")


class ComparisonPublic(_Public):
    """Per-tuner statistics over seeds of the succeeded jobs named (docs/api.md, "Comparison")."""

    job_ids: list[int]
    tuners: list[str]
    tuner_info: dict[str, TunerInfoPublic]
    tuning_setups: list[str] = Field(description="the problems' labels")
    problems: list[ProblemPublic] = Field(default_factory=list)
    duplicates: list[DuplicatePublic] = Field(default_factory=list)
    not_comparable: list[NotComparablePublic] = Field(default_factory=list)
    metrics: list[str]
    groups: list[GroupPublic]
    pvalues: list[MetricPairPublic]
    cost: dict[str, CostSummaryPublic] = Field(description="tuner → its final best costs (eq. 6) over seeds")
    cost_pvalues: list[PairStatsPublic]
    kruskal: list[KruskalPublic] = Field(default_factory=list)
    friedman: list[FriedmanPublic] = Field(default_factory=list)
    anytime: list[AnytimePublic] = Field(default_factory=list)
    convergence: dict[str, list[CurvePublic]]


# -- analyses (``quadtune.stability``, ``quadtune.robustness``; docs/api.md "Analyses") ------------


class ModePublic(_Public):
    axis: str
    z: list[float] = Field(description="[re, im] of the discrete-time pole")
    s: list[float | None] = Field(description="[re, im] of s = ln(z)/dt; null where infinite")
    natural_frequency_rad_s: float | None
    damping_ratio: float


class MarginsPublic(_Public):
    """One loop's margins; infinite ones are null."""

    gain_margin: float | None
    gain_margin_db: float | None
    gain_margin_upper_db: float | None
    gain_margin_lower_db: float | None
    phase_margin_deg: float | None
    phase_crossover_rad_s: float | None
    gain_crossover_rad_s: float | None
    stability_margin: float | None


class StabilityPublic(_Public):
    """The closed loop at hover (``quadtune.stability.StabilityReport.to_dict``)."""

    stable: bool
    discrete: bool
    dt: float
    spectral_radius: float
    eigenvalues: list[list[float]] = Field(description="[re, im] of each pole z")
    unstable_axes: list[str]
    dominant: list[ModePublic]
    margins: dict[str, MarginsPublic] = Field(description="axis (x, y, z, phi, theta, psi) → its loop margins")
    states: list[str]


class RobustnessConfigPublic(_Public):
    """The study as asked for (``RobustnessCreate``, defaults filled in)."""

    scenario: str | dict[str, Any] = Field(description="a scenario name or spec")
    samples: int
    seed: int
    spread: float | dict[str, float]
    wind: bool


class WorstSamplePublic(_Public):
    index: int
    diverged: bool
    params: dict[str, float]
    wind_seed: int | None
    metrics: dict[str, float | None]


class QuantilesPublic(_Public):
    """``quadtune.robustness.QUANTILES`` of one metric over the samples that define it (null: none does)."""

    q05: float | None
    q25: float | None
    q50: float | None
    q75: float | None
    q95: float | None


class RobustnessSummaryPublic(_Public):
    scenario: str
    samples: int
    seed: int
    spread: dict[str, float] = Field(description="parameter → half-width of its uniform factor")
    wind: bool
    success_rate: float | None
    quantiles: dict[str, QuantilesPublic] = Field(description="metric (rmse, mae, iae, itae) → its quantiles")
    worst: WorstSamplePublic


class RobustnessDataPublic(_Public):
    metrics: dict[str, list[float | None]] = Field(description="metric → one value per sample (null where undefined)")
    diverged: list[bool]
    params: list[dict[str, float]]
    wind_seeds: list[int | None]


class AnalysisPublic(_Public):
    """One robustness study, without its per-sample data."""

    id: int
    job_id: int
    kind: str = Field(description="robustness")
    status: JobStatus = Field(description="queued | running | succeeded | failed (a study is never cancelled)")
    config: RobustnessConfigPublic
    summary: RobustnessSummaryPublic | None = Field(description="once it succeeded")
    error: str | None
    code_version: str | None
    created_at: Timestamp | None
    finished_at: Timestamp | None


class AnalysisDataPublic(AnalysisPublic):
    """One robustness study with every sample's metrics, parameters and wind seed."""

    data: RobustnessDataPublic | None = Field(description="once it succeeded")


class CrosscheckConfigPublic(_Public):
    """The cross-check as asked for (``CrosscheckCreate``, defaults filled in)."""

    sim: str
    mode: str = Field(description="ideal | full")
    scenario: str | dict[str, Any] = Field(description="a scenario name or spec")
    duration: float | None
    wind_seed: int | None


class CrosscheckFlightPublic(_Public):
    """One flight of a cross-check (``quadtune.external.FlightSummary``)."""

    survived: bool
    exit_reason: str = Field(description="completed | non_finite | tilt | too_far")
    exit_time_s: float
    rmse: float
    mae: float
    iae: float
    itae: float
    saturated_fraction: float | None = Field(description="steps with a rotor past its limits (null: no rotors)")


class CrosscheckSummaryPublic(_Public):
    """``quadtune.external.CrosscheckResult.to_dict()``."""

    sim: str
    mode: str
    scenario: dict[str, Any]
    duration: float
    dt: float
    wind: dict[str, Any] | None
    params: dict[str, Any]
    gains: list[float]
    rotorpy: CrosscheckFlightPublic
    quadtune: CrosscheckFlightPublic = Field(description="quadtune's own prediction of the same flight")
    max_gap_m: float
    rmse_ratio: float | None = Field(description="RotorPy / quadtune RMSE when both survived")
    itae_ratio: float | None
    wall_s: float
    simulator_version: str


class CrosscheckPublic(_Public):
    """One cross-check of a job's best gains."""

    id: int
    job_id: int
    kind: str = Field(description="crosscheck")
    status: str = Field(description="queued | running | succeeded | failed")
    config: CrosscheckConfigPublic
    summary: CrosscheckSummaryPublic | None = Field(description="once it succeeded")
    error: str | None
    code_version: str | None
    created_at: str | None
    finished_at: str | None


class TransferRowPublic(_Public):
    """One algorithm × tuning set-up × model of the transfer table (``quadtune.transfer.TransferRow``)."""

    algorithm: str
    setup: str
    model: str
    seeds: int = Field(description="jobs (seeds) flown in RotorPy's full model")
    survived: int
    survival: float
    rmse_ratio_median: float | None = Field(description="RotorPy / quadtune RMSE over the survivors")
    rmse_ratio_max: float | None
    itae_ratio_median: float | None
    itae_ratio_max: float | None
    failures: dict[str, int] = Field(description="exit reason → how many of the seeds met it")


class TransferFlightPublic(_Public):
    job_id: int | None
    algorithm: str
    setup: str
    model: str
    seed: int
    survived: bool
    exit_reason: str
    rmse_ratio: float | None
    itae_ratio: float | None


class TransferMissingPublic(_Public):
    job_id: int
    scenario: str | dict[str, Any] = Field(description="the scenario (name or spec) its full-mode cross-check "
                                                       "should fly: its first tuning scenario")


class TransferPublic(_Public):
    """``GET /api/compare/transfer``: the table, the flights it was drawn from, and the jobs that
    have no full-mode cross-check of their set-up's scenario yet."""

    rows: list[TransferRowPublic]
    flights: list[TransferFlightPublic]
    missing: list[TransferMissingPublic]


class JobAnalysesPublic(_Public):
    """A job's stored analyses: its stability, its robustness studies (without their data) and its
    RotorPy cross-checks."""

    job_id: int
    stability: StabilityPublic | None = Field(description="null before the job succeeded")
    robustness: list[AnalysisPublic]
    crosschecks: list[CrosscheckPublic]


class InfoPublic(_Public):
    name: str
    version: str
    code_version: str
    engine_version: int = Field(description="the engine version new jobs are made with (the version of the numbers)")
    workers: int | None = None
    viser_url: str | None = None
    database: str
    token_required: bool
    executor: str = Field(description="local (the worker pool) or dask (--dask-scheduler)")
    threads: int | None = Field(None, description="numba threads in all")
    dask_scheduler: str | None = Field(None, description="the Dask scheduler's address (null: local)")
    executor_connected: bool = Field(description="false while the Dask scheduler is unreachable")


class JobStatusesPublic(_Public):
    """quadtune.store.status.JobStatus and its groups: the dashboard takes its status list from here."""

    all: list[JobStatus] = Field(description="every job status, in life-cycle order")
    finished: list[JobStatus] = Field(description="statuses a job does not leave (unless deleted)")
    active: list[JobStatus] = Field(description="waiting for or holding a worker (cancel applies)")
    retryable: list[JobStatus] = Field(description="statuses that retry accepts")


class AlgorithmMetaPublic(_Public):
    defaults: dict[str, float] = Field(description="its hyper-parameters' defaults")


class LimitsPublic(_Public):
    """The budgets a submission must keep (docs/api.md "Info and form metadata")."""

    population_min: int
    population_max: int
    iterations_min: int
    iterations_max: int
    budget_max: int = Field(description="population × iterations")
    seeds_max: int
    wind_seeds_max: int
    batch_jobs_max: int
    flight_seconds_max: float
    max_body_bytes: int


class JobDefaultsPublic(_Public):
    algorithm: Algorithm
    scenario: NamedScenario
    population: int
    iterations: int
    seed: int
    alpha: float
    wind_seeds: list[int]


class PresetPublic(_Public):
    algorithms: list[Algorithm]
    scenarios: list[NamedScenario]
    population: int
    iterations: int
    seeds: list[int]


class RobustnessDefaultsPublic(_Public):
    samples: int
    spread: float | dict[str, float]
    scenario: NamedScenario
    wind: bool


class RobustnessFormPublic(_Public):
    defaults: RobustnessDefaultsPublic
    samples_max: int
    spread_max: float


class CrosscheckDefaultsPublic(_Public):
    sim: str
    mode: str
    scenario: NamedScenario
    duration: float | None = None
    wind_seed: int | None = None


class CrosscheckFormPublic(_Public):
    defaults: CrosscheckDefaultsPublic
    modes: list[str]
    duration_max: float
    unavailable: str | None = Field(None, description="null, or why this service cannot fly RotorPy")


class MetaPublic(_Public):
    algorithms: dict[str, AlgorithmMetaPublic] = Field(description="tuner name → its hyper-parameters' defaults")
    scenarios: list[NamedScenario]
    paper_scenarios: list[NamedScenario]
    gain_names: list[str]
    lower_bounds: list[float]
    upper_bounds: list[float]
    metric_fields: list[str]
    job_statuses: JobStatusesPublic
    limits: LimitsPublic
    defaults: JobDefaultsPublic
    presets: dict[str, PresetPublic]
    robustness: RobustnessFormPublic = Field(description="the robustness study form")
    crosscheck: CrosscheckFormPublic = Field(description="the cross-check form")
    dt: float = Field(description="the simulation step, s")
    scenario_durations: dict[str, float] = Field(description="named scenario → its flight length, s")
    palette: list[str] = Field(description="plot colours (#rrggbb), in order")
    algorithm_colours: dict[str, str] = Field(description="tuner → its plot colour")


class ViewerSelectionPublic(_Public):
    jobs: list[int]
    scenario: str | None = None
    wind: bool


class EstimatePublic(_Public):
    """The service's measured speed (``quadtune.jobs.estimate``): a job is estimated at
    ``overhead_s + flight_seconds / flight_seconds_per_s``, ``workers`` jobs at a time."""

    flight_seconds_per_s: float
    overhead_s: float
    workers: int
    measured_jobs: int
    source: str


class ViewerInfoPublic(_Public):
    enabled: bool
    port: int | None = None
    url: str | None = None
    embed_url: str | None = None
    selection_path: str
    instance: str | None = Field(None, description="changes whenever the service restarts (null: viewer off)")
    selection: ViewerSelectionPublic | None = Field(None, description="what the ``tab`` shows now (null: none)")


def _err(description: str, model: type[BaseModel] = ErrorPublic) -> dict:
    return {"model": model, "description": description}


ERRORS: dict[int, dict] = {
    400: _err("the request could not be read (malformed JSON, a bad Content-Length)"),
    401: _err("a token is configured and this request lacks it (state-changing requests only)"),
    403: _err("a state-changing request from another site (Origin, Sec-Fetch-Site)"),
    404: _err("no such job, experiment, trajectory or analysis"),
    409: _err("the command does not fit the job's state"),
    413: _err("the request body is over the limit (limits.max_body_bytes of /api/meta)"),
    415: _err("a state-changing request whose body is not JSON"),
    421: _err("the Host header names a host this service does not serve (--allowed-host)"),
    422: _err("a field or parameter is invalid; loc names it", ValidationErrorPublic),
    503: _err("the store cannot write (a full disk, a read-only folder): the reason in detail"),
}
READ = (400, 421, 422, 503)
WRITE = (*READ, 401, 403, 413, 415)


def responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """The ``responses=`` of a route: these error statuses documented with their models."""
    return {s: ERRORS[s] for s in sorted(set(statuses))}


CSV: dict[int | str, dict[str, Any]] = {200: {
    "content": {"text/csv": {"schema": {"type": "string"}}},
    "description": "the rows as CSV, a header row first"}}


def json_responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """Like ``responses`` for a route whose success is not JSON (an HTML page): its errors still are.
    FastAPI would document a ``model`` under the route's own media type (text/html), so these
    name the models' components by ``$ref`` under application/json (ErrorPublic and
    ValidationErrorPublic are components: every JSON route documents them)."""
    return {st: {"description": ERRORS[st]["description"],
                 "content": {"application/json": {"schema": {
                     "$ref": f"#/components/schemas/{ERRORS[st]['model'].__name__}"}}}}
            for st in sorted(set(statuses))}


class MetricsExportRowPublic(EvaluationRowPublic, _Whose):
    """One row of GET /api/export/metrics.json: an evaluation flight, with whose it is."""
