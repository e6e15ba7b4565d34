"""The package version, the code version (git commit) and the engine version recorded with every run."""

from __future__ import annotations

import functools
import subprocess
from pathlib import Path

__version__ = "0.1.0"

# The version of the numbers: a job's J, gains and metrics are reproducible from its config and
# seed under one engine version. It changes only when a change of the code changes the numbers
# (a new simulation kernel, a new integration of eq. 1), never for a refactor or a new feature:
# unlike ``code_version()``, two runs with equal engine versions are comparable across commits.
# Jobs stored before it existed (Alembic revision 0007) are engine 1, today's RK4 kernel.
# A comparison treats jobs of different engine versions as different problems (docs/api.md
# "Comparison").
ENGINE_VERSION = 1


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """``<version>+g<commit>[.dirty]`` from git when the source is a checkout, else the version."""
    root = Path(__file__).resolve().parents[2]
    try:
        commit = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short=12", "HEAD"],
            capture_output=True, text=True, timeout=5, check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True, text=True, timeout=5, check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return __version__
    return f"{__version__}+g{commit}{'.dirty' if dirty else ''}" if commit else __version__
