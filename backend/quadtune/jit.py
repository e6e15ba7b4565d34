"""One place that configures numba for the simulation kernel.

``jit`` is ``numba.njit`` with on-disk caching, so a second process starts without recompiling.
numba keys a cached function on its own file only, not on the jitted functions it calls from
other modules; after an edit to ``dynamics.py`` a cached ``kernel.py`` would silently run the old
physics. So the cache lives in a folder named by a hash of every kernel source file: any edit
gets a fresh cache.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

_PKG = Path(__file__).resolve().parent
KERNEL_SOURCES = (
    "jit.py",
    "model/params.py",
    "model/dynamics.py",
    "control/pid.py",
    "sim/exits.py",
    "sim/kernel.py",
    "sim/metrics_kernel.py",
    "metrics.py",  # the Table 3 definitions metrics_kernel compiles in
)


def _cache_dir() -> str:
    digest = hashlib.sha256()
    for rel in KERNEL_SOURCES:
        digest.update((_PKG / rel).read_bytes())
    root = os.environ.get("QUADTUNE_NUMBA_CACHE") or os.environ.get("NUMBA_CACHE_DIR")
    base = Path(root) if root else Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "quadtune" / "numba"
    return str(base / digest.hexdigest()[:16])


numba.config.CACHE_DIR = _cache_dir()


# Reciprocal and contraction only: a division becomes a multiplication by a hoisted reciprocal
# and a·b + c may fuse. The kernel is latency-bound (each step waits on the last), and divisions
# on that path cost most. No "nnan"/"ninf": divergence detection relies on isfinite.
FASTMATH = {"arcp", "contract"}


def jit(fn=None, **options):
    """``numba.njit(cache=True, fastmath=FASTMATH, **options)``, usable bare or with options."""
    options.setdefault("cache", True)
    options.setdefault("fastmath", FASTMATH)
    if fn is None:
        return numba.njit(**options)
    return numba.njit(**options)(fn)
