"""The live viser playback server: one independent scene, GUI and clock per browser tab.

``start_viewer(source)`` starts a ``viser.ViserServer`` on its own port (viser cannot be mounted
inside FastAPI). viser silently moves to the next free port when its own is taken, which leaves
links, a published container port and a firewall rule pointing at the wrong server; a taken port is
therefore a ``ConfigError`` naming it and ``--viser-port`` (:func:`check_viewer_port`; port 0 asks
the OS for any free one, read back with ``server.get_port()``). Every connecting client gets a
:class:`ClientSession`: its own scene (``client.scene``), its own controls (``client.gui``) and,
only while it plays, its own playback thread. ``on_client_disconnect`` stops that thread, so a
closed tab leaves no work running.

Pre-selection (how ``/viewer?jobs=1,2&scenario=lemniscate&wind=0`` reaches the right tab): viser
1.1.1 tells the server nothing about a client's page URL (viser issue #365), but its client opens
its websocket at whatever URL its ``?websocket=`` parameter names, path included, and the server
accepts any path. The page served by :mod:`quadtune.viewer.routes` therefore embeds
``http://HOST:VPORT/?websocket=ws://HOST:VPORT/select/1,2/lemniscate/0``; on connect the session
reads that handshake path (:func:`connection_path`) and parses it with
:meth:`Selection.from_path`. The selection rides inside the tab's own connection, so several tabs
opened at once each get theirs (no shared "pending selection" to race on), a reload keeps it, and
nothing needs to be stored server-side. The handshake path is read from viser's websocket server
object (not public API; the pin ``viser>=1.1.1,<1.2`` holds it, and a test fails if it moves); if
it cannot be read the tab simply opens with the default selection and the GUI still works.
"""

from __future__ import annotations

import socket
import threading
import time
import uuid
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import viser

from quadtune.api.guards import host_rule
from quadtune.errors import ConfigError
from quadtune.viewer.guard import guarded_serve
from quadtune.viewer.scene import RunSpec, Scene, algorithm_colours, build_scene, camera_framing, run_colour, wind_text
from quadtune.viewer.source import Selection, ViewerSource, available, has_trajectory, resolve, tab_from_path

FPS = 20.0  # playback frame rate: smooth enough, light enough for software WebGL
SPEEDS = ("0.25x", "0.5x", "1x", "2x", "4x")
MAX_JOB_BOXES = 40  # newest jobs offered as checkboxes; others can still be preselected by link


def connection_path(server: viser.ViserServer, client_id: int) -> str | None:
    """The websocket handshake path of ``client_id`` (carries the pre-selection), or None."""
    try:
        conn = server._websock_server._live_connections.get(client_id)  # see module doc
        request = None if conn is None else conn.request
        return None if request is None else str(request.path)
    except AttributeError:
        return None


def load_runs(source: ViewerSource, selection: Selection, jobs: list[dict] | None = None) -> list[RunSpec]:
    """The stored flights of ``selection`` (jobs lacking that scenario/wind are skipped)."""
    if selection.scenario is None:
        return []
    by_id = {int(j["id"]): j for j in (jobs if jobs is not None else source.list_jobs())}
    runs = []
    # the algorithm's colour (a shade of it for a second run of the same algorithm)
    colours = algorithm_colours([(i, str(by_id.get(i, {}).get("algorithm") or "")) for i in selection.jobs])
    for job_id in selection.jobs:
        traj = source.load(job_id, selection.scenario, selection.wind)
        if traj is None:
            continue
        job = by_id.get(job_id, {})
        label = str(job.get("label") or f"job {job_id}")
        runs.append(RunSpec(f"job{job_id}", label, traj, selection.wind, colours[job_id]))
    return runs


@dataclass
class ClientSession:
    """One tab: its selection, scene, controls and playback clock."""

    client: Any  # viser.ClientHandle
    source: ViewerSource
    selection: Selection
    tab: str | None = None  # the /viewer page's token for this tab (see tab_from_path)
    scene: Scene | None = None
    playing: bool = False
    _lock: threading.RLock = field(default_factory=threading.RLock)
    _stop: threading.Event = field(default_factory=threading.Event)
    _thread: threading.Thread | None = None
    _gui: dict[str, Any] = field(default_factory=dict)
    _job_boxes: dict[int, Any] = field(default_factory=dict)
    _jobs: dict[int, dict] = field(default_factory=dict)
    _building: bool = False

    # ---- GUI -----------------------------------------------------------------------------------
    def start(self) -> None:
        gui = self.client.gui
        self.client.scene.set_up_direction("+z")
        jobs = self.source.list_jobs()
        self.selection = resolve(self.selection, jobs)
        scenarios, _ = available(jobs)
        g = self._gui
        with gui.add_folder("Selection"):
            g["scenario"] = gui.add_dropdown("Scenario", tuple(scenarios) or ("-",),
                                             initial_value=self.selection.scenario or (scenarios or ["-"])[0])
            g["wind"] = gui.add_checkbox("Wind", initial_value=self.selection.wind)
            g["jobs_folder"] = gui.add_folder("Jobs")
            g["refresh"] = gui.add_button("Refresh job list")
        with gui.add_folder("Playback"):
            g["time"] = gui.add_slider("Time [s]", min=0.0, max=1.0, step=0.01, initial_value=0.0)
            g["play"] = gui.add_button("Play")
            g["speed"] = gui.add_dropdown("Speed", SPEEDS, initial_value="1x")
            g["loop"] = gui.add_checkbox("Loop", initial_value=True)
            g["jump"] = gui.add_button_group("Jump to", ("Start", "End"))
        g["status"] = gui.add_markdown("")
        self._fill_job_boxes(jobs)
        g["scenario"].on_update(lambda _: self._on_selection_widgets())
        g["wind"].on_update(lambda _: self._on_selection_widgets())
        g["refresh"].on_click(lambda _: self.refresh())
        g["time"].on_update(lambda _: self._apply_time(float(g["time"].value)))
        g["play"].on_click(lambda _: self.set_playing(not self.playing))
        g["jump"].on_click(lambda ev: self.jump(ev.target.value))
        self.rebuild()

    def refresh(self) -> None:
        """Pick up jobs and scenarios stored since the tab opened."""
        jobs = self.source.list_jobs()
        with self._lock:
            scenarios, _ = available(jobs)
            if scenarios:  # viser re-selects (and so rebuilds) only if the current one vanished
                self._gui["scenario"].options = tuple(scenarios)
            self._fill_job_boxes(jobs)
            self._grey_out()

    def _grey_out(self) -> None:
        """Disable the boxes of jobs without a flight for the chosen scenario and wind."""
        for jid, box in self._job_boxes.items():
            job = self._jobs.get(jid, {})
            box.disabled = self.selection.scenario is None or not has_trajectory(
                job, self.selection.scenario, self.selection.wind)

    def _fill_job_boxes(self, jobs: list[dict]) -> None:
        """One checkbox per job (newest first), ticked for the selected ones."""
        with self._lock:
            for box in self._job_boxes.values():
                box.remove()
            self._job_boxes.clear()
            newest = sorted(jobs, key=lambda j: -int(j["id"]))[:MAX_JOB_BOXES]
            wanted = set(self.selection.jobs)
            with self._gui["jobs_folder"]:
                for job in newest:
                    jid = int(job["id"])
                    label = str(job.get("label") or "")
                    box = self.client.gui.add_checkbox(
                        label if label.startswith(f"#{jid}") else f"#{jid} {label}".strip(),
                        initial_value=jid in wanted,
                        hint=f"{job.get('algorithm', '')} seed {job.get('seed', '')} · {job.get('status', '')}",
                    )
                    box.on_update(lambda _: self._on_selection_widgets())
                    self._job_boxes[jid] = box
            self._jobs = {int(j["id"]): j for j in jobs}

    def _on_selection_widgets(self) -> None:
        if self._building:
            return
        g = self._gui
        scenario = str(g["scenario"].value)
        ids = tuple(jid for jid, box in sorted(self._job_boxes.items()) if box.value)
        # Preselected jobs beyond the checkbox list stay selected.
        ids += tuple(j for j in self.selection.jobs if j not in self._job_boxes)
        self.selection = Selection(ids, None if scenario == "-" else scenario, bool(g["wind"].value))
        self.rebuild()

    # ---- scene and clock -----------------------------------------------------------------------
    def rebuild(self) -> None:
        """Rebuild this tab's scene for the current selection and frame the camera on it."""
        with self._lock:
            t_prev = float(self._gui["time"].value)
            if self.scene is not None:
                self.scene.remove()
                self.scene = None  # stays None if the rebuild fails: the clock then stops
            jobs = list(self._jobs.values()) or self.source.list_jobs()
            runs = load_runs(self.source, self.selection, jobs)
            with self.client.atomic():
                self.scene = build_scene(self.client.scene, runs)
            slider = self._gui["time"]
            self._building = True
            try:
                slider.min, slider.max = self.scene.t0, max(self.scene.t1, self.scene.t0 + 0.01)
                slider.value = min(max(t_prev, self.scene.t0), self.scene.t1)
            finally:
                self._building = False
            if runs:
                position, look_at = camera_framing(runs)
                self.client.camera.up_direction = (0.0, 0.0, 1.0)
                self.client.camera.position = tuple(position)
                self.client.camera.look_at = tuple(look_at)
            self._apply_time(float(slider.value))
            self._grey_out()

    def _apply_time(self, t: float) -> None:
        with self._lock:
            if self.scene is None:
                return
            with self.client.atomic():
                poses = self.scene.set_time(t)
            lines = [f"**t = {t:.2f} s** of {self.scene.t1:.1f} s"]
            for i, (run, pose) in enumerate(zip(self.scene.runs, poses)):
                r, gr, b = run_colour(run, i)
                swatch = f"<span style='color:rgb({r},{gr},{b})'>■</span>"
                wind = f", wind {wind_text(float(np.linalg.norm(pose.wind_force)))}" if run.wind else ""
                lines.append(f"{swatch} {run.label}: error {pose.error_norm:.3f} m{wind}")
            if not self.scene.runs:
                lines.append("No stored trajectory for this selection.")
            self._gui["status"].content = "\n\n".join(lines)

    def jump(self, where: str) -> None:
        if self.scene is not None:
            self._gui["time"].value = self.scene.t0 if where == "Start" else self.scene.t1

    def set_playing(self, playing: bool) -> None:
        """Start or stop this tab's playback thread (it only exists while playing)."""
        with self._lock:
            self.playing = playing and self.scene is not None and not self._stop.is_set()
            self._gui["play"].label = "Pause" if self.playing else "Play"
            if self.playing and (self._thread is None or not self._thread.is_alive()):
                if self.scene is not None and float(self._gui["time"].value) >= self.scene.t1:
                    self._gui["time"].value = self.scene.t0
                self._thread = threading.Thread(target=self._run, name=f"viewer-play-{self.client.client_id}",
                                                daemon=True)
                self._thread.start()

    def _run(self) -> None:
        last = time.monotonic()
        while not self._stop.wait(1.0 / FPS):
            with self._lock:
                if not self.playing or self.scene is None:
                    break
                now = time.monotonic()
                speed = float(str(self._gui["speed"].value).rstrip("x"))
                t = float(self._gui["time"].value) + (now - last) * speed
                last = now
                if t >= self.scene.t1:
                    if self._gui["loop"].value:
                        t = self.scene.t0
                    else:
                        t = self.scene.t1
                        self.playing = False
                        self._gui["play"].label = "Play"
                self._gui["time"].value = t  # its on_update poses the scene
        self._thread = None

    def close(self) -> None:
        """The tab went away: stop its clock and forget its scene (viser drops its nodes)."""
        self._stop.set()
        self.playing = False
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout=2.0)

    @property
    def thread_alive(self) -> bool:
        return self._thread is not None and self._thread.is_alive()


@dataclass
class ViewerHandle:
    """A running playback server over a ``ViewerSource``."""

    server: viser.ViserServer
    source: ViewerSource
    host: str
    sessions: dict[int, ClientSession] = field(default_factory=dict)
    # a new value per process: a page that sees it change knows the service restarted and that its
    # viser client (which, inside an iframe without focus, does not retry) must be reloaded
    instance: str = field(default_factory=lambda: uuid.uuid4().hex[:12])

    def selection_of(self, tab: str) -> Selection | None:
        """What the tab with this token shows now (its in-viewer choices included), or None."""
        for session in list(self.sessions.values()):
            if session.tab == tab:
                return session.selection
        return None

    @property
    def port(self) -> int:
        return int(self.server.get_port())

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    stopped: bool = False

    def stop(self) -> None:
        """Stop every tab's clock and the server; safe to call twice (lifespan and tests)."""
        if self.stopped:
            return
        self.stopped = True
        for session in list(self.sessions.values()):
            session.close()
        self.sessions.clear()
        self.server.stop()


def port_taken(host: str, port: int) -> str:
    """The one line for a viewer port that something else holds."""
    return (f"the 3-D viewer's port {port} on {host} is in use: choose another with --viser-port "
            "(QUADTUNE_VISER_PORT), or start without the viewer (--no-viewer)")


def check_viewer_port(host: str, port: int) -> None:
    """``ConfigError`` (exit status 2 on the CLI) when ``port`` cannot be bound on ``host``; port 0
    (any free port) always can. The probe binds as asyncio's server does (``SO_REUSEADDR``), so a
    port left in TIME_WAIT by the last run is not reported as taken."""
    if port == 0:
        return
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((host, port))
        except OSError:
            raise ConfigError(port_taken(host, port)) from None


def start_viewer(source: ViewerSource, host: str = "127.0.0.1", port: int = 8080,
                 allowed_hosts: tuple[str, ...] = ()) -> ViewerHandle:
    """Start the viser server that plays back ``source``'s stored trajectories on ``port``
    (``ConfigError`` when it is taken: viser itself would move to another one), its handshake under
    the service's Host and Origin rules (``quadtune.viewer.guard``; ``allowed_hosts`` as the
    service's ``--allowed-host``, the bound host name included)."""
    check_viewer_port(host, port)
    with guarded_serve(host_rule(allowed_hosts)) as guarded:
        server = viser.ViserServer(host=host, port=port, label="quadtune playback", verbose=False)
    if not guarded:  # a viser release that no longer starts through websockets' serve: refuse to run open
        server.stop()
        raise RuntimeError("viser started without quadtune's handshake guard (see quadtune.viewer.guard)")
    if port and int(server.get_port()) != port:  # taken between the check and viser's bind
        server.stop()
        raise ConfigError(port_taken(host, port))
    server.scene.set_up_direction("+z")
    handle = ViewerHandle(server, source, "127.0.0.1" if host in ("0.0.0.0", "::", "") else host)

    @server.on_client_connect
    def _connect(client: viser.ClientHandle) -> None:
        path = connection_path(server, client.client_id)
        selection = Selection.from_path(path)
        session = ClientSession(client, source, selection or Selection(), tab_from_path(path))
        handle.sessions[client.client_id] = session
        try:
            session.start()
        except Exception:  # one tab's bad selection must not kill the server
            import traceback

            traceback.print_exc()

    @server.on_client_disconnect
    def _disconnect(client: viser.ClientHandle) -> None:
        session = handle.sessions.pop(client.client_id, None)
        if session is not None:
            session.close()

    return handle
