"""The command line: real subprocesses, exit codes and one-line messages."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "quadtune.cli", *args], capture_output=True, text=True, timeout=120, cwd=cwd
    )


def test_tune_then_evaluate(tmp_path):
    out = tmp_path / "gains.json"
    r = run("tune", "-a", "pso", "-n", "12", "-i", "3", "--seed", "4", "-q", "-o", str(out))
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert len(doc["gains"]) == 18 and doc["evaluations"] == 36 and doc["code_version"]
    full = tmp_path / "full.json"  # --no-prune flies everything: the same result, more RK4 steps
    r = run("tune", "-a", "pso", "-n", "12", "-i", "3", "--seed", "4", "-q", "--no-prune", "-o", str(full))
    assert r.returncode == 0, r.stderr
    flown = json.loads(full.read_text())
    assert flown["gains"] == doc["gains"] and flown["best_history"] == doc["best_history"]
    assert flown["steps_simulated"] >= doc["steps_simulated"] and flown["config"]["prune"] is False
    r = run("evaluate", str(out), "-s", "step", "-s", "circle", "--both")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].split() == ["scenario", "wind", "rmse", "mae", "iae", "itae"]
    assert sum(line.startswith("circle") for line in lines) == 2
    r = run("evaluate", str(out), "-s", "lemniscate", "--json")
    rows = json.loads(r.stdout)
    assert rows[0]["scenario"] == "lemniscate" and rows[0]["rmse"] > 0


@pytest.mark.parametrize(
    "args, needle",
    [
        (["tune", "-a", "ga"], "invalid choice"),
        (["tune", "-n", "0"], "at least 1"),
        (["tune", "-s", "square", "-n", "8", "-i", "1"], "unknown scenario"),
        (["tune", "--hyper", "gamma", "-n", "8", "-i", "1"], "NAME=VALUE"),
        (["tune", "-a", "pso", "--hyper", "gamma=1", "-n", "8", "-i", "1"], "no hyper-parameter"),
        (["tune", "--seed", "-1", "-n", "8", "-i", "1", "-q"], "seed must be an integer in [0, 4294967295], not -1"),
        (["tune", "--wind", "-3", "-n", "8", "-i", "1", "-q"], "wind seed must be an integer in [0, 4294967295]"),
        (["tune", "--alpha", "nan", "-n", "8", "-i", "1", "-q"], "alpha (eq. 6's overshoot weight) must be a finite"),
        (["tune", "--alpha=-inf", "-n", "8", "-i", "1", "-q"], "must be a finite number, not -inf"),
        (["tune", "--duration", "1e9", "-n", "8", "-i", "1", "-q"],
         "duration must be at most 1,000,000 steps of dt = 0.01 s (10000 s), not 1e+09 s"),
        (["tune", "--duration", "inf", "-n", "8", "-i", "1", "-q"], "duration must be at most"),
        (["tune", "--wind", "1", "--wind", "2", "--wind", "1", "-n", "8", "-i", "1", "-q"], "--wind lists 1 twice"),
        (["evaluate", "/no/such/file.json"], "cannot read gains file"),
        (["evaluate", "--wind", "strong", "x.json"], "wind is a seed"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(args, needle):
    r = run(*args)
    assert r.returncode == 2
    assert needle in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "Traceback" not in r.stderr


def test_bad_gains_file(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2, 3]")
    r = run("evaluate", str(bad))
    assert r.returncode == 2 and "expected 18 gains" in r.stderr
    bad.write_text('{"id": 7, "status": "queued", "gains": null}')  # GET /api/jobs/7 before it succeeded
    r = run("evaluate", str(bad))
    assert r.returncode == 2 and r.stderr == (
        f"quadtune: error: gains file {bad}: its gains are null: a job has gains only once it has succeeded\n")
    bad.write_text("{not json")
    r = run("evaluate", str(bad))
    assert r.returncode == 2 and "not JSON" in r.stderr


@pytest.mark.parametrize("args, needle", [
    (["evaluate", "GAINS", "--wind", "-1"], "wind seed must be an integer in [0, 4294967295], not -1"),
    (["evaluate", "GAINS", "--both", "--wind", "4294967296"], "wind seed must be an integer"),
    (["analyze", "GAINS", "--seed", "-1", "--samples", "2"], "seed must be an integer in [0, 4294967295], not -1"),
])
def test_negative_seeds_are_usage_errors(tmp_path, capsys, args, needle):
    """numpy refuses a negative seed with a ValueError of its own (a traceback naming no option);
    the seed rules (``quadtune.rules.seed_errors``) say which seed. In-process for speed."""
    from quadtune.cli import main

    gains = tmp_path / "gains.json"
    gains.write_text(json.dumps([1.0] * 18))
    code = main([str(gains) if a == "GAINS" else a for a in args])
    err = capsys.readouterr().err
    assert code == 2
    assert needle in err and len(err.strip().splitlines()) == 1, err


def test_an_unwritable_out_is_refused_before_the_run(tmp_path, capsys):
    """``tune -o`` and ``paper --out`` name the path they cannot write, with exit status 2, before
    any tuning: a path below a plain file (fails for root too) and an existing folder."""
    from quadtune.cli import main

    blocker = tmp_path / "plain-file"
    blocker.write_text("keep me")
    r = run("tune", "-n", "8", "-i", "1", "-q", "-o", str(blocker / "gains.json"))
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert r.stderr.strip() == (f"quadtune: error: the output file (--out) {blocker / 'gains.json'} "
                                "is not writable (Not a directory)")
    assert main(["tune", "-n", "8", "-i", "1", "-q", "-o", str(tmp_path)]) == 2
    assert "is not writable (Is a directory)" in capsys.readouterr().err
    assert main(["paper", "--quick", "--out", str(blocker / "report")]) == 2
    err = capsys.readouterr().err
    assert err == f"quadtune: error: the report folder (--out) {blocker / 'report'} is not writable (Not a directory)\n"
    assert blocker.read_text() == "keep me" and sorted(p.name for p in tmp_path.iterdir()) == ["plain-file"]


def test_help_names_the_defaults():
    """A newcomer reads ``--help`` before the README: the budget options say what they default to
    (the values of quadtune.defaults, Table 2)."""
    from quadtune import defaults

    r = run("tune", "--help")
    assert r.returncode == 0
    text = " ".join(r.stdout.split())  # argparse wraps the lines
    for needle in (f"(default {defaults.ALGORITHM})", f"(default {defaults.SCENARIO})",
                   f"(default {defaults.POPULATION}, Table 2)", f"(default {defaults.ITERATIONS}, Table 2)",
                   f"(default {defaults.SEED})", f"(default {defaults.ALPHA:g})"):
        assert needle in text, needle
    text = " ".join(run("paper", "--help").stdout.split())
    assert f"(default {defaults.PAPER_SEEDS})" in text and f"(default {defaults.POPULATION}, Table 2)" in text
