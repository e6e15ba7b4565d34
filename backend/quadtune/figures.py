"""Plotly figure builders for reports: trajectories, wind forces, convergence and spreads over seeds.

They take plain arrays or ``Trajectory``/``SimResult`` objects (anything with ``t``, ``position``,
``reference``, ``wind_force``) so that the paper report, notebooks and the service can share them.
Figures are written with ``write_figure``, which never points at a CDN: reports must open offline.
"""

from __future__ import annotations

import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import plotly
import plotly.graph_objects as go

from quadtune.defaults import algorithm_colour

AXIS_LABELS = ("x", "y", "z")
PLOTLY_JS = "plotly.min.js"
REFERENCE_STYLE = {"color": "black", "dash": "dash", "width": 2}


def colour(i: int, name: str = "") -> str:
    """The series' colour: its algorithm's (``quadtune.defaults.ALGORITHM_COLOURS``, the same in the
    viewer and the dashboard), else the shared palette's entry ``i``."""
    return algorithm_colour(name, i)


def _rgba(hex_colour: str, alpha: float) -> str:
    h = hex_colour.lstrip("#")
    r, g, b = (int(h[i:i + 2], 16) for i in (0, 2, 4))
    return f"rgba({r},{g},{b},{alpha})"


def trajectory_3d(flights: Mapping[str, Any], title: str) -> go.Figure:
    """3-D path of each flight with the (shared) reference dashed: Figures 3b, 4b, 5b, 7 and 9's (a)."""
    fig = go.Figure()
    ref_drawn = False
    for i, (name, fl) in enumerate(flights.items()):
        pos = np.asarray(fl.position)
        if not ref_drawn:
            ref = np.asarray(fl.reference)
            fig.add_trace(go.Scatter3d(x=ref[:, 0], y=ref[:, 1], z=ref[:, 2], mode="lines", name="reference",
                                       line=REFERENCE_STYLE))
            ref_drawn = True
        fig.add_trace(go.Scatter3d(x=pos[:, 0], y=pos[:, 1], z=pos[:, 2], mode="lines", name=name,
                                   line={"color": colour(i, name), "width": 4}))
    fig.update_layout(title=title, scene={"xaxis_title": "x [m]", "yaxis_title": "y [m]", "zaxis_title": "z [m]",
                                          "aspectmode": "data"}, margin={"l": 0, "r": 0, "t": 40, "b": 0})
    return fig


def positions_vs_time(flights: Mapping[str, Any], title: str) -> go.Figure:
    """x, y, z against time, one row per axis, reference dashed: Figures 3a, 4a, 5a, 7 and 9's (b)."""
    from plotly.subplots import make_subplots

    fig = make_subplots(rows=3, cols=1, shared_xaxes=True, subplot_titles=[f"{a} [m]" for a in AXIS_LABELS])
    for i, (name, fl) in enumerate(flights.items()):
        t, pos = np.asarray(fl.t), np.asarray(fl.position)
        for a in range(3):
            if i == 0:
                fig.add_trace(go.Scatter(x=t, y=np.asarray(fl.reference)[:, a], name="reference", line=REFERENCE_STYLE,
                                         legendgroup="reference", showlegend=a == 0), row=a + 1, col=1)
            fig.add_trace(go.Scatter(x=t, y=pos[:, a], name=name, line={"color": colour(i, name)}, legendgroup=name,
                                     showlegend=a == 0), row=a + 1, col=1)
    fig.update_xaxes(title_text="t [s]", row=3, col=1)
    fig.update_layout(title=title, height=700)
    return fig


def wind_forces(flight, title: str) -> go.Figure:
    """F_x, F_y, F_z of eq. 20 against time (held over each step): Figures 6 and 8."""
    force = np.asarray(flight.wind_force)
    t = np.asarray(flight.t)[: len(force)]
    fig = go.Figure()
    for a in range(3):
        fig.add_trace(go.Scatter(x=t, y=force[:, a], name=f"F_{AXIS_LABELS[a]}", line={"color": colour(a + 2)}))
    fig.update_layout(title=title, xaxis_title="t [s]", yaxis_title="force [N]")
    return fig


def convergence(curves: Mapping[str, Sequence[Sequence[float]]], title: str, log_y: bool = True) -> go.Figure:
    """Best cost per iteration: the median over seeds as a line, min–max over seeds as a band, and
    the mean dotted. ``curves`` maps a series name to its per-seed curves (seeds × iterations)."""
    fig = go.Figure()
    for i, (name, per_seed) in enumerate(curves.items()):
        c = np.asarray(per_seed, dtype=float)
        it = np.arange(1, c.shape[1] + 1)
        col = colour(i, name)
        fig.add_trace(go.Scatter(x=it, y=c.max(axis=0), line={"width": 0}, showlegend=False, hoverinfo="skip",
                                 legendgroup=name))
        fig.add_trace(go.Scatter(x=it, y=c.min(axis=0), fill="tonexty", fillcolor=_rgba(col, 0.2), line={"width": 0},
                                 name=f"{name} min–max", legendgroup=name))
        fig.add_trace(go.Scatter(x=it, y=np.median(c, axis=0), name=f"{name} median", line={"color": col},
                                 legendgroup=name))
        fig.add_trace(go.Scatter(x=it, y=c.mean(axis=0), name=f"{name} mean", line={"color": col, "dash": "dot"},
                                 legendgroup=name))
    fig.update_layout(title=title, xaxis_title="iteration", yaxis_title="best J (eq. 6)",
                      yaxis_type="log" if log_y else "linear")
    return fig


def box_over_seeds(values: Mapping[str, Sequence[float | None]], title: str, y_title: str) -> go.Figure:
    """One box per series of a metric's values over seeds, every seed drawn as a point."""
    fig = go.Figure()
    for i, (name, vals) in enumerate(values.items()):
        v = [x for x in vals if x is not None]
        fig.add_trace(go.Box(y=v, name=name, boxpoints="all", jitter=0.3, marker_color=colour(i, name)))
    fig.update_layout(title=title, yaxis_title=y_title, showlegend=False)
    return fig


def ecdf(curves: Mapping[str, tuple[Sequence[float], Sequence[float]]], title: str) -> go.Figure:
    """Fixed-target ECDFs: per series, the fraction of (run, target) pairs reached against the
    evaluations spent (a step function; ``quadtune.stats.fixed_target_ecdf``)."""
    fig = go.Figure()
    for i, (name, (x, y)) in enumerate(curves.items()):
        fig.add_trace(go.Scatter(x=list(x), y=list(y), name=name, line={"color": colour(i, name), "shape": "hv"}))
    fig.update_layout(title=title, xaxis_title="evaluations", xaxis_type="log",
                      yaxis_title="fraction of (run, target) pairs", yaxis_range=[0, 1.02])
    return fig


def cd_diagram(mean_ranks: Mapping[str, float], cd: float, cliques: Sequence[Sequence[str]], title: str) -> go.Figure:
    """A critical-difference diagram (Demšar 2006): the treatments at their mean ranks on one axis,
    a bar the length of the critical difference, and a thick bar under each group whose mean ranks
    differ by less than it (not told apart)."""
    fig = go.Figure()
    order = sorted(mean_ranks, key=lambda t: mean_ranks[t])
    for i, name in enumerate(order):
        fig.add_trace(go.Scatter(x=[mean_ranks[name]], y=[0], mode="markers+text", text=[name],
                                 textposition="top center" if i % 2 == 0 else "bottom center",
                                 marker={"size": 11, "color": colour(i, name)}, showlegend=False))
    for k, group in enumerate(cliques):
        xs = [mean_ranks[t] for t in group]
        fig.add_trace(go.Scatter(x=[min(xs), max(xs)], y=[-0.35 - 0.15 * k] * 2, mode="lines",
                                 line={"color": "black", "width": 5}, showlegend=False, hoverinfo="skip"))
    best = mean_ranks[order[0]] if order else 1.0
    fig.add_trace(go.Scatter(x=[best, best + cd], y=[0.6, 0.6], mode="lines+text", text=["", f"CD {cd:.3g}"],
                             textposition="top left", line={"color": "black", "width": 2}, showlegend=False))
    fig.update_layout(title=title, xaxis_title="mean rank (1 = best)", xaxis_range=[0.5, len(order) + 0.5],
                      xaxis_dtick=1, yaxis_visible=False, yaxis_range=[-0.45 - 0.15 * len(cliques), 0.9], height=320)
    return fig


def copy_plotly_js(folder: Path) -> Path:
    """Copy the plotly package's own bundled ``plotly.min.js`` next to the figures (no CDN)."""
    src = Path(plotly.__file__).parent / "package_data" / PLOTLY_JS
    dst = Path(folder) / PLOTLY_JS
    if not dst.exists():
        shutil.copyfile(src, dst)
    return dst


def write_figure(fig: go.Figure, path: Path) -> Path:
    """Write ``fig`` as a standalone HTML page that loads the local ``plotly.min.js`` beside it."""
    path = Path(path)
    copy_plotly_js(path.parent)
    fig.write_html(path, include_plotlyjs=PLOTLY_JS, full_html=True)
    return path
