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


def test_the_service_starts_without_scipy_stats():
    """``quadtune serve`` imports the app before it answers; scipy.stats alone is about a third of
    that import (~1 s), and only the comparison's rank-sum test needs it: it loads on first use."""
    code = ("import sys, quadtune.api.server, quadtune.api.app, quadtune.stats as st;"
            "assert 'scipy.stats' not in sys.modules, 'scipy.stats imported at start-up';"
            "st.ranksum_pvalue([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]); assert 'scipy.stats' in sys.modules")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


def test_the_service_starts_without_numba_or_viser():
    """``quadtune serve`` imports the app and builds it before it answers. numba (the kernel's JIT:
    ~1.5 s to import) runs in the worker processes only, and viser (~1 s) only once the viewer
    starts or an export is asked for: neither loads with the service's modules, an app built over
    a store, or the answers of /api/meta, /api/info and /api/jobs."""
    code = """
import sys, tempfile
import quadtune.api.server, quadtune.api.app, quadtune.cli
from quadtune.api import Settings, create_app
from fastapi.testclient import TestClient
app = create_app(Settings(data_dir=tempfile.mkdtemp(), viewer=False))
client = TestClient(app, base_url="http://127.0.0.1")  # no lifespan: the worker pool is not started
for path in ("/api/meta", "/api/info", "/api/jobs", "/api/viewer/info"):
    assert client.get(path).status_code == 200, path
loaded = [m for m in ("numba", "viser", "quadtune.jit", "quadtune.sim.core") if m in sys.modules]
assert not loaded, f"loaded at start-up: {loaded}"
import quadtune.viewer.export
assert "viser" in sys.modules  # the probe above can see viser load
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
