"""``/docs`` (Swagger UI) and ``/redoc`` served from the service itself, never from a CDN; and the
OpenAPI document's one repair (``add_schema_fixes``: integer bounds written as integers).

FastAPI's built-in pages load Swagger UI's script, stylesheet and favicon from a CDN, so they are
blank offline. This is FastAPI's self-hosting recipe: the same pages, with the files the
``fastapi-offline`` package ships (Swagger UI 5, which renders OpenAPI 3.1; ReDoc) served under
``/vendor/docs/``.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path
from typing import Any

from fastapi import FastAPI, HTTPException
from fastapi.openapi.docs import get_redoc_html, get_swagger_ui_html, get_swagger_ui_oauth2_redirect_html
from fastapi.responses import FileResponse, HTMLResponse

from quadtune.api.guards import page_policy
from quadtune.store.models import ID_MAX

VENDOR = "/vendor/docs"


def _own_scripts(page: HTMLResponse) -> HTMLResponse:
    """The page's Content-Security-Policy allows its inline start-up script (by hash), no other."""
    page.headers["Content-Security-Policy"] = page_policy(bytes(page.body).decode())
    return page
FILES = {"swagger-ui-bundle.js": "application/javascript", "swagger-ui.css": "text/css",
         "redoc.standalone.js": "application/javascript", "favicon.png": "image/png"}


def docs_assets() -> Path | None:
    """The folder holding Swagger UI's and ReDoc's files (the ``fastapi-offline`` package's, a
    required dependency); None if a release of it moved them."""
    folder = Path(str(files("fastapi_offline") / "static"))
    return folder if all((folder / name).is_file() for name in FILES) else None


def add_docs(app: FastAPI) -> None:
    """Routes for the pages and their files; without the files, ``/docs`` says so (503)."""
    folder = docs_assets()
    title = f"{app.title} API"

    @app.get("/docs", include_in_schema=False)
    def swagger_ui() -> HTMLResponse:
        if folder is None:
            return HTMLResponse("<p>Swagger UI's files are missing from the fastapi-offline package; the schema is at "
                                "<a href='/openapi.json'>/openapi.json</a>.</p>", status_code=503)
        return _own_scripts(get_swagger_ui_html(openapi_url=app.openapi_url or "/openapi.json", title=title,
                                                swagger_js_url=f"{VENDOR}/swagger-ui-bundle.js",
                                                swagger_css_url=f"{VENDOR}/swagger-ui.css",
                                                swagger_favicon_url=f"{VENDOR}/favicon.png",
                                                oauth2_redirect_url="/docs/oauth2-redirect"))

    @app.get("/docs/oauth2-redirect", include_in_schema=False)
    def swagger_ui_redirect() -> HTMLResponse:
        return _own_scripts(get_swagger_ui_oauth2_redirect_html())

    @app.get("/redoc", include_in_schema=False)
    def redoc() -> HTMLResponse:
        if folder is None:
            return HTMLResponse("<p>ReDoc's files are missing from the fastapi-offline package.</p>", status_code=503)
        return _own_scripts(get_redoc_html(openapi_url=app.openapi_url or "/openapi.json", title=title,
                                           redoc_js_url=f"{VENDOR}/redoc.standalone.js",
                                           redoc_favicon_url=f"{VENDOR}/favicon.png", with_google_fonts=False))

    @app.get(VENDOR + "/{name}", include_in_schema=False)
    def docs_file(name: str) -> FileResponse:
        if folder is None or name not in FILES:
            raise HTTPException(404, f"no docs asset {name!r}")
        return FileResponse(folder / name, media_type=FILES[name],
                            headers={"Cache-Control": "public, max-age=86400"})


# -- the schema itself ------------------------------------------------------------------------
BOUNDS = ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum")


def _exact_int(value: float) -> int:
    """The integer bound a float stands for. FastAPI's OpenAPI models hold bounds as floats, which
    writes ``"minimum": 4.0`` on an integer and rounds ID_MAX (2^63 − 1) up to 2^63; every other
    bound quadtune sets is an integer below 2^53, exact as a float."""
    return ID_MAX if value == float(ID_MAX) else int(value)


def integer_bounds(node: Any) -> None:
    """Every bound of an ``integer`` schema in ``node`` (the OpenAPI document) as an integer, in place."""
    if isinstance(node, dict):
        if node.get("type") == "integer":
            for key in BOUNDS:
                if isinstance(node.get(key), float) and node[key].is_integer():
                    node[key] = _exact_int(node[key])
        for value in node.values():
            integer_bounds(value)
    elif isinstance(node, list):
        for value in node:
            integer_bounds(value)


def add_schema_fixes(app: FastAPI) -> None:
    """``app.openapi()`` as FastAPI builds it (once, cached), with integer bounds written as integers."""
    build = app.openapi

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            schema = build()
            integer_bounds(schema)
            app.openapi_schema = schema
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]  # FastAPI's documented way to customise it
