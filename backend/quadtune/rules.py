"""The validity rules of a tuning set-up, written once and called by each front door: the optimizers
(``Optimizer.__init__``), the objective (``tuning.Objective``) and the wind (``WindConfig``) for Python
callers and the CLI, the API's schemas and the paper protocol's config.

Each function returns one-line messages (empty when all is well), so a caller can raise the first
(``ConfigError``), collect them all (the protocol file), or attach them to a field (the API).
Hyper-parameters have their own single rule, ``quadtune.optim.base.validate_hyper``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from numbers import Integral, Real

POPULATION_MIN = 4  # the smallest population every optimizer here accepts
ITERATIONS_MIN = 1
DURATION_MIN = 0.5  # seconds: the shortest flight a job may tune on (50 steps of the kernel's dt)
# Seeds (an optimizer's, a wind realisation's, a Monte Carlo study's) are numpy seeds, which must be
# non-negative; the upper end keeps them inside what the service stores and JSON readers keep exact.
SEED_MAX = 2**32 - 1
PORT_MAX = 65535  # TCP's; uvicorn would take 70000 as 70000 mod 65536 and announce the wrong URL
SEEDS_MAX = 100  # seeds of one experiment or paper protocol (each is a job per algorithm and set-up)
# Worker processes on one machine: each holds numba's compiled kernels (~0.2 GB); more than this is a
# typo (a cluster scales out through --dask-scheduler instead).
WORKERS_MAX = 64
# A PID gain's search bound: gains are non-negative (a negative gain turns the loop's feedback into
# positive feedback), and the upper end keeps a typo (1e9) from reaching the kernel as a bound.
GAIN_BOUND_MAX = 1.0e6
# Stability-aware tuning's optional margin floors (docs/engine.md, "Stability-aware tuning"):
# a gain margin above 40 dB (100×) or a phase margin of 90° or more no PID loop here can meet.
GAIN_MARGIN_FLOOR_MAX_DB = 40.0
PHASE_MARGIN_FLOOR_MAX_DEG = 90.0


def budget_errors(population: int, iterations: int) -> list[str]:
    out = []
    if int(population) < POPULATION_MIN:
        out.append(f"population must be at least {POPULATION_MIN}")
    if int(iterations) < ITERATIONS_MIN:
        out.append(f"iterations must be at least {ITERATIONS_MIN}")
    return out


def seed_errors(seed: object, name: str = "seed") -> list[str]:
    """``seed`` is an integer in 0..SEED_MAX (numpy refuses negative seeds with a message that names
    no option; bools are not seeds)."""
    if isinstance(seed, bool) or not isinstance(seed, Integral) or not 0 <= int(seed) <= SEED_MAX:
        return [f"{name} must be an integer in [0, {SEED_MAX}], not {seed}"]
    return []


def repeated_errors(values: Sequence[object], name: str) -> list[str]:
    """Each of ``values`` once: a wind seed listed twice only weighs that wind double in eq. 6's mean
    (and counts twice against the service's flight-second cap)."""
    seen: set = set()
    for v in values:
        if v in seen:
            return [f"{name} lists {v} twice"]
        seen.add(v)
    return []


def alpha_errors(alpha: object) -> list[str]:
    """eq. 6's overshoot weight is a finite number. (A negative one is allowed: it only turns
    pruning off, docs/engine.md.) NaN would reach the kernel as "no alpha given" and score every
    flight as diverged, so a run would end with a penalty cost and arbitrary gains."""
    if isinstance(alpha, bool) or not isinstance(alpha, Real) or not math.isfinite(float(alpha)):
        return [f"alpha (eq. 6's overshoot weight) must be a finite number, not {alpha}"]
    return []


def margin_floor_errors(min_gain_margin_db: object, min_phase_margin_deg: object) -> list[str]:
    """Each floor is None (no floor) or a finite number in [0, its maximum]."""
    out = []
    for name, value, high, unit in (("min_gain_margin_db", min_gain_margin_db, GAIN_MARGIN_FLOOR_MAX_DB, "dB"),
                                    ("min_phase_margin_deg", min_phase_margin_deg, PHASE_MARGIN_FLOOR_MAX_DEG, "°")):
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, Real) or not 0.0 <= float(value) <= high:
            out.append(f"{name} must be a number in [0, {high:g}] {unit} (or absent: no floor), not {value}")
    return out


def bounds_errors(lower: Sequence[float], upper: Sequence[float], names: Sequence[str] | None = None) -> list[str]:
    """lower < upper for every gain; ``names`` name the offending ones (default: their indices)."""
    if len(lower) != len(upper):
        return ["lower and upper bounds must have the same length"]
    bad = [(names[i] if names is not None and i < len(names) else str(i))
           for i in range(len(lower)) if not float(lower[i]) < float(upper[i])]
    if not bad:
        return []
    return [f"every lower bound must be below its upper bound (not so for {', '.join(bad)})"]


# Text a user names things with (labels, tags, notes, experiment names, hyper-parameter keys) is
# stored, exported and echoed in errors: it must be valid Unicode that every store, JSON encoder
# and CSV reader takes. A lone surrogate (``"\ud800"`` in JSON) cannot be encoded as UTF-8 at all
# (SQLite's driver and every JSON response fail on it), NUL ends a PostgreSQL text value, and
# non-characters (U+FDD0–U+FDEF, U+xFFFE/U+xFFFF) and C0/C1 controls are never meaningful in a name.
_BAD_TEXT = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f\ud800-\udfff\ufdd0-\ufdef"
                       + "".join(f"{chr(p << 16 | 0xFFFE)}{chr(p << 16 | 0xFFFF)}" for p in range(17)) + "]")
_BAD_LINE = re.compile("[\t\n\r]")


def _char_name(ch: str) -> str:
    code = ord(ch)
    if 0xD800 <= code <= 0xDFFF:
        kind = "a lone surrogate"
    elif code < 0x20 or 0x7F <= code <= 0x9F:
        kind = "a control character"
    else:
        kind = "a Unicode non-character"
    return f"{kind} (U+{code:04X})"


def text_errors(text: str, name: str, *, multiline: bool = False) -> list[str]:
    """``text`` holds only characters fit to store and show: no lone surrogate, non-character or
    control character (``multiline`` text, such as notes, may hold tabs and line breaks)."""
    bad = _BAD_TEXT.search(text) or (None if multiline else _BAD_LINE.search(text))
    if bad is None:
        return []
    return [f"{name} holds {_char_name(bad.group())} at position {bad.start()}; "
            "text must be printable Unicode" + ("" if multiline else " on one line")]


def gain_bound_errors(value: float, name: str = "a gain bound") -> list[str]:
    """A search bound of a PID gain lies in [0, GAIN_BOUND_MAX] (the API's and the form's rule)."""
    if not 0.0 <= float(value) <= GAIN_BOUND_MAX:
        return [f"{name} must lie between 0 and {GAIN_BOUND_MAX:,.0f} (gains are non-negative), not {value:g}"]
    return []
