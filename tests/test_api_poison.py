"""Poison against the real service (issue 21): text that is not printable Unicode, specs that mean
nothing, spreadsheet formulas in exports, tracebacks in public errors. Each is refused where it
enters (a 422 naming the field, nothing stored), and every later read keeps working."""

from __future__ import annotations

import csv
import io
import json

import httpx
import pytest

from quadtune.api.routers.export import csv_cell
from quadtune.errors import one_line, public_error
from quadtune.jobs.messages import Failed
from quadtune.jobs.runner import run_job
from quadtune.rules import text_errors
from tests.support.live_server import live_server

TINY = {"algorithm": "random", "scenario": "step", "population": 4, "iterations": 1, "seed": 0}
JSON = {"content-type": "application/json"}
# JSON escapes, written raw: json.dumps of a Python str holding a lone surrogate writes the same
SURROGATE = "\\ud800"
POISON = [SURROGATE, "\\udfff", "\\ufffe", "\\uffff", "\\ufdd0", "\\u0000", "\\u001b"]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with live_server(tmp_path_factory.mktemp("poison"), workers=1) as srv:
        yield srv


def _send(client, method: str, path: str, text: str) -> httpx.Response:
    return client.request(method, path, content=text.encode(), headers=JSON)


def _assert_422(r: httpx.Response, *field) -> None:
    assert r.status_code == 422, (r.status_code, r.text)
    detail = json.loads(r.content.decode("utf-8"))["detail"]  # strict UTF-8: the body always encodes
    assert any(list(field) == e["loc"][1:1 + len(field)] for e in detail), detail


def _reads_work(client) -> int:
    for path in ("/api/jobs", "/api/experiments", "/api/export/jobs.csv", "/api/export/jobs.json"):
        r = client.get(path)
        assert r.status_code == 200, (path, r.status_code, r.text)
    return client.get("/api/jobs").json()["total"]


@pytest.fixture(scope="module")
def job(client):
    r = client.post("/api/jobs", json=TINY)
    assert r.status_code == 201, r.text
    return r.json()["id"]


@pytest.fixture(scope="module")
def experiment(client):
    r = client.post("/api/experiments", json={"algorithms": ["random"], "population": 4, "iterations": 1})
    assert r.status_code == 201, r.text
    return r.json()["id"]


@pytest.mark.parametrize("bad", POISON)
def test_text_fields_refuse_what_is_not_printable_unicode(client, job, experiment, bad):
    """Each text field, each kind of bad character: a 422 that names the field (the handler echoes
    it without failing), and the job list, experiments and exports still answer 200."""
    before = _reads_work(client)
    text_of = ("label", "tags", "notes")
    was = {k: client.get(f"/api/jobs/{job}").json()[k] for k in text_of}
    body = json.dumps(TINY)[:-1]
    cases = [
        ("POST", "/api/jobs", body + f', "label": "a{bad}b"}}', ("label",)),
        ("POST", "/api/jobs", json.dumps({**TINY, "algorithm": "pso"})[:-1] + f', "hyper": {{"w{bad}": 0.5}}}}',
         ("hyper",)),
        ("POST", "/api/experiments", f'{{"algorithms": ["random"], "population": 4, "iterations": 1, '
                                     f'"name": "{bad}"}}', ("name",)),
        ("POST", "/api/experiments", f'{{"algorithms": ["pso"], "population": 4, "iterations": 1, '
                                     f'"hyper": {{"pso": {{"{bad}": 0.5}}}}}}', ("hyper", "pso")),
        ("PATCH", f"/api/jobs/{job}", f'{{"label": "{bad}"}}', ("label",)),
        ("PATCH", f"/api/jobs/{job}", f'{{"tags": ["ok", "x{bad}"]}}', ("tags", 1)),
        ("PATCH", f"/api/jobs/{job}", f'{{"notes": "line 1\\n{bad}"}}', ("notes",)),
        ("PATCH", f"/api/experiments/{experiment}", f'{{"name": "{bad}"}}', ("name",)),
        ("PATCH", f"/api/experiments/{experiment}", f'{{"notes": "{bad}"}}', ("notes",)),
    ]
    for method, path, text, field in cases:
        _assert_422(_send(client, method, path, text), *field)
    assert _reads_work(client) == before
    assert {k: client.get(f"/api/jobs/{job}").json()[k] for k in text_of} == was  # nothing half-stored
    assert "ok" not in was["tags"]


def test_errors_that_echo_poison_still_encode(client, job):
    """Messages and locations built from the input (an unknown scenario parameter, an unknown
    hyper-parameter, a spread key) carry it escaped: the 422 is valid UTF-8 JSON."""
    for path, text, field in [
        ("/api/jobs", '{"scenario": {"type": "circle", "\\ud800": 1}}', ("scenario",)),
        ("/api/jobs", '{"scenario": "\\ud800"}', ("scenario",)),
        ("/api/jobs", '{"algorithm": "\\ud800"}', ("algorithm",)),
        ("/api/jobs", '{"\\ud800": 1}', ()),
        (f"/api/jobs/{job}/robustness", '{"spread": {"\\ud800": 0.1}}', ("spread",)),
    ]:
        r = _send(client, "POST", path, text)
        _assert_422(r, *field)
    _reads_work(client)


def test_multiline_notes_and_any_script_are_fine(client, job):
    """The rule is about characters no text needs: accents, CJK, emoji and line breaks in notes pass."""
    r = client.patch(f"/api/jobs/{job}", json={"label": "Flügel 飞行 🚁", "tags": ["été"], "notes": "a\n\tb\r\nc"})
    assert r.status_code == 200, r.text
    assert r.json()["notes"] == "a\n\tb\r\nc"
    assert client.patch(f"/api/jobs/{job}", json={"label": "tiny", "tags": [], "notes": ""}).status_code == 200


def test_text_rule_itself():
    assert text_errors("plain ascii, é, 🚁", "label") == []
    assert "lone surrogate (U+D800) at position 2" in text_errors("ab\ud800", "label")[0]
    assert "non-character (U+10FFFF)" in text_errors("\U0010ffff", "label")[0]
    assert text_errors("a\nb", "label") and not text_errors("a\nb", "notes", multiline=True)
    assert text_errors("a\x00b", "notes", multiline=True)


FORMULAS = ["=cmd|' /C calc'!A0", "+1+1", "-2+3", "@SUM(A1)", "\tx", "\rx"]


def test_csv_export_neutralises_formulas_but_not_numbers(client):
    """OWASP's CSV-injection rule: a text cell starting with = + - @ tab or CR gets a leading ';
    numbers are left as numbers (a negative one too); JSON keeps the text as stored."""
    assert csv_cell(-1.5) == -1.5 and csv_cell("-1.5") == "'-1.5" and csv_cell(None) is None
    ids = []
    for i, label in enumerate(FORMULAS):
        notes = "=HYPERLINK(\"http://x\")" if i == 0 else "plain"
        r = client.post("/api/jobs", json={**TINY, "label": label.replace("\t", "t").replace("\r", "r"),
                                           "alpha": 0.5, "seed": i})
        assert r.status_code == 201, r.text
        ids.append(r.json()["id"])
        r = client.patch(f"/api/jobs/{ids[-1]}", json={"notes": label if "\t" in label or "\r" in label else notes,
                                                       "tags": ["-neg", "ok"]})
        assert r.status_code == 200, r.text
    query = {"jobs": ",".join(map(str, ids))}
    rows = list(csv.DictReader(io.StringIO(client.get("/api/export/jobs.csv", params=query).text)))
    assert len(rows) == len(FORMULAS)
    for row in rows:
        for column in ("label", "notes", "tags"):
            assert row[column][:1] not in ("=", "+", "-", "@", "\t", "\r"), (column, row[column])
        assert row["alpha"] == "0.5" and row["seed"].isdigit()  # numbers, untouched
    assert rows[0]["label"] == "'=cmd|' /C calc'!A0" and rows[0]["tags"] == "'-neg, ok"
    assert rows[4]["notes"] == "'\tx"
    raw = client.get("/api/export/jobs.json", params=query).json()
    assert raw[0]["label"] == "=cmd|' /C calc'!A0" and raw[0]["notes"].startswith("=HYPERLINK")


MEANINGLESS = [
    ({"scenario": {"type": "waypoints", "times": [-100, 0.001], "points": [[0, 0, 1], [1, 1, 1]]}}, "scenario"),
    ({"scenario": {"type": "waypoints", "times": [0, 0.2], "points": [[0, 0, 1], [1, 1, 1]]}}, "scenario"),
    ({"scenario": {"type": "waypoints", "times": [0, 5, 5], "points": [[0, 0, 1], [1, 1, 1], [0, 0, 1]]}},
     "scenario"),
    ({"scenario": {"type": "circle", "radius": 0}}, "scenario"),
    ({"scenario": {"type": "lemniscate", "radius": -1}}, "scenario"),
    ({"scenarios": ["step", {"type": "helix", "radius": 0}]}, "scenarios"),
    ({"algorithm": "pso", "hyper": {"vmax": 0}}, "hyper"),
    ({"algorithm": "de", "hyper": {"F": 0}}, "hyper"),
    ({"algorithm": "fpa", "hyper": {"gamma": 0}}, "hyper"),
]


@pytest.mark.parametrize("fields,field", MEANINGLESS, ids=[json.dumps(f)[:50] for f, _ in MEANINGLESS])
def test_meaningless_specs_are_refused_at_submission(client, fields, field):
    before = _reads_work(client)
    _assert_422(client.post("/api/jobs", json={**TINY, **fields}), field)
    assert _reads_work(client) == before


def test_public_error_is_one_line_and_the_traceback_is_logged(caplog):
    """A job that raises at run time: its public error is one line without the server's paths."""
    sent = []
    config = {"algorithm": "no-such-optimizer", "scenarios": ["step"]}
    run_job(1, config, None, sent.append, lambda: 0)
    failed = sent[-1]
    assert isinstance(failed, Failed) and "\n" not in failed.error and failed.error.startswith("KeyError")
    assert "Traceback" in failed.trace and ".py" in failed.trace and ".py" not in failed.error
    assert one_line("first\nsecond") == "first" and len(one_line("x" * 10_000)) == 500
    assert public_error(ValueError("bad\n  at /srv/x.py")) == "ValueError: bad"
