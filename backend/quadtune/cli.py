"""The ``quadtune`` command line: tune, evaluate, analyze, crosscheck, paper, serve; and submit,
jobs, wait, get for the jobs of a running service (``quadtune.cli_service``).

Bad arguments get a one-line message on stderr and exit status 2, as argparse's convention, but
without the usage dump. Only the user-facing errors of ``quadtune.errors`` (``USER_ERRORS``) are
reported that way; any other exception is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path

from quadtune import defaults
from quadtune.errors import USER_ERRORS, ConfigError, UsageError
from quadtune.jsonfile import check_writable_file, read_json_file
from quadtune.rules import SEEDS_MAX, repeated_errors
from quadtune.scenarios import PAPER_SCENARIOS

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _int_at_least(minimum: int) -> Callable[[str], int]:
    """An argparse ``type`` for integers ≥ ``minimum``: a bad value is a one-line usage error."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if v < minimum:
            raise argparse.ArgumentTypeError(f"{text} must be at least {minimum}")
        return v

    return parse


_positive_int = _int_at_least(1)
_non_negative_int = _int_at_least(0)


def _seeds(text: str) -> list[int]:
    """``5`` (seeds 0..4) or ``0,3,7``."""
    try:
        if "," in text:
            return [int(s) for s in text.split(",") if s.strip()]
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is neither a count nor a comma list of seeds") from None
    if not 1 <= n <= SEEDS_MAX:
        raise argparse.ArgumentTypeError(f"the number of seeds must be in [1, {SEEDS_MAX}], not {n}")
    return list(range(n))


def _wind(text: str) -> int | None:
    if text.lower() in ("none", "off", "no"):
        return None
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"wind is a seed (integer) or 'none', not {text!r}") from None


def _hyper(items: list[str] | None) -> dict[str, float]:
    out: dict[str, float] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep:
            raise UsageError(f"--hyper takes NAME=VALUE, not {item!r}")
        try:
            out[key] = float(value)
        except ValueError:
            raise UsageError(f"--hyper {key} needs a number, not {value!r}") from None
    return out


def scenario_spec(text: str) -> str | dict:
    """A scenario name, inline JSON (``{"type": "helix", ...}``) or a JSON file, as a name or spec."""
    spec: object = text
    if text.lstrip().startswith("{"):
        try:
            spec = json.loads(text)
        except json.JSONDecodeError as exc:
            raise UsageError(f"scenario JSON does not parse: {exc.msg}") from None
    elif text.endswith(".json"):
        spec = read_json_file(text, "scenario file")
    return spec  # type: ignore[return-value]  # get_scenario (here, or the service's) checks it


def _scenario_arg(text: str):
    """``scenario_spec`` as a ``Scenario``, checked here."""
    from quadtune.scenarios import get_scenario

    return get_scenario(scenario_spec(text))


def add_vehicle_arguments(parser: argparse.ArgumentParser) -> None:
    """The vehicle model's choices (docs/engine.md, "The vehicle model"); the defaults are eq. 1
    as printed with ideal actuators."""
    from quadtune.model import AttitudeInput, Dynamics

    parser.add_argument("--attitude-input", default=AttitudeInput.LEVER.value, choices=[v.value for v in AttitudeInput],
                        help="body moments L·U (lever: eq. 1 as printed, the default) or U (torque: §3.1)")
    parser.add_argument("--dynamics", default=Dynamics.PAPER.value, choices=[v.value for v in Dynamics],
                        help="eq. 1's Euler-angle model (paper, the default) or the rigid body")
    parser.add_argument("--rotors", default=None, metavar="FILE",
                        help="JSON file of RotorParams fields ({} for the documented defaults): rotors, thrust "
                             "limits and motor lag instead of ideal actuators")


def _vehicle(args):
    """The QuadParams of ``add_vehicle_arguments``' flags (a bad rotors file: one line, exit 2)."""
    from quadtune.model import QuadParams

    rotors = None
    if args.rotors is not None:
        rotors = read_json_file(args.rotors, "rotors file (--rotors)")
        if not isinstance(rotors, dict):
            raise ConfigError(f"rotors file {args.rotors}: expected a JSON object of rotor fields")
    try:
        return QuadParams(attitude_input=args.attitude_input, dynamics=args.dynamics, rotors=rotors)
    except ConfigError as exc:
        raise ConfigError(f"{exc}" if args.rotors is None else f"rotors file {args.rotors}: {exc}") from None


def add_job_arguments(parser: argparse.ArgumentParser) -> None:
    """The flags that define one tuning run: one spec for ``tune`` (runs it here) and ``submit``
    (queues it on a service, ``quadtune.cli_service``), so the two take the same run the same way.
    A flag added here must be mapped in ``job_fields`` too."""
    from quadtune.optim import OPTIMIZERS

    parser.add_argument("--algorithm", "-a", default=defaults.ALGORITHM, choices=sorted(OPTIMIZERS),
                        help=f"the tuner (default {defaults.ALGORITHM})")
    parser.add_argument("--scenario", "-s", action="append", default=None,
                        help="tuning scenario (repeat to average several); name, inline JSON or .json file "
                             f"(default {defaults.SCENARIO})")
    parser.add_argument("--population", "-n", type=_positive_int, default=defaults.POPULATION,
                        help=f"candidates per iteration (default {defaults.POPULATION}, Table 2)")
    parser.add_argument("--iterations", "-i", type=_positive_int, default=defaults.ITERATIONS,
                        help=f"iterations (default {defaults.ITERATIONS}, Table 2)")
    parser.add_argument("--seed", type=int, default=defaults.SEED,
                        help=f"the run's seed: the same seed gives the same result (default {defaults.SEED})")
    parser.add_argument("--wind", type=int, action="append", help="tune under wind with this seed (repeatable)")
    parser.add_argument("--alpha", type=float, default=defaults.ALPHA,
                        help=f"eq. 6 overshoot weight per metre (default {defaults.ALPHA:g})")
    parser.add_argument("--duration", type=float, default=None, help="override the scenario's duration (s)")
    parser.add_argument("--hyper", action="append", metavar="NAME=VALUE", help="optimizer hyper-parameter")
    parser.add_argument("--no-require-stable", dest="require_stable", action="store_false",
                        default=defaults.REQUIRE_STABLE,
                        help="the paper's plain eq. 6: fly candidates that are unstable at hover too (default: "
                             "reject them unflown; docs/engine.md, \"Stability-aware tuning\")")
    parser.add_argument("--min-gain-margin", type=float, default=None, metavar="DB",
                        help="also reject stable candidates whose loops have less gain margin, up or down (dB)")
    parser.add_argument("--min-phase-margin", type=float, default=None, metavar="DEG",
                        help="also reject stable candidates whose loops have less phase margin (degrees)")
    add_vehicle_arguments(parser)  # the vehicle is part of the problem a run solves


def job_fields(args) -> dict:
    """The run ``add_job_arguments``' flags describe, as the fields of ``POST /api/jobs``
    (``quadtune.api.schemas.JobCreate``): what ``submit`` sends, and what the service checks."""
    specs = [scenario_spec(s) for s in args.scenario or [defaults.SCENARIO]]
    fields = {"algorithm": args.algorithm, "population": args.population, "iterations": args.iterations,
              "seed": args.seed, "wind_seeds": list(args.wind or []), "alpha": args.alpha,
              "duration": args.duration, "hyper": _hyper(args.hyper), "require_stable": args.require_stable,
              "min_gain_margin_db": args.min_gain_margin, "min_phase_margin_deg": args.min_phase_margin,
              "vehicle": _vehicle(args).to_dict()}
    fields.update({"scenario": specs[0]} if len(specs) == 1 else {"scenarios": specs})
    return fields


def _cmd_tune(args) -> int:
    from quadtune.tuning import tune
    from quadtune.version import code_version

    scenarios = [_scenario_arg(s) for s in args.scenario]
    vehicle = _vehicle(args)
    if problems := repeated_errors(args.wind or [], "--wind"):
        raise UsageError(problems[0])
    if args.out:  # before the run, not after its minutes
        check_writable_file(args.out, "output file (--out)")

    def progress(info):
        if not args.quiet:
            print(
                f"\r{args.algorithm} it {info.iteration + 1}/{info.iterations} best {info.best_cost:.6g}",
                end="", file=sys.stderr, flush=True,
            )

    result = tune(
        args.algorithm, scenarios, args.population, args.iterations, args.seed,
        wind=args.wind or None, alpha=args.alpha, duration=args.duration, hyper=_hyper(args.hyper),
        callback=progress, prune=args.prune, params=vehicle, require_stable=args.require_stable,
        min_gain_margin_db=args.min_gain_margin, min_phase_margin_deg=args.min_phase_margin,
    )
    if not args.quiet:
        print(file=sys.stderr)
    doc = result.to_dict()
    doc["code_version"] = code_version()
    doc["vehicle"] = vehicle.to_dict()
    text = json.dumps(doc, indent=2)
    if args.out:
        Path(args.out).write_text(text + "\n")
        print(f"best cost {result.cost:.6g}; wrote {args.out}")
    else:
        print(text)
    return 0


def _load_gains(path: str):
    from quadtune.control import gains_from_any

    data = read_json_file(path, "gains file")
    try:
        return gains_from_any(data)
    except ConfigError as exc:
        raise ConfigError(f"gains file {path}: {exc}") from None


def _cmd_evaluate(args) -> int:
    from quadtune.evaluation import evaluate_gains

    gains = _load_gains(args.gains)
    scenarios = [_scenario_arg(s) for s in args.scenario]
    winds = [None] if args.wind is None else [args.wind]
    if args.both:
        winds = [None, 0 if args.wind is None else args.wind]
    vehicle = _vehicle(args)
    rows = evaluate_gains(gains, scenarios, winds, params=vehicle)
    if args.json:
        doc = [{"scenario": e.scenario, "wind_seed": e.wind_seed, "diverged": e.diverged, **e.metrics} for e in rows]
        print(json.dumps(doc, indent=2))
        return 0
    cols = ("rmse", "mae", "iae", "itae")
    print(f"{'scenario':<12}{'wind':<6}" + "".join(f"{c:>12}" for c in cols))
    for e in rows:
        wind = "-" if e.wind_seed is None else str(e.wind_seed)
        vals = "".join(f"{e.metrics[c]:>12.6f}" for c in cols)
        print(f"{e.scenario:<12}{wind:<6}{vals}{'  DIVERGED' if e.diverged else ''}")
        if e.result.scenario.kind == "step":
            for axis in ("x", "y", "z"):
                os_, ts = e.metrics[f"overshoot_pct_{axis}"], e.metrics[f"settling_time_s_{axis}"]
                if os_ is not None:
                    ts_text = "never" if ts is None else f"{ts:.2f} s"
                    print(f"{'':<18}{axis}: overshoot {os_:.2f} %, settling (2 %) {ts_text}")
    return 0


def _spread(text: str) -> float | dict[str, float]:
    """``0.2`` (every parameter) or ``m=0.3,Ix=0.1`` (those parameters, the rest nominal)."""
    try:
        if "=" not in text:
            return float(text)
        return {k.strip(): float(v) for k, v in (item.split("=", 1) for item in text.split(",") if item.strip())}
    except ValueError:
        raise argparse.ArgumentTypeError(f"spread is a number or NAME=NUMBER,..., not {text!r}") from None


def _fmt(v, spec: str = ".2f", none: str = "inf") -> str:
    return none if v is None else format(v, spec)


def _cmd_analyze(args) -> int:
    from quadtune.analysis import robustness, stability

    gains = _load_gains(args.gains)
    scenario = _scenario_arg(args.scenario)
    vehicle = _vehicle(args)
    st = stability(gains, params=vehicle)
    rob = None
    if args.samples:
        rob = robustness(gains, scenario, samples=args.samples, seed=args.seed, spread=args.spread,
                         wind=True if args.wind else None, params=vehicle)
    if args.json:
        print(json.dumps({"vehicle": vehicle.to_dict(), "stability": st.to_dict(),
                          "robustness": None if rob is None else rob.summary()}, indent=2, allow_nan=False))
        return 0
    print(f"vehicle: {vehicle.describe()}")
    verdict = "STABLE" if st.stable else "UNSTABLE (" + ", ".join(st.unstable_axes) + ")"
    print(f"stability at hover (discrete closed loop, dt = {st.dt} s, |z| < 1): {verdict}; "
          f"spectral radius {st.spectral_radius:.9f}")
    print("dominant modes:")
    for m in st.dominant:
        print(f"  {m.axis:<6} |z| = {abs(m.z):.9f}  s = {m.s.real:+.3e} {m.s.imag:+.3e}j  "
              f"wn = {m.natural_frequency_rad_s:.3g} rad/s  zeta = {m.damping_ratio:.3f}")
    print("margins (each loop broken at its PID output, the others closed):")
    head = ("axis", "GM dB", "GM up dB", "GM low dB", "w_pc rad/s", "PM deg", "w_gc rad/s")
    print("  " + "".join(f"{h:>11}" for h in head))
    for axis, mg in st.margins.items():
        cells = (axis, _fmt(mg["gain_margin_db"]), _fmt(mg["gain_margin_upper_db"]),
                 _fmt(mg["gain_margin_lower_db"], none="-"), _fmt(mg["phase_crossover_rad_s"], none="-"),
                 _fmt(mg["phase_margin_deg"]), _fmt(mg["gain_crossover_rad_s"], none="-"))
        print("  " + "".join(f"{c:>11}" for c in cells))
    if rob is not None:
        summary = rob.summary()
        spreads = sorted(set(rob.spread.values()))
        spread_text = f"±{100 * spreads[0]:g} %" if len(spreads) == 1 else "per parameter " + ", ".join(
            f"{k} ±{100 * v:g} %" for k, v in rob.spread.items() if v)
        print(f"robustness: {rob.scenario}, {len(rob.samples)} vehicles {spread_text}, "
              f"{'wind (one seed each)' if rob.wind else 'no wind'}, seed {rob.seed}: "
              f"success {100 * rob.success_rate:.1f} %")
        print("  " + "".join(f"{h:>12}" for h in ("metric", "q05", "median", "q95", "worst")))
        worst = summary["worst"]
        for name, q in summary["quantiles"].items():
            qcells: tuple[str, ...] = (name, _fmt(q["q05"], ".4f", "-"), _fmt(q["q50"], ".4f", "-"),
                                       _fmt(q["q95"], ".4f", "-"), _fmt(worst["metrics"][name], ".4f", "diverged"))
            print("  " + "".join(f"{c:>12}" for c in qcells))
        params = ", ".join(f"{k}={v:.4g}" for k, v in worst["params"].items())
        print(f"  worst case: sample {worst['index']}{' (diverged)' if worst['diverged'] else ''}: {params}"
              + ("" if worst["wind_seed"] is None else f", wind seed {worst['wind_seed']}"))
    return 0


def _cmd_crosscheck(args) -> int:
    from quadtune.external import crosscheck

    gains = _load_gains(args.gains)
    res = crosscheck(gains, _scenario_arg(args.scenario), sim=args.sim, mode=args.mode, wind=args.wind,
                     duration=args.duration)
    if args.json:
        print(json.dumps(res.to_dict(), indent=2, allow_nan=False))
        return 0
    wind = "no wind" if res.wind is None else f"wind seed {res.wind['seed']}"
    print(f"{res.scenario['type']}, {res.duration:g} s, {wind}: "
          f"{res.sim.value} {res.mode.value} model (rotorpy {res.simulator_version}, {res.wall_s:.1f} s) "
          f"against quadtune's prediction")
    cols = ("survived", "exit", "t_exit s", "rmse", "mae", "iae", "itae", "saturated")
    print(f"{'':<10}" + "".join(f"{c:>12}" for c in cols))
    for name, f in (("rotorpy", res.rotorpy), ("quadtune", res.quadtune)):
        sat = "-" if f.saturated_fraction is None else f"{100 * f.saturated_fraction:.1f} %"
        cells = ("yes" if f.survived else "NO", f.exit_reason.label, f"{f.exit_time_s:.2f}", f"{f.rmse:.6f}",
                 f"{f.mae:.6f}", f"{f.iae:.6f}", f"{f.itae:.6f}", sat)
        print(f"{name:<10}" + "".join(f"{c:>12}" for c in cells))
    ratios = "" if res.rmse_ratio is None else f"; RMSE ratio {res.rmse_ratio:.4f}, ITAE ratio {res.itae_ratio:.4f}"
    print(f"largest position gap {res.max_gap_m:.3g} m{ratios}")
    return 0


def _cmd_paper(args) -> int:
    from quadtune.paper import run_paper_cli

    return run_paper_cli(args)


def _cmd_serve(args) -> int:
    from quadtune.api.server import serve_cli

    return serve_cli(args)


def build_parser() -> argparse.ArgumentParser:
    from quadtune.cli_service import add_service_commands
    from quadtune.external.modes import CrosscheckMode, Simulator

    p = _Parser(prog="quadtune", description="Tune a quadrotor's cascaded PID with metaheuristics.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    t = sub.add_parser("tune", help="tune the 18 gains and print or write JSON")
    add_job_arguments(t)
    t.add_argument("--out", "-o", help="write the result JSON here")
    t.add_argument("--no-prune", dest="prune", action="store_false",
                   help="fly every candidate to the end (the same result as the default exact early "
                        "abandoning, with more simulation work; docs/engine.md)")
    t.add_argument("--quiet", "-q", action="store_true")
    t.set_defaults(func=_cmd_tune)

    e = sub.add_parser("evaluate", help="fly gains from a JSON file and print the metrics table")
    e.add_argument("gains", help="JSON: a list of 18 gains, {axis: {kp, ki, kd}} or a tune result")
    e.add_argument("--scenario", "-s", action="append", default=None,
                   help="scenario to fly (repeatable); name, inline JSON or .json file "
                        "(default step, circle and lemniscate)")
    e.add_argument("--wind", type=_wind, default=None, help="wind seed, or 'none' (default)")
    e.add_argument("--both", action="store_true", help="evaluate without and with wind")
    e.add_argument("--json", action="store_true", help="print JSON rows instead of a table")
    add_vehicle_arguments(e)
    e.set_defaults(func=_cmd_evaluate)

    an = sub.add_parser("analyze", help="stability at hover, loop margins and Monte Carlo robustness of gains")
    an.add_argument("gains", help="JSON: a list of 18 gains, {axis: {kp, ki, kd}} or a tune result")
    an.add_argument("--samples", type=_non_negative_int, default=defaults.ROBUSTNESS_SAMPLES,
                    help=f"Monte Carlo vehicles (0: margins only; default {defaults.ROBUSTNESS_SAMPLES})")
    an.add_argument("--spread", type=_spread, default=defaults.ROBUSTNESS_SPREAD,
                    help=f"parameter spread: {defaults.ROBUSTNESS_SPREAD:g} on all (the default) or m=0.3,Ix=0.1")
    an.add_argument("--wind", action="store_true", help="fly each vehicle under its own wind")
    an.add_argument("--scenario", default=defaults.ROBUSTNESS_SCENARIO,
                    help=f"Monte Carlo scenario (default {defaults.ROBUSTNESS_SCENARIO})")
    an.add_argument("--seed", type=int, default=defaults.SEED,
                    help=f"the study's seed: vehicles and winds (default {defaults.SEED})")
    an.add_argument("--json", action="store_true", help="print JSON instead of tables")
    add_vehicle_arguments(an)
    an.set_defaults(func=_cmd_analyze)

    x = sub.add_parser("crosscheck", help="fly gains in RotorPy beside quadtune's prediction (quadtune[rotorpy])")
    x.add_argument("gains", help="JSON: a list of 18 gains, {axis: {kp, ki, kd}} or a tune result")
    x.add_argument("--sim", default=Simulator.ROTORPY.value, choices=[v.value for v in Simulator],
                   help=f"the independent simulator (default {Simulator.ROTORPY.value})")
    x.add_argument("--mode", default=CrosscheckMode.FULL.value, choices=[v.value for v in CrosscheckMode],
                   help="ideal: the paper's actuators and drag in RotorPy's rigid body; full: RotorPy's motors, "
                        f"speed limits and rotor drag (default {CrosscheckMode.FULL.value})")
    x.add_argument("--scenario", "-s", default=defaults.SCENARIO,
                   help=f"scenario to fly; name, inline JSON or .json file (default {defaults.SCENARIO})")
    x.add_argument("--duration", type=float, default=None, help="override the scenario's duration (s)")
    x.add_argument("--wind", type=_wind, default=None, help="wind seed, or 'none' (default)")
    x.add_argument("--json", action="store_true", help="print JSON instead of a table")
    x.set_defaults(func=_cmd_crosscheck)

    pp = sub.add_parser("paper", help="reproduce the paper's protocol and write a report folder")
    pp.add_argument("--quick", action="store_true",
                    help="the protocol of experiments/paper-quick.json: a small budget, under two minutes "
                         "(the flags below override it)")
    pp.add_argument("--seeds", type=_seeds, default=None,
                    help=f"count (N → 0..N-1) or comma list (default {defaults.PAPER_SEEDS})")
    pp.add_argument("--population", type=_positive_int, default=None,
                    help=f"candidates per iteration (default {defaults.POPULATION}, Table 2)")
    pp.add_argument("--iterations", type=_positive_int, default=None,
                    help=f"iterations (default {defaults.ITERATIONS}, Table 2)")
    pp.add_argument("--algorithms", default=None,
                    help="comma list, e.g. fpa,pso,cmaes,de,random (default: the protocol's, fpa,pso,cmaes)")
    pp.add_argument("--tuning-scenarios", default=None,
                    help="comma list of scenarios to tune on, each separately (default: step,circle,lemniscate)")
    pp.add_argument("--no-robust", action="store_true", help="leave out the robust-under-wind row")
    pp.add_argument("--config", help="an experiments/*.json protocol file")
    pp.add_argument("--out", default=None, help="report folder (default reports/paper-<time>)")
    pp.add_argument("--dask-scheduler", default=None, metavar="ADDRESS",
                    help="run the jobs on this Dask cluster (tcp://HOST:8786) instead of local worker processes")
    pp.add_argument("--database-url", default=None, help="the experiment's store (default: paper.sqlite3 in --out)")
    pp.set_defaults(func=_cmd_paper)

    s = sub.add_parser("serve", help="run the tuning service with its dashboard and 3-D viewer")
    # every default is Settings' (quadtune.api.settings): a flag, else $QUADTUNE_<NAME>, else the default
    s.add_argument("--host", default=None, help="default 127.0.0.1 ($QUADTUNE_HOST)")
    s.add_argument("--port", type=int, default=None, help="default 8000 ($QUADTUNE_PORT)")
    s.add_argument("--data-dir", default=None, help="default ./data ($QUADTUNE_DATA_DIR)")
    s.add_argument("--workers", type=_positive_int, default=None, help="worker processes (default: cores)")
    s.add_argument("--database-url", default=None, help="SQLAlchemy URL (default: SQLite in the data folder)")
    s.add_argument("--viser-port", type=int, default=None, help="default 8080 ($QUADTUNE_VISER_PORT)")
    s.add_argument("--no-viewer", action="store_true", help="do not start the viser 3-D viewer")
    s.add_argument("--allowed-host", action="append", metavar="NAME",
                   help="also answer requests for this host name (repeatable; '*' for any; IP addresses and "
                        "localhost are always accepted)")
    s.add_argument("--dask-scheduler", default=None, metavar="ADDRESS",
                   help="run jobs on this Dask cluster, e.g. tcp://HOST:8786 (default: $QUADTUNE_DASK_SCHEDULER, "
                        "else the local worker pool)")
    s.set_defaults(func=_cmd_serve)
    add_service_commands(sub)  # submit, jobs, wait, get: a running service's jobs (quadtune.cli_service)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "scenario", "absent") is None:
        args.scenario = [defaults.SCENARIO] if args.command in ("tune", "submit") else list(PAPER_SCENARIOS)
    try:
        return int(args.func(args) or 0)
    except USER_ERRORS as exc:
        print(f"quadtune: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
