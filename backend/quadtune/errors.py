"""The errors quadtune raises on purpose, in one small tree.

Everything a *user* can cause (a bad config value, an unknown name, a missing job, a command that
does not fit a job's state) is a ``QuadtuneError``; anything else is a bug and must surface as one.
The two front ends map the tree once, in one place each:

- the CLI (``quadtune.cli.main``) prints ``quadtune: error: <message>`` and exits with status 2 for
  ``USER_ERRORS``, and lets every other exception raise with its traceback;
- the API (``quadtune.api.app``) registers exception handlers: ``NotFound`` → 404, ``Conflict`` →
  409, ``ConfigError`` → 422 (the routers raise these and never build HTTP errors themselves);
- the Python client (``quadtune.client``) maps a service's answers back: a 404 is a ``NotFound``,
  a 409 a ``Conflict``, a 4xx of bad input a ``ConfigError``, each also a ``ServiceError``.

``ConfigError`` is also a ``ValueError`` so that pydantic validators that call domain code turn it
into a 422 naming the field, and callers written against ``ValueError`` keep working.
"""

from __future__ import annotations


class QuadtuneError(Exception):
    """Base of every error quadtune raises deliberately (a user's mistake, not a bug)."""


class ConfigError(QuadtuneError, ValueError):
    """A configuration value is wrong: an unknown algorithm or scenario, bounds, a budget, a file
    that does not parse. The message is one line that names the offending value; ``field``, where
    given, is the key it is about (a hyper-parameter's name), so the API can put it in a 422's loc."""

    def __init__(self, message: str, *, field: str | None = None) -> None:
        super().__init__(message)
        self.field = field


class NotFound(QuadtuneError, LookupError):
    """A job, experiment or trajectory that is not in the store (HTTP 404)."""


class Conflict(QuadtuneError, RuntimeError):
    """A command that does not fit the current state, e.g. cancelling a finished job (HTTP 409)."""


class UsageError(QuadtuneError):
    """A bad command-line argument found after argparse's own checks (exit status 2)."""


class ServiceError(QuadtuneError):
    """A quadtune service refused a request, or could not be reached (``quadtune.client``). The
    message is the server's own one line (a 422 names the field); ``status`` is the HTTP status,
    None when no answer came."""

    def __init__(self, message: str, status: int | None = None, detail: object = None):
        super().__init__(message)
        self.status = status
        self.detail = detail


#: What the CLI reports as one line with exit status 2; everything else keeps its traceback.
USER_ERRORS: tuple[type[QuadtuneError], ...] = (ConfigError, UsageError, NotFound, Conflict, ServiceError)


PUBLIC_ERROR_MAX = 500  # characters of a job's or study's public ``error``


def one_line(text: str, limit: int = PUBLIC_ERROR_MAX) -> str:
    """The first non-empty line of ``text``, at most ``limit`` characters: what a public ``error``
    field shows. Tracebacks (with the server's paths) go to the log, never into the API."""
    line = next((ln.strip() for ln in text.splitlines() if ln.strip()), "")
    return line if len(line) <= limit else line[:limit - 1] + "…"


def public_error(exc: BaseException) -> str:
    """``Type: first line of the message`` (one line) for an exception a job or study ended with."""
    return one_line(f"{type(exc).__name__}: {exc}")
