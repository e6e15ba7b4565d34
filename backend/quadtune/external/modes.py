"""The cross-check's vocabulary (plain Python, no numba, no rotorpy): the simulators, the modes, the
pinned RotorPy release and whether it is installed."""

from __future__ import annotations

from enum import StrEnum

# The rotorpy release whose private ``Multirotor._s_dot_fn`` quadtune.external.flight's
# PaperMultirotor overrides (pyproject's ``rotorpy`` extra pins the same version; a cross-check
# refuses another).
ROTORPY_VERSION = "3.0.0"


class Simulator(StrEnum):
    """The independent simulators a cross-check can fly in."""

    ROTORPY = "rotorpy"


class CrosscheckMode(StrEnum):
    """``ideal``: the paper's actuators and drag in RotorPy's rigid body; ``full``: RotorPy's motors,
    speed limits and rotor drag (docs/engine.md, "Cross-checking in RotorPy")."""

    IDEAL = "ideal"
    FULL = "full"


def rotorpy_available() -> str | None:
    """None when the pinned rotorpy is installed, else the one-line reason (what to install)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        found = version("rotorpy")
    except PackageNotFoundError:
        return "RotorPy is not installed: pip install 'quadtune[rotorpy]'"
    if found != ROTORPY_VERSION:
        return f"the cross-check needs rotorpy {ROTORPY_VERSION} (it overrides a private method), not {found}"
    return None
