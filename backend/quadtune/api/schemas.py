"""Request bodies with their limits (docs/api.md). Each check sits on the field it is about, so a
422 names that field in ``loc``.

Every body is strict (``"population": "10"`` or ``"duration": true`` is a 422, not a coercion) and
takes finite numbers only (NaN, Infinity and 1e400 are 422s): nothing that passes here can break a
worker, the results insert or a later JSON export.
"""

from __future__ import annotations

from enum import Enum, StrEnum
from typing import TYPE_CHECKING, Annotated, Any, Literal, Union

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    PlainSerializer,
    Strict,
    Tag,
    ValidationInfo,
    create_model,
    field_validator,
    model_validator,
)

from quadtune.api.validation import printable, subfield_error
from quadtune.control import GAIN_NAMES, LOWER_BOUNDS, UPPER_BOUNDS
from quadtune.defaults import (
    REQUIRE_STABLE,
    ROBUSTNESS_SAMPLES,
    ROBUSTNESS_SCENARIO,
    ROBUSTNESS_SPREAD,
    SCENARIO,
    SEED,
)
from quadtune.errors import ConfigError
from quadtune.jobs.config import (
    BATCH_JOBS_MAX,
    BUDGET_MAX,
    DEFAULTS,
    ITERATIONS_MAX,
    ITERATIONS_MIN,
    PAPER_PRESET,
    POPULATION_MAX,
    POPULATION_MIN,
    SEEDS_MAX,
    WIND_SEEDS_MAX,
)
from quadtune.optim import OPTIMIZERS
from quadtune.optim.base import validate_hyper
from quadtune.rules import (
    DURATION_MIN,
    GAIN_BOUND_MAX,
    GAIN_MARGIN_FLOOR_MAX_DB,
    PHASE_MARGIN_FLOOR_MAX_DEG,
    SEED_MAX,
    bounds_errors,
    gain_bound_errors,
    repeated_errors,
    text_errors,
)
from quadtune.scenarios import SCENARIOS, get_scenario
from quadtune.scenarios.base import PARAM_ABS_MAX, POINTS_MAX, parameter_shapes
from quadtune.store.models import ID_MAX

N = len(GAIN_NAMES)
HYPER_KEYS_MAX = 20

if TYPE_CHECKING:  # built from the registries at run time; plain names to the type checker
    Algorithm = str
    NamedScenario = str
else:
    # Named enums (one OpenAPI component each, so a generated client has one Algorithm type), built
    # from the registries that are their one home. StrEnum members are their values (``"fpa"``).
    Algorithm = StrEnum("Algorithm", {name: name for name in OPTIMIZERS}, module=__name__)
    Algorithm.__doc__ = "A tuner (quadtune.optim.OPTIMIZERS)."
    NamedScenario = StrEnum("NamedScenario", {name: name for name in SCENARIOS}, module=__name__)
    NamedScenario.__doc__ = "A scenario by name, with its default parameters (quadtune.scenarios.SCENARIOS)."


def _plain(value: Any) -> Any:
    """An enum member as its plain value: configs, rows and labels hold ``"fpa"``, not a member of
    a class built here (a worker process unpickling one would import the API)."""
    return str(value.value) if isinstance(value, Enum) else value


# The bodies are strict, and a strict enum field takes only enum members from Python: FastAPI
# validates the parsed JSON as Python, so these are lax (the values, ``"fpa"``, and nothing else).
# The schema names the enum; the value kept is the plain string.
AlgorithmName = Annotated[Algorithm, Strict(False), AfterValidator(_plain), PlainSerializer(_plain, return_type=str)]
ScenarioName = Annotated[NamedScenario, Strict(False), AfterValidator(_plain),
                         PlainSerializer(_plain, return_type=str)]
Seed = Annotated[int, Field(ge=0, le=SEED_MAX)]
HYPER_KEY_MAX = 40


def _gain_bound(v: float) -> float:
    if problems := gain_bound_errors(v, "a gain's search bound"):
        raise ValueError(problems[0])
    return v


def _line(v: str) -> str:
    if problems := text_errors(v, "the text"):
        raise ValueError(problems[0])
    return v


def _lines(v: str) -> str:
    if problems := text_errors(v, "the text", multiline=True):
        raise ValueError(problems[0])
    return v


# Every text field of a body is one of these two (rules.text_errors): a lone surrogate or a
# non-character is a 422 naming the field, never a row that breaks each later read.
Line = Annotated[str, AfterValidator(_line)]
Lines = Annotated[str, AfterValidator(_lines)]
HyperKey = Annotated[str, Field(max_length=HYPER_KEY_MAX), AfterValidator(_line)]
# A search bound of a PID gain: [0, GAIN_BOUND_MAX], with a sentence when not (rules.gain_bound_errors)
Bound = Annotated[float, AfterValidator(_gain_bound),
                  Field(json_schema_extra={"minimum": 0, "maximum": GAIN_BOUND_MAX})]


def _wind_seeds_field() -> Any:
    return Field(default_factory=list, max_length=WIND_SEEDS_MAX, json_schema_extra={"uniqueItems": True})


def _distinct(values: list[int], name: str) -> list[int]:
    if problems := repeated_errors(values, name):
        raise ValueError(problems[0])
    return values


# -- scenario specs: one model per scenario type, from its dataclass ------------------------------
_Number = Annotated[float, Field(ge=-PARAM_ABS_MAX, le=PARAM_ABS_MAX)]
_Vector3 = Annotated[list[_Number], Field(min_length=3, max_length=3)]
SHAPE_TYPES: dict[str, Any] = {
    "number": _Number, "vector3": _Vector3,
    "numbers": Annotated[list[_Number], Field(min_length=2, max_length=POINTS_MAX)],
    "vectors3": Annotated[list[_Vector3], Field(min_length=2, max_length=POINTS_MAX)],
}


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


def _spec_model(name: str, cls: type) -> type[BaseModel]:
    """``{"type": name, **its parameters}`` with the dataclass's defaults: a named component
    (``HelixScenario``...) that every body and answer holding a spec shares by ``$ref``."""
    defaults = cls().to_dict()
    fields: dict[str, Any] = {"type": (Literal[name], ...)}
    fields.update({k: (SHAPE_TYPES[shape], defaults[k]) for k, shape in parameter_shapes(cls).items()})
    return create_model(f"{name.capitalize()}Scenario", __base__=_Spec, __doc__=cls.__doc__, **fields)


SCENARIO_SPECS: dict[str, type[BaseModel]] = {name: _spec_model(name, cls) for name, cls in SCENARIOS.items()}
NAME_TAG = "name"  # the branch of a scenario given by name
_NOT_A_SCENARIO = (f"a scenario is a name ({', '.join(SCENARIOS)}) or an object whose \"type\" is one of them, "
                   "with that type's parameters")


def _spec_tag(value: Any) -> str | None:
    """Which branch validates a scenario: a string is a name, an object its ``type``'s spec. So a
    422 names the spec's field under its type (``["body", "scenario", "circle", "radius"]``), not
    every branch the value failed."""
    if isinstance(value, str):
        return NAME_TAG
    if isinstance(value, dict):
        kind = value.get("type")
        return kind if isinstance(kind, str) else None
    return None


def spec_value(spec: Any) -> str | dict[str, Any]:
    """A validated name or spec as the engine takes it: the name, or the spec's given fields."""
    if isinstance(spec, BaseModel):
        return spec.model_dump(exclude_unset=True)
    return spec


def _check_scenario(spec: Any) -> str | dict[str, Any]:
    """The spec's meaning, checked by ``get_scenario`` (the one home of what a spec may hold: times
    increasing, a positive radius...); the body keeps the plain name or dict."""
    value = spec_value(spec)
    try:
        get_scenario(value)
    except (ValueError, TypeError) as exc:  # the message may quote the spec: printable (pydantic fails on a surrogate)
        raise ValueError(printable(str(exc))) from None
    return value


# A scenario name or a spec: typed by the models above (the schema, and pydantic's shape checks),
# then ``_check_scenario``; the body holds it as ``str | dict`` (what ``normalize_config`` takes).
if TYPE_CHECKING:
    ScenarioSpec = str | dict[str, Any]
    ScenarioSpecModel = BaseModel
else:
    ScenarioSpecModel = Annotated[Union[tuple(Annotated[m, Tag(n)] for n, m in SCENARIO_SPECS.items())],  # noqa: UP007
                                  Discriminator(_spec_tag, custom_error_type="scenario",
                                                custom_error_message=_NOT_A_SCENARIO)]
    ScenarioSpec = Annotated[
        Union[(Annotated[ScenarioName, Tag(NAME_TAG)], *(Annotated[m, Tag(n)] for n, m in SCENARIO_SPECS.items()))],  # noqa: UP007
        Discriminator(_spec_tag, custom_error_type="scenario", custom_error_message=_NOT_A_SCENARIO),
        AfterValidator(_check_scenario), PlainSerializer(lambda v: v, return_type=Any)]


def _check_hyper(algorithm: str | None, hyper: dict[str, float], *where: str) -> None:
    """``validate_hyper``'s rule; an error about one hyper-parameter names it in the 422's loc
    (after ``where``: an experiment's algorithm key)."""
    if algorithm is None:
        return
    try:
        validate_hyper(OPTIMIZERS[algorithm], hyper)
    except ConfigError as exc:
        if exc.field is None:  # e.g. it names unknown keys
            raise ValueError(printable(str(exc))) from None
        raise subfield_error(printable(str(exc)), *where, exc.field) from None


def _check_bounds(lower: list[float] | None, upper: list[float] | None) -> None:
    """lower < upper per gain; a side not given is Table 2's default, so one side alone is checked too."""
    lo = list(LOWER_BOUNDS) if lower is None else lower
    up = list(UPPER_BOUNDS) if upper is None else upper
    problems = bounds_errors(lo, up, GAIN_NAMES)
    if problems:
        raise ValueError(problems[0])


def _check_budget(population: int | None, iterations: int) -> None:
    if population is not None and population * iterations > BUDGET_MAX:
        raise ValueError(f"population × iterations = {population * iterations} exceeds the limit {BUDGET_MAX}")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)

    @field_validator("iterations", check_fields=False)
    @classmethod
    def _budget(cls, v: int, info: ValidationInfo) -> int:
        """population × iterations within BUDGET_MAX, reported on ``iterations``."""
        _check_budget(info.data.get("population"), v)
        return v

    @field_validator("upper", check_fields=False)
    @classmethod
    def _bounds(cls, v: list[float] | None, info: ValidationInfo) -> list[float] | None:
        """Optional search-space bounds (18 each, Table 2 by default), checked on ``upper``."""
        if "lower" in info.data:  # else ``lower`` itself failed and has its own error
            _check_bounds(info.data["lower"], v)
        return v


def _stability_fields() -> tuple[Any, Any, Any]:
    """Stability-aware tuning's fields (docs/engine.md, "Stability-aware tuning"), one definition
    for jobs and experiments."""
    return (
        Field(REQUIRE_STABLE, description="reject, unflown, every candidate unstable at hover (false: the "
                                          "paper's plain eq. 6)"),
        Field(None, ge=0, le=GAIN_MARGIN_FLOOR_MAX_DB,
              description="also reject stable candidates with less gain margin, up or down, in any loop (dB)"),
        Field(None, ge=0, le=PHASE_MARGIN_FLOOR_MAX_DEG,
              description="also reject stable candidates with less phase margin in any loop (degrees)"),
    )


def stability_fields(body: JobCreate | ExperimentCreate) -> dict[str, Any]:
    """The stability-aware tuning keywords of ``normalize_config`` from a job or experiment body."""
    return {"require_stable": body.require_stable, "min_gain_margin_db": body.min_gain_margin_db,
            "min_phase_margin_deg": body.min_phase_margin_deg}


def _population():
    return Field(DEFAULTS["population"], ge=POPULATION_MIN, le=POPULATION_MAX)


def _iterations():
    return Field(DEFAULTS["iterations"], ge=ITERATIONS_MIN, le=ITERATIONS_MAX, validate_default=True)


def _bounds_field(upper: bool = False):
    return Field(None, min_length=N, max_length=N, validate_default=upper,  # type: ignore[call-overload]
                 description="18 gains' search bounds (Table 2 when not given)")


def _positive(upper: float, default: float | None = None, ge: float | None = None):
    if ge is not None:
        return Field(default, ge=ge, le=upper)
    return Field(default, gt=0, le=upper)


class RotorSpec(_Strict):
    """``quadtune.RotorParams`` over REST (docs/api.md, "vehicle"; docs/engine.md, "Rotors and motors")."""

    layout: Literal["+", "x"] = "+"
    thrust_coefficient: float = _positive(1.0, 5.57e-06)
    drag_torque_coefficient: float = _positive(1.0, 1.36e-07)
    thrust_to_weight: float = _positive(20.0, 2.0)
    thrust_max: float | None = Field(None, gt=0, le=10_000)
    motor_time_constant: float = _positive(1.0, 0.03, ge=0)
    rotor_drag: float = _positive(1.0, 0.0, ge=0)


class VehicleSpec(_Strict):
    """``quadtune.QuadParams`` over REST: Table 1 (the defaults) and the model's choices; a vehicle
    that cannot hover is a 422 on ``vehicle``."""

    m: float = _positive(100.0, 1.0)
    L: float = _positive(10.0, 0.25)
    g: float = _positive(100.0, 9.81)
    Ix: float = _positive(100.0, 0.02)
    Iy: float = _positive(100.0, 0.02)
    Iz: float = _positive(100.0, 0.04)
    Kx: float = _positive(100.0, 0.1, ge=0)
    Ky: float = _positive(100.0, 0.1, ge=0)
    Kz: float = _positive(100.0, 0.2, ge=0)
    c_min: float = _positive(1.0, 0.1)
    attitude_input: Literal["lever", "torque"] = "lever"
    dynamics: Literal["paper", "rigid-body"] = "paper"
    rotors: RotorSpec | None = None

    @model_validator(mode="after")
    def _hovers(self) -> VehicleSpec:
        from quadtune.model.params import QuadParams

        QuadParams.from_dict(self.model_dump())  # ConfigError (a ValueError) → 422 on ``vehicle``
        return self


class JobCreate(_Strict):
    algorithm: AlgorithmName = DEFAULTS["algorithm"]
    scenario: ScenarioSpec = DEFAULTS["scenario"]
    scenarios: list[ScenarioSpec] | None = Field(None, min_length=1, max_length=10)
    population: int = _population()
    iterations: int = _iterations()
    seed: Seed = DEFAULTS["seed"]
    wind_seeds: list[Seed] = _wind_seeds_field()
    alpha: float = Field(DEFAULTS["alpha"], ge=0, le=1e6)
    duration: float | None = Field(None, ge=DURATION_MIN, le=120)
    require_stable: bool = _stability_fields()[0]
    min_gain_margin_db: float | None = _stability_fields()[1]
    min_phase_margin_deg: float | None = _stability_fields()[2]
    hyper: dict[HyperKey, float] = Field(default_factory=dict, max_length=HYPER_KEYS_MAX)
    lower: list[Bound] | None = _bounds_field()
    upper: list[Bound] | None = _bounds_field(upper=True)
    label: Line | None = Field(None, max_length=200)
    experiment_id: Annotated[int, Field(ge=1, le=ID_MAX)] | None = None
    vehicle: VehicleSpec | None = Field(None, description="the vehicle and its model (default: the paper's)")

    _winds = field_validator("wind_seeds")(classmethod(lambda cls, v: _distinct(v, "wind_seeds")))

    @field_validator("hyper")
    @classmethod
    def _hyper(cls, v: dict[str, float], info: ValidationInfo) -> dict[str, float]:
        _check_hyper(info.data.get("algorithm"), v)
        return v

    def tuning_scenarios(self) -> list[str | dict[str, Any]]:
        return list(self.scenarios) if self.scenarios else [self.scenario]


class ExperimentCreate(_Strict):
    name: Line = Field("experiment", min_length=1, max_length=200)
    preset: Literal["paper"] | None = None
    algorithms: list[AlgorithmName] = Field(default_factory=lambda: ["fpa", "pso"], min_length=1,
                                            max_length=len(OPTIMIZERS))
    seeds: list[Seed] = Field(default_factory=lambda: [0], min_length=1, max_length=SEEDS_MAX)
    scenarios: list[ScenarioSpec] = Field(default_factory=lambda: [DEFAULTS["scenario"]], min_length=1,
                                          max_length=10)
    population: int = _population()
    iterations: int = _iterations()
    wind_seeds: list[Seed] = _wind_seeds_field()
    alpha: float = Field(DEFAULTS["alpha"], ge=0, le=1e6)
    duration: float | None = Field(None, ge=DURATION_MIN, le=120)
    require_stable: bool = _stability_fields()[0]
    min_gain_margin_db: float | None = _stability_fields()[1]
    min_phase_margin_deg: float | None = _stability_fields()[2]
    hyper: dict[AlgorithmName, dict[HyperKey, float]] = Field(default_factory=dict)
    lower: list[Bound] | None = _bounds_field()
    upper: list[Bound] | None = _bounds_field(upper=True)
    vehicle: VehicleSpec | None = Field(None, description="the vehicle and its model (default: the paper's)")

    @model_validator(mode="before")
    @classmethod
    def _preset(cls, data):
        """``preset: paper`` fills Table 2's protocol; explicitly given fields win."""
        if isinstance(data, dict) and data.get("preset") == "paper":
            data = {**PAPER_PRESET, "name": "paper reproduction", **data}
        return data

    @field_validator("seeds")
    @classmethod
    def _seeds(cls, v: list[int]) -> list[int]:
        if len(set(v)) != len(v):
            raise ValueError("seeds must be distinct")
        return v

    _winds = field_validator("wind_seeds")(classmethod(lambda cls, v: _distinct(v, "wind_seeds")))

    @field_validator("scenarios")
    @classmethod
    def _scenarios(cls, v: list, info: ValidationInfo) -> list:
        n = len(info.data.get("algorithms") or [1]) * len(info.data.get("seeds") or [1]) * len(v)
        if n > BATCH_JOBS_MAX:
            raise ValueError(f"the batch would make {n} jobs; the limit is {BATCH_JOBS_MAX}")
        return v

    @field_validator("hyper")
    @classmethod
    def _hyper(cls, v: dict[str, dict[str, float]], info: ValidationInfo) -> dict[str, dict[str, float]]:
        for alg, params in v.items():
            _check_hyper(alg, params, alg)
        return v


STUDY_SAMPLES_MAX = 2000  # a 30-s study of 2,000 vehicles is about 10 s of CPU on 2 cores
SPREAD_MAX = 0.9  # a factor U(1 − s, 1 + s) must stay clearly positive


class RobustnessCreate(_Strict):
    """A Monte Carlo robustness study of a job's best gains (``quadtune.robustness``)."""

    scenario: ScenarioSpec = ROBUSTNESS_SCENARIO
    samples: int = Field(ROBUSTNESS_SAMPLES, ge=1, le=STUDY_SAMPLES_MAX)
    seed: Seed = SEED
    spread: (Annotated[float, Field(ge=0, le=SPREAD_MAX)]
             | dict[str, Annotated[float, Field(ge=0, le=SPREAD_MAX)]]) = ROBUSTNESS_SPREAD
    wind: bool = True

    @field_validator("spread")
    @classmethod
    def _spread(cls, v):
        from quadtune.analysis.robustness import PERTURBED

        if isinstance(v, dict):
            unknown = sorted(set(v) - set(PERTURBED))
            if unknown:
                raise ValueError(printable(f"unknown parameter(s) {', '.join(unknown)}; known: {', '.join(PERTURBED)}"))
        return v


CROSSCHECK_DURATION_MAX = 60.0  # s: a RotorPy flight is ~0.25 s of CPU per flown second


class CrosscheckCreate(_Strict):
    """A cross-check of a job's best gains in RotorPy (``quadtune.crosscheck``)."""

    sim: Literal["rotorpy"] = "rotorpy"
    mode: Literal["ideal", "full"] = "full"
    scenario: ScenarioSpec = SCENARIO
    duration: float | None = Field(None, ge=0.05, le=CROSSCHECK_DURATION_MAX, validate_default=True,
                                   description="seconds of flight (default: the scenario's duration)")
    wind_seed: Seed | None = Field(None, description="fly under this wind realisation (default: no wind)")

    _scen = field_validator("scenario")(classmethod(lambda cls, v: _check_scenario(v)))

    @field_validator("duration")
    @classmethod
    def _short_enough(cls, v: float | None, info: ValidationInfo) -> float | None:
        """A scenario whose default duration is past the limit needs an explicit, shorter one."""
        scenario = info.data.get("scenario")
        if v is None and scenario is not None:
            default = get_scenario(scenario).default_duration
            if default > CROSSCHECK_DURATION_MAX:
                raise ValueError(f"a cross-check flies at most {CROSSCHECK_DURATION_MAX:g} s and this scenario's "
                                 f"default is {default:g} s: give a shorter duration")
        return v

TAG_MAX = 40
TAGS_MAX = 20
NOTES_MAX = 10_000


class JobUpdate(_Strict):
    """``PATCH /api/jobs/{id}``: what may change after submission (None: leave as it is)."""

    label: Line | None = Field(None, max_length=200)
    tags: list[Line] | None = Field(None, max_length=TAGS_MAX)
    notes: Lines | None = Field(None, max_length=NOTES_MAX)

    @field_validator("tags")
    @classmethod
    def _tags(cls, v: list[str] | None) -> list[str] | None:
        """Trimmed, non-empty, short, each once (first spelling kept)."""
        if v is None:
            return None
        out: list[str] = []
        for tag in (t.strip() for t in v):
            if not tag:
                raise ValueError("a tag may not be empty")
            if len(tag) > TAG_MAX or "," in tag:
                raise ValueError(f"a tag is at most {TAG_MAX} characters, without commas")
            if tag.lower() not in (t.lower() for t in out):
                out.append(tag)
        return out


class ExperimentUpdate(_Strict):
    """``PATCH /api/experiments/{id}``: rename it or set its notes (None: leave as it is)."""

    name: Line | None = Field(None, min_length=1, max_length=200)
    notes: Lines | None = Field(None, max_length=NOTES_MAX)
