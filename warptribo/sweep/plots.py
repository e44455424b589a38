"""Plots of a finished sweep: ``DIR/plots/Y.png`` for each plotted summary value Y.

- 1-D sweep (one parameter, or every parameter zipped): Y over x, one line
  (``Y.png``); with zipped parameters x is the first of them.
- 2-D sweep (two factors): Y over x, one line per value of the series parameter
  (``Y.png``, e.g. friction mu over log speed, one line per temperature), and for a full
  product also a colour map of Y over the (x, series) grid (``Y_map.png``).
- more factors: no plots (the table has everything; plot slices of it yourself).

Which Y: ``[plots] y = [...]`` in the sweep file, else every numeric summary value that
varies over the points (bookkeeping such as ``wall_time_s`` left out), at most
:data:`MAX_DEFAULT_PLOTS`. Failed points leave gaps. ``x`` is drawn on a log axis when it
was given as a log range (or ``[plots] log_x``).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

MAX_DEFAULT_PLOTS = 8
_SKIP = {"point", "wall_time_s", "solve_time_s", "newton_iterations", "residual"}


def _numeric(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def default_y(rows: list[dict], columns: list[str], skip: set) -> list[str]:
    """Numeric summary columns whose value differs between ok points."""
    ok = [r for r in rows if r.get("status") == "ok"]
    out = []
    for c in columns:
        if c in skip or c in _SKIP or c.startswith("point") or c.endswith("wall_time_s"):
            continue
        vals = [r.get(c) for r in ok]
        nums = [v for v in vals if _numeric(v)]
        if len(nums) >= 2 and len(nums) == len([v for v in vals if v is not None]) and \
                max(nums) - min(nums) > 1e-12 * max(abs(max(nums)), abs(min(nums)), 1e-300):
            out.append(c)
        if len(out) >= MAX_DEFAULT_PLOTS:
            break
    return out


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def _factors(spec) -> list[list[str]]:
    """The sweep's factors in order: a zipped group or a single parameter each."""
    out, seen = [], set()
    for n in spec.parameter_names:
        if n in seen:
            continue
        g = next((list(g) for g in spec.zip_groups if n in g), [n])
        seen.update(g)
        out.append(g)
    if spec.mode == "zip":
        return [list(spec.parameter_names)]
    return out


def plot_sweep(spec, columns: list[str], rows: list[dict], out_dir) -> list[Path]:
    """Write the plots of a 1-D or 2-D sweep into ``out_dir/plots``; return their paths."""
    from ..plotting import figure

    factors = _factors(spec)
    if len(factors) > 2 or not rows:
        return []
    names = spec.parameter_names
    ps = spec.plots
    ys = list(ps.y) or default_y(rows, columns, set(names))
    if not ys:
        return []
    plot_dir = Path(out_dir) / "plots"
    plot_dir.mkdir(parents=True, exist_ok=True)
    if len(factors) == 1:
        x = ps.x if ps.x in factors[0] else factors[0][0]
        series = None
    else:
        x = ps.x or (factors[1][0] if ps.series in factors[0] else factors[0][0])
        other = next(f for f in factors if x not in f)
        series = ps.series if ps.series in other else other[0]
    log_x = ps.log_x if ps.log_x is not None else spec.axis(x).log
    log_x = log_x and all(_numeric(r.get(x)) and r.get(x) > 0 for r in rows)
    paths = []
    for y in ys:
        col = y if y in columns else (f"summary.{y}" if f"summary.{y}" in columns else None)
        if col is None:
            continue
        groups = {}
        for r in rows:
            key = r.get(series) if series else None
            groups.setdefault(key, []).append(r)
        path = plot_dir / f"{_safe(y)}.png"
        with figure(path) as (fig, ax):
            for key, rs in groups.items():
                xs = np.array([r.get(x) if _numeric(r.get(x)) else np.nan for r in rs], dtype=float)
                vs = np.array([r.get(col) if r.get("status") == "ok" and _numeric(r.get(col)) else np.nan
                               for r in rs], dtype=float)
                order = np.argsort(xs, kind="stable")
                label = None if series is None else f"{series} = {key:g}" if _numeric(key) else f"{series} = {key}"
                ax.plot(xs[order], vs[order], "o-", ms=4, label=label)
            if log_x:
                ax.set_xscale("log")
            if ps.log_y:
                ax.set_yscale("log")
            ax.set_xlabel(x)
            ax.set_ylabel(y)
            ax.set_title(f"{spec.name}: {spec.scene} ({spec.preset})", fontsize=9)
            if series is not None:
                ax.legend(fontsize=7)
            ax.grid(alpha=0.3)
        paths.append(path)
        if series is not None and ps.map and spec.mode == "product" and \
                not any(x in g and series in g for g in spec.zip_groups):
            mpath = _map_plot(spec, rows, x, series, col, y, log_x, plot_dir)
            if mpath:
                paths.append(mpath)
    return paths


def _map_plot(spec, rows, x, series, col, y, log_x, plot_dir) -> Path | None:
    from ..plotting import figure

    xv = sorted({r.get(x) for r in rows if _numeric(r.get(x))})
    sv = sorted({r.get(series) for r in rows if _numeric(r.get(series))})
    if len(xv) < 2 or len(sv) < 2:
        return None
    grid = np.full((len(sv), len(xv)), np.nan)
    for r in rows:
        if r.get("status") == "ok" and _numeric(r.get(col)) and r.get(x) in xv and r.get(series) in sv:
            grid[sv.index(r.get(series)), xv.index(r.get(x))] = r.get(col)
    if not np.isfinite(grid).any():
        return None
    path = plot_dir / f"{_safe(y)}_map.png"
    with figure(path) as (fig, ax):
        xs = np.log10(xv) if log_x else np.asarray(xv, dtype=float)
        mesh = ax.pcolormesh(xs, np.asarray(sv, dtype=float), np.ma.masked_invalid(grid), shading="nearest")
        fig.colorbar(mesh, ax=ax, label=y)
        ax.set_xlabel(f"log10 {x}" if log_x else x)
        ax.set_ylabel(series)
        ax.set_title(f"{spec.name}: {y}", fontsize=9)
    return path
