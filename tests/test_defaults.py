"""One home per default: the signatures, the CLI, the API metadata, the viewer and the dashboard read
``quadtune.defaults``; none repeats the literal."""

from __future__ import annotations

import inspect
import json
import re
from pathlib import Path

from quadtune import defaults
from quadtune.cli import build_parser
from quadtune.defaults import algorithm_colour

ROOT = Path(__file__).resolve().parents[1]


def test_signatures_read_the_defaults():
    from quadtune.analysis.stability import stability
    from quadtune.evaluation import evaluate_gains
    from quadtune.optim import get_optimizer
    from quadtune.sim.core import prepare
    from quadtune.tuning import tune

    for fn in (stability, evaluate_gains, prepare, tune):
        assert inspect.signature(fn).parameters["dt"].default == defaults.DT, fn
    for fn in (get_optimizer, tune):
        params = inspect.signature(fn).parameters
        assert params["population"].default == defaults.POPULATION
        assert params["iterations"].default == defaults.ITERATIONS
    assert inspect.signature(tune).parameters["alpha"].default == defaults.ALPHA


def test_cli_defaults():
    args = build_parser().parse_args(["tune"])
    assert (args.population, args.iterations, args.seed, args.alpha, args.algorithm) == (
        defaults.POPULATION, defaults.ITERATIONS, defaults.SEED, defaults.ALPHA, defaults.ALGORITHM)


def test_one_palette_everywhere():
    from types import SimpleNamespace

    from quadtune.api.routers.info import meta
    from quadtune.api.settings import Settings
    from quadtune.viewer.scene import PALETTE as VIEWER

    m = meta(SimpleNamespace(app=SimpleNamespace(state=SimpleNamespace(settings=Settings()))))
    assert m["palette"] == list(defaults.PALETTE) and m["algorithm_colours"]["pso"] == defaults.PALETTE[1]
    assert m["defaults"]["population"] == defaults.POPULATION and m["dt"] == defaults.DT
    assert m["scenario_durations"]["step"] == 10.0
    assert VIEWER == tuple(defaults.rgb(c) for c in defaults.PALETTE)
    # The dashboard keeps no copy: plots.js's palette starts empty and is filled from /api/meta
    # (usePalette) before the router mounts a page; no JS file spells a palette colour.
    js = (ROOT / "frontend" / "js" / "plots.js").read_text()
    assert json.loads(re.search(r"export const COLORS = (\[.*?\]);", js).group(1)) == []
    for path in (ROOT / "frontend" / "js").rglob("*.js"):
        text = path.read_text().lower()
        assert not [c for c in defaults.PALETTE if c in text], path
    assert algorithm_colour("pso@circle") == algorithm_colour("pso") == defaults.ALGORITHM_COLOURS["pso"]
    assert algorithm_colour("manual", 9) == defaults.PALETTE[1]
