"""How close to the step's set-point can any gain vector inside Table 2's bounds hold x and y under
the paper's wind (eq. 18–20)? The evidence behind the report's robust-row settling criterion.

The outer (position) loops are swept on a grid of (kp, ki, kd) within Table 2's bounds, the same
triple on x and on y, with z and the attitude loops fixed at a robust-tuned vector (those loops sit
at their bounds already). Each candidate flies the 10-s step (and a longer one, ``--duration``)
under several wind seeds; per axis we record the largest |e| over the last ``--window`` seconds and
whether the flight settles into the 2 % band (±2 cm in x, ±1 cm for the 0.5-m y step).
``--linear``: the error amplitude eq. 18's 0.7 rad/s sinusoid alone forces on the linearised loop
(``quadtune.analysis.stability.disturbance_gain``), minimised over the outer-loop box.
``--direct x|y``: CMA-ES over all 18 gains for the smallest worst-seed final-window error.
``--robust``: the robust row's own tuning (eq. 6 averaged over the step under its wind seeds, CMA-ES),
then the final-window errors on the unseen winds.
``--box-scale K`` multiplies Table 2's upper bounds by K for ``--direct`` and ``--robust``: how much
wider the box must be before a band is reachable, and whether eq. 6 then asks for it.

Run: ``.venv/bin/python experiments/wind_floor.py [--seeds 0,4,5,6,7] [--duration 10] [--linear]
[--direct y --tuning-seeds 0,4,5 --population 100 --iterations 100] [--robust] [--box-scale 4]``.
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

# z and attitude loops of the CMA-ES robust row (step under wind seeds 1-3, 200 × 300, seed 0).
ROBUST = [3.659, 0.0, 3.0, 4.16, 0.0, 3.0, 9.24, 0.012, 5.0, 3.0, 0.46, 0.464, 3.0, 0.149, 0.687, 1.68, 1.959,
          0.013]
KP = (2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0)
KI = (0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0)
KD = (1.5, 2.0, 2.5, 3.0)


def candidates() -> np.ndarray:
    rows = []
    for kp, ki, kd in itertools.product(KP, KI, KD):
        g = np.array(ROBUST, float)
        g[0:3] = g[3:6] = (kp, ki, kd)
        rows.append(g)
    return np.array(rows)


def fly(gains: np.ndarray, seed: int, duration: float, window: float) -> dict[str, np.ndarray]:
    """Per candidate and axis: the last-``window`` max |e| [m], the 2 % settling time (NaN: never),
    the overshoot [%] and whether the flight diverged."""
    from quadtune.metrics import settling_time
    from quadtune.sim.core import prepare, run_batch

    setup = prepare("step", duration, wind=seed)
    out, states, _ = run_batch(setup, gains, record=True)
    t = setup.t
    target = np.array([1.0, 0.5, 1.0])
    res: dict[str, np.ndarray] = {}
    tail = t >= t[-1] - window
    for ax, col in (("x", 6), ("y", 8)):
        pos = states[:, :, col]
        err = target["xy".index(ax)] - pos
        res[f"tail_{ax}"] = np.nanmax(np.abs(err[:, tail]), axis=1)
        size = target["xy".index(ax)]
        res[f"settle_{ax}"] = np.array([settling_time(t, p, size, size, 0.02) if np.all(np.isfinite(p)) else np.nan
                                        for p in pos])
        res[f"os_{ax}"] = np.nanmax(np.maximum(0, (pos - size) / size), axis=1) * 100
    return res


def linear_floor(omega: float = 0.7) -> None:
    """The smallest error amplitude eq. 18's deterministic ``omega`` sinusoid alone forces on x and y,
    over a grid of the outer loop's (kp, ki, kd) within Table 2's bounds (inner loops: ``ROBUST``),
    among the loops stable at hover (every eigenvalue of the sampled loop inside the unit circle): the
    linearised floor of any band."""
    from quadtune.analysis.stability import closed_loop_jacobian, disturbance_gain
    from quadtune.model.wind import deterministic_harmonic

    force = deterministic_harmonic(omega)
    best: dict[str, tuple[float, tuple[float, ...]]] = {"x": (np.inf, ()), "y": (np.inf, ())}
    robust = disturbance_gain(ROBUST, omega) * force
    for kp, ki, kd in itertools.product(np.linspace(0.5, 8, 16), np.linspace(0, 4, 9), np.linspace(0, 3, 7)):
        g = np.array(ROBUST, float)
        g[0:3] = g[3:6] = (kp, ki, kd)
        g[15:18] = (2.0, 0.1, 0.5)  # a stable yaw (it does not couple into x, y at hover)
        if np.max(np.abs(np.linalg.eigvals(closed_loop_jacobian(g)))) >= 1.0:
            continue  # unstable at hover
        amp = disturbance_gain(g, omega) * force
        for k, ax in enumerate("xy"):
            if amp[k] < best[ax][0]:
                best[ax] = (float(amp[k]), (float(kp), float(ki), float(kd)))
    for k, ax in enumerate("xy"):
        print(f"{ax}: the {omega:g} rad/s harmonic of the deterministic wind's drag is {force[k]:.4f} N; it forces "
              f"±{robust[k] * 100:.2f} cm with the robust row's gains, ±{best[ax][0] * 100:.2f} cm at best over "
              f"Table 2's outer-loop box (kp, ki, kd = {best[ax][1]}), before any turbulence")


def tail_errors(gains: np.ndarray, seeds: list[int], duration: float, window: float) -> np.ndarray:
    """(seeds, candidates, 2): the largest |e_x|, |e_y| over the last ``window`` s of each flight
    (1 m where the flight diverged)."""
    from quadtune.sim.core import prepare, run_batch

    out = []
    for seed in seeds:
        setup = prepare("step", duration, wind=seed)
        _, states, _ = run_batch(setup, gains, record=True)
        tail = setup.t >= setup.t[-1] - window
        err = np.abs(np.array([1.0, 0.5])[None, None, :] - states[:, tail][:, :, [6, 8]]).max(axis=1)
        out.append(np.where(np.isfinite(err), err, 1.0))
    return np.array(out)


def upper(box_scale: float) -> np.ndarray:
    """Table 2's upper bounds times ``box_scale`` (the lower bounds stay 0)."""
    from quadtune.control import UPPER_BOUNDS

    return np.asarray(UPPER_BOUNDS, float) * box_scale


def direct(axis: str, seeds: list[int], check: list[int], duration: float, window: float, population: int,
           iterations: int, box_scale: float = 1.0) -> None:
    """CMA-ES over all 18 gains within Table 2's bounds (times ``box_scale``) minimising the worst
    seed's last-window |e| on ``axis``: the floor any tuner could reach on these winds."""
    from quadtune.control import LOWER_BOUNDS
    from quadtune.optim import cmaes

    k = "xy".index(axis)
    res = cmaes(lambda pop: tail_errors(pop, seeds, duration, window)[:, :, k].max(axis=0), LOWER_BOUNDS,
                upper(box_scale), population=population, iterations=iterations, seed=0)
    g = res.x
    on = tail_errors(g[None], seeds, duration, window)[:, 0, k]
    off = tail_errors(g[None], check, duration, window)[:, 0, k]
    print(f"direct {axis}, box × {box_scale:g}: worst last-{window:g}-s |e_{axis}| {res.fun * 100:.2f} cm on seeds "
          f"{seeds} ({', '.join(f'{v * 100:.2f}' for v in on)}); on unseen {check}: "
          f"{', '.join(f'{v * 100:.2f}' for v in off)} cm; outer gains {np.round(g[3 * k:3 * k + 3], 3).tolist()}; "
          f"attitude {np.round(g[9:15], 3).tolist()}")


def robust(seeds: list[int], window: float, population: int, iterations: int, box_scale: float) -> None:
    """The robust row's tuning (eq. 6 averaged over the 10-s step under ``ROBUST_WIND_SEEDS``, CMA-ES
    seed 0) within Table 2's bounds times ``box_scale``; then each axis's last-``window`` |e| under the
    unseen ``seeds``. Shows whether eq. 6 asks for the integral action a band under wind needs."""
    import quadtune
    from quadtune.defaults import ROBUST_WIND_SEEDS

    res = quadtune.tune("cmaes", "step", population, iterations, 0, wind=list(ROBUST_WIND_SEEDS),
                        upper=upper(box_scale).tolist())
    g = np.asarray(res.gains, float)
    tail = tail_errors(g[None], seeds, 10.0, window)[:, 0, :] * 100
    print(f"robust row, box × {box_scale:g}: J {res.cost:.3f}; last-{window:g}-s |e| on unseen winds {seeds}: "
          f"x {', '.join(f'{v:.2f}' for v in tail[:, 0])}, y {', '.join(f'{v:.2f}' for v in tail[:, 1])} cm; "
          f"(kp, ki, kd) x {np.round(g[0:3], 2).tolist()}, y {np.round(g[3:6], 2).tolist()}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0,4,5,6,7")
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--window", type=float, default=2.0, help="seconds at the end of the flight")
    ap.add_argument("--linear", action="store_true", help="the linearised floor only")
    ap.add_argument("--direct", default="", help="x or y: tune all 18 gains for that axis's floor instead")
    ap.add_argument("--tuning-seeds", default="0,4,5")
    ap.add_argument("--population", type=int, default=60)
    ap.add_argument("--iterations", type=int, default=60)
    ap.add_argument("--robust", action="store_true", help="the robust row's eq. 6 tuning, then its errors")
    ap.add_argument("--box-scale", type=float, default=1.0, help="Table 2's upper bounds times this")
    args = ap.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    if args.linear:
        linear_floor()
        return 0
    if args.direct:
        t0 = time.perf_counter()
        tuning = [int(s) for s in args.tuning_seeds.split(",")]
        direct(args.direct, tuning, [s for s in seeds if s not in tuning], args.duration, args.window,
               args.population, args.iterations, args.box_scale)
        print(f"{time.perf_counter() - t0:.1f} s")
        return 0
    if args.robust:
        t0 = time.perf_counter()
        robust(seeds, args.window, args.population, args.iterations, args.box_scale)
        print(f"{time.perf_counter() - t0:.1f} s")
        return 0
    g = candidates()
    t0 = time.perf_counter()
    per_seed = [fly(g, s, args.duration, args.window) for s in seeds]
    print(f"{len(g)} candidates × wind seeds {seeds}, {args.duration:g}-s step, last {args.window:g} s; "
          f"{time.perf_counter() - t0:.1f} s")
    for ax in ("x", "y"):
        tail = np.array([r[f"tail_{ax}"] for r in per_seed])  # (seeds, candidates)
        settle = np.array([r[f"settle_{ax}"] for r in per_seed])
        worst = np.nanmax(tail, axis=0)
        settled = np.sum(np.isfinite(settle), axis=0)
        best = np.argsort(worst)[:5]
        print(f"\n{ax}: smallest worst-seed last-{args.window:g}-s |e| over the grid: {worst[best[0]] * 100:.2f} cm; "
              f"most seeds settling in 2 %: {settled.max()}/{len(seeds)}")
        print("| kp | ki | kd | worst |e| [cm] | per seed [cm] | settled 2 % | overshoot [%] |")
        print("|---|---|---|---|---|---|---|")
        for i in list(best) + list(np.argsort(-settled)[:3]):
            kp, ki, kd = g[i, 0:3]
            per = ", ".join(f"{v * 100:.2f}" for v in tail[:, i])
            os_ = max(r[f"os_{ax}"][i] for r in per_seed)
            print(f"| {kp:g} | {ki:g} | {kd:g} | {worst[i] * 100:.2f} | {per} | {settled[i]}/{len(seeds)} | "
                  f"{os_:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
