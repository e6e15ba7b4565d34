"""Does a response model describe a payload completely? For the ``*Public`` models of
``quadtune.api.models``: every key of the payload is a declared field (no extras passed through
undescribed, at any depth) and the model writes back exactly the payload the service built."""

from __future__ import annotations

import json
import math

from pydantic import BaseModel, TypeAdapter


def _finite(value):
    """The payload as the service writes it: non-finite floats are null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def _undescribed(obj, where: str = "$") -> list[str]:
    if isinstance(obj, BaseModel):
        out = [f"{where}.{k}" for k in (obj.model_extra or {})]
        for name in type(obj).model_fields:
            out += _undescribed(getattr(obj, name), f"{where}.{name}")
        return out
    if isinstance(obj, dict):
        return [p for k, v in obj.items() for p in _undescribed(v, f"{where}[{k!r}]")]
    if isinstance(obj, list):
        return [p for i, v in enumerate(obj) for p in _undescribed(v, f"{where}[{i}]")]
    return []


def assert_described(model: type[BaseModel], payload: dict) -> None:
    """``payload`` (a dict a route returns, or its JSON answer) validates against ``model`` with no
    undeclared key, and the model's JSON is the payload's (so the API's answer did not change)."""
    parsed = model.model_validate(payload)
    extra = _undescribed(parsed)
    assert not extra, f"{model.__name__} does not describe {extra[:10]}"
    assert json.loads(TypeAdapter(model).dump_json(parsed)) == _finite(payload)
