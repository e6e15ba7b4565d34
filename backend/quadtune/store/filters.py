"""A search language over jobs and experiments, MLflow-style, turned into SQLAlchemy expressions
(``GET /api/jobs?filter=…``, ``GET /api/experiments?filter=…``; docs/api.md "Search").

    algorithm = "fpa" and best_cost < 1.0 and tags.reviewed = "yes"
    (status = "failed" or status = "cancelled") and hyper.gamma >= 0.5
    label ilike "%windy%" and seed in (0, 1, 2)

A clause is ``key op value``; clauses join with ``and`` / ``or`` (``and`` binds tighter) and
parentheses. Keys are the fields of ``JOB_FIELDS`` / ``EXPERIMENT_FIELDS``, ``hyper.<name>`` (a
job's hyper-parameter, a number) and ``tags.<key>`` (a job has the tag ``<key>=<value>``; ``tags``
alone: it has that tag as written). Operators: ``= != < <= > >=`` on numbers and text, ``like`` /
``ilike`` (``%`` any run, ``_`` one character; ``ilike`` ignores case) on text, ``in (v, …)`` on
both. Values are numbers or quoted text (``"…"`` or ``'…'``, a backslash escapes the quote).
Keywords are case-insensitive.

Everything becomes portable SQLAlchemy (columns, ``JSON`` element access, ``lower()``, ``LIKE``):
nothing SQLite-only, so the same filter runs on PostgreSQL. A tag test matches the tag's JSON text
inside the stored list (``LIKE '%"key=value"%'``), which both stores keep verbatim for ASCII tags.
A filter that does not parse, names an unknown field or compares a field with the wrong kind of
value is a ``FilterError`` whose message names the offending token and its position (the API
answers 422 on ``filter``).
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from sqlalchemy import String, and_, cast, func, not_, or_
from sqlalchemy.sql.elements import ColumnElement

from quadtune.errors import ConfigError
from quadtune.store.models import Experiment, Job

FILTER_MAX_CHARS = 2000
IN_MAX = 500


class FilterError(ConfigError):
    """A filter that cannot be run; the message names the token and its position."""


@dataclass(frozen=True)
class Token:
    kind: str  # "name", "string", "number", "op", "lparen", "rparen", "comma", "end"
    text: str
    pos: int  # 1-based character position in the filter
    value: Any = None


_TOKEN = re.compile(r"""
    (?P<ws>\s+)
  | (?P<string>"(?:[^"\\]|\\.)*"|'(?:[^'\\]|\\.)*')
  | (?P<number>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)
  | (?P<op><=|>=|!=|<>|==|=|<|>)
  | (?P<lparen>\()
  | (?P<rparen>\))
  | (?P<comma>,)
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z0-9_-]+)*)
""", re.X)


def tokenize(text: str) -> list[Token]:
    out: list[Token] = []
    i = 0
    while i < len(text):
        m = _TOKEN.match(text, i)
        if m is None:
            raise FilterError(f"unexpected {text[i:i + 12]!r} at position {i + 1}")
        kind = m.lastgroup or ""
        raw = m.group()
        if kind == "string":
            out.append(Token(kind, raw, i + 1, re.sub(r"\\(.)", r"\1", raw[1:-1])))
        elif kind == "number":
            out.append(Token(kind, raw, i + 1, float(raw)))
        elif kind != "ws":
            out.append(Token(kind, raw, i + 1))
        i = m.end()
    out.append(Token("end", "the end", len(text) + 1))
    return out


# A field: the column (or expression) and whether it holds numbers or text.
@dataclass(frozen=True)
class Field:
    expr: Callable[[], Any]
    numeric: bool


JOB_FIELDS: dict[str, Field] = {
    "id": Field(lambda: Job.id, True),
    "experiment_id": Field(lambda: Job.experiment_id, True),
    "status": Field(lambda: Job.status, False),
    "algorithm": Field(lambda: Job.algorithm, False),
    "scenario": Field(lambda: Job.scenario, False),  # the first tuning scenario's name
    "label": Field(lambda: Job.label, False),
    "notes": Field(lambda: Job.notes, False),
    "seed": Field(lambda: Job.seed, True),
    "population": Field(lambda: Job.population, True),
    "iterations": Field(lambda: Job.iterations, True),
    "alpha": Field(lambda: Job.alpha, True),
    "duration": Field(lambda: Job.duration, True),
    "best_cost": Field(lambda: Job.best_cost, True),
    "evaluations": Field(lambda: Job.evaluations, True),
    "tuning_s": Field(lambda: Job.elapsed_s, True),
    "steps_simulated": Field(lambda: Job.steps_simulated, True),
    "attempts": Field(lambda: Job.attempts, True),
    "engine_version": Field(lambda: Job.engine_version, True),
    "code_version": Field(lambda: Job.code_version, False),
}
EXPERIMENT_FIELDS: dict[str, Field] = {
    "id": Field(lambda: Experiment.id, True),
    "name": Field(lambda: Experiment.name, False),
    "preset": Field(lambda: Experiment.preset, False),
    "notes": Field(lambda: Experiment.notes, False),
}
_KEYWORDS = {"and", "or", "in", "like", "ilike", "not"}
_OPS = {"=": "=", "==": "=", "!=": "!=", "<>": "!=", "<": "<", "<=": "<=", ">": ">", ">=": ">="}
_ORDERING = {"<", "<=", ">", ">="}


class _Parser:
    def __init__(self, text: str, fields: dict[str, Field], jobs: bool) -> None:
        self.tokens = tokenize(text)
        self.i = 0
        self.fields = fields
        self.jobs = jobs

    @property
    def tok(self) -> Token:
        return self.tokens[self.i]

    def _take(self) -> Token:
        t = self.tokens[self.i]
        self.i += 1
        return t

    def _word(self, t: Token) -> str | None:
        return t.text.lower() if t.kind == "name" and t.text.lower() in _KEYWORDS else None

    def _fail(self, t: Token, expected: str) -> FilterError:
        shown = "the end of the filter" if t.kind == "end" else repr(t.text)
        return FilterError(f"unexpected {shown} at position {t.pos}: expected {expected}")

    def parse(self) -> ColumnElement:
        expr = self._or()
        if self.tok.kind != "end":
            raise self._fail(self.tok, "'and', 'or' or the end of the filter")
        return expr

    def _or(self) -> ColumnElement:
        parts = [self._and()]
        while self._word(self.tok) == "or":
            self._take()
            parts.append(self._and())
        return parts[0] if len(parts) == 1 else or_(*parts)

    def _and(self) -> ColumnElement:
        parts = [self._factor()]
        while self._word(self.tok) == "and":
            self._take()
            parts.append(self._factor())
        return parts[0] if len(parts) == 1 else and_(*parts)

    def _factor(self) -> ColumnElement:
        if self.tok.kind == "lparen":
            self._take()
            inner = self._or()
            if self.tok.kind != "rparen":
                raise self._fail(self.tok, "')'")
            self._take()
            return inner
        return self._clause()

    def _clause(self) -> ColumnElement:
        key = self._take()
        if key.kind != "name" or self._word(key):
            raise self._fail(key, "a field name such as algorithm, best_cost, hyper.gamma or tags.reviewed")
        negate = False
        if self._word(self.tok) == "not":
            self._take()
            negate = True
            if self._word(self.tok) not in ("in", "like", "ilike"):
                raise self._fail(self.tok, "'in', 'like' or 'ilike' after 'not'")
        op_tok = self._take()
        word = self._word(op_tok)
        if op_tok.kind == "op":
            op = _OPS[op_tok.text]
        elif word in ("in", "like", "ilike"):
            op = word
        else:
            raise self._fail(op_tok, "an operator (=, !=, <, <=, >, >=, like, ilike, in)")
        values = self._values() if op == "in" else [self._value()]
        expr = self._compare(key, op, op_tok, values)
        return not_(expr) if negate else expr

    def _value(self) -> Token:
        t = self._take()
        if t.kind not in ("string", "number"):
            raise self._fail(t, "a number or a quoted text")
        return t

    def _values(self) -> list[Token]:
        if self._take().kind != "lparen":
            raise self._fail(self.tokens[self.i - 1], "'(' after 'in'")
        values = [self._value()]
        while self.tok.kind == "comma":
            self._take()
            values.append(self._value())
        if self.tok.kind != "rparen":
            raise self._fail(self.tok, "',' or ')'")
        self._take()
        if len(values) > IN_MAX:
            raise FilterError(f"'in' takes at most {IN_MAX} values")
        return values

    def _compare(self, key: Token, op: str, op_tok: Token, values: list[Token]) -> ColumnElement:
        name = key.text
        if self.jobs and name.startswith("tags.") or (self.jobs and name == "tags"):
            return self._tag(key, op, op_tok, values)
        if self.jobs and name.startswith("hyper.") and name.count(".") == 1:
            field = Field(lambda: Job.hyper[name.split(".", 1)[1]].as_float(), True)
        elif name in self.fields:
            field = self.fields[name]
        else:
            known = ", ".join(self.fields) + (", hyper.<name>, tags.<key>" if self.jobs else "")
            raise FilterError(f"unknown field {name!r} at position {key.pos}; known: {known}")
        if op in ("like", "ilike") and field.numeric:
            raise FilterError(f"{op} compares text; {name} holds numbers (position {op_tok.pos})")
        for v in values:
            if field.numeric != (v.kind == "number"):
                kind = "a number" if field.numeric else "a quoted text"
                raise FilterError(f"{name} takes {kind}, not {v.text} (position {v.pos})")
        col = field.expr()
        if op in ("like", "ilike"):
            pattern = str(values[0].value)
            return func.lower(col).like(pattern.lower()) if op == "ilike" else col.like(pattern)
        if op == "in":
            return col.in_([v.value for v in values])
        v = values[0].value
        return {"=": col == v, "!=": col != v, "<": col < v, "<=": col <= v, ">": col > v, ">=": col >= v}[op]

    def _tag(self, key: Token, op: str, op_tok: Token, values: list[Token]) -> ColumnElement:
        if op not in ("=", "!=", "in"):
            raise FilterError(f"tags take =, != or in, not {op_tok.text} (position {op_tok.pos})")
        prefix = key.text[len("tags."):] + "=" if key.text != "tags" else ""
        tests = []
        for v in values:
            if v.kind != "string":
                raise FilterError(f"{key.text} takes a quoted text, not {v.text} (position {v.pos})")
            tests.append(_has_tag(prefix + str(v.value)))
        expr = or_(*tests) if len(tests) > 1 else tests[0]
        return not_(expr) if op == "!=" else expr


def _like_escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_")


def _has_tag(tag: str) -> ColumnElement:
    """The job's tag list holds ``tag`` exactly: its JSON text inside the stored list's text."""
    needle = _like_escape(json.dumps(tag))
    return func.coalesce(cast(Job.tags, String), "").like(f"%{needle}%", escape="\\")


def _parse(text: str, fields: dict[str, Field], jobs: bool) -> ColumnElement:
    if len(text) > FILTER_MAX_CHARS:
        raise FilterError(f"a filter is at most {FILTER_MAX_CHARS} characters")
    return _Parser(text, fields, jobs).parse()


def job_filter(text: str) -> ColumnElement:
    """The WHERE clause of a jobs filter (``FilterError`` when it cannot be run)."""
    return _parse(text, JOB_FIELDS, jobs=True)


def experiment_filter(text: str) -> ColumnElement:
    """The WHERE clause of an experiments filter."""
    return _parse(text, EXPERIMENT_FIELDS, jobs=False)
