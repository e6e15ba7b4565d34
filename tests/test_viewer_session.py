"""One tab's controls and clock (ClientSession) on a fake viser client: jump, speed, loop, pause,
job selection, and no thread left once the tab is gone."""

from __future__ import annotations

import contextlib
from types import SimpleNamespace

import pytest

from quadtune.viewer import ClientSession, MemoryViewerSource, Selection

from .conftest import STABLE_GAINS
from .support.live_server import wait_until
from .test_viewer_scene import FakeScene


class FakeWidget:
    """A viser GUI handle: assigning ``value`` runs the update callbacks synchronously, as viser does."""

    def __init__(self, label: str, value=None, **kw) -> None:
        self.label, self._value, self.kw = label, value, kw
        self.min, self.max, self.options = kw.get("min"), kw.get("max"), kw.get("options")
        self.disabled, self.removed, self.content = False, False, ""
        self._cbs: list = []

    @property
    def value(self):
        return self._value

    @value.setter
    def value(self, v) -> None:
        self._value = v
        for cb in list(self._cbs):
            cb(SimpleNamespace(target=self))

    def on_update(self, cb):
        self._cbs.append(cb)
        return cb

    on_click = on_update

    def click(self, value=None) -> None:
        for cb in list(self._cbs):
            cb(SimpleNamespace(target=SimpleNamespace(value=value)))

    def remove(self) -> None:
        self.removed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None


class FakeGui:
    def __init__(self) -> None:
        self.widgets: dict[str, FakeWidget] = {}

    def _add(self, label, value=None, **kw) -> FakeWidget:
        self.widgets[label] = FakeWidget(label, value, **kw)
        return self.widgets[label]

    def add_folder(self, label):
        return self._add(label)

    def add_dropdown(self, label, options, initial_value=None):
        return self._add(label, initial_value, options=options)

    def add_checkbox(self, label, initial_value=False, hint=None):
        return self._add(label, initial_value)

    def add_slider(self, label, min, max, step, initial_value):  # viser's names
        return self._add(label, initial_value, min=min, max=max)

    def add_button(self, label):
        return self._add(label)

    def add_button_group(self, label, options):
        return self._add(label)

    def add_markdown(self, content):
        return self._add("status")


class FakeClient:
    client_id = 7

    def __init__(self) -> None:
        self.gui, self.scene = FakeGui(), FakeScene()
        self.scene.set_up_direction = lambda *_: None
        self.camera = SimpleNamespace(position=None, look_at=None, up_direction=None)

    def atomic(self):
        return contextlib.nullcontext()


@pytest.fixture(scope="module")
def source() -> MemoryViewerSource:
    src = MemoryViewerSource()
    src.add_gains(1, STABLE_GAINS, scenarios=("circle",), label="stable")
    src.add_gains(2, STABLE_GAINS * 1.3, scenarios=("circle",), wind_seeds=(None,), label="stiffer")
    return src


def test_session_controls_and_clock(source):
    client = FakeClient()
    session = ClientSession(client, source, Selection((1,), "circle", False))
    session.start()
    w = client.gui.widgets
    slider = w["Time [s]"]
    assert [r.label for r in session.scene.runs] == ["stable"] and slider.max == pytest.approx(30.0)
    assert client.camera.position is not None and not session.thread_alive  # idle tab: no thread

    w["Jump to"].click("End")
    assert slider.value == pytest.approx(30.0) and "t = 30.00 s" in w["status"].content
    w["Jump to"].click("Start")
    assert slider.value == 0.0

    w["Speed"].value = "4x"
    w["Play"].click()
    assert session.playing and w["Play"].label == "Pause"
    wait_until(lambda: slider.value > 1.0, 3.0, "playback at 4x")  # about 4 s of flight per second
    w["Play"].click()
    wait_until(lambda: not session.thread_alive, 5.0, "the clock thread to stop on pause")
    assert w["Play"].label == "Play"
    paused_at = slider.value  # the clock's thread has ended, so nothing can move the slider now
    assert not session.playing and slider.value == paused_at

    w["Loop"].value = False
    slider.value = 29.8
    session.set_playing(True)
    wait_until(lambda: not session.playing, 5.0, "playback to stop at the end without loop")
    assert slider.value == pytest.approx(30.0)
    wait_until(lambda: not session.thread_alive, 5.0, "the clock thread to end")

    w["Loop"].value = True
    w["Speed"].value = "1x"
    slider.value = 29.8
    session.set_playing(True)
    wait_until(lambda: slider.value < 5.0, 3.0, "the loop to wrap to the start")  # still playing
    assert session.playing

    # Ticking job 2 overlays it; asking for wind greys job 2 out (it has no windy flight).
    w["#2 stiffer"].value = True
    assert [r.label for r in session.scene.runs] == ["stable", "stiffer"]
    w["Wind"].value = True
    assert [r.label for r in session.scene.runs] == ["stable"] and w["#2 stiffer"].disabled

    # A job stored after the tab opened shows up on refresh, with its scenario.
    source.add_gains(3, STABLE_GAINS, scenarios=("lemniscate",), wind_seeds=(None,))
    w["Refresh job list"].click()
    assert w["Scenario"].options == ("circle", "lemniscate")
    assert w["#3 job 3"].disabled and not w["#1 stable"].disabled and w["#1 stable"].value

    session.close()
    assert not session.thread_alive and not session.playing
