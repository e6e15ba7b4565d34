"""The search language of ``?filter=`` (quadtune.store.filters) on a real SQLite store, and the SQL
it compiles to for PostgreSQL (no SQLite-only function such as json_extract or json_each)."""

from __future__ import annotations

import pytest
from sqlalchemy import update
from sqlalchemy.dialects import postgresql

from quadtune.jobs import normalize_config
from quadtune.store import open_store, sqlite_url
from quadtune.store import repository as repo
from quadtune.store.filters import FilterError, experiment_filter, job_filter
from quadtune.store.models import Job


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    engine, factory = open_store(sqlite_url(tmp_path_factory.mktemp("filters")))
    with factory.begin() as s:
        exp = repo.create_experiment(s, "windy pair", None, {})
        made = [("fpa", 0, 0.8, ["reviewed=yes", "keep"], {"gamma": 0.5}),
                ("fpa", 1, 2.5, ["reviewed=no"], {"gamma": 1.0}),
                ("pso", 0, 0.4, [], None),
                ("cmaes", 2, None, ["reviewed=yes"], None)]
        for alg, seed, cost, tags, hyper in made:
            cfg = normalize_config(alg, ["step"], 10, 4, seed, hyper=hyper)
            job = repo.create_job(s, cfg, code_version="t", experiment_id=exp.id if alg == "fpa" else None,
                                  label=f"{alg} seed {seed}")
            s.execute(update(Job).where(Job.id == job.id).values(best_cost=cost, tags=tags,
                                                                  status="succeeded" if cost else "failed"))
        repo.create_experiment(s, "calm", "paper", {})
    yield factory
    engine.dispose()


def ids(factory, text: str) -> list[int]:
    with factory() as s:
        jobs, total = repo.list_jobs(s, where=job_filter(text), newest_first=False)
        assert total == len(jobs)
        return [j.id for j in jobs]


@pytest.mark.parametrize(("text", "expected"), [
    ('algorithm = "fpa" and best_cost < 1.0 and tags.reviewed = "yes"', [1]),
    ('algorithm = "fpa"', [1, 2]),
    ("best_cost >= 0.5", [1, 2]),
    ('status = "failed" or best_cost < 0.5', [3, 4]),
    ('(algorithm = "fpa" or algorithm = "pso") and seed = 0', [1, 3]),
    ('tags.reviewed = "yes"', [1, 4]),
    ('tags.reviewed != "yes"', [2, 3]),
    ('tags = "keep"', [1]),
    ('tags.reviewed in ("yes", "no") and not_a_keyword_field_is_refused = 1', None),
    ("hyper.gamma < 0.8", [1]),
    ('label ilike "%SEED 0"', [1, 3]),
    ('label like "fpa%"', [1, 2]),
    ('label not like "fpa%"', [3, 4]),
    ("seed in (1, 2)", [2, 4]),
    ("experiment_id = 1", [1, 2]),
    ("ALGORITHM = 'pso' AND seed = 0", None),  # field names are lower case
    ("seed = 0 AND algorithm = 'pso'", [3]),  # keywords are not
])
def test_filters_select_the_jobs_they_say(store, text, expected):
    if expected is None:
        with pytest.raises(FilterError, match="unknown field"):
            ids(store, text)
    else:
        assert ids(store, text) == expected


@pytest.mark.parametrize(("text", "message"), [
    ('algorithm = "fpa" and', "unexpected the end of the filter at position 22: expected a field name"),
    ('algorithm == "fpa" best_cost < 1', "unexpected 'best_cost' at position 20: expected 'and', 'or'"),
    ('algorithm ~ "fpa"', "unexpected '~ \"fpa\"' at position 11"),
    ('algorthm = "fpa"', "unknown field 'algorthm' at position 1; known: id, experiment_id, status"),
    ('best_cost < "low"', 'best_cost takes a number, not "low" (position 13)'),
    ("algorithm = 3", "algorithm takes a quoted text, not 3 (position 13)"),
    ("seed like 3", "like compares text; seed holds numbers (position 6)"),
    ('best_cost like "1%"', "like compares text; best_cost holds numbers (position 11)"),
    ('tags.reviewed < "yes"', "tags take =, != or in, not < (position 15)"),
    ('algorithm = "fpa', "unexpected '\"fpa' at position 13"),
    ("seed in 1, 2", "unexpected '1' at position 9: expected '(' after 'in'"),
    ("(seed = 1", "unexpected the end of the filter at position 10: expected ')'"),
])
def test_a_filter_that_cannot_run_names_its_bad_token(text, message):
    with pytest.raises(FilterError) as err:
        job_filter(text)
    assert message in str(err.value)


def test_experiments_filter(store):
    with store() as s:
        assert [e.name for e in repo.list_experiments(s, experiment_filter('name ilike "%WINDY%"'))] == ["windy pair"]
        assert [e.name for e in repo.list_experiments(s, experiment_filter('preset = "paper"'))] == ["calm"]
    with pytest.raises(FilterError, match="unknown field 'algorithm'"):
        experiment_filter('algorithm = "fpa"')


def test_the_sql_is_portable_to_postgresql():
    """Compiled for PostgreSQL: JSON access is ->> and tags a text match, no SQLite function."""
    expr = job_filter('hyper.gamma < 0.8 and tags.reviewed = "yes" and label ilike "%x%" and seed in (1, 2)')
    sql = str(expr.compile(dialect=postgresql.dialect(), compile_kwargs={"literal_binds": True}))
    assert "->>" in sql and "lower(jobs.label) LIKE" in sql and "CAST(jobs.tags AS VARCHAR)" in sql, sql
    assert not any(f in sql.lower() for f in ("json_extract", "json_each", "instr(", "glob")), sql
