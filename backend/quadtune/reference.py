"""The paper's reported numbers (Table 3 and Table 4), printed beside ours in every comparison."""

from __future__ import annotations

# Table 3: settling time (s) and overshoot (%) per axis of the step response.
PAPER_TABLE3: dict[str, dict[str, dict[str, float]]] = {
    "pso": {
        "x": {"settling_time_s": 2.2, "overshoot_pct": 43.0},
        "y": {"settling_time_s": 1.8, "overshoot_pct": 33.3},
        "z": {"settling_time_s": 3.6, "overshoot_pct": 28.6},
    },
    "fpa": {
        "x": {"settling_time_s": 1.1, "overshoot_pct": 2.3},
        "y": {"settling_time_s": 2.0, "overshoot_pct": 2.2},
        "z": {"settling_time_s": 1.0, "overshoot_pct": 0.0},
    },
}

# Table 4: tracking metrics of the 3-D Euclidean error, no wind.
PAPER_TABLE4: dict[str, dict[str, dict[str, float]]] = {
    "fpa": {
        "circle": {"rmse": 0.143865, "mae": 0.050983, "iae": 1.522934, "itae": 12.700344},
        "lemniscate": {"rmse": 0.137204, "mae": 0.032794, "iae": 0.977154, "itae": 5.363847},
    },
    "pso": {
        "circle": {"rmse": 0.149294, "mae": 0.058172, "iae": 1.738653, "itae": 12.937651},
        "lemniscate": {"rmse": 0.147136, "mae": 0.043116, "iae": 1.286909, "itae": 6.183683},
    },
}


def paper_values(algorithm: str, scenario: str) -> dict[str, float]:
    """The paper's numbers for one algorithm × scenario in our flat metric names (may be empty)."""
    if scenario == "step":
        rows = PAPER_TABLE3.get(algorithm, {})
        return {f"{k}_{axis}": v for axis, figs in rows.items() for k, v in figs.items()}
    return dict(PAPER_TABLE4.get(algorithm, {}).get(scenario, {}))
