"""A user's files: reading their JSON files, and proving up front that an output can be written,
each with a one-line message (``ConfigError``) for what went wrong.

The output checks run before the work whose result they will hold: a tuning run or a protocol that
ends in a traceback about a missing folder has thrown its minutes away."""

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


def check_writable_folder(path: str | Path, what: str) -> Path:
    """Create the folder ``path`` (with its parents) and write and remove a probe file in it;
    ``ConfigError`` naming ``what`` ("data folder", "--out folder") when that fails."""
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".quadtune-write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise ConfigError(f"the {what} {folder} is not writable ({exc.strerror or exc})") from None
    return folder


def check_writable_file(path: str | Path, what: str) -> Path:
    """Prove that the file ``path`` can be written (opened for appending, so an existing file is
    kept as it is; one the probe created is removed again); ``ConfigError`` naming ``what``."""
    target = Path(path)
    existed = target.exists()
    try:
        if target.is_dir():
            raise IsADirectoryError(21, "Is a directory")
        with target.open("a"):
            pass
        if not existed:
            target.unlink()
    except OSError as exc:
        raise ConfigError(f"the {what} {target} is not writable ({exc.strerror or exc})") from None
    return target
