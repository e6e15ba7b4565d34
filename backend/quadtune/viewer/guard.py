"""The viser playback port's front door: the service's Host and Origin rules on viser's own server.

A browser lets any web page open a WebSocket to any port (WebSockets are outside the same-origin
policy), and viser 1.1 accepts every handshake: a page on another site, or a DNS-rebinding name
pointing at 127.0.0.1, could open the viewer's socket and read the jobs list and every flight it
plays. Here, as on the service (``quadtune.api.guards``):

- a ``Host`` header the service would refuse (not an IP, ``localhost``, the bound name or an
  ``--allowed-host``) is answered 421, for the viewer's HTTP files and its WebSocket alike;
- a WebSocket handshake whose ``Origin`` is not the viser port's own origin (its client page is
  served from that port, so its socket's Origin is always that) is answered 403. Clients that send
  no Origin (scripts, tests) are not browsers and are let in, as on the service.

viser 1.1 offers no hook for this, so :func:`guarded_serve` wraps the ``process_request`` that
viser passes to ``websockets.asyncio.server.serve`` while the ``ViserServer`` starts (viser's
``start()`` returns only once its server is listening). The pin ``viser>=1.1.1,<1.2`` holds that
call site; tests/test_viewer_service.py fails if a viser release stops going through it.
"""

from __future__ import annotations

import contextlib
import http
import inspect
from collections.abc import Callable, Iterator

import websockets.asyncio.server as ws_server

from quadtune.api.guards import host_name, same_origin


def handshake_check(host_ok: Callable[[str], bool]):
    """A ``process_request`` callback refusing what the service's rules refuse (else None)."""

    def check(connection, request):
        hosts, origins = request.headers.get_all("Host"), request.headers.get_all("Origin")
        host = hosts[0] if len(hosts) == 1 else ""  # none or several: refused as no host
        if not host_ok(host):
            return connection.respond(http.HTTPStatus.MISDIRECTED_REQUEST,
                                      f"host {host_name(host)[:100]!r} is not served here; start the service "
                                      "with --allowed-host NAME to allow it\n")
        upgrade = ",".join(request.headers.get_all("Upgrade")).lower()
        if "websocket" in upgrade and origins and not (len(origins) == 1 and same_origin(origins[0], host)):
            return connection.respond(http.HTTPStatus.FORBIDDEN, "cross-site connections are refused here\n")
        return None

    return check


@contextlib.contextmanager
def guarded_serve(host_ok: Callable[[str], bool]) -> Iterator[list[int]]:
    """While active, every ``websockets.asyncio.server.serve`` call runs ``handshake_check`` before
    its own ``process_request``. Yields a list that counts the servers so guarded (a test checks
    viser's start went through it: no count, no guard)."""
    original = ws_server.serve
    check = handshake_check(host_ok)
    guarded: list[int] = []

    def serve(*args, process_request=None, **kwargs):
        async def both(connection, request):
            refused = check(connection, request)
            if refused is not None or process_request is None:
                return refused
            answer = process_request(connection, request)
            return (await answer) if inspect.isawaitable(answer) else answer

        guarded.append(1)
        return original(*args, process_request=both, **kwargs)

    ws_server.serve = serve  # type: ignore[assignment,misc]
    try:
        yield guarded
    finally:
        ws_server.serve = original  # type: ignore[misc]
