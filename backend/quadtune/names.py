"""The names the store, the API and the dashboard share with the engine: the 18 gains and the stored
metrics. Plain tuples, numba-free, so ``quadtune.store`` (and a migration) never loads the kernel.

They name *columns* (``results``, ``evaluations``): changing one here changes what the models expect,
so it needs a new Alembic revision as well (see docs/service.md "Schema changes").
"""

from __future__ import annotations

AXES = ("x", "y", "z", "phi", "theta", "psi")  # the six PID loops, in gain-vector order
TERMS = ("kp", "ki", "kd")
N_GAINS = 18
GAIN_NAMES = tuple(f"{term}_{axis}" for axis in AXES for term in TERMS)  # kp_x, ki_x, kd_x, kp_y, ...

AXIS_NAMES = ("x", "y", "z")  # the position axes the step metrics are taken on
STEP_FIELDS = ("overshoot_pct", "settling_time_s", "settling_time_5pct_s", "rise_time_s", "steady_state_error")
METRIC_FIELDS = ("rmse", "mae", "iae", "itae", "control_effort") + tuple(
    f"{f}_{a}" for a in AXIS_NAMES for f in STEP_FIELDS
)
