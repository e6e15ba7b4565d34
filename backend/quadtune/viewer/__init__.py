"""3-D playback of stored flights with viser: scene building (pure), the live per-tab server,
self-contained exports, and the FastAPI routes that link and embed it (``viewer.routes``)."""

from quadtune.viewer.export import export_playback, record_playback
from quadtune.viewer.memory import MemoryViewerSource
from quadtune.viewer.pose import BodyPose, euler_to_wxyz, pose_at
from quadtune.viewer.scene import RunSpec, Scene, SceneTarget, build_scene, camera_framing
from quadtune.viewer.server import ClientSession, ViewerHandle, start_viewer
from quadtune.viewer.source import Selection, ViewerSource

__all__ = [
    "BodyPose", "ClientSession", "MemoryViewerSource", "RunSpec", "Scene", "SceneTarget", "Selection",
    "ViewerHandle", "ViewerSource", "build_scene", "camera_framing", "euler_to_wxyz", "export_playback",
    "pose_at", "record_playback", "start_viewer",
]
