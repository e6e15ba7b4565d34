"""The service's front door (docs/service.md, "Cross-site policy and limits"), one ASGI middleware:

1. **Host allow-list** (DNS rebinding): the ``Host`` header must be an IP address, ``localhost``,
   the name the service was bound to, or one given with ``--allowed-host``; else 421. A rebinding
   attack needs the attacker's *name* in ``Host``, so IP literals are safe to accept.
2. **Cross-site writes**: a state-changing request (POST, PUT, PATCH, DELETE) whose ``Origin`` is
   not the service's own, or whose ``Sec-Fetch-Site`` is ``cross-site``, is refused with 403; one
   whose ``Content-Type`` is not JSON is refused with 415 — so a plain HTML form on another site
   (which cannot send JSON without a CORS preflight, and no CORS is granted) can change nothing.
3. **Body limit**: a body over ``max_body_bytes`` is refused with 413 before it is parsed.
"""

from __future__ import annotations

import ipaddress
import json
from collections.abc import Iterable
from urllib.parse import urlsplit

from starlette.types import ASGIApp, Message, Receive, Scope, Send

STATE_CHANGING = frozenset({"POST", "PUT", "PATCH", "DELETE"})
MAX_BODY_BYTES = 1_048_576  # 1 MiB: ten 1,000-waypoint scenarios fit several times over
LOOPBACK_NAMES = frozenset({"localhost", "localhost.localdomain"})


def _host_name(host_header: str) -> str:
    """``example.org:8000`` → ``example.org``; ``[::1]:8000`` → ``::1`` (lower case)."""
    h = host_header.strip().lower()
    if h.startswith("["):
        return h[1:h.find("]")] if "]" in h else h
    return h.rsplit(":", 1)[0] if h.count(":") == 1 else h


def _is_ip(name: str) -> bool:
    try:
        ipaddress.ip_address(name)
    except ValueError:
        return False
    return True


def _json_type(content_type: str) -> bool:
    media = content_type.split(";", 1)[0].strip().lower()
    return media == "application/json" or (media.startswith("application/") and media.endswith("+json"))


class Guards:
    def __init__(self, app: ASGIApp, *, allowed_hosts: Iterable[str] = (), max_body_bytes: int = MAX_BODY_BYTES):
        self.app = app
        names = {h.strip().lower().strip("[]") for h in allowed_hosts if h and h.strip()}
        self.any_host = "*" in names
        self.allowed = frozenset(names | LOOPBACK_NAMES)
        self.max_body = int(max_body_bytes)

    def host_ok(self, host_header: str) -> bool:
        name = _host_name(host_header)
        return self.any_host or name in self.allowed or _is_ip(name) or name.endswith(".localhost")

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope["headers"]}
        host = headers.get("host", "")
        if not self.host_ok(host):
            await _refuse(send, 421, f"host {_host_name(host)[:100]!r} is not served here; "
                                     "start the service with --allowed-host NAME to allow it")
            return
        if scope["method"] in STATE_CHANGING:
            origin = headers.get("origin")
            if headers.get("sec-fetch-site") == "cross-site" or (
                    origin is not None and not _same_origin(origin, host)):
                await _refuse(send, 403, "cross-site requests may not change anything here")
                return
            ctype = headers.get("content-type")
            if ctype is not None and not _json_type(ctype):
                await _refuse(send, 415, "request bodies are JSON: send Content-Type: application/json")
                return
        declared = headers.get("content-length")
        if declared is not None:
            if not declared.isdigit():
                await _refuse(send, 400, "Content-Length is not a number")
                return
            if int(declared) > self.max_body:
                await _refuse(send, 413, f"the request body is over the limit of {self.max_body} bytes")
                return
        if declared is None and "chunked" not in headers.get("transfer-encoding", ""):
            await self.app(scope, receive, send)
            return
        # read (at most max_body bytes of) the body here, then hand it on whole
        chunks: list[bytes] = []
        size = 0
        while True:
            msg = await receive()
            if msg["type"] != "http.request":
                return  # the client went away
            body = msg.get("body", b"")
            size += len(body)
            if size > self.max_body:
                await _refuse(send, 413, f"the request body is over the limit of {self.max_body} bytes")
                return
            chunks.append(body)
            if not msg.get("more_body", False):
                break
        replayed = False

        async def replay() -> Message:
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": b"".join(chunks), "more_body": False}
            return await receive()

        await self.app(scope, replay, send)


def _same_origin(origin: str, host_header: str) -> bool:
    """The page's origin names this service's host and port (the scheme may differ behind a TLS proxy)."""
    return urlsplit(origin).netloc.lower() == host_header.strip().lower() != ""


async def _refuse(send: Send, status: int, detail: str) -> None:
    body = json.dumps({"detail": detail}).encode()
    await send({"type": "http.response.start", "status": status,
                "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
                            (b"connection", b"close")]})
    await send({"type": "http.response.body", "body": body})
