"""Colour maps for the viewer and the recordings: values -> uint8 RGB, plus a colour-bar strip.

Continuous maps are 256-entry tables sampled once from matplotlib (a core dependency);
categorical colours (bands, ids) come from a fixed 10-colour palette.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

CONTINUOUS = ("viridis", "turbo", "plasma", "coolwarm")

# matplotlib's tab10, as uint8
PALETTE = np.array([[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189],
                    [140, 86, 75], [227, 119, 194], [127, 127, 127], [188, 189, 34], [23, 190, 207]],
                   dtype=np.uint8)


@lru_cache(maxsize=None)
def table(name: str = "viridis") -> np.ndarray:
    """(256, 3) uint8 lookup table of a matplotlib colour map."""
    import matplotlib

    cmap = matplotlib.colormaps[name]
    return (np.asarray(cmap(np.linspace(0.0, 1.0, 256)))[:, :3] * 255 + 0.5).astype(np.uint8)


def continuous(values, lo: float, hi: float, name: str = "viridis") -> np.ndarray:
    """Map values linearly from [lo, hi] onto the colour map; NaN -> grey. Returns (N, 3) uint8."""
    v = np.asarray(values, dtype=np.float64)
    span = hi - lo if hi > lo else 1.0
    u = np.clip((v - lo) / span, 0.0, 1.0)
    idx = np.nan_to_num(u * 255.0, nan=0.0).astype(np.int64)
    out = table(name)[idx]
    out[~np.isfinite(v)] = 128
    return out


def categorical(ids) -> np.ndarray:
    """Palette colour per integer id (cycled). Returns (N, 3) uint8."""
    ids = np.asarray(ids, dtype=np.int64)
    return PALETTE[np.mod(ids, len(PALETTE))]


def band_colors(bands) -> np.ndarray:
    """Initial-height bands in alternating dark/light grey with a tint, as in the flow-pattern plot."""
    bands = np.asarray(bands, dtype=np.int64)
    dark, light = np.array([48, 48, 56], np.uint8), np.array([215, 210, 195], np.uint8)
    return np.where((bands % 2 == 0)[:, None], dark, light)


def colorbar_html(name: str, lo: float, hi: float, label: str, ticks: int = 5) -> str:
    """HTML for a horizontal colour bar (CSS gradient) with tick labels, for viser's GUI panel."""
    t = table(name)
    stops = ", ".join(f"rgb({r},{g},{b}) {100 * k / 15:.1f}%" for k, (r, g, b) in enumerate(t[::17][:16]))
    vals = np.linspace(lo, hi, ticks)
    labels = "".join(f"<span>{v:.3g}</span>" for v in vals)
    return (f"<div style='font-size:0.8em;padding:0 0.5em'>"
            f"<div>{label}</div>"
            f"<div style='height:12px;border-radius:2px;background:linear-gradient(to right, {stops})'></div>"
            f"<div style='display:flex;justify-content:space-between'>{labels}</div></div>")


def legend_html(items: list[tuple[str, np.ndarray]], label: str) -> str:
    """HTML legend for categorical colours: [(text, rgb), ...]."""
    cells = "".join(f"<span style='display:inline-block;margin-right:0.6em'>"
                    f"<span style='display:inline-block;width:10px;height:10px;background:rgb({c[0]},{c[1]},{c[2]})'>"
                    f"</span> {text}</span>" for text, c in items)
    return f"<div style='font-size:0.8em;padding:0 0.5em'><div>{label}</div>{cells}</div>"
