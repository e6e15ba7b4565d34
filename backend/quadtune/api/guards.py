"""The service's front door (docs/service.md, "Cross-site policy and limits"), one ASGI middleware:

1. **Host allow-list** (DNS rebinding): the ``Host`` header must be an IP address, ``localhost``,
   the name the service was bound to, or one given with ``--allowed-host``; else 421. A rebinding
   attack needs the attacker's *name* in ``Host``, so IP literals are safe to accept.
2. **Cross-site writes**: a state-changing request (POST, PUT, PATCH, DELETE) whose ``Origin`` is
   not the service's own, or whose ``Sec-Fetch-Site`` is ``cross-site``, is refused with 403; one
   whose ``Content-Type`` is not JSON is refused with 415 — so a plain HTML form on another site
   (which cannot send JSON without a CORS preflight, and no CORS is granted) can change nothing.
3. **Body limit**: a body over ``max_body_bytes`` is refused with 413 before it is parsed.
4. **Response headers** on every answer (``SECURITY_HEADERS``): a Content-Security-Policy that runs
   only the service's own scripts (an HTML page with inline scripts names their hashes,
   ``page_policy``) and lets only the service's own pages frame it (``frame-ancestors 'self'``,
   and ``X-Frame-Options: SAMEORIGIN`` for older browsers), ``nosniff``, and a Referrer-Policy that
   never sends a page's URL (job ids, selections) to another site. The dashboard keeps the API
   token in localStorage: a script injected from elsewhere is what would steal it.

5. **Token**: with an API token configured, a state-changing request without it is a 401.
6. **Admission** (load shedding): at most ``max_in_flight`` requests are inside the application at
   once (running on a request thread or waiting for one; the event stream's long-lived responses
   do not count). One more is answered ``503`` with ``Retry-After`` at once, without touching the
   database: a crowd gets fast refusals it can retry instead of a queue that outlives it.

Everything here is plain ASGI: Starlette's ``BaseHTTPMiddleware`` costs a task group and two
memory streams per request, a large share of a job read.

The viser playback port applies rules 1 and 2 to its own handshake (``quadtune.viewer.guard``).
"""

from __future__ import annotations

import base64
import hashlib
import hmac
import ipaddress
import json
import re
from collections.abc import Callable, Iterable, Mapping
from urllib.parse import urlsplit

from starlette.types import ASGIApp, Message, Receive, Scope, Send

STATE_CHANGING = frozenset({"POST", "PUT", "PATCH", "DELETE"})
RETRY_AFTER_S = 1  # what a shed request is told to wait
# Requests inside the application at once (docs/service.md, "Load"): with REQUEST_THREADS threads
# serving, the rest wait in this bounded queue; at ~5 ms of CPU per read on 2 cores a full queue
# drains in well under a second.
MAX_IN_FLIGHT = 64
UNCOUNTED_PATHS = ("/api/events",)  # open for minutes: they hold no thread and no connection
MAX_BODY_BYTES = 1_048_576  # 1 MiB: ten 1,000-waypoint scenarios fit several times over
LOOPBACK_NAMES = frozenset({"localhost", "localhost.localdomain"})


# The policy of every page: the service's own files only. Styles may be inline (plotly and the
# viewer page set them); scripts never are, unless ``page_policy`` names their hashes.
CSP: dict[str, tuple[str, ...]] = {
    "default-src": ("'self'",), "script-src": ("'self'",), "style-src": ("'self'", "'unsafe-inline'"),
    "img-src": ("'self'", "data:", "blob:"), "font-src": ("'self'", "data:"), "connect-src": ("'self'",),
    "worker-src": ("'self'", "blob:"), "frame-src": ("'self'",), "frame-ancestors": ("'self'",),
    "object-src": ("'none'",), "base-uri": ("'none'",), "form-action": ("'self'",),
}


def content_security_policy(*, scripts: Iterable[str] = (), frames: Iterable[str] = ()) -> str:
    """``CSP`` with extra script sources (``'sha256-…'`` of inline scripts) and frame sources."""
    extra = {"script-src": tuple(scripts), "frame-src": tuple(frames)}
    return "; ".join(f"{k} {' '.join(v + extra.get(k, ()))}" for k, v in CSP.items())


_INLINE_SCRIPT = re.compile(r"<script(?![^>]*\bsrc=)[^>]*>(.*?)</script>", re.S | re.I)


def page_policy(html: str, *, frames: Iterable[str] = ()) -> str:
    """The policy of an HTML page whose inline scripts are its own: each one's hash is allowed
    (a script injected into it would have another hash and not run)."""
    hashes = [f"'sha256-{base64.b64encode(hashlib.sha256(m.encode()).digest()).decode()}'"
              for m in _INLINE_SCRIPT.findall(html)]
    return content_security_policy(scripts=hashes, frames=frames)


SECURITY_HEADERS: tuple[tuple[bytes, bytes], ...] = (
    (b"content-security-policy", content_security_policy().encode()),
    (b"x-frame-options", b"SAMEORIGIN"),
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"same-origin"),
)


def host_name(host_header: str) -> str:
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


def host_rule(allowed_hosts: Iterable[str] = ()) -> Callable[[str], bool]:
    """Rule 1 as a predicate on a ``Host`` header (the service's and the viser port's)."""
    names = {h.strip().lower().strip("[]") for h in allowed_hosts if h and h.strip()}
    any_host = "*" in names
    allowed = frozenset(names | LOOPBACK_NAMES)

    def host_ok(host_header: str) -> bool:
        name = host_name(host_header)
        return any_host or name in allowed or _is_ip(name) or name.endswith(".localhost")

    return host_ok


def token_ok(headers: Mapping[str, str], token: str | None) -> bool:
    """True when no token is configured, or the request's (lower-case) ``headers`` carry it
    (Bearer or X-API-Token)."""
    if not token:
        return True
    auth = headers.get("authorization", "")
    given = auth[7:].strip() if auth.lower().startswith("bearer ") else headers.get("x-api-token", "")
    return hmac.compare_digest(given.encode(errors="replace"), token.encode())


def with_security_headers(send: Send) -> Send:
    """``send`` that adds ``SECURITY_HEADERS`` to a response lacking them (a route may set its own
    Content-Security-Policy, e.g. one that names its inline scripts)."""

    async def wrapped(message: Message) -> None:
        if message["type"] == "http.response.start":
            headers = list(message.get("headers", ()))
            present = {k.lower() for k, _ in headers}
            headers += [(k, v) for k, v in SECURITY_HEADERS if k not in present]
            message = {**message, "headers": headers}
        await send(message)

    return wrapped


class Guards:
    def __init__(self, app: ASGIApp, *, allowed_hosts: Iterable[str] = (), max_body_bytes: int = MAX_BODY_BYTES,
                 api_token: str | None = None, max_in_flight: int = MAX_IN_FLIGHT):
        self.app = app
        self.host_ok = host_rule(allowed_hosts)
        self.max_body = int(max_body_bytes)
        self.api_token = api_token
        self.max_in_flight = int(max_in_flight)
        self.in_flight = 0  # only touched on the event loop's thread: no lock needed
        self.shed = 0  # requests answered 503 by admission, for the log and tests

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        send = with_security_headers(send)
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope["headers"]}
        host = headers.get("host", "")
        if not self.host_ok(host):
            await _refuse(send, 421, f"host {host_name(host)[:100]!r} is not served here; "
                                     "start the service with --allowed-host NAME to allow it")
            return
        if scope["method"] in STATE_CHANGING:
            origin = headers.get("origin")
            if headers.get("sec-fetch-site") == "cross-site" or (
                    origin is not None and not same_origin(origin, host)):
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
        if scope["method"] in STATE_CHANGING and not token_ok(headers, self.api_token):
            await _refuse(send, 401, "missing or wrong API token", ((b"www-authenticate", b"Bearer"),))
            return
        if scope["path"].startswith(UNCOUNTED_PATHS):
            await self.app(scope, receive, send)
            return
        if self.in_flight >= self.max_in_flight:
            self.shed += 1
            await _refuse(send, 503, f"the service is busy ({self.in_flight} requests in progress); retry shortly",
                          ((b"retry-after", str(RETRY_AFTER_S).encode()),))
            return
        self.in_flight += 1
        try:
            await self._admitted(scope, receive, send, headers, declared)
        finally:
            self.in_flight -= 1

    async def _admitted(self, scope: Scope, receive: Receive, send: Send, headers: dict[str, str],
                        declared: str | None) -> None:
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


def same_origin(origin: str, host_header: str) -> bool:
    """The page's origin names this service's host and port (the scheme may differ behind a TLS proxy)."""
    return urlsplit(origin).netloc.lower() == host_header.strip().lower() != ""


async def _refuse(send: Send, status: int, detail: str, extra: tuple[tuple[bytes, bytes], ...] = ()) -> None:
    body = json.dumps({"detail": detail}).encode()
    # a shed request keeps its connection: closing it would make the client pay a new handshake
    close = () if status == 503 else ((b"connection", b"close"),)
    await send({"type": "http.response.start", "status": status,
                "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
                            *close, *extra]})
    await send({"type": "http.response.body", "body": body})
