"""Speed benchmark of the simulation kernel (issue 2, "Speed"): a benchmark, not a timed test.

Prints, in one run:
  1. simulations per second for a population of 200 on the 30-s circle (stable and random gains);
  2. the wall time of paper-scale tuning runs (FPA and PSO, 200 × 300) on the 30-s circle;
  3. the ratio against a plain-Python RK4 loop of the same model and controller (below, written
     independently from eq. 1, eq. 4–5 and DESIGN.md's controller), after checking on a small
     sample that it agrees with ``quadtune.simulate`` to about 1e-9;
  4. the start-up time of a second process (import + first simulate, warm on-disk numba cache).

Run: ``.venv/bin/python experiments/bench.py`` (``--quick`` skips the paper-scale tuning runs).
"""

from __future__ import annotations

import argparse
import math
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
    """DESIGN.md's cascaded PID (eq. 4–5): position PID with reference-rate feed-forward on the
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
    way a first implementation is usually written (and the one DESIGN.md's 0.35 s figure timed).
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


def startup_seconds() -> tuple[float, float]:
    """(wall of a fresh interpreter that imports quadtune and simulates once, that part measured inside)."""
    code = ("import time; t = time.perf_counter(); import quadtune; quadtune.simulate([1.0] * 18, 'circle'); "
            "print(time.perf_counter() - t)")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)  # warm the on-disk cache
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    return time.perf_counter() - t0, float(out.strip())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the paper-scale tuning runs")
    args = ap.parse_args(argv)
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
    return 0


if __name__ == "__main__":
    sys.exit(main())
