"""The report's transfer table: every tuned gain vector flown in RotorPy's full model (motors,
speed limits, rotor drag; ``quadtune.crosscheck``) beside quadtune's prediction, per algorithm ×
tuning set-up × model (``quadtune.transfer``). Each flies its set-up's first tuning scenario without
wind (``quadtune.transfer.flight_scenario``), for the protocol's ``transfer_duration``."""

from __future__ import annotations

from collections.abc import Sequence

from quadtune.comparison import JobOutcome
from quadtune.external.modes import CrosscheckMode, rotorpy_available
from quadtune.paper.tables import Table, fmt
from quadtune.transfer import TransferEntry, flight_scenario, transfer_rows


def setup_label(o: JobOutcome) -> str:
    """The outcome's tuning set-up as the table names it: its scenario label, and "· stability-aware"
    for a job tuned with ``require_stable`` (the protocol's ``stable_scenarios``), never pooled with
    the plain eq. 6 jobs of the same scenario."""
    stable = bool(o.the_setup().problem.value("require_stable"))
    return f"{o.tuning_scenario} · stability-aware" if stable else o.tuning_scenario


def transfer_entries(outcomes: Sequence[JobOutcome], algorithms: Sequence[str],
                     duration: float | None) -> list[TransferEntry]:
    """Fly every outcome of ``algorithms`` (in that order) in RotorPy's full model."""
    from quadtune.external import crosscheck

    entries = []
    for alg in algorithms:
        for o in sorted((o for o in outcomes if o.algorithm == alg), key=lambda o: (setup_label(o), o.seed)):
            res = crosscheck(o.gains, flight_scenario(o), mode=CrosscheckMode.FULL, duration=duration)
            entries.append(TransferEntry.from_summary(alg, setup_label(o), o.seed, res.to_dict(), o.job_id))
    return entries


def transfer_table(outcomes: Sequence[JobOutcome], algorithms: Sequence[str], duration: float | None) -> Table:
    """The table, or a one-line note where rotorpy is not installed."""
    title = "Transfer to RotorPy's full model (motors, speed limits, rotor drag)"
    if (missing := rotorpy_available()) is not None:
        return Table(title, ["note"], [[missing]], "")
    rows = transfer_rows(transfer_entries(outcomes, algorithms, duration))
    header = ["algorithm", "tuning set-up", "model", "survive k/n", "failures", "RMSE ratio median (max)",
              "ITAE ratio median (max)"]
    cells = []
    for r in rows:
        fails = ", ".join(f"{k} {v}" for k, v in sorted(r.failures.items())) or "—"
        cells.append([r.algorithm, r.setup, r.model, f"{r.survived}/{r.seeds}", fails,
                      f"{fmt(r.rmse_ratio_median, 4)} ({fmt(r.rmse_ratio_max, 4)})",
                      f"{fmt(r.itae_ratio_median, 4)} ({fmt(r.itae_ratio_max, 4)})"])
    span = "each scenario's own duration" if duration is None else f"{duration:g} s"
    note = ("Each seed's best gains flown with the same PID in RotorPy (docs/engine.md, \"Cross-checking in "
            "RotorPy\") on the set-up's first tuning scenario, without wind, for " + span + ". Survive: the "
            "whole flight without any of quadtune's exit reasons (non-finite, tilt past 90°, 20 m off). Ratios: "
            "RotorPy over quadtune's own prediction of the same flight, over the survivors. A yaw no scenario "
            "excites may be unstable at hover (the margins table): RotorPy's rotor drag turns the vehicle, and "
            "such a yaw can grow until the rotors saturate.")
    return Table(title, header, cells, note)
