"""The error tree: user mistakes are ``QuadtuneError``s mapped once by each front end; bugs surface."""

from __future__ import annotations

import subprocess
import sys

import pytest

from quadtune import cli
from quadtune.errors import USER_ERRORS, ConfigError, Conflict, NotFound, QuadtuneError, UsageError


def test_tree():
    assert issubclass(ConfigError, ValueError)  # pydantic validators and ValueError callers keep working
    assert issubclass(NotFound, LookupError) and issubclass(Conflict, RuntimeError)
    for cls in (ConfigError, NotFound, Conflict, UsageError):
        assert issubclass(cls, QuadtuneError) and cls in USER_ERRORS


def test_domain_code_raises_config_errors():
    from quadtune.control import gains_from_any
    from quadtune.optim import get_optimizer
    from quadtune.scenarios import get_scenario

    with pytest.raises(ConfigError, match="unknown algorithm"):
        get_optimizer("ga", [0.0], [1.0])
    with pytest.raises(ConfigError, match="scenario 'waypoints'"):
        get_scenario({"type": "waypoints", "times": [0, "soon"]})
    with pytest.raises(ConfigError, match="gains must be numbers"):
        gains_from_any(["a"] * 18)


def test_cli_reports_user_errors_but_not_bugs(monkeypatch, capsys):
    assert cli.main(["tune", "-s", "square", "-n", "8", "-i", "1", "-q"]) == cli.EXIT_USAGE
    assert "unknown scenario" in capsys.readouterr().err

    def broken(*_args, **_kwargs):
        raise ValueError("a bug, not a bad argument")

    monkeypatch.setattr("quadtune.tuning.tune", broken)
    with pytest.raises(ValueError, match="a bug"):  # no longer turned into "exit 2"
        cli.main(["tune", "-n", "8", "-i", "1", "-q"])


def test_paper_does_not_import_the_cli():
    code = "import sys, quadtune.paper; assert 'quadtune.cli' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)
