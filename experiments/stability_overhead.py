"""Stability-aware tuning at a small budget: its overhead on tuning wall time, how many tuned
vectors are unstable at hover with and without it, and what the optional margin floors cost.

    .venv/bin/python experiments/stability_overhead.py [--population 40] [--iterations 40] [--seeds 3]

For each algorithm × scenario × seed it tunes with ``require_stable=False`` (the paper's eq. 6) and
with the default, times the hover gate itself (``quadtune.sim.hover.hover_gate``, wrapped), and
judges the best gains with ``quadtune.stability``. Results: experiments/README.md.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import quadtune.tuning as tuning
from quadtune import stability, tune

GATE_S = [0.0]
_gate = tuning.hover_gate


def timed_gate(*args, **kwargs):
    t0 = time.perf_counter()
    try:
        return _gate(*args, **kwargs)
    finally:
        GATE_S[0] += time.perf_counter() - t0


tuning.hover_gate = timed_gate  # type: ignore[assignment]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--population", type=int, default=40)
    ap.add_argument("--iterations", type=int, default=40)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--algorithms", default="fpa,pso,cmaes")
    ap.add_argument("--scenarios", default="step,circle")
    ap.add_argument("--floors", action="store_true", help="also run with margin floors (--gm dB, --pm degrees)")
    ap.add_argument("--gm", type=float, default=3.0)
    ap.add_argument("--pm", type=float, default=20.0)
    args = ap.parse_args()
    tune("fpa", "step", 8, 2, duration=0.5)  # compile everything first
    tune("fpa", "step", 8, 2, duration=0.5, min_gain_margin_db=1.0, min_phase_margin_deg=1.0)
    modes = {"plain": dict(require_stable=False), "stable": {}}
    if args.floors:
        modes["floors"] = dict(min_gain_margin_db=args.gm, min_phase_margin_deg=args.pm)
    rows = []
    for alg in args.algorithms.split(","):
        for scen in args.scenarios.split(","):
            for seed in range(args.seeds):
                for mode, kw in modes.items():
                    GATE_S[0] = 0.0
                    t0 = time.perf_counter()
                    r = tune(alg, scen, args.population, args.iterations, seed, **kw)
                    wall = time.perf_counter() - t0
                    st = stability(r.gains)
                    rows.append((alg, scen, seed, mode, wall, GATE_S[0], r.cost, r.rejected, r.steps_simulated,
                                 st.stable, ",".join(st.unstable_axes)))
                    print(*(f"{v:.4g}" if isinstance(v, float) else v for v in rows[-1]), flush=True)
    print("\nmode    wall_s  gate_s  gate/wall  unstable  median_J  rejected  steps")
    for mode in modes:
        sel = [r for r in rows if r[3] == mode]
        wall, gate = sum(r[4] for r in sel), sum(r[5] for r in sel)
        print(f"{mode:7s} {wall:7.2f} {gate:7.3f} {gate / wall:9.1%} {sum(not r[9] for r in sel):4d}/{len(sel)}"
              f" {np.median([r[6] for r in sel]):9.4g} {sum(r[7] for r in sel):8d} {sum(r[8] for r in sel):9d}")


if __name__ == "__main__":
    main()
