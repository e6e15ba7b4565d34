"""Benchmark FPA's Lévy step scale γ on the real tuning objective (eq. 6 on the step, α = 10 per
metre), population 200 × 100 iterations over a few seeds, with PSO at the same budget for
reference. γ matters more than anything else in FPA (docs/engine.md, "FPA, eq. 8"); Yang's code uses 0.01.

Run: ``.venv/bin/python experiments/gamma_sweep.py [--seeds 3] [--iterations 100]``.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

GAMMAS = (0.01, 0.1, 0.3, 1.0, 3.0)


def run(algorithm: str, seeds: list[int], population: int, iterations: int, hyper: dict | None = None) -> dict:
    from quadtune import tune

    costs, t0 = [], time.perf_counter()
    for seed in seeds:
        costs.append(tune(algorithm, "step", population, iterations, seed, hyper=hyper).cost)
    c = np.array(costs)
    return {"mean": float(c.mean()), "std": float(c.std(ddof=1)) if len(c) > 1 else 0.0, "best": float(c.min()),
            "worst": float(c.max()), "costs": costs, "wall_s": time.perf_counter() - t0}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--population", type=int, default=200)
    ap.add_argument("--iterations", type=int, default=100)
    args = ap.parse_args(argv)
    seeds = list(range(args.seeds))
    print(f"step objective (eq. 6, α = 10/m), population {args.population} × {args.iterations} iterations, "
          f"seeds {seeds}")
    print("| tuner | mean J ± std | best J | worst J | wall (all seeds) |")
    print("|---|---|---|---|---|")
    rows = [(f"FPA γ = {g:g}", run("fpa", seeds, args.population, args.iterations, {"gamma": g})) for g in GAMMAS]
    rows.append(("PSO (Table 2)", run("pso", seeds, args.population, args.iterations)))
    for name, r in rows:
        cells = [name, f"{r['mean']:.4f} ± {r['std']:.4f}", f"{r['best']:.4f}", f"{r['worst']:.4f}",
                 f"{r['wall_s']:.1f} s"]
        print("| " + " | ".join(cells) + " |", flush=True)
    best = min(rows[:-1], key=lambda nr: nr[1]["mean"])
    print(f"lowest mean J among the FPA settings: {best[0]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
