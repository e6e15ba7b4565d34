"""Why a flight ended: the kernel's exit-reason codes (pure Python, no numba, so the store and the
API can name them without loading the kernel)."""

from __future__ import annotations

from enum import IntEnum


class ExitReason(IntEnum):
    """How a flight ended. The kernel writes the integer code; ``label`` is what the store keeps.

    ``NON_FINITE``, ``TILT`` and ``TOO_FAR`` are divergence (docs/engine.md, "Conventions"): the
    flight is cut at its last valid state and tuning gives it the divergence penalty. ``PRUNED`` is
    not divergence: exact early abandoning (docs/engine.md, "Exact early abandoning") stopped a
    tuning flight once its partial eq. 6 cost proved the optimizer would reject it; its cost is a
    lower bound and it never gets the penalty. ``simulate`` and evaluations never prune.

    ``UNSTABLE`` and ``LOW_MARGIN`` are never flown: stability-aware tuning (docs/engine.md,
    "Stability-aware tuning") rejects a candidate whose closed loop at hover is unstable in some
    axis, or below a margin floor, before its flights, and gives it a cost above every flight's.
    The kernel never writes them."""

    COMPLETED = 0  # flew the whole duration
    NON_FINITE = 1  # a state component turned NaN or infinite
    TILT = 2  # roll or pitch past 90°
    TOO_FAR = 3  # farther than MAX_DISTANCE_M from the reference
    PRUNED = 4  # abandoned by exact early abandoning (tuning only)
    UNSTABLE = 5  # rejected unflown: unstable at hover (stability-aware tuning only)
    LOW_MARGIN = 6  # rejected unflown: stable at hover but below a margin floor (tuning only)

    @property
    def diverged(self) -> bool:
        return self in (ExitReason.NON_FINITE, ExitReason.TILT, ExitReason.TOO_FAR)

    @property
    def label(self) -> str:
        """Lower-case name (``"completed"``, ``"too_far"``, …): the stored and JSON form."""
        return self.name.lower()

    @classmethod
    def from_label(cls, label: str) -> ExitReason:
        return cls[label.upper()]


EXIT_LABELS = tuple(r.label for r in ExitReason)
