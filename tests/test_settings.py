"""Settings: a flag beats the environment, which beats the default; every variable of the table."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from quadtune.api.server import settings_from_args
from quadtune.api.settings import Settings
from quadtune.cli import build_parser, main
from quadtune.errors import ConfigError


def test_environment_then_defaults(monkeypatch):
    for name, value in {"QUADTUNE_PORT": "9001", "QUADTUNE_WORKERS": "3", "QUADTUNE_CHECKPOINT_S": "0.5",
                        "QUADTUNE_HEADER_TIMEOUT_S": "4", "QUADTUNE_ALLOWED_HOSTS": "a.example, b.example",
                        "QUADTUNE_API_TOKEN": "", "QUADTUNE_DASK_SCHEDULER": "", "QUADTUNE_VIEWER": "false"}.items():
        monkeypatch.setenv(name, value)
    s = Settings()
    assert (s.port, s.workers, s.checkpoint_every_s, s.timeout_header_s) == (9001, 3, 0.5, 4.0)
    assert s.allowed_hosts == ("a.example", "b.example") and s.viewer is False
    assert s.api_token is None and s.dask_scheduler is None  # empty = unset
    assert s.host == "127.0.0.1" and s.viser_port == 8080  # untouched defaults


def test_flags_win_over_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("QUADTUNE_PORT", "9001")
    monkeypatch.setenv("QUADTUNE_DATA_DIR", str(tmp_path / "env"))
    args = build_parser().parse_args(["serve", "--port", "9100", "--no-viewer", "--allowed-host", "x.example"])
    s = settings_from_args(args)
    assert s.port == 9100 and s.viewer is False and s.allowed_hosts == ("x.example",)
    assert s.data_dir == tmp_path / "env"  # not given as a flag: the environment's


@pytest.mark.parametrize("argv, env, message", [
    (["--port", "-1"], {}, "--port: Input should be greater than or equal to 1 (got -1)"),
    ([], {"QUADTUNE_WORKERS": "0"}, "QUADTUNE_WORKERS: Input should be greater than or equal to 1 (got '0')"),
    (["--workers", "200"], {}, "--workers: Input should be less than or equal to 64 (got 200)"),
    (["--database-url", "nope://x"], {}, "database URL nope://x: Can't load plugin: sqlalchemy.dialects:nope"),
    (["--database-url", "sqlite:///TMP/no/such/folder/q.sqlite3"], {},
     "cannot open the database sqlite:///TMP/no/such/folder/q.sqlite3: unable to open database file"),
    (["--dask-scheduler", "scheduler-without-port"], {},
     "Dask scheduler address 'scheduler-without-port' is not usable: missing port number in address "
     "'scheduler-without-port' (expected tcp://HOST:PORT, e.g. tcp://127.0.0.1:8786)"),
    ([], {"QUADTUNE_DATABASE_URL": "postgresql+nodriver://me:secret@db/quadtune"},
     "database URL postgresql+nodriver://me:***@db/quadtune: "
     "Can't load plugin: sqlalchemy.dialects:postgresql.nodriver"),
])
def test_a_bad_setting_is_one_line_naming_it(tmp_path, argv, env, message):
    """A real ``quadtune serve``: it stops before starting anything, with exit status 2 (``--port -1``
    used to run the whole start-up and end in uvicorn's error, status 3; a bad variable was
    pydantic's traceback)."""
    argv, message = [a.replace("TMP", str(tmp_path)) for a in argv], message.replace("TMP", str(tmp_path))
    proc = subprocess.run([sys.executable, "-m", "quadtune", "serve", "--no-viewer", "--data-dir", str(tmp_path),
                           *argv], env={**os.environ, **env}, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stderr == f"quadtune: error: {message}\n", proc.stderr


def test_paper_names_a_database_url_or_scheduler_it_cannot_use(tmp_path, capsys):
    assert main(["paper", "--quick", "--out", str(tmp_path / "r"), "--database-url", "nope://x"]) == 2
    err = capsys.readouterr().err
    assert err == "quadtune: error: database URL nope://x: Can't load plugin: sqlalchemy.dialects:nope\n"
    assert main(["paper", "--quick", "--out", str(tmp_path / "r"), "--dask-scheduler", "tcp://host:99999"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("quadtune: error: Dask scheduler address 'tcp://host:99999' is not usable: ") and (
        err.count("\n") == 1), err


def test_ports_are_tcp_ports(monkeypatch):
    """uvicorn takes port 70000 as 70000 mod 65536 and announces a URL nothing listens on."""
    monkeypatch.setenv("QUADTUNE_VISER_PORT", "70000")
    with pytest.raises(ConfigError, match=r"^QUADTUNE_VISER_PORT: Input should be less than or equal to 65535"):
        settings_from_args(build_parser().parse_args(["serve"]))
    with pytest.raises(ConfigError, match=r"^--port: Input should be greater than or equal to 1 \(got 0\)"):
        settings_from_args(build_parser().parse_args(["serve", "--port", "0"]))
