"""The playback scene without a browser: which nodes exist, and where the body is at a time.

Flights come from ``evaluate_gains`` through the in-memory ViewerSource, the same path the
service stores them by; the scene is built on a recording fake of viser's SceneApi.
"""

from __future__ import annotations

import numpy as np
import pytest

from quadtune.defaults import ALGORITHM_COLOURS, rgb
from quadtune.viewer import MemoryViewerSource, RunSpec, Selection, build_scene, pose_at
from quadtune.viewer.pose import euler_to_wxyz
from quadtune.viewer.scene import ROOT, algorithm_colours, camera_framing, wind_arrow_length, wind_text
from quadtune.viewer.server import load_runs
from quadtune.viewer.source import resolve, tab_from_path

from .conftest import STABLE_GAINS
from .support.reference import rotation_matrix, wxyz_to_matrix


class FakeHandle:
    """Stands in for a viser scene handle: remembers how it was made and what was assigned."""

    def __init__(self, kind: str, name: str, args: tuple, kwargs: dict, owner: FakeScene) -> None:
        self.kind, self.name, self.args, self.kwargs, self.owner = kind, name, args, kwargs, owner
        self.position = np.asarray(kwargs.get("position", (0.0, 0.0, 0.0)), float)
        self.wxyz = np.asarray(kwargs.get("wxyz", (1.0, 0.0, 0.0, 0.0)), float)
        self.points = kwargs.get("points", args[0] if args and isinstance(args[0], np.ndarray) else None)
        self.removed = False

    def remove(self) -> None:
        self.removed = True
        self.owner.live.pop(self.name, None)


class FakeScene:
    """Records every ``add_*`` call by node name (the SceneTarget protocol)."""

    def __init__(self) -> None:
        self.nodes: dict[str, FakeHandle] = {}  # every node ever added, by name (latest wins)
        self.live: dict[str, FakeHandle] = {}  # those not removed

    def __getattr__(self, attr: str):
        if not attr.startswith("add_"):
            raise AttributeError(attr)

        def add(name: str, *args, **kwargs) -> FakeHandle:
            assert name not in self.live, f"{name} added twice"
            self.nodes[name] = self.live[name] = FakeHandle(attr[4:], name, args, kwargs, self)
            return self.nodes[name]

        return add


@pytest.fixture(scope="module")
def source() -> MemoryViewerSource:
    src = MemoryViewerSource()
    src.add_gains(1, STABLE_GAINS, scenarios=("circle", "lemniscate"), label="stable", algorithm="fpa")
    src.add_gains(2, STABLE_GAINS * 1.3, scenarios=("circle",), wind_seeds=(None,), label="stiffer", algorithm="pso")
    return src


def _runs(source, jobs, scenario="circle", wind=False) -> list[RunSpec]:
    return load_runs(source, Selection(tuple(jobs), scenario, wind))


def test_nodes_of_two_runs_without_wind(source):
    scene = FakeScene()
    built = build_scene(scene, _runs(source, [1, 2]))
    names = set(scene.nodes)
    assert {f"{ROOT}/grid", f"{ROOT}/reference", f"{ROOT}/reference_marker"} <= names
    for i in (0, 1):
        base = f"{ROOT}/runs/{i}"
        body = [f"{base}/body/{p}" for p in ("arm_0", "arm_1", "rotor_0", "rotor_1", "rotor_2", "rotor_3", "heading")]
        assert {f"{base}/path", f"{base}/body", f"{base}/label", f"{base}/error", *body} <= names
        assert f"{base}/wind" not in names
    assert not any("/runs/2" in n for n in names)
    assert built.names == names
    # Each run has its own colour and label; the flown path follows the stored positions.
    assert scene.nodes[f"{ROOT}/runs/0/path"].args[1] != scene.nodes[f"{ROOT}/runs/1/path"].args[1]
    assert [scene.nodes[f"{ROOT}/runs/{i}/label"].args[0] for i in (0, 1)] == ["stable", "stiffer"]
    segs = scene.nodes[f"{ROOT}/runs/0/path"].args[0]
    traj = built.runs[0].trajectory
    np.testing.assert_allclose(segs[0, 0], traj.position[0], atol=1e-6)
    np.testing.assert_allclose(segs[-1, 1], traj.position[-1], atol=1e-5)


def test_wind_arrow_only_with_wind(source):
    calm, windy = FakeScene(), FakeScene()
    build_scene(calm, _runs(source, [1], wind=False))
    built = build_scene(windy, _runs(source, [1], wind=True))
    assert f"{ROOT}/runs/0/wind" not in calm.nodes
    assert f"{ROOT}/runs/0/wind_label" not in calm.nodes
    arrow, label = windy.nodes[f"{ROOT}/runs/0/wind"], windy.nodes[f"{ROOT}/runs/0/wind_label"]
    t = 7.3
    pose = built.set_time(t)[0]
    force = np.linalg.norm(pose.wind_force)
    assert force > 0  # eq. 18-20: the mean wind alone is about 1 m/s
    np.testing.assert_allclose(arrow.points[0, 0], pose.position, atol=1e-5)
    shaft = arrow.points[0, 1] - arrow.points[0, 0]
    np.testing.assert_allclose(shaft / np.linalg.norm(shaft), pose.wind_force / force, atol=1e-5)  # along the force
    assert np.linalg.norm(shaft) == pytest.approx(wind_arrow_length(force, built.arm), rel=1e-5)
    assert label.text == f"{force:.2f} N" and np.allclose(label.position, arrow.points[0, 1], atol=1e-5)
    built.set_time(20.0)  # the label follows the force during playback
    assert label.text == f"{np.linalg.norm(built.poses[0].wind_force):.2f} N" != f"{force:.2f} N"
    k = int(np.searchsorted(built.runs[0].trajectory.t, t, side="right") - 1)
    np.testing.assert_allclose(pose.wind_force, built.runs[0].trajectory.wind_force[k])


def test_wind_arrow_scale_shows_every_force():
    """Log scale in arm lengths: 2 at 0.01 N and below (clear of the body's 1.45-arm rotors), +2 per
    decade, 6 at 1 N and above; nothing for no force. A 0.04-N breeze gets 3.2 arm lengths."""
    arm = 0.5
    assert wind_arrow_length(0.0, arm) == 0.0
    assert wind_arrow_length(0.001, arm) == wind_arrow_length(0.01, arm) == pytest.approx(2.0 * arm)
    assert wind_arrow_length(0.04, arm) == pytest.approx(arm * (2.0 + 2.0 * np.log10(4.0)))
    assert wind_arrow_length(0.1, arm) == pytest.approx(4.0 * arm)
    assert wind_arrow_length(1.0, arm) == wind_arrow_length(50.0, arm) == pytest.approx(6.0 * arm)
    forces = np.geomspace(1e-4, 10.0, 50)
    lengths = [wind_arrow_length(f, arm) for f in forces]
    assert all(b >= a for a, b in zip(lengths, lengths[1:])) and min(lengths) > 1.45 * arm
    assert (wind_text(0.04), wind_text(0.8), wind_text(0.003)) == ("0.04 N", "0.80 N", "0.003 N")


@pytest.mark.parametrize("wind", [False, True])
def test_body_pose_matches_stored_state(source, wind):
    scene = FakeScene()
    built = build_scene(scene, _runs(source, [1], "lemniscate", wind))
    traj = built.runs[0].trajectory
    body = scene.nodes[f"{ROOT}/runs/0/body"]
    for k in (0, 1234, len(traj.t) - 1):  # at stored samples the pose is the stored state itself
        built.set_time(float(traj.t[k]))
        np.testing.assert_allclose(body.position, traj.position[k], atol=1e-9)
        phi, theta, psi = traj.attitude[k]
        rot = wxyz_to_matrix(body.wxyz)
        np.testing.assert_allclose(rot, rotation_matrix(phi, theta, psi), atol=1e-9)
        # Third column = eq. 1's thrust direction.
        thrust = [np.cos(phi) * np.sin(theta) * np.cos(psi) + np.sin(phi) * np.sin(psi),
                  np.cos(phi) * np.sin(theta) * np.sin(psi) - np.sin(phi) * np.cos(psi),
                  np.cos(phi) * np.cos(theta)]
        np.testing.assert_allclose(rot[:, 2], thrust, atol=1e-9)
        err = scene.nodes[f"{ROOT}/runs/0/error"].points[0]
        np.testing.assert_allclose(err[0], traj.position[k], atol=1e-5)
        np.testing.assert_allclose(err[1], traj.reference[k], atol=1e-5)
        np.testing.assert_allclose(scene.nodes[f"{ROOT}/reference_marker"].position, traj.reference[k])
    # Between samples: linear interpolation of the stored state.
    t = 0.5 * (traj.t[500] + traj.t[501])
    built.set_time(t)
    np.testing.assert_allclose(body.position, 0.5 * (traj.position[500] + traj.position[501]), atol=1e-9)
    assert pose_at(traj, t).error_norm == pytest.approx(
        np.linalg.norm(0.5 * (traj.reference[500] + traj.reference[501] - traj.position[500] - traj.position[501])))


def test_quaternion_convention():
    """ZYX: yaw turns the nose (+x body) in the xy plane; roll alone tilts thrust toward -y."""
    rng = np.random.default_rng(0)
    for phi, theta, psi in rng.uniform(-1.2, 1.2, size=(20, 3)):
        np.testing.assert_allclose(wxyz_to_matrix(euler_to_wxyz(phi, theta, psi)),
                                   rotation_matrix(phi, theta, psi), atol=1e-12)
    nose = rotation_matrix(0.0, 0.0, 0.7) @ [1.0, 0.0, 0.0]
    assert np.arctan2(nose[1], nose[0]) == pytest.approx(0.7)
    assert (rotation_matrix(0.3, 0.0, 0.0) @ [0.0, 0.0, 1.0])[1] < 0


def test_runs_in_sync_and_camera_framing(source):
    built = build_scene(FakeScene(), _runs(source, [1, 2]))
    poses = built.set_time(12.0)
    assert [p.t for p in poses] == [12.0, 12.0]
    assert not np.allclose(poses[0].position, poses[1].position)  # different gains, different flights
    assert built.set_time(1e9)[0].t == built.t1 == pytest.approx(30.0)
    position, look_at = camera_framing(built.runs)
    pts = np.vstack([r.trajectory.position for r in built.runs])
    assert np.all(np.linalg.norm(pts - position, axis=1) > 1.0)  # the camera is outside the flight
    np.testing.assert_allclose(look_at[:2], 0.5 * (pts.min(0) + pts.max(0))[:2], atol=0.5)


def test_remove_clears_every_node(source):
    scene = FakeScene()
    built = build_scene(scene, _runs(source, [1], wind=True))
    built.remove()
    assert all(h.removed for h in scene.nodes.values()) and not built.nodes and not scene.live


def test_selection_path_and_defaults(source):
    sel = Selection((1, 2), "lemniscate", False)
    assert Selection.from_path(sel.to_path()) == sel
    assert Selection.from_path("/select/3/my%20path/1") == Selection((3,), "my path", True)
    assert Selection.from_path("/") is None and Selection.from_path(None) is None
    # the /viewer page adds its tab token as a fifth segment
    assert Selection.from_path("/select/3/circle/1/k2x9") == Selection((3,), "circle", True)
    assert tab_from_path("/select/3/circle/1/k2x9") == "k2x9" and tab_from_path("/select/3/circle/1") is None
    assert Selection.from_query("1, 2,x", "circle", "1") == Selection((1, 2), "circle", True)
    # junk a fuzzer sent (schemathesis found both as 500s): a non-ASCII digit, ids past SQLite's INTEGER, 0
    assert Selection.from_query("\u00b9,3,\u0663,0,9223372036854775808,9223372036854775807", None, None).jobs \
        == (3, 2**63 - 1)
    jobs = source.list_jobs()
    assert resolve(None, jobs) == Selection((2,), "circle", False)  # newest job holding the scenario
    assert resolve(Selection((1, 99), None, True), jobs) == Selection((1,), "circle", True)
    assert load_runs(source, Selection((1, 2), "lemniscate", False))[0].key == "job1"  # job 2 has none


def test_a_run_is_drawn_in_its_algorithms_colour():
    """Issue 26: the viewer colours by algorithm (the dashboard's and reports' palette), not by job id;
    a second run of an algorithm gets a shade of its colour (by id order), and adding a run of another
    algorithm recolours none."""
    fpa, pso = rgb(ALGORITHM_COLOURS["fpa"]), rgb(ALGORITHM_COLOURS["pso"])
    assert algorithm_colours([(7, "fpa")])[7] == fpa == algorithm_colours([(3, "pso"), (7, "fpa")])[7]
    assert algorithm_colours([(3, "pso")])[3] == pso
    before = algorithm_colours([(3, "fpa"), (9, "fpa")])
    after = algorithm_colours([(9, "fpa"), (3, "fpa"), (5, "pso")])
    assert before == {k: after[k] for k in before} and before[3] == fpa and before[9] != fpa
