"""Simulation: the batched JIT kernel and the public ``simulate``."""

from quadtune.sim.core import MAX_DISTANCE_M, SimResult, SimSetup, prepare, run_batch, simulate

__all__ = ["MAX_DISTANCE_M", "SimResult", "SimSetup", "prepare", "run_batch", "simulate"]
