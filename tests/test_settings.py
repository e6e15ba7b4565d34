"""Settings: a flag beats the environment, which beats the default; every variable of the table."""

from __future__ import annotations

from quadtune.api.server import settings_from_args
from quadtune.api.settings import Settings
from quadtune.cli import build_parser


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
