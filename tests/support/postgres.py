"""A real PostgreSQL server for the tests, in a temporary folder, on a free loopback port.

Debian's binaries (``initdb``, ``pg_ctl``) refuse to run as root, so as root the cluster is made and
run by the unprivileged ``postgres`` user (``runuser``); as anyone else, by that user. ``available()``
says why not when it cannot run (no binaries, no such user, no psycopg): the tests that need it are
skipped with that reason, and only then.
"""

from __future__ import annotations

import contextlib
import os
import pwd
import shutil
import subprocess
import tempfile
from collections.abc import Iterator
from pathlib import Path

from tests.support.live_server import free_port

USER = "postgres"


def _tool(name: str) -> str | None:
    """``name`` on PATH, else in Debian's versioned folder (the package puts only wrappers on PATH)."""
    found = shutil.which(name)
    if found:
        return found
    versions = sorted(Path("/usr/lib/postgresql").glob(f"*/bin/{name}"), key=lambda p: p.parts[-3])
    return str(versions[-1]) if versions else None


def _as_user(cmd: list[str]) -> list[str]:
    return ["runuser", "-u", USER, "--", *cmd] if os.geteuid() == 0 else cmd


def available() -> str | None:
    """None when a server can be started here, else why not (the skip reason)."""
    for tool in ("initdb", "pg_ctl", "psql"):
        if _tool(tool) is None:
            return f"PostgreSQL's {tool} is not on PATH (Debian's postgresql package)"
    if os.geteuid() == 0:
        try:
            pwd.getpwnam(USER)
        except KeyError:
            return f"running as root and there is no {USER!r} user to run PostgreSQL as"
        if shutil.which("runuser") is None:
            return "running as root without runuser"
    try:
        import psycopg  # noqa: F401
    except ImportError:
        return "psycopg is not installed (the quadtune[postgres] extra)"
    return None


@contextlib.contextmanager
def postgres_server() -> Iterator[str]:
    """Start a throw-away cluster; yield its SQLAlchemy URL; stop it and remove its folder."""
    folder = Path(tempfile.mkdtemp(prefix="qt-pg-", dir="/tmp"))
    if os.geteuid() == 0:
        shutil.chown(folder, USER, USER)
    data = folder / "data"
    port = free_port()
    subprocess.run(_as_user([str(_tool("initdb")), "-D", str(data), "-A", "trust", "-U", "qt", "--no-sync"]),
                   check=True, capture_output=True, timeout=120)
    opts = f"-p {port} -k {folder} -c listen_addresses=127.0.0.1 -c fsync=off -c max_connections=200"
    pg_ctl = str(_tool("pg_ctl"))
    subprocess.run(_as_user([pg_ctl, "-D", str(data), "-o", opts, "-l", str(folder / "log"), "-w", "start"]),
                   check=True, capture_output=True, timeout=120)
    try:
        subprocess.run(_as_user([str(_tool("psql")), "-h", "127.0.0.1", "-p", str(port), "-U", "qt", "-d", "postgres",
                                 "-c", "CREATE DATABASE quadtune"]), check=True, capture_output=True, timeout=60)
        yield f"postgresql+psycopg://qt@127.0.0.1:{port}/quadtune"
    finally:
        subprocess.run(_as_user([pg_ctl, "-D", str(data), "-m", "immediate", "stop"]), capture_output=True, timeout=60)
        shutil.rmtree(folder, ignore_errors=True)
