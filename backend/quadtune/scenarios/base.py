"""References r(t) and their rates r_dot(t); the paper's three (eq. 10–12) and user-defined ones.

A scenario is a small frozen dataclass with a ``reference(t)`` method returning positions and
velocities as (N, 3) arrays. References depend only on time, so they are computed once with numpy
and handed to the kernel.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import ClassVar, get_type_hints

import numpy as np

from quadtune.errors import ConfigError
from quadtune.rules import DURATION_MIN


@dataclass(frozen=True)
class Scenario:
    """Base of all scenarios. ``kind`` decides how overshoot is measured (docs/engine.md, "objective"): for a
    ``step`` the largest excursion past the set-point in the step's direction, for a
    ``trajectory`` the largest absolute error."""

    type: ClassVar[str] = "scenario"
    kind: ClassVar[str] = "trajectory"
    default_duration: ClassVar[float] = 30.0
    # parameters that must be > 0: a circle of radius 0 is a hover, and of radius −1 the same circle
    # flown from the opposite side — a spec that means something else than it says
    positive: ClassVar[tuple[str, ...]] = ()

    def __post_init__(self):
        for name in self.positive:
            if not getattr(self, name) > 0:
                raise ConfigError(f"scenario {self.type!r}: {name} must be positive, not {getattr(self, name):g}")

    def reference(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
        raise NotImplementedError

    @property
    def name(self) -> str:
        return self.type

    def step_direction(self) -> np.ndarray:
        """Per axis: +1/−1 for the direction of a step, 0 where overshoot is max |e|."""
        return np.zeros(3)

    def to_dict(self) -> dict:
        """A JSON spec that ``get_scenario`` turns back into an equal scenario."""
        data = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}
        return {"type": self.type, **data}


@dataclass(frozen=True)
class Step(Scenario):
    """eq. 10: a step to (1, 0.5, 1) m at t = 0 from the zero initial state, 10 s (docs/engine.md, "durations")."""

    type: ClassVar[str] = "step"
    kind: ClassVar[str] = "step"
    default_duration: ClassVar[float] = 10.0
    target: tuple[float, float, float] = (1.0, 0.5, 1.0)

    def reference(self, t):
        pos = np.broadcast_to(np.asarray(self.target, float), (len(t), 3)).copy()
        return pos, np.zeros((len(t), 3))

    def step_direction(self):
        return np.sign(np.asarray(self.target, float))


@dataclass(frozen=True)
class Circle(Scenario):
    """eq. 11: x = R cos(w t), y = R sin(w t), z = h with R = 1 m, w = 0.5 rad/s, h = 1 m."""

    type: ClassVar[str] = "circle"
    positive: ClassVar[tuple[str, ...]] = ("radius",)
    radius: float = 1.0
    omega: float = 0.5
    altitude: float = 1.0

    def reference(self, t):
        r, w = self.radius, self.omega
        pos = np.stack([r * np.cos(w * t), r * np.sin(w * t), np.full_like(t, self.altitude)], axis=1)
        vel = np.stack([-r * w * np.sin(w * t), r * w * np.cos(w * t), np.zeros_like(t)], axis=1)
        return pos, vel


@dataclass(frozen=True)
class Lemniscate(Scenario):
    """eq. 12, Bernoulli's lemniscate: x = R cos(wt)/(1 + sin²(wt)), y = R cos(wt) sin(wt)/(1 + sin²(wt)),
    z = h with R = 1 m, w = 0.25 rad/s, h = 1 m."""

    type: ClassVar[str] = "lemniscate"
    positive: ClassVar[tuple[str, ...]] = ("radius",)
    radius: float = 1.0
    omega: float = 0.25
    altitude: float = 1.0

    def reference(self, t):
        r, w = self.radius, self.omega
        s, c = np.sin(w * t), np.cos(w * t)
        d = 1.0 + s * s
        pos = np.stack([r * c / d, r * c * s / d, np.full_like(t, self.altitude)], axis=1)
        dx = r * w * (-s * d - 2.0 * s * c * c) / (d * d)
        dy = r * w * ((c * c - s * s) * d - 2.0 * s * s * c * c) / (d * d)
        return pos, np.stack([dx, dy, np.zeros_like(t)], axis=1)


@dataclass(frozen=True)
class Helix(Scenario):
    """A climbing circle: the circle of eq. 11 with z = z0 + climb_rate·t."""

    type: ClassVar[str] = "helix"
    positive: ClassVar[tuple[str, ...]] = ("radius",)
    radius: float = 1.0
    omega: float = 0.5
    z0: float = 1.0
    climb_rate: float = 0.05

    def reference(self, t):
        r, w = self.radius, self.omega
        pos = np.stack([r * np.cos(w * t), r * np.sin(w * t), self.z0 + self.climb_rate * t], axis=1)
        vel = np.stack([-r * w * np.sin(w * t), r * w * np.cos(w * t), np.full_like(t, self.climb_rate)], axis=1)
        return pos, vel


@dataclass(frozen=True)
class Lissajous(Scenario):
    """x = A sin(wx t + delta), y = B sin(wy t), z = h; the default (1:2) is a figure of eight."""

    type: ClassVar[str] = "lissajous"
    amp_x: float = 1.0
    amp_y: float = 1.0
    omega_x: float = 0.25
    omega_y: float = 0.5
    phase: float = float(np.pi / 2)
    altitude: float = 1.0

    def reference(self, t):
        ax, ay, wx, wy = self.amp_x, self.amp_y, self.omega_x, self.omega_y
        pos = np.stack(
            [ax * np.sin(wx * t + self.phase), ay * np.sin(wy * t), np.full_like(t, self.altitude)], axis=1
        )
        vel = np.stack([ax * wx * np.cos(wx * t + self.phase), ay * wy * np.cos(wy * t), np.zeros_like(t)], axis=1)
        return pos, vel


@dataclass(frozen=True)
class Waypoints(Scenario):
    """Timed waypoints joined by a clamped cubic spline: C² positions, a continuous rate, zero
    velocity at the first and last waypoint; held at the last point afterwards."""

    type: ClassVar[str] = "waypoints"
    times: tuple[float, ...] = (0.0, 5.0, 10.0, 15.0, 20.0)
    points: tuple[tuple[float, float, float], ...] = (
        (0.0, 0.0, 1.0),
        (1.0, 0.0, 1.0),
        (1.0, 1.0, 1.5),
        (0.0, 1.0, 1.0),
        (0.0, 0.0, 1.0),
    )

    def __post_init__(self):
        super().__post_init__()
        times = np.asarray(self.times, float)
        pts = np.asarray(self.points, float)
        if times.ndim != 1 or len(times) < 2:
            raise ConfigError("waypoints need at least two times")
        if pts.shape != (len(times), 3):
            raise ConfigError("waypoints need one (x, y, z) point per time")
        if np.any(np.diff(times) <= 0):
            raise ConfigError("waypoint times must increase strictly")
        if times[0] < 0:
            raise ConfigError(f"waypoint times start at t = 0 or later (the flight starts at 0), not {times[0]:g}")
        if times[-1] < DURATION_MIN:
            raise ConfigError(f"the last waypoint time (the default duration) must be at least {DURATION_MIN:g} s, "
                              f"not {times[-1]:g}")
        object.__setattr__(self, "times", tuple(map(float, times)))
        object.__setattr__(self, "points", tuple(tuple(map(float, p)) for p in pts))

    @property
    def default_duration(self) -> float:  # type: ignore[override]
        return float(self.times[-1])

    def reference(self, t):
        from scipy.interpolate import CubicSpline

        spline = CubicSpline(np.asarray(self.times), np.asarray(self.points), bc_type="clamped", axis=0)
        tc = np.clip(t, self.times[0], self.times[-1])
        pos = spline(tc)
        vel = spline(tc, 1)
        vel[(t < self.times[0]) | (t > self.times[-1])] = 0.0
        return pos, vel


SCENARIOS: dict[str, type[Scenario]] = {
    cls.type: cls for cls in (Step, Circle, Lemniscate, Helix, Lissajous, Waypoints)
}
PAPER_SCENARIOS = ("step", "circle", "lemniscate")


def get_scenario(spec: str | dict | Scenario) -> Scenario:
    """A scenario from its name (``"circle"``), a spec (``{"type": "helix", "radius": 2}``) or itself."""
    if isinstance(spec, Scenario):
        return spec
    if isinstance(spec, str):
        spec = {"type": spec}
    if not isinstance(spec, dict):
        raise ConfigError(f"a scenario is a name, a dict or a Scenario, not {type(spec).__name__}")
    spec = dict(spec)
    kind = spec.pop("type", None)
    if kind not in SCENARIOS:
        raise ConfigError(f"unknown scenario {kind!r}; known: {', '.join(SCENARIOS)}")
    cls = SCENARIOS[kind]
    shapes = parameter_shapes(cls)
    unknown = set(spec) - set(shapes)
    if unknown:
        raise ConfigError(f"scenario {kind!r} has no parameter(s) {', '.join(sorted(unknown))}")
    return cls(**{k: _checked(kind, k, shapes[k], v) for k, v in spec.items()})


# What a scenario parameter may hold: every value a finite number of moderate size, lists of
# bounded length — so a spec can never carry NaN, a string, or deep nesting into a stored job.
PARAM_ABS_MAX = 1.0e4
POINTS_MAX = 1000


def parameter_shapes(cls: type[Scenario]) -> dict[str, str]:
    """Each parameter's shape, from the dataclass annotation: ``number``, ``vector3`` (x, y, z),
    ``numbers`` (a list) or ``vectors3`` (a list of x, y, z). The API's JSON schema is built from it."""
    hints = get_type_hints(cls)
    shapes = {
        float: "number",
        tuple[float, float, float]: "vector3",
        tuple[float, ...]: "numbers",
        tuple[tuple[float, float, float], ...]: "vectors3",
    }
    return {f.name: shapes[hints[f.name]] for f in fields(cls)}


def _number(kind: str, name: str, v) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ConfigError(f"scenario {kind!r}: {name} must be a number, not {type(v).__name__}")
    if not math.isfinite(v) or abs(v) > PARAM_ABS_MAX:
        raise ConfigError(f"scenario {kind!r}: {name} must be a finite number within ±{PARAM_ABS_MAX:g}")
    return float(v)


def _list(kind: str, name: str, v, length: int | None = None) -> list:
    if not isinstance(v, (list, tuple)):
        raise ConfigError(f"scenario {kind!r}: {name} must be a list, not {type(v).__name__}")
    if length is not None and len(v) != length:
        raise ConfigError(f"scenario {kind!r}: {name} must hold {length} numbers (x, y, z), not {len(v)}")
    if len(v) > POINTS_MAX:
        raise ConfigError(f"scenario {kind!r}: {name} holds at most {POINTS_MAX} entries")
    return list(v)


def _checked(kind: str, name: str, shape: str, v):
    """A JSON parameter value, checked against its shape and frozen into the dataclass's tuples."""
    if shape == "number":
        return _number(kind, name, v)
    if shape == "vector3":
        return tuple(_number(kind, f"{name}[{i}]", x) for i, x in enumerate(_list(kind, name, v, 3)))
    if shape == "numbers":
        return tuple(_number(kind, f"{name}[{i}]", x) for i, x in enumerate(_list(kind, name, v)))
    return tuple(_checked(kind, f"{name}[{i}]", "vector3", p) for i, p in enumerate(_list(kind, name, v)))


