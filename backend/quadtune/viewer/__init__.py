"""3-D playback of stored flights with viser: scene building (pure), the live per-tab server,
self-contained exports, and the FastAPI routes that link and embed it (``viewer.routes``).

The names load on first use (PEP 562): the service includes ``viewer.routes`` at start-up, and that
must load neither viser (only a started viewer or an export needs it) nor the simulation kernel
(only ``MemoryViewerSource`` flies gains).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from quadtune.viewer.export import export_playback, record_playback
    from quadtune.viewer.memory import MemoryViewerSource
    from quadtune.viewer.pose import BodyPose, euler_to_wxyz, pose_at
    from quadtune.viewer.scene import RunSpec, Scene, SceneTarget, build_scene, camera_framing
    from quadtune.viewer.server import ClientSession, ViewerHandle, start_viewer
    from quadtune.viewer.source import Selection, ViewerSource

_LAZY = {
    "export_playback": "export", "record_playback": "export", "MemoryViewerSource": "memory",
    "BodyPose": "pose", "euler_to_wxyz": "pose", "pose_at": "pose",
    "RunSpec": "scene", "Scene": "scene", "SceneTarget": "scene", "build_scene": "scene", "camera_framing": "scene",
    "ClientSession": "server", "ViewerHandle": "server", "start_viewer": "server",
    "Selection": "source", "ViewerSource": "source",
}

__all__ = [
    "BodyPose", "ClientSession", "MemoryViewerSource", "RunSpec", "Scene", "SceneTarget", "Selection",
    "ViewerHandle", "ViewerSource", "build_scene", "camera_framing", "euler_to_wxyz", "export_playback",
    "pose_at", "record_playback", "start_viewer",
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f"quadtune.viewer.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'quadtune.viewer' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
