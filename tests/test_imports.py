"""Every module of the package imports on its own: an import cycle that an earlier import happens
to hide in the test session (``quadtune.viewer.routes`` ↔ ``quadtune.api`` once did) shows up here.

One fresh interpreter; before each module every ``quadtune`` module is dropped from
``sys.modules``, so each import starts from nothing of the package (third-party packages stay
loaded, which keeps this fast)."""

from __future__ import annotations

import pkgutil
import subprocess
import sys

import quadtune

CODE = """
import importlib, sys
failed = []
for name in sys.argv[1:]:
    for loaded in [m for m in sys.modules if m == "quadtune" or m.startswith("quadtune.")]:
        del sys.modules[loaded]
    try:
        importlib.import_module(name)
    except Exception as exc:
        failed.append(f"{name}: {type(exc).__name__}: {exc}")
print("\\n".join(failed))
sys.exit(1 if failed else 0)
"""


def test_every_module_imports_alone():
    names = [m.name for m in pkgutil.walk_packages(quadtune.__path__, "quadtune.")
             if ".alembic" not in m.name and not m.name.endswith("__main__")]
    assert "quadtune.viewer.routes" in names
    r = subprocess.run([sys.executable, "-c", CODE, *names], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
