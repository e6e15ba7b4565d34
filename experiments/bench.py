"""Speed benchmark of the simulation kernel (issue 2, "Speed"): a benchmark, not a timed test.

Prints, in one run:
  1. simulations per second for a population of 200 on the 30-s circle (stable and random gains);
  2. the wall time of paper-scale tuning runs (FPA and PSO, 200 × 300) on the 30-s circle;
  3. the ratio against a plain-Python RK4 loop of the same model and controller (below, written
     independently from eq. 1, eq. 4–5 and the controller of docs/engine.md), after checking on a small
     sample that it agrees with ``quadtune.simulate`` to about 1e-9;
  4. the start-up time of a second process (import + first simulate, warm on-disk numba cache);
  5. exact early abandoning (issue 14): RK4 steps and wall time with and without pruning for FPA
     and PSO at 200 × 150 and 200 × 300 on the step (seed 3), their ratios, and a check that the
     results are identical;
  6. the threading rule: ``quadtune.simulate`` of one 30-s flight against the single-thread kernel
     (and against the parallel path it no longer takes), and batches of 16–256 on one thread
     against two threads with a static and a dynamic schedule, with and without pruning;
  7. Monte Carlo robustness (issue 12): 400 perturbed vehicles under their own winds against a
     400-candidate objective evaluation on the circle with wind, and their ratio, on one numba
     thread and on all (``--only robustness``);
  8. the paper protocol's wall time: ``experiments/paper-step.json`` (FPA and PSO × 10 seeds tuned on the
     step, 20 runs of 200 × 300: the speed reference of the pruning work) in the ``paper`` section, and the
     whole per-scenario protocol ``experiments/paper.json`` (120 runs) only with ``--only paper-full``.

Run: ``.venv/bin/python experiments/bench.py`` (``--quick`` skips the paper-scale tuning runs, the
pruning runs and the paper protocol; ``--only robustness,prune,threads,paper`` runs just those sections).
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time

import numpy as np

# Gains found by FPA on the step objective (a stable, well-damped controller): the "stable" case.
STABLE_GAINS = np.array([
    3.7061, 0.0, 3.0, 3.4366, 0.0, 3.0, 9.4738, 0.0, 4.9962,
    3.0, 0.0504, 0.4958, 2.9993, 0.1714, 0.5319, 4.0, 1.6304, 0.0,
])
POPULATION = 200
SCENARIO = "circle"  # 30 s, 3,000 RK4 steps


# --- plain-Python reference: eq. 1 and the cascaded PID, one candidate, no numpy in the loop ----------------


def plain_derivative(s, u, f, p):
    """eq. 1 for the state s (eq. 2's order: phi, dphi, theta, dtheta, psi, dpsi, x, dx, y, dy, z, dz),
    controls u = (U_z, U_phi, U_theta, U_psi), external force f = (F_x, F_y, F_z), Table 1 parameters p."""
    m, L, g, ix, iy, iz, kx, ky, kz = p["m"], p["L"], p["g"], p["Ix"], p["Iy"], p["Iz"], p["Kx"], p["Ky"], p["Kz"]
    phi, dphi, theta, dtheta, psi, dpsi, _x, dx, _y, dy, _z, dz = s
    uz, uphi, utheta, upsi = u
    cphi, sphi, cth, sth, cpsi, spsi = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                                        math.cos(psi), math.sin(psi))
    return [
        dphi,
        (iy - iz) / ix * dtheta * dpsi + L / ix * uphi,
        dtheta,
        (iz - ix) / iy * dphi * dpsi + L / iy * utheta,
        dpsi,
        (ix - iy) / iz * dphi * dtheta + L / iz * upsi,
        dx,
        (cphi * sth * cpsi + sphi * spsi) * uz / m - kx * dx / m + f[0] / m,
        dy,
        (cphi * sth * spsi - sphi * cpsi) * uz / m - ky * dy / m + f[1] / m,
        dz,
        cphi * cth * uz / m - kz * dz / m - g + f[2] / m,
    ]


def plain_controller(s, r, rdot, k, integ, p, dt):
    """The cascaded PID of docs/engine.md (eq. 4–5): position PID with reference-rate feed-forward on the
    derivative, the standard inversion for (phi_d, theta_d), psi_d = 0, thrust with gravity
    feed-forward and tilt compensation; integrals advanced once per step. ``k`` the 18 gains."""
    phi, dphi, theta, dtheta, psi, dpsi, x, dx, y, dy, z, dz = s
    e = [r[0] - x, r[1] - y, r[2] - z]
    v = [dx, dy, dz]
    integ = list(integ)
    u_pos = []
    for a in range(3):
        integ[a] += e[a] * dt
        u_pos.append(k[3 * a] * e[a] + k[3 * a + 1] * integ[a] + k[3 * a + 2] * (rdot[a] - v[a]))
    ux, uy, uz_v = u_pos
    g = p["g"]
    phi_d = (ux * math.sin(psi) - uy * math.cos(psi)) / g
    theta_d = (ux * math.cos(psi) + uy * math.sin(psi)) / g
    att, rates, refs = [phi, theta, psi], [dphi, dtheta, dpsi], [phi_d, theta_d, 0.0]
    u_att = []
    for j in range(3):
        a = 3 + j
        ej = refs[j] - att[j]
        integ[a] += ej * dt
        u_att.append(k[3 * a] * ej + k[3 * a + 1] * integ[a] + k[3 * a + 2] * (-rates[j]))
    tilt = max(math.cos(phi) * math.cos(theta), p["c_min"])
    thrust = p["m"] * (g + uz_v) / tilt
    return [thrust, *u_att], integ


def plain_simulate(gains, reference, reference_rate, force, params, dt):
    """Fixed-step RK4 from the zero state, controls and force held over each step, on Python floats
    and lists only (the lean way to write it). (N+1, 12) states."""
    k = [float(v) for v in gains]
    p = dict(params)
    s = [0.0] * 12
    integ = [0.0] * 6
    states = [list(s)]
    for n in range(len(reference) - 1):
        u, integ = plain_controller(s, reference[n], reference_rate[n], k, integ, p, dt)
        f = force[n]
        k1 = plain_derivative(s, u, f, p)
        k2 = plain_derivative([a + 0.5 * dt * b for a, b in zip(s, k1)], u, f, p)
        k3 = plain_derivative([a + 0.5 * dt * b for a, b in zip(s, k2)], u, f, p)
        k4 = plain_derivative([a + dt * b for a, b in zip(s, k3)], u, f, p)
        s = [a + dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4) for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4)]
        states.append(list(s))
    return np.array(states)


def plain_simulate_numpy(gains, reference, reference_rate, force, params, dt):
    """The same loop with the state as a numpy vector and numpy arithmetic in the RK4 stages: the
    way a first implementation is usually written (and the one the 0.35 s figure of docs/engine.md timed).
    Small-array numpy calls cost microseconds each, so this is several times slower than floats."""
    k = np.asarray(gains, dtype=float)
    p = dict(params)
    s = np.zeros(12)
    integ = np.zeros(6)
    states = np.zeros((len(reference), 12))
    for n in range(len(reference) - 1):
        u, integ = plain_controller(s, reference[n], reference_rate[n], k, integ, p, dt)
        u, integ = np.asarray(u), np.asarray(integ)
        f = force[n]
        k1 = np.array(plain_derivative(s, u, f, p))
        k2 = np.array(plain_derivative(s + 0.5 * dt * k1, u, f, p))
        k3 = np.array(plain_derivative(s + 0.5 * dt * k2, u, f, p))
        k4 = np.array(plain_derivative(s + dt * k3, u, f, p))
        s = s + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        states[n + 1] = s
    return states


def plain_run(gains, scenario: str = SCENARIO, duration: float | None = None, wind=None, dt: float = 0.01,
              numpy_state: bool = False):
    """The plain loop on quadtune's reference grid and wind forces (inputs, not the model)."""
    from quadtune.sim import prepare

    setup = prepare(scenario, duration, dt, wind)
    ref, rate, force = setup.reference.tolist(), setup.reference_rate.tolist(), setup.force.tolist()
    loop = plain_simulate_numpy if numpy_state else plain_simulate
    return loop(gains, ref, rate, force, setup.params.to_dict(), dt)


def max_deviation(gains, scenario: str = SCENARIO, duration: float | None = None, wind=None,
                  numpy_state: bool = False) -> float:
    """Largest |state difference| between the plain loop and ``quadtune.simulate`` over the flight."""
    from quadtune import simulate

    res = simulate(gains, scenario, duration=duration, wind=wind)
    ref = plain_run(gains, scenario, duration, wind, numpy_state=numpy_state)
    if res.diverged:
        raise ValueError("compare on gains that do not diverge")
    return float(np.max(np.abs(res.state - ref)))


# --- the benchmark ---------------------------------------------------------------------------------------


def sims_per_second(gains: np.ndarray, repeats: int = 5) -> float:
    from quadtune.sim import prepare, run_batch

    setup = prepare(SCENARIO)
    run_batch(setup, gains[:2])  # compile / load the cache outside the timing
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        run_batch(setup, gains)
        best = min(best, time.perf_counter() - t0)
    return len(gains) / best


def robustness_vs_objective(samples: int = 400, repeats: int = 5) -> tuple[float, float]:
    """Best-of wall time of ``quadtune.robustness`` (``samples`` vehicles, ±20 %, each under its own
    wind) and of one evaluation of the tuning objective on as many candidates (±10 % around a tuned
    vector) on the same scenario with the evaluation wind, in the same run, after warm-up."""
    from quadtune import robustness
    from quadtune.defaults import WIND_SEED
    from quadtune.tuning import Objective

    objective = Objective(scenarios=[SCENARIO], winds=[WIND_SEED])
    population = STABLE_GAINS * np.random.default_rng(1).uniform(0.9, 1.1, (samples, 18))
    objective(population)  # compile / load the caches outside the timing
    robustness(STABLE_GAINS, SCENARIO, samples=samples, wind=True)
    times: dict[str, list[float]] = {"robust": [], "objective": []}
    for _ in range(repeats):  # interleaved, so that a burst of load hits both
        t0 = time.perf_counter()
        robustness(STABLE_GAINS, SCENARIO, samples=samples, wind=True)
        times["robust"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        objective(population)
        times["objective"].append(time.perf_counter() - t0)
    return min(times["robust"]), min(times["objective"])


def robustness_figures() -> None:
    """Issue 12's target — 400 Monte Carlo samples cost ≤ about 3× a 400-candidate objective
    evaluation — on one numba thread and on all of them (both sides follow the same threading
    rule, ``quadtune.sim.core.threads_for``: on a saturated machine both run on one thread)."""
    import os

    import numba

    threads = numba.get_num_threads()
    for n in sorted({1, threads}):
        numba.set_num_threads(n)
        try:
            load = os.getloadavg()[0]
            robust_s, objective_s = robustness_vs_objective()
        finally:
            numba.set_num_threads(threads)
        print(f"Monte Carlo robustness on the 30-s circle with wind, numba threads {n} (load {load:.1f}): "
              f"400 perturbed vehicles {robust_s:.3f} s; a 400-candidate objective evaluation {objective_s:.3f} s; "
              f"ratio {robust_s / objective_s:.2f}× (target ≤ 3×)")


def startup_seconds() -> tuple[float, float]:
    """(wall of a fresh interpreter that imports quadtune and simulates once, that part measured inside)."""
    code = ("import time; t = time.perf_counter(); import quadtune; quadtune.simulate([1.0] * 18, 'circle'); "
            "print(time.perf_counter() - t)")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)  # warm the on-disk cache
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    return time.perf_counter() - t0, float(out.strip())


def _timed_min(fn, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def prune_runs(population: int = POPULATION, iterations: int = 300, half: int = 150, seed: int = 3) -> list[dict]:
    """FPA and PSO on the step with and without pruning. The 200 × ``half`` figures are read at
    iteration ``half`` of the 200 × ``iterations`` run through the callback: nothing in FPA or PSO
    depends on the total, so the first ``half`` iterations are exactly the shorter run."""
    from quadtune import tune

    rows = []
    for alg in ("fpa", "pso"):
        runs = {}
        for prune in (False, True):
            at_half = {}

            def record(info, at_half=at_half):
                if info.iteration == half - 1:
                    at_half.update(steps=info.steps_simulated, wall=info.elapsed_s, best=info.best_cost)

            tune(alg, "step", 8, 1, seed, prune=prune)  # compile / load outside the timing
            r = tune(alg, "step", population, iterations, seed, prune=prune, callback=record)
            runs[prune] = (r, at_half)
        (full, full_half), (cut, cut_half) = runs[False], runs[True]
        same = (full.cost == cut.cost and full.best_history == cut.best_history
                and full.mean_history == cut.mean_history and bool(np.array_equal(full.gains, cut.gains)))
        for label, f, c in ((f"{population} × {half}", full_half, cut_half),
                            (f"{population} × {iterations}", {"steps": full.steps_simulated, "wall": full.elapsed_s},
                             {"steps": cut.steps_simulated, "wall": cut.elapsed_s})):
            rows.append({"algorithm": alg, "budget": label, "steps_full": f["steps"], "steps_pruned": c["steps"],
                         "wall_full": f["wall"], "wall_pruned": c["wall"], "identical": same})
    return rows


def print_prune(rows: list[dict]) -> None:
    print("exact early abandoning, step (10 s), seed 3 — prune=False vs prune=True:")
    for r in rows:
        print(f"  {r['algorithm'].upper()} {r['budget']}: steps {r['steps_full']:,} → {r['steps_pruned']:,} "
              f"({r['steps_full'] / r['steps_pruned']:.2f}× fewer); wall {r['wall_full']:.1f} s → "
              f"{r['wall_pruned']:.1f} s ({r['wall_full'] / r['wall_pruned']:.2f}× less); "
              f"identical results: {r['identical']}")


def thread_figures() -> None:
    """One flight through ``simulate`` vs the single-thread kernel; ns per RK4 step; batches on 1 vs 2
    threads and the 2-thread gain at 200 candidates."""
    import numba

    from quadtune import simulate
    from quadtune.sim import prepare, run_batch
    from quadtune.sim.core import PARALLEL_MIN_BATCH, Pruning, cores_saturated
    from quadtune.sim.kernel import OUT_COST, OUT_STEPS

    setup = prepare(SCENARIO)
    g = STABLE_GAINS[None, :]
    run_batch(setup, g, True, threads=1)
    run_batch(setup, np.repeat(g, 4, axis=0), threads=2)
    threads_before = numba.get_num_threads()

    def single_thread_simulate():
        numba.set_num_threads(1)
        try:
            simulate(STABLE_GAINS, SCENARIO)
        finally:
            numba.set_num_threads(threads_before)

    t_simulate = _timed_min(lambda: simulate(STABLE_GAINS, SCENARIO), 9)
    t_single = _timed_min(single_thread_simulate, 9)
    t_serial = _timed_min(lambda: run_batch(setup, g, True, threads=1), 9)
    t_parallel = _timed_min(lambda: run_batch(setup, g, True, threads=2), 9)
    print(f"one 30-s flight: quadtune.simulate {t_simulate * 1e3:.2f} ms with numba's {threads_before} threads, "
          f"{t_single * 1e3:.2f} ms with 1 thread ({t_simulate / t_single:.2f}×); its kernel call alone "
          f"{t_serial * 1e3:.2f} ms on the calling thread, {t_parallel * 1e3:.2f} ms through the 2-thread "
          f"parallel path ({t_parallel / t_serial:.1f}×, the path it no longer takes)")
    step = prepare("step")
    rng = np.random.default_rng(0)
    gains = STABLE_GAINS * rng.uniform(0.7, 1.3, (256, 18))
    full, _, _ = run_batch(step, gains, alpha=10.0)
    t_steps = _timed_min(lambda: run_batch(step, gains, alpha=10.0, threads=1), 5)
    ns_per_step = t_steps * 1e9 / full[:, OUT_STEPS].sum()
    print(f"kernel, tuning path (no recording, no pruning), one thread: {ns_per_step:.0f} ns per RK4 step "
          f"(256 flights on the 10-s step, best of 5)")
    limit = np.full(256, np.quantile(full[:, OUT_COST], 0.3))  # ~70 % pruned, at very different times
    print(f"batches on the 10-s step (numba threads {numba.get_num_threads()}; the rule: 1 thread below "
          f"{PARALLEL_MIN_BATCH} or while the cores are saturated — now: {cores_saturated()}), best of 5, ms:")
    print("  n    mode     1 thread  2 static  2 dynamic(4)")
    gain_at_200 = {}
    for mode in ("full", "pruned"):
        for n in (16, 32, 64, 128, 200, 256):
            pr = None if mode == "full" else Pruning(limit[:n], np.zeros(n), 1.0e6, 1)
            cols = []
            for threads, chunk in ((1, 0), (2, 0), (2, 4)):
                def run(threads=threads, chunk=chunk, n=n, pr=pr):
                    with numba.parallel_chunksize(chunk):
                        run_batch(step, gains[:n], alpha=10.0, pruning=pr, threads=threads)
                cols.append(_timed_min(run, 5) * 1e3)
            print(f"  {n:<4d} {mode:<8} {cols[0]:8.1f}  {cols[1]:8.1f}  {cols[2]:8.1f}")
            if n == 200:
                gain_at_200[mode] = cols[0] / cols[2]
    print(f"2-thread gain (1 thread / 2 dynamic) at 200 candidates: full {gain_at_200['full']:.2f}×, pruned "
          f"{gain_at_200['pruned']:.2f}× (load average now {os.getloadavg()[0]:.1f}; on an idle 2-core machine "
          f"up to 2×)")


def paper_protocol_seconds(config: str = "paper-step.json") -> tuple[float, float, dict]:
    """(wall, CPU, the report's own timings) of ``quadtune paper --config experiments/<config>`` into
    a temporary folder. The CPU seconds (user + system of the command and the worker processes it
    waited for) hardly depend on how many other processes share the cores; on an idle machine the
    wall time is about CPU / cores for the parallel part. The timings (results.json) split the wall
    time into tuning + evaluation, the rest of the report, and the sum of the runs' own tuning
    times."""
    import json
    import resource
    import tempfile
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    exe = Path(sys.executable).with_name("quadtune")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([str(exe), "paper", "--config", str(root / "experiments" / config), "--out",
                        str(Path(tmp) / "paper")], check=True, capture_output=True, cwd=tmp)
        wall = time.perf_counter() - t0
        meta = json.loads((Path(tmp) / "paper" / "results.json").read_text())
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    timings = {k: meta[k] for k in ("tuning_and_evaluation_wall_s", "wall_s", "run_wall_sum_s") if k in meta}
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), timings


def print_protocol(label: str, wall: float, cpu: float, timings: dict) -> None:
    cores = os.cpu_count() or 1
    print(f"{label}: {wall:.1f} s wall, {cpu:.1f} s CPU (≈ {cpu / cores:.1f} s wall on an idle {cores}-core machine); "
          f"inside: tuning + evaluation {timings.get('tuning_and_evaluation_wall_s', math.nan):.1f} s, up to the "
          f"report {timings.get('wall_s', math.nan):.1f} s, the runs' own tuning times summed "
          f"{timings.get('run_wall_sum_s', math.nan):.1f} s")


def model_figures(repeats: int = 5) -> dict[str, float]:
    """ns per RK4 step of the tuning path (one thread, no pruning, 200 stable flights on the 10-s
    step) for each vehicle model beside the paper model, with the ratio (target for the richest:
    ≤ 1.5×; docs/engine.md, "The vehicle model")."""
    from quadtune import QuadParams, RotorParams
    from quadtune.sim import prepare, run_batch
    from quadtune.sim.kernel import OUT_STEPS

    gains = STABLE_GAINS * np.random.default_rng(0).uniform(0.9, 1.1, (POPULATION, 18))
    models = {
        "paper (eq. 1, lever, ideal)": QuadParams(),
        "torque reading": QuadParams(attitude_input="torque"),
        "rigid body": QuadParams(dynamics="rigid-body"),
        "rigid body + rotors (30 ms motors)": QuadParams(dynamics="rigid-body", rotors=RotorParams()),
        "rigid body + rotors + rotor drag": QuadParams(dynamics="rigid-body", rotors=RotorParams(rotor_drag=3.8e-5)),
    }
    setups = {name: prepare("step", params=q) for name, q in models.items()}
    for setup in setups.values():
        run_batch(setup, gains[:2], alpha=10.0, threads=1)  # compile / load outside the timing
    best = dict.fromkeys(models, math.inf)
    steps = {}
    for _ in range(repeats):  # interleaved, so that a burst of load hits every model
        for name, setup in setups.items():
            t0 = time.perf_counter()
            out, _, _ = run_batch(setup, gains, alpha=10.0, threads=1)
            best[name] = min(best[name], time.perf_counter() - t0)
            steps[name] = out[:, OUT_STEPS].sum()
    ns = {name: best[name] * 1e9 / steps[name] for name in models}
    base = ns["paper (eq. 1, lever, ideal)"]
    print(f"vehicle models, tuning path, one thread ({POPULATION} flights on the 10-s step, best of {repeats}; "
          "target ≤ 1.5× the paper model):")
    for name in models:
        print(f"  {name:<36} {ns[name]:6.1f} ns per RK4 step  {ns[name] / base:5.2f}×")
    return ns


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the paper-scale tuning, pruning and paper runs")
    ap.add_argument("--only", default="",
                    help="comma list of sections: kernel, models, robustness, prune, threads, paper, paper-full")
    args = ap.parse_args(argv)
    only = {s.strip() for s in args.only.split(",") if s.strip()}

    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    if only and "kernel" not in only:
        return _sections(only, args.quick)
    import numba

    from quadtune import tune
    from quadtune.control import LOWER_BOUNDS, UPPER_BOUNDS

    print(f"numba threads: {numba.get_num_threads()}; population {POPULATION}; {SCENARIO} 30 s (3,000 RK4 steps)")
    rng = np.random.default_rng(0)
    stable = STABLE_GAINS * rng.uniform(0.9, 1.1, (POPULATION, 18))
    random_gains = rng.uniform(LOWER_BOUNDS, UPPER_BOUNDS, (POPULATION, 18))
    sps_stable = sims_per_second(stable)
    sps_random = sims_per_second(random_gains)
    print(f"simulations/s, stable gains (±10 % around a tuned vector): {sps_stable:,.0f}")
    print(f"simulations/s, random gains (uniform in Table 2's box):   {sps_random:,.0f}")

    sample = stable[:3]
    per_sim = {}
    for numpy_state, label in ((False, "floats"), (True, "numpy state")):
        dev = max(max_deviation(g, numpy_state=numpy_state) for g in sample)
        times = []
        for g in sample:  # the fastest of the flights: the least disturbed by other load
            t0 = time.perf_counter()
            plain_run(g, numpy_state=numpy_state)
            times.append(time.perf_counter() - t0)
        per_sim[label] = min(times)
        print(f"plain-Python RK4 loop ({label}): {per_sim[label] * 1e3:.0f} ms per 30-s simulation "
              f"(max |state − quadtune.simulate| = {dev:.1e} on {len(sample)} flights); "
              f"kernel at population 200, stable gains: {per_sim[label] * sps_stable:,.0f}× faster")
    plain_per_sim = per_sim["numpy state"]

    if not args.quick:
        for alg in ("fpa", "pso"):
            tune(alg, SCENARIO, 8, 1, 0)
            r = tune(alg, SCENARIO, POPULATION, 300, 0)
            plain_total = r.evaluations * plain_per_sim
            floats_total = r.evaluations * per_sim["floats"]
            print(f"paper-scale tuning {alg.upper()} 200 × 300 on the 30-s circle: {r.elapsed_s:.1f} s wall "
                  f"({r.evaluations / r.elapsed_s:,.0f} sims/s); the plain loops would take "
                  f"{plain_total / 3600:.1f} h (numpy state, {plain_total / r.elapsed_s:,.0f}×) and "
                  f"{floats_total / 3600:.1f} h (floats, {floats_total / r.elapsed_s:,.0f}×)")
    wall, inside = startup_seconds()
    print(f"second process start-up (warm numba cache): {wall:.2f} s wall, {inside:.2f} s import + first simulate")
    return _sections(only or {"models", "robustness", "prune", "threads", "paper"}, args.quick)


def _sections(only: set[str], quick: bool) -> int:
    if "models" in only:
        model_figures()
    if "robustness" in only:
        robustness_figures()
    if "threads" in only:
        thread_figures()
    if "prune" in only and not quick:
        print_prune(prune_runs())
    if "paper" in only and not quick:
        print_protocol("step protocol (experiments/paper-step.json, 20 runs of 200 × 300, pruning on; target "
                       "≤ 30 s wall idle)", *paper_protocol_seconds())
    if "paper-full" in only and not quick:
        print_protocol("per-scenario paper protocol (experiments/paper.json, 120 runs of 200 × 300, pruning on)",
                       *paper_protocol_seconds("paper.json"))
    print(f"load average at end: {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
