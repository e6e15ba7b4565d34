"""422 bodies that always serialise and never echo a large input back.

FastAPI's default handler returns pydantic's errors with the offending ``input`` inside: a NaN
there makes the JSON response itself fail (a 500), and a 50 MB body would be sent back whole.
Here each error keeps ``type``, ``loc`` and ``msg``; ``input`` only when it is a small JSON scalar.
Every string echoed (a message, a location — a dict key is one —, an input) goes through
``printable``: a lone surrogate there would make the response itself fail to encode, so the
handler that reports bad text could never report it.
A validator's own message loses pydantic's "Value error, " prefix (the dashboard shows ``msg`` as
it is), and one raised through ``subfield_error`` names the key inside the field in ``loc``
(``["body", "hyper", "gamma"]``), so the form can show it beside that input.
"""

from __future__ import annotations

import math
from typing import Any

from fastapi import HTTPException, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic_core import PydanticCustomError

ECHO_MAX_CHARS = 200
ERRORS_MAX = 50
VALUE_ERROR_PREFIX = "Value error, "


def subfield_error(message: str, *keys: str) -> PydanticCustomError:
    """A validator's error about ``keys`` inside its field (a dict's entry): ``clean_error`` appends
    them to the 422's ``loc``."""
    return PydanticCustomError("value_error", "{message}", {"message": message, "subfield": ".".join(keys)})


def printable(text: str) -> str:
    """``text`` with each lone surrogate written as ``\\udXXX`` (it cannot be encoded as UTF-8):
    safe in any JSON response or log line."""
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


def _small_scalar(value: Any) -> bool:
    if value is None or isinstance(value, bool | int):
        return not isinstance(value, int) or abs(value) < 2**64
    if isinstance(value, float):
        return math.isfinite(value)
    return isinstance(value, str) and len(value) <= ECHO_MAX_CHARS


def _loc_part(part: Any) -> str | int:
    return part if isinstance(part, int) else printable(str(part)[:ECHO_MAX_CHARS])


def _echo(value: Any) -> Any:
    return printable(value) if isinstance(value, str) else value


def clean_error(err: dict) -> dict:
    msg = str(err.get("msg", ""))
    if msg.startswith(VALUE_ERROR_PREFIX):
        msg = msg[len(VALUE_ERROR_PREFIX):]
    out: dict[str, Any] = {"type": str(err.get("type", "value_error")),
                           "loc": [_loc_part(p) for p in err.get("loc", ())],
                           "msg": printable(msg[:1000])}
    if "input" in err and _small_scalar(err["input"]):
        out["input"] = _echo(err["input"])
    ctx = err.get("ctx")
    if isinstance(ctx, dict) and isinstance(ctx.get("subfield"), str) and ctx["subfield"]:
        out["loc"].extend(_loc_part(k) for k in ctx["subfield"].split("."))
    if isinstance(ctx, dict):
        simple = {printable(str(k)): _echo(v) for k, v in ctx.items()
                  if _small_scalar(v) and k not in ("message", "subfield")}
        if simple:
            out["ctx"] = simple
    return out


async def validation_error_handler(_request: Request, exc: RequestValidationError) -> JSONResponse:
    errors = list(exc.errors())
    return JSONResponse({"detail": [clean_error(e) for e in errors[:ERRORS_MAX]]}, status_code=422)


def field_error(loc: list[str | int], msg: str, kind: str = "value_error") -> HTTPException:
    """A 422 shaped like pydantic's, for checks that need the service's state (a configured cap)."""
    return HTTPException(422, [{"type": kind, "loc": [_loc_part(p) for p in loc], "msg": printable(msg)}])
