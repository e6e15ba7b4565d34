"""``quadtune analyze``: margins and the Monte Carlo summary from a real subprocess."""

from __future__ import annotations

import json

import pytest

from quadtune.cli import main
from tests.test_cli import run
from tests.test_stability import FPA_STEP_ARBITRARY_YAW, PSO_STEP


def test_analyze_prints_margins_and_the_robustness_summary(tmp_path, capsys):
    gains = tmp_path / "gains.json"
    gains.write_text(json.dumps({"gains": PSO_STEP.tolist()}))
    r = run("analyze", str(gains), "--samples", "8", "--spread", "0.1", "--wind", "--scenario", "circle")
    assert r.returncode == 0, r.stderr
    out = r.stdout
    assert "STABLE" in out and "UNSTABLE" not in out
    rows = {line.split()[0]: line.split() for line in out.splitlines() if line.strip()}
    assert set(rows) >= {"x", "y", "z", "phi", "theta", "psi", "rmse", "itae"}
    assert float(rows["x"][1]) > 0 and float(rows["x"][5]) > 0  # gain margin dB, phase margin
    assert "8 vehicles ±10 %" in out and "wind (one seed each)" in out and "success 100.0 %" in out

    assert main(["analyze", str(gains), "--samples", "0", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["robustness"] is None and doc["stability"]["stable"] is True


def test_analyze_names_an_unstable_yaw(tmp_path, capsys):
    gains = tmp_path / "gains.json"
    gains.write_text(json.dumps(FPA_STEP_ARBITRARY_YAW.tolist()))
    assert main(["analyze", str(gains), "--samples", "0"]) == 0
    out = capsys.readouterr().out
    assert "UNSTABLE (psi)" in out
    assert out.splitlines()[-1].split()[0] == "psi"  # margins only: no robustness table


@pytest.mark.parametrize(
    "args, needle",
    [
        (["analyze", "/no/such/gains.json"], "cannot read gains file"),
        (["analyze", "GAINS", "--samples", "-1"], "at least 0"),
        (["analyze", "GAINS", "--spread", "big"], "spread is a number"),
        (["analyze", "GAINS", "--spread", "mass=0.1"], "unknown parameter"),
        (["analyze", "GAINS", "--spread", "1.5"], "must be in [0, 1)"),
        (["analyze", "GAINS", "--scenario", "square"], "unknown scenario"),
    ],
)
def test_analyze_bad_input_exits_2_with_one_line(tmp_path, capsys, args, needle):
    """In-process (``main``, the entry point's function) to keep it fast; the subprocess path is
    covered above and by tests/test_cli.py."""
    gains = tmp_path / "gains.json"
    gains.write_text(json.dumps(PSO_STEP.tolist()))
    try:
        code = main([str(gains) if a == "GAINS" else a for a in args])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2
    assert needle in err and len(err.strip().splitlines()) == 1, err
