"""The product cites its own docs: no code, doc, report or page refers to the team's private notes."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ("backend", "docs", "frontend", "experiments", "README.md")
TEXT = {".py", ".md", ".js", ".html", ".css", ".json", ".txt", ".mako"}


def test_no_citation_of_the_team_notes():
    needle = "DESIGN" + ".md"  # split so this file does not match itself
    hits = []
    for top in SHIPPED:
        paths = [ROOT / top] if (ROOT / top).is_file() else (ROOT / top).rglob("*")
        for path in paths:
            if path.is_file() and path.suffix in TEXT and needle in path.read_text(errors="replace"):
                hits.append(str(path.relative_to(ROOT)))
    assert hits == [], f"cite docs/engine.md instead in: {hits}"
