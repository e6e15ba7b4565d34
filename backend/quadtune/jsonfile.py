"""Reading a user's JSON file with a one-line message for what went wrong."""

from __future__ import annotations

import json
from pathlib import Path

from quadtune.errors import ConfigError


def read_json_file(path: str | Path, what: str) -> object:
    """The parsed contents of ``path``; ``ValueError`` naming ``what`` ("gains file", "protocol
    file", …) when it cannot be read or is not JSON."""
    try:
        return json.loads(Path(path).read_text())
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {path}: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{what} {path} is not JSON: {exc.msg} (line {exc.lineno})") from None
