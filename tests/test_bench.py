"""The benchmark's plain-Python reference flies the same model as the kernel, so its speed ratio
compares like with like."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "experiments" / "bench.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("quadtune_bench", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("scenario, duration, wind", [("step", 3.0, None), ("circle", 3.0, 0), ("lemniscate", 2.0, 5)])
def test_plain_reference_agrees_with_simulate(bench, stable_gains, scenario, duration, wind):
    for gains in (stable_gains, bench.STABLE_GAINS):
        assert bench.max_deviation(gains, scenario, duration, wind) < 1e-9
    assert bench.max_deviation(stable_gains, scenario, duration, wind, numpy_state=True) < 1e-9


def test_the_comparison_can_fail(bench, stable_gains):
    """A 1 % change of the gains is far above the tolerance: agreement means the same model."""
    from quadtune import simulate

    ref = bench.plain_run(stable_gains, "step", 2.0)
    res = simulate(stable_gains * 1.01, "step", duration=2.0)
    assert abs(res.state - ref).max() > 1e-6
