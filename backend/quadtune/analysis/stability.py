"""Stability of a gain vector at hover: eigenvalues and loop margins of the linearised closed loop.

The closed loop is linearised as the simulator runs it: one step of the discrete map
``X_{k+1} = F(X_k)`` with ``X = (12 states of eq. 2, 6 error integrals)`` (+ 4 motor thrusts when
the vehicle's motors lag), where ``F`` is the simulator's own loop body ``loop_step`` —
``cascaded_pid`` (eq. 4–5) evaluated once, its controls held through the step of whichever model
``QuadParams`` chooses (zero-order hold at dt; under the rigid body the rate states are p, q, r).
Its Jacobian at hover (X = 0, reference 0) comes from
Richardson-extrapolated central differences of those same compiled functions: no second copy of
the physics or of the controller's wiring. docs/engine.md ("Stability at hover") states the
assumptions.

Why the discrete reading (|z| < 1) decides ``stable``: the controller is a zero-order hold at
dt = 0.01 s and integrates its errors once a step, so the simulated vehicle *is* a sampled-data
system; the hold's half-step delay costs phase that a continuous-time idealisation would not see.
Continuous-time equivalents s = ln(z)/dt are reported for damping ratios and natural frequencies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import optimize
from scipy.interpolate import splev, splprep

from quadtune.control.pid import AXES, N_GAINS, gains_from_any
from quadtune.defaults import DT
from quadtune.errors import ConfigError
from quadtune.jit import jit
from quadtune.model.dynamics import hover_thrusts, params_tuple, rotor_constants
from quadtune.model.params import N_ROTORS, STATE_NAMES, QuadParams, X, Y, Z
from quadtune.sim.kernel import loop_step

N_STATE = 12
N_INTEG = 6
N_X = N_STATE + N_INTEG
N_MOTOR = N_ROTORS  # with lagged motors (rotors, time constant > 0) their thrusts join the loop's state
STATE_LABELS = STATE_NAMES + tuple(f"int_{a}" for a in AXES)
MOTOR_LABELS = tuple(f"thrust_{i + 1}" for i in range(N_MOTOR))
# Central-difference step and Richardson extrapolation: truncation O(h⁴) ≈ 1e-12 and rounding
# ≈ eps·g/h ≈ 1e-12 relative at h = 1e-3 (the model's scales are metres, radians and seconds).
FD_STEP = 1e-3
N_DOMINANT = 3
N_FREQ = 1500  # points of the loops' frequency responses (log-spaced)


@jit
def _closed_loop_map(xs, gains, pa, dt, out):  # pragma: no cover - jitted
    """One simulator step from each row of ``xs`` (m, N_X + 4: 12 states, 6 integrals, 4 motor
    thrusts) at a hover reference (r = ṙ = 0, no wind): the kernel's loop body, ``loop_step``."""
    zero3 = (0.0, 0.0, 0.0)
    p = params_tuple(pa)
    rc = rotor_constants(pa, pa, dt)
    for r in range(xs.shape[0]):
        x = xs[r]
        s = (x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11])
        integ = (x[12], x[13], x[14], x[15], x[16], x[17])
        motors = (x[18], x[19], x[20], x[21])
        s2, motors2, integ2, _, _ = loop_step(s, motors, integ, zero3, zero3, zero3, gains, p, p, rc, dt)
        for i in range(N_STATE):
            out[r, i] = s2[i]
        for i in range(N_INTEG):
            out[r, N_STATE + i] = integ2[i]
        for i in range(N_MOTOR):
            out[r, N_X + i] = motors2[i]


@jit
def _forced_hover_step(fs, gains, pa, dt, out):  # pragma: no cover - jitted
    """One simulator step from hover (X = 0, motors at hover thrust, reference 0) under each row
    of ``fs`` (m, 3) as the external force held over the step: ``loop_step``, the 12 states only."""
    zero3 = (0.0, 0.0, 0.0)
    p = params_tuple(pa)
    rc = rotor_constants(pa, pa, dt)
    integ = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    s = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    motors = hover_thrusts(p)
    for r in range(fs.shape[0]):
        s2, _, _, _, _ = loop_step(s, motors, integ, zero3, zero3, (fs[r, 0], fs[r, 1], fs[r, 2]), gains, p, p, rc, dt)
        for i in range(N_STATE):
            out[r, i] = s2[i]


def _hover_point(quad: QuadParams) -> np.ndarray:
    """X at hover: zero states and integrals, each motor at m·g/4 (``hover_thrusts``)."""
    x = np.zeros(N_X + N_MOTOR)
    x[N_X:] = quad.m * quad.g / 4.0
    return x


def _motor_lag(quad: QuadParams) -> bool:
    """The motors are states of the loop (rotors with a time constant > 0)."""
    return quad.rotors is not None and quad.rotors.motor_time_constant > 0.0


def closed_loop_jacobian(gains, params: QuadParams | dict | None = None, dt: float = DT) -> np.ndarray:
    """∂F/∂X of the simulator's closed-loop step at hover: 18 × 18 (12 states, 6 integrals), or
    22 × 22 with lagged motors (their 4 thrusts, ``STATE_LABELS`` + ``MOTOR_LABELS``).

    Central differences at h and h/2 combined by Richardson extrapolation (error O(h⁴)): the map
    is smooth at hover (the thrust floor c_min and the rotor limits are far away)."""
    g = np.ascontiguousarray(gains_from_any(gains), dtype=np.float64)
    quad = _params(params)
    p = quad.to_array()
    n = N_X + N_MOTOR if _motor_lag(quad) else N_X
    base = _hover_point(quad)
    eye = np.eye(N_X + N_MOTOR)[:n]
    jac = []
    for h in (FD_STEP, FD_STEP / 2):
        xs = base + np.vstack([h * eye, -h * eye])
        out = np.empty_like(xs)
        _closed_loop_map(xs, g, p, float(dt), out)
        jac.append(((out[:n, :n] - out[n:, :n]) / (2 * h)).T)
    return (4 * jac[1] - jac[0]) / 3


def _params(params: QuadParams | dict | None) -> QuadParams:
    return params if isinstance(params, QuadParams) else QuadParams.from_dict(params)


@dataclass(frozen=True)
class Mode:
    """One closed-loop eigenvalue ``z`` with its continuous-time equivalent s = ln(z)/dt."""

    z: complex
    s: complex
    natural_frequency_rad_s: float  # |s|
    damping_ratio: float  # −Re(s)/|s|; 1 for a real stable pole, negative when unstable
    axis: str  # the axis whose states carry most of the mode's eigenvector

    def to_dict(self) -> dict:
        return {
            "axis": self.axis,
            "z": [self.z.real, self.z.imag],
            "s": [_finite(self.s.real), _finite(self.s.imag)],
            "natural_frequency_rad_s": _finite(self.natural_frequency_rad_s),
            "damping_ratio": self.damping_ratio,
        }


@dataclass
class StabilityResult:
    """Closed loop at hover. ``eigenvalues`` are the discrete-time poles z of the minimal
    realisation (integrators whose ki is exactly 0 are dropped: they are decoupled modes at
    z = 1 that no output sees). ``stable`` is max |z| < 1."""

    eigenvalues: np.ndarray  # complex z, sorted by |z| descending (slowest first)
    stable: bool
    spectral_radius: float
    dt: float
    modes: list[Mode]  # one per eigenvalue, same order
    unstable_axes: tuple[str, ...]  # axes that carry a mode with |z| ≥ 1
    dominant: list[Mode]  # the slowest N_DOMINANT modes, a conjugate pair counted once
    margins: dict[str, dict[str, float | None]]  # axis -> gain/phase margins and crossovers
    states: tuple[str, ...]  # the state of each row of the minimal realisation
    gains: np.ndarray = field(repr=False)
    params: QuadParams = field(repr=False)

    @property
    def continuous_eigenvalues(self) -> np.ndarray:
        """s = ln(z)/dt of each eigenvalue (the equivalent continuous-time poles)."""
        return np.array([m.s for m in self.modes])

    def to_dict(self) -> dict:
        """JSON-able summary (stored per job, served by the API, printed by the CLI)."""
        return {
            "stable": self.stable,
            "discrete": True,
            "dt": self.dt,
            "spectral_radius": self.spectral_radius,
            "eigenvalues": [[float(z.real), float(z.imag)] for z in self.eigenvalues],
            "unstable_axes": list(self.unstable_axes),
            "dominant": [m.to_dict() for m in self.dominant],
            "margins": self.margins,
            "states": list(self.states),
        }


def _mode(z: complex, dt: float, axis: str) -> Mode:
    if z == 0:  # deadbeat: no finite continuous-time equivalent
        return Mode(complex(z), complex(-math.inf, 0.0), math.inf, 1.0, axis)
    s = complex(np.log(complex(z))) / dt
    wn = abs(s)
    zeta = -s.real / wn if wn > 0 else 1.0
    return Mode(complex(z), s, float(wn), float(zeta), axis)


def _dominant(modes: list[Mode], n: int) -> list[Mode]:
    picked: list[Mode] = []
    for m in modes:
        if m.z.imag < 0:
            continue  # keep the upper member of each conjugate pair
        picked.append(m)
        if len(picked) == n:
            break
    return picked


def _finite(v: float) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def loop_omega(dt: float) -> np.ndarray:
    """The loops' frequency grid: ``N_FREQ`` log-spaced points from 1e-4 rad/s up to the Nyquist
    frequency π/dt."""
    return np.geomspace(1e-4, math.pi / dt, N_FREQ, endpoint=False)


def loop_response_data(loop: Any, omega: np.ndarray) -> np.ndarray:
    """(1, 1, len(omega)): the loop's frequency response at z = e^{jω·dt}. Margins are read from it
    (python-control's method for frequency response data) rather than from a transfer function:
    the loop has up to 17 states and poles at z ≈ 1, where the polynomial form loses digits.

    Computed by the very operations of python-control's
    ``StateSpace.horner`` without slycot — one LAPACK solve of (zI − A) x = B per frequency, then
    C x + D — batched instead of a Python loop over 1,500 frequencies (numpy runs the same LAPACK and
    matrix-product kernels on each frequency's slice: bit for bit the same values,
    ``tests/test_stability.py``). Falls back to python-control where its special
    cases apply (fewer than two states, a frequency on a pole). ``loop``: a ``DiscreteLoop`` or a
    python-control ``StateSpace``."""
    z = np.exp(1j * omega * loop.dt)
    n = loop.nstates
    if n < 2:
        return _as_control(loop)(z, squeeze=False)
    try:
        x = np.linalg.solve(z[:, None, None] * np.eye(n) - loop.A, np.broadcast_to(loop.B, (len(z), *loop.B.shape)))
    except np.linalg.LinAlgError:
        return _as_control(loop)(z, squeeze=False)
    return np.moveaxis(loop.C @ x + loop.D, 0, -1)


class _SmoothResponse:
    """A SISO frequency response interpolated as python-control's smooth FRD does it (one
    parametric cubic spline through the real and imaginary parts, weights 1/(|H| + 0.001)), but
    evaluated on a whole array of frequencies in one ``splev`` call: FITPACK evaluates each point
    on its own, so the values are those of the FRD's point-by-point loop."""

    def __init__(self, omega: np.ndarray, response: np.ndarray):
        self.omega = omega
        degree = 3 if omega.size > 3 else omega.size - 1
        self.tck, _ = splprep(u=omega, x=[np.real(response), np.imag(response)],
                              w=1.0 / (np.absolute(response) + 0.001), s=0.0, k=degree)

    def __call__(self, w):
        w = np.asarray(w, dtype=float)
        if w.size == 0:
            return np.empty(w.shape, dtype=complex)
        re, im = splev(w, self.tck, der=0)
        return re + 1.0j * im


def frd_margins(omega: np.ndarray, response: np.ndarray):
    """``control.stability_margins(control.frd(response, omega, smooth=True), returnall=True)``:
    python-control 0.10's branch for frequency response data, step for step (the same crossings,
    the same ``brentq``/``minimize_scalar`` searches on the same interpolated values), with the
    spline built once and evaluated a whole grid at a time instead of one frequency per ``splev``
    call — about 20× faster, the same numbers (``tests/test_stability.py``)."""
    resp = _SmoothResponse(omega, response)

    def _mod(w):
        return np.abs(resp(w)) - 1

    def _arg(w):
        return np.angle(-resp(w))

    def _dstab(w):
        return np.abs(resp(w) + 1.)

    om = resp.omega
    widx = np.where(np.diff(np.sign(_arg(om))))[0]
    widx = widx[np.real(resp(om[widx])) <= 0]
    w_180 = np.array([optimize.brentq(_arg, om[i], om[i + 1]) for i in widx])
    w180_resp = resp(w_180)
    widx = np.where(np.diff(np.sign(_mod(om))))[0]
    wc = np.array([optimize.brentq(_mod, om[i], om[i + 1]) for i in widx])
    wc_resp = resp(wc)
    widx, = np.where(np.diff(np.sign(np.diff(_dstab(om)))) > 0)
    wstab = np.array([optimize.minimize_scalar(_dstab, bracket=(om[i], om[i + 1])).x for i in widx])
    wstab = wstab[(wstab >= om[0]) * (wstab <= om[-1])]
    ws_resp = resp(wstab)
    with np.errstate(all="ignore"):  # |G| = 0 is okay and yields inf
        gm = 1. / np.abs(w180_resp)
    pm = np.remainder(np.angle(wc_resp, deg=True), 360.) - 180.
    sm = np.abs(ws_resp + 1.)
    return gm, pm, sm, w_180, wc, wstab


def loop_margins(loop: Any) -> dict[str, float | None]:
    """python-control's stability margins of an open loop ``loop`` (negative-feedback convention),
    from its frequency response on ``loop_omega`` (``frd_margins``).

    ``gain_margin``/``gain_margin_db``/``phase_crossover_rad_s``: python-control's pick, the
    crossing closest to 0 dB; ``gain_margin_upper_db`` (how far the loop may be scaled up) and
    ``gain_margin_lower_db`` (down, ≤ 0 dB; None when no crossing lies below) separate the two
    directions. ``phase_margin_deg`` at ``gain_crossover_rad_s``, ``stability_margin`` the least
    distance of the Nyquist curve to −1. Infinite values become None (JSON)."""
    omega = loop_omega(loop.dt)
    gms, pms, sms, wpcs, wgcs, _ = (
        np.atleast_1d(np.asarray(v, float)) for v in frd_margins(omega, loop_response_data(loop, omega)[0, 0])
    )
    # python-control's own picks (its non-returnall rule): the gain crossing closest to 0 dB,
    # the phase crossing of least |PM|, the least distance to −1.
    gm = wpc = pm = wgc = sm = math.inf
    if gms.size:
        i = int(np.argmin(np.abs(np.log(gms))))
        gm, wpc = float(gms[i]), float(wpcs[i])
    if pms.size:
        i = int(np.argmin(np.abs(pms)))
        pm, wgc = float(pms[i]), float(wgcs[i])
    if sms.size:
        sm = float(sms.min())
    up = gms[gms > 1.0]
    down = gms[(gms < 1.0) & (gms > 0.0)]
    return {
        "gain_margin": _finite(gm),
        "gain_margin_db": _db(gm),
        "gain_margin_upper_db": _db(float(up.min())) if up.size else None,
        "gain_margin_lower_db": _db(float(down.max())) if down.size else None,
        "phase_margin_deg": _finite(pm),
        "phase_crossover_rad_s": _finite(wpc),
        "gain_crossover_rad_s": _finite(wgc),
        "stability_margin": _finite(sm),
    }


def _db(ratio: float) -> float | None:
    return _finite(20 * math.log10(ratio)) if ratio > 0 and math.isfinite(ratio) else None


@dataclass(frozen=True)
class DiscreteLoop:
    """A discrete state-space loop x⁺ = A x + B u, y = C x + D u at sample time ``dt``, in
    python-control's attribute names. The margins need only these arrays, and importing
    python-control (it pulls in scipy.signal and scipy.stats, ~4 s of CPU under load) would cost
    every job-worker process more than its stability analysis; ``to_control`` gives the
    ``control.StateSpace`` for anything else."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float

    @property
    def nstates(self) -> int:
        return self.A.shape[0]

    @property
    def ninputs(self) -> int:
        return self.B.shape[1]

    @property
    def noutputs(self) -> int:
        return self.C.shape[0]

    def to_control(self):
        import control

        return control.ss(self.A, self.B, self.C, self.D, self.dt)


def _as_control(loop: Any):
    return loop.to_control() if isinstance(loop, DiscreteLoop) else loop


def axis_loop(full: np.ndarray, opened: np.ndarray, dt: float) -> DiscreteLoop:
    """The discrete open loop of one axis broken at the output of its PID (eq. 5), every other
    loop closed, from the closed-loop Jacobians with (``full``) and without (``opened``: that
    axis's three gains set to 0) the axis. For phi, theta, psi the break is at the plant input
    U_phi, U_theta, U_psi, for z at the virtual u_z of the thrust law, for x, y at the virtual
    U_x, U_y that eq. 4 turns into attitude references (the attitude loops stay closed).
    Negative-feedback convention: 1 + L = 0 closes it.

    Every signal the axis's PID output drives is linear in its three gains, so the two Jacobians
    differ by a rank-one matrix b·c: b is how the PID output moves the next state, c how the state
    makes the PID output. The loop is L(z) = −c (zI − A₀)⁻¹ b with A₀ = ``opened``, and scaling
    the loop by k is exactly scaling the axis's three gains by k."""
    u, sv, vt = np.linalg.svd(full - opened)
    b = (u[:, 0] * sv[0])[:, None]
    c = vt[0][None, :]
    return DiscreteLoop(opened, b, -c, np.zeros((1, 1)), float(dt))


def _opened_jacobian(g: np.ndarray, axis: str, params, dt: float) -> np.ndarray:
    a = AXES.index(axis)
    g0 = g.copy()
    g0[3 * a : 3 * a + 3] = 0.0
    return closed_loop_jacobian(g0, params, dt)


def _axis_of(vector: np.ndarray, labels: tuple[str, ...]) -> str:
    """The axis whose states carry most of an eigenvector (its angle or position, rate, integral)."""
    weight = dict.fromkeys(AXES, 0.0)
    for v, label in zip(np.abs(vector), labels):
        name = label.removeprefix("int_").removeprefix("d")
        if name in weight:  # a motor's thrust belongs to no one axis
            weight[name] += float(v)
    return max(weight, key=weight.__getitem__)


def _kept_states(gains: np.ndarray, motors: bool = False) -> np.ndarray:
    """Rows of the minimal realisation: every state except the integrators whose ki is exactly 0
    (their state is reached by the error but never read: an exact, decoupled mode at z = 1), and
    the motors' thrusts when they lag."""
    keep = list(range(N_STATE))
    keep += [N_STATE + a for a in range(N_INTEG) if gains[3 * a + 1] != 0.0]
    keep += list(range(N_X, N_X + N_MOTOR)) if motors else []
    return np.array(keep)


def closed_loop_eigen(g: np.ndarray, quad: QuadParams, dt: float) -> tuple[np.ndarray, np.ndarray, tuple[str, ...],
                                                                           np.ndarray]:
    """The eigenvalues z of the minimal realisation (sorted by |z| descending), their eigenvectors,
    the state labels of its rows and its Jacobian: what ``stability``'s verdict max |z| < 1 reads
    (and what ``quadtune.sim.hover``'s per-axis test is checked against)."""
    keep = _kept_states(g, _motor_lag(quad))
    labels = tuple((STATE_LABELS + MOTOR_LABELS)[i] for i in keep)
    jac = closed_loop_jacobian(g, quad, dt)[np.ix_(keep, keep)]
    # z − 1 from the eigenvalues of J − I keeps slow integrator poles (|z| ≈ 1 − 1e-7) accurate.
    dz, vectors = np.linalg.eig(jac - np.eye(len(keep)))
    z = 1.0 + dz
    order = np.lexsort((-z.imag, -np.abs(z)))
    return z[order], vectors[:, order], labels, jac


def stability(gains, params: QuadParams | dict | None = None, dt: float = DT) -> StabilityResult:
    """Linearise the simulated closed loop at hover and judge its stability (module docstring).

    ``gains``: 18 values (``[kp, ki, kd]`` for x, y, z, phi, theta, psi), or the dict forms
    ``gains_from_any`` accepts; ``params``: the vehicle (Table 1 by default); ``dt``: the
    controller's sample time, the simulator's step."""
    g = gains_from_any(gains)
    if g.shape != (N_GAINS,) or not np.all(np.isfinite(g)):
        raise ConfigError("gains must be 18 finite numbers")
    if not dt > 0:
        raise ConfigError("dt must be positive")
    quad = _params(params)
    z, vectors, labels, jac = closed_loop_eigen(g, quad, dt)
    keep = _kept_states(g, _motor_lag(quad))
    axes = [_axis_of(vectors[:, i], labels) for i in range(len(z))]
    modes = [_mode(v, dt, ax) for v, ax in zip(z, axes)]
    radius = float(np.max(np.abs(z)))
    margins = {
        axis: loop_margins(axis_loop(jac, _opened_jacobian(g, axis, quad, dt)[np.ix_(keep, keep)], dt))
        for axis in AXES
    }
    return StabilityResult(
        eigenvalues=z,
        stable=bool(radius < 1.0),
        spectral_radius=radius,
        dt=float(dt),
        modes=modes,
        unstable_axes=tuple(a for a in AXES if any(m.axis == a and abs(m.z) >= 1.0 for m in modes)),
        dominant=_dominant(modes, N_DOMINANT),
        margins=margins,
        states=labels,
        gains=g,
        params=quad,
    )


def disturbance_gain(gains, omega: float, params: QuadParams | dict | None = None, dt: float = DT) -> np.ndarray:
    """|E_i / F_i| [m per N] for the position axes x, y, z: the error a sinusoidal external force of
    ``omega`` rad/s along axis i forces on the linearised closed loop at hover, per newton of its
    amplitude (docs/engine.md, "Stability at hover").

    The sampled loop X_{k+1} = A X_k + B f_k: A is ``closed_loop_jacobian``; B is the RK4 step's
    response to a force held over the step (it moves the 12 states only: the integrals advance
    from the error the controller saw). E = −C (zI − A)⁻¹ B at z = exp(jω dt). Why it matters: a
    disturbance at ω forces an error of this times its amplitude whatever the tuning objective, so
    it is a floor under the band a disturbed step can settle into (the report's robust table)."""
    g = np.ascontiguousarray(gains_from_any(gains), dtype=np.float64)
    a = closed_loop_jacobian(g, params, dt)
    fs = np.vstack([FD_STEP * np.eye(3), -FD_STEP * np.eye(3)])
    out = np.empty((6, N_STATE))
    _forced_hover_step(fs, g, _params(params).to_array(), float(dt), out)
    b = np.zeros((len(a), 3))
    b[:N_STATE] = ((out[:3] - out[3:]) / (2 * FD_STEP)).T  # linear in the force: one difference is exact
    z = np.exp(1j * omega * dt)
    resp = np.linalg.solve(z * np.eye(len(a)) - a, b.astype(complex))  # (18 or 22, 3)
    return np.abs(np.array([resp[X, 0], resp[Y, 1], resp[Z, 2]]))
