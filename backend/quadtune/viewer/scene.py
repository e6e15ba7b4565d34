"""Build and pose the playback scene on any object that offers viser's ``add_*`` scene calls.

The target is a :class:`SceneTarget`: a ``viser`` client's ``client.scene`` (one scene per browser
tab), a server's ``server.scene`` (used when recording a ``.viser`` file), or the small recording
fake in the tests. Keeping the scene here, away from GUI and threads, lets unit tests check which
nodes exist and where the body is at a given time without a browser.

Node names (``/qt`` is the root so a rebuild removes one subtree):

- ``/qt/grid``: ground grid (z = 0 plane; the world is z-up as in eq. 1)
- ``/qt/reference`` and ``/qt/reference_marker``: the reference path r(t) and r at the current time
- ``/qt/runs/<i>/path``: run i's flown path, in its own colour
- ``/qt/runs/<i>/body`` with children ``arm_0``, ``arm_1``, ``rotor_0..3``, ``heading``: the
  quadrotor, posed from the stored position and attitude (eq. 2's roll, pitch, yaw; R = Rz Ry Rx)
- ``/qt/runs/<i>/label``: the run's label, riding above the body
- ``/qt/runs/<i>/error``: segment from the body to r(t), the current position error
- ``/qt/runs/<i>/wind``: the wind force on the body as an arrow, and ``/qt/runs/<i>/wind_label`` its
  magnitude in newtons at the arrow's tip (stacked per run; only for runs flown with wind; the
  arrow's length: ``wind_arrow_length``)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from quadtune import defaults
from quadtune.defaults import rgb
from quadtune.sim.trajectory import Trajectory
from quadtune.viewer.pose import BodyPose, pose_at, time_range

ROOT = "/qt"
MAX_PATH_POINTS = 1500  # segments sent per path; 3,001 samples would be needlessly heavy on the wire
PALETTE: tuple[tuple[int, int, int], ...] = tuple(rgb(c) for c in defaults.PALETTE)  # the one palette, as RGB
REFERENCE_COLOR = (60, 60, 60)
HEADING_COLOR = (230, 30, 30)
WIND_COLOR = (0, 150, 255)
# The wind arrow's length, in arm lengths, on a log scale of the force (``wind_arrow_length``): the
# paper's winds push with 0.003–0.8 N, and a linear arrow for 0.04 N would hide inside the body.
WIND_ARROW_MIN_ARMS = 2.0  # at WIND_FORCE_LOW_N and below: clear of the rotors (which reach 1.45 arms)
WIND_ARROW_ARMS_PER_DECADE = 2.0
WIND_FORCE_LOW_N = 0.01
WIND_FORCE_HIGH_N = 1.0  # 6 arm lengths here and above


class SceneTarget(Protocol):
    """The subset of ``viser.SceneApi`` the playback uses. Each call returns a handle with
    assignable ``position``, ``wxyz``, ``visible`` (and ``points`` for lines and arrows) and
    a ``remove()`` method."""

    def add_grid(self, name: str, width: float = ..., height: float = ..., **kw: Any) -> Any: ...
    def add_line_segments(self, name: str, points: np.ndarray, colors: Any, **kw: Any) -> Any: ...
    def add_arrows(self, name: str, points: np.ndarray, colors: Any, **kw: Any) -> Any: ...
    def add_frame(self, name: str, show_axes: bool = ..., **kw: Any) -> Any: ...
    def add_box(self, name: str, color: Any = ..., dimensions: Any = ..., **kw: Any) -> Any: ...
    def add_cylinder(self, name: str, radius: float = ..., height: float = ..., color: Any = ...,
                     **kw: Any) -> Any: ...
    def add_icosphere(self, name: str, radius: float = ..., color: Any = ..., **kw: Any) -> Any: ...
    def add_label(self, name: str, text: str, **kw: Any) -> Any: ...


@dataclass(frozen=True)
class RunSpec:
    """One flown trajectory to show: a job's run on one scenario with or without wind."""

    key: str  # stable id, e.g. "job3"
    label: str  # shown next to the body and in the legend
    trajectory: Trajectory
    wind: bool
    colour: tuple[int, int, int] | None = None  # its RGB colour (algorithm_colours); None: by position in the selection


def algorithm_colours(jobs: list[tuple[int, str]]) -> dict[int, tuple[int, int, int]]:
    """Each job's colour: its algorithm's (``defaults.ALGORITHM_COLOURS``, the dashboard's and the
    reports' colour: FPA is the same red wherever it is drawn). A second, third … job of the same
    algorithm in one selection gets a lighter, then darker shade of it (by id order), so runs stay
    apart and a job keeps its shade whichever order the selection lists it in."""
    out: dict[int, tuple[int, int, int]] = {}
    seen: dict[str, int] = {}
    for i, (job_id, algorithm) in enumerate(sorted(jobs)):
        k = seen.get(algorithm, 0)
        seen[algorithm] = k + 1
        out[job_id] = shade(rgb(defaults.algorithm_colour(algorithm or "", i)), k)
    return out


SHADES = (0.0, 0.45, -0.4, 0.7, -0.65)  # mix towards white (> 0) or black (< 0)


def shade(colour: tuple[int, int, int], k: int) -> tuple[int, int, int]:
    """The ``k``-th shade of ``colour`` (0: itself)."""
    f = SHADES[k % len(SHADES)]
    target = 255 if f > 0 else 0
    return tuple(round(c + (target - c) * abs(f)) for c in colour)  # type: ignore[return-value]


def run_colour(run: RunSpec, i: int) -> tuple[int, int, int]:
    return run.colour if run.colour is not None else PALETTE[i % len(PALETTE)]


def _polyline(points: np.ndarray, max_points: int = MAX_PATH_POINTS) -> np.ndarray:
    """(N, 2, 3) consecutive segments through (decimated) ``points``, keeping the last one."""
    pts = np.asarray(points, dtype=np.float32)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) > max_points:
        idx = np.unique(np.r_[np.linspace(0, len(pts) - 1, max_points).astype(int), len(pts) - 1])
        pts = pts[idx]
    if len(pts) < 2:
        pts = np.vstack([pts, pts]) if len(pts) else np.zeros((2, 3), np.float32)
    return np.stack([pts[:-1], pts[1:]], axis=1)


def wind_arrow_length(force_n: float, arm: float) -> float:
    """The wind arrow's length in metres for a force of ``force_n`` newtons: ``arm`` × (2 + 2 ·
    log10(F / 0.01 N)), clamped to 2–6 arm lengths (0.01 N and below: 2; 0.1 N: 4; 1 N and above: 6),
    and 0 for no force at all. Logarithmic so that a 0.04-N breeze and a 0.8-N gust both show; the
    label beside it gives the magnitude itself."""
    if not force_n > 0.0:
        return 0.0
    decades = np.log10(np.clip(force_n, WIND_FORCE_LOW_N, WIND_FORCE_HIGH_N) / WIND_FORCE_LOW_N)
    return float(arm * (WIND_ARROW_MIN_ARMS + WIND_ARROW_ARMS_PER_DECADE * decades))


def wind_text(force_n: float) -> str:
    """The wind label: the force's magnitude in newtons ("0.04 N"; three decimals under 0.01 N)."""
    return f"{force_n:.3f} N" if force_n < 0.01 else f"{force_n:.2f} N"


def scene_extent(runs: list[RunSpec]) -> tuple[np.ndarray, float]:
    """Centre and size (largest side of the bounding box, at least 1 m) of paths and references."""
    if not runs:
        return np.zeros(3), 1.0
    pts = np.vstack([np.vstack([r.trajectory.position, r.trajectory.reference]) for r in runs])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return (lo + hi) / 2.0, float(max(np.max(hi - lo), 1.0))


def camera_framing(runs: list[RunSpec]) -> tuple[np.ndarray, np.ndarray]:
    """(camera position, look-at) that shows every path: from the -x, -y side, a little above."""
    centre, size = scene_extent(runs)
    direction = np.array([-0.55, -0.75, 0.55])
    return centre + direction / np.linalg.norm(direction) * (1.15 * size + 0.8), centre


@dataclass
class Scene:
    """The built nodes and what is needed to pose them at a time."""

    runs: list[RunSpec]
    nodes: dict[str, Any]
    arm: float
    t0: float
    t1: float
    poses: list[BodyPose] = field(default_factory=list)

    @property
    def names(self) -> set[str]:
        return set(self.nodes)

    def set_time(self, t: float) -> list[BodyPose]:
        """Pose every body, label, error segment and wind arrow at time ``t`` (runs stay in sync)."""
        t = float(np.clip(t, self.t0, self.t1))
        self.poses = []
        for i, run in enumerate(self.runs):
            pose = pose_at(run.trajectory, t)
            self.poses.append(pose)
            base = f"{ROOT}/runs/{i}"
            body = self.nodes[f"{base}/body"]
            body.position = pose.position
            body.wxyz = pose.wxyz
            lift = (1.6 + 0.9 * i) * self.arm  # stacked, so overlaid runs' labels stay readable
            self.nodes[f"{base}/label"].position = pose.position + np.array([0.0, 0.0, lift])
            self.nodes[f"{base}/error"].points = np.array([[pose.position, pose.reference]], np.float32)
            wind = self.nodes.get(f"{base}/wind")
            if wind is not None:
                force = float(np.linalg.norm(pose.wind_force))
                direction = pose.wind_force / force if force > 0.0 else np.zeros(3)
                tip = pose.position + direction * wind_arrow_length(force, self.arm)
                wind.points = np.array([[pose.position, tip]], np.float32)
                label = self.nodes[f"{base}/wind_label"]
                label.position = tip + np.array([0.0, 0.0, 0.9 * i * self.arm])  # stacked, as the run labels
                label.text = wind_text(force)
            if i == 0:
                self.nodes[f"{ROOT}/reference_marker"].position = pose.reference
        return self.poses

    def remove(self) -> None:
        """Remove every node this scene added (children before parents)."""
        for name in sorted(self.nodes, key=len, reverse=True):
            try:
                self.nodes[name].remove()
            except Exception:  # a node already gone with its client is fine
                pass
        self.nodes.clear()


def _add_body(target: SceneTarget, base: str, color: tuple[int, int, int], arm: float,
              nodes: dict[str, Any]) -> None:
    """Quadrotor in "+" layout along the body x and y axes: two arms, four rotors, and a red
    heading mark on the +x (nose) arm so yaw is visible."""
    body = f"{base}/body"
    nodes[body] = target.add_frame(body, show_axes=False)
    t = 0.08 * arm
    nodes[f"{body}/arm_0"] = target.add_box(f"{body}/arm_0", color=color, dimensions=(2 * arm, t, t))
    nodes[f"{body}/arm_1"] = target.add_box(f"{body}/arm_1", color=color, dimensions=(t, 2 * arm, t))
    for k, (x, y) in enumerate(((arm, 0.0), (0.0, arm), (-arm, 0.0), (0.0, -arm))):
        nodes[f"{body}/rotor_{k}"] = target.add_cylinder(
            f"{body}/rotor_{k}", radius=0.45 * arm, height=0.04 * arm, color=(90, 90, 90),
            opacity=0.75, position=(x, y, 0.06 * arm),
        )
    nodes[f"{body}/heading"] = target.add_box(
        f"{body}/heading", color=HEADING_COLOR, dimensions=(0.35 * arm, 0.18 * arm, 0.18 * arm),
        position=(1.15 * arm, 0.0, 0.0),
    )


def build_scene(target: SceneTarget, runs: list[RunSpec], *, grid: bool = True) -> Scene:
    """Add the whole playback scene for ``runs`` (overlaid, in sync) and pose it at the start.

    All runs of one selection share a scenario, so the reference path is drawn once, from the
    first run."""
    nodes: dict[str, Any] = {}
    centre, size = scene_extent(runs)
    arm = float(np.clip(0.07 * size, 0.2, 1.0))  # the 0.25-m arm is invisible on a 10-m path
    if grid:
        side = float(np.ceil(size + 2.0))
        nodes[f"{ROOT}/grid"] = target.add_grid(
            f"{ROOT}/grid", width=side, height=side, plane="xy", cell_size=0.5, section_size=1.0,
            position=(float(np.round(centre[0])), float(np.round(centre[1])), 0.0),
        )
    if runs:
        nodes[f"{ROOT}/reference"] = target.add_line_segments(
            f"{ROOT}/reference", _polyline(runs[0].trajectory.reference), REFERENCE_COLOR,
            thickness=2.0, thickness_units="screen",
        )
        nodes[f"{ROOT}/reference_marker"] = target.add_icosphere(
            f"{ROOT}/reference_marker", radius=0.25 * arm, color=REFERENCE_COLOR,
        )
    for i, run in enumerate(runs):
        base = f"{ROOT}/runs/{i}"
        color = run_colour(run, i)
        nodes[f"{base}/path"] = target.add_line_segments(
            f"{base}/path", _polyline(run.trajectory.position), color, thickness=3.0,
            thickness_units="screen",
        )
        _add_body(target, base, color, arm, nodes)
        nodes[f"{base}/label"] = target.add_label(f"{base}/label", run.label)
        nodes[f"{base}/error"] = target.add_line_segments(
            f"{base}/error", np.zeros((1, 2, 3), np.float32), color, thickness=2.0,
            thickness_units="screen",
        )
        if run.wind:
            nodes[f"{base}/wind"] = target.add_arrows(
                f"{base}/wind", np.zeros((1, 2, 3), np.float32), WIND_COLOR,
                shaft_radius=0.05 * arm, head_radius=0.14 * arm, head_length=0.3 * arm,
            )
            nodes[f"{base}/wind_label"] = target.add_label(f"{base}/wind_label", wind_text(0.0), anchor="bottom-left")
    t0, t1 = time_range([r.trajectory for r in runs])
    scene = Scene(runs, nodes, arm, t0, t1)
    if runs:
        scene.set_time(t0)
    return scene
