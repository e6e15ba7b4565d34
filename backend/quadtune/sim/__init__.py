"""Simulation: the batched JIT kernel and the public ``simulate``.

The names load on first use (PEP 562): ``quadtune.sim.trajectory`` (a stored flight, read by the
service and the viewer) is numba-free, and importing it must not load the kernel through this file.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from quadtune.sim.core import MAX_DISTANCE_M, SimResult, SimSetup, prepare, run_batch, simulate

__all__ = ["MAX_DISTANCE_M", "SimResult", "SimSetup", "prepare", "run_batch", "simulate"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from quadtune.sim import core

        return getattr(core, name)
    raise AttributeError(f"module 'quadtune.sim' has no attribute {name!r}")
