"""Self-contained playback files that open without a running server.

viser records scenes through its scene serializer: a ``.viser`` file (zstd-compressed messages
with timestamps) that its client plays back with a built-in time bar, or the same recording
inlined into viser's single-file client page (``as_html``), which opens straight from disk.
Recording needs a ``ViserServer`` object (the serializer reads its message buffer), so a private
one is started on an ephemeral loopback port, used for this one recording and stopped.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Literal

import numpy as np
import viser

from quadtune.errors import ConfigError
from quadtune.viewer.scene import RunSpec, build_scene, camera_framing
from quadtune.viewer.server import load_runs
from quadtune.viewer.source import Selection, ViewerSource

EXPORT_FPS = 20.0
_record_lock = threading.Lock()  # one recording at a time: each needs its own throwaway server


def record_playback(runs: list[RunSpec], *, fmt: Literal["viser", "html"] = "viser",
                    fps: float = EXPORT_FPS) -> bytes:
    """Record ``runs`` (overlaid, in sync) flying from start to end at real time, ``fps`` frames
    per second. Returns the ``.viser`` bytes or the standalone HTML page (UTF-8)."""
    if fmt not in ("viser", "html"):
        raise ConfigError(f"unknown export format {fmt!r}")
    with _record_lock:
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        try:
            server.scene.set_up_direction("+z")
            if runs:
                position, look_at = camera_framing(runs)
                server.initial_camera.position = tuple(position)
                server.initial_camera.look_at = tuple(look_at)
                server.initial_camera.up = (0.0, 0.0, 1.0)
            scene = build_scene(server.scene, runs)  # type: ignore[arg-type]  # viser's SceneApi is wider than SceneTarget
            serializer = server.get_scene_serializer()
            frames = np.arange(scene.t0, scene.t1 + 0.5 / fps, 1.0 / fps)
            for t in frames:
                scene.set_time(float(t))
                serializer.insert_sleep(1.0 / fps)
            if fmt == "html":
                return serializer.as_html().encode("utf-8")
            return serializer.serialize()
        finally:
            server.stop()


def export_playback(source: ViewerSource, selection: Selection, *, fmt: Literal["viser", "html"] = "viser",
                    path: Path | None = None, fps: float = EXPORT_FPS) -> bytes:
    """Record the stored flights of ``selection``; also write them to ``path`` when given.

    Raises ``LookupError`` when the source holds none of them."""
    runs = load_runs(source, selection)
    if not runs:
        raise LookupError(f"no stored trajectory for {selection}")
    data = record_playback(runs, fmt=fmt, fps=fps)
    if path is not None:
        Path(path).write_bytes(data)
    return data
