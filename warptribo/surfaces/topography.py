"""Height maps and profiles on regular grids: the :class:`Surface` container,
import from CSV/NPY files with spacing and units, and levelling (detrending).

Conventions (shared by the whole ``warptribo.surfaces`` package):

* Heights and spacings are in metres inside the library. File readers take a
  ``units`` argument and convert once, on import.
* A 2-D height map ``z`` has shape ``(ny, nx)``: rows are line scans along x
  (``z[j, i]`` is the height at ``x = i*dx``, ``y = j*dy``). A 1-D array is a
  single profile along x. ``M = nx`` points per line, ``N = ny`` lines, as in
  the thesis' Appendix B.
* Grids start at 0 (``x_i = i*dx``). Synthetic surfaces are periodic with
  period ``nx*dx`` (and ``ny*dy``); imported ones usually are not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError

#: metres per unit for the length units accepted at the edges
LENGTH_UNITS = {"m": 1.0, "mm": 1e-3, "um": 1e-6, "nm": 1e-9}


def unit_factor(units: str, field: str = "units") -> float:
    """Metres per ``units`` (one of ``m, mm, um, nm``); InputError otherwise."""
    try:
        return LENGTH_UNITS[units]
    except KeyError:
        raise InputError(f"{field}: {units!r} is not allowed; allowed: "
                         + ", ".join(LENGTH_UNITS)) from None


def check_spacing(value, field: str = "dx") -> float:
    """A grid spacing: finite and > 0, else InputError naming ``field``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{field}: expected a number > 0, got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise InputError(f"{field}: grid spacing must be finite and > 0, got {value!r}")
    return v


def check_heights(z, field: str = "heights", min_points: int = 4) -> np.ndarray:
    """Heights as a float array of 1 or 2 dimensions with only finite values and
    at least ``min_points`` points per axis; InputError naming ``field`` otherwise."""
    arr = np.asarray(z, dtype=float)
    if arr.ndim not in (1, 2):
        raise InputError(f"{field}: expected a 1-D profile or a 2-D height map, got an array of shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = np.argwhere(bad)[0]
        raise InputError(f"{field}: {int(bad.sum())} non-finite value(s) (NaN/inf), first at index "
                         f"{tuple(int(i) for i in idx)}; fill or crop missing data before analysis")
    if min(arr.shape) < min_points:
        raise InputError(f"{field}: needs at least {min_points} points along each axis, got shape {arr.shape}")
    return arr


@dataclass(frozen=True, eq=False)
class Surface:
    """Heights on a regular grid (SI: metres).

    ``heights``: 1-D profile (``nx``) or 2-D map (``ny, nx``); ``dx``/``dy``:
    spacing along x/y (``dy`` defaults to ``dx``; unused for profiles);
    ``periodic``: whether the grid is one period of a periodic surface (then
    spectra need no window). Instances are immutable; the array is made
    read-only.
    """

    heights: np.ndarray
    dx: float
    dy: float | None = None
    periodic: bool = False

    def __post_init__(self):
        z = check_heights(self.heights).copy()
        z.setflags(write=False)
        object.__setattr__(self, "heights", z)
        object.__setattr__(self, "dx", check_spacing(self.dx, "dx"))
        dy = self.dx if self.dy is None else check_spacing(self.dy, "dy")
        object.__setattr__(self, "dy", dy)

    # --- shape and coordinates ---
    @property
    def is_profile(self) -> bool:
        return self.heights.ndim == 1

    @property
    def nx(self) -> int:
        return self.heights.shape[-1]

    @property
    def ny(self) -> int:
        return 1 if self.is_profile else self.heights.shape[0]

    @property
    def size(self) -> tuple[float, ...]:
        """Physical extent ``(Lx,)`` or ``(Lx, Ly)`` = points x spacing."""
        return (self.nx * self.dx,) if self.is_profile else (self.nx * self.dx, self.ny * self.dy)

    @property
    def x(self) -> np.ndarray:
        return np.arange(self.nx) * self.dx

    @property
    def y(self) -> np.ndarray:
        return np.arange(self.ny) * self.dy

    # --- simple statistics (about the mean plane) ---
    def rms_height(self) -> float:
        """Root-mean-square height about the mean, sqrt(<(z - <z>)^2>)."""
        z = self.heights
        return float(np.sqrt(np.mean((z - z.mean()) ** 2)))

    def rms_slope(self) -> float:
        """RMS gradient magnitude sqrt(<|grad z|^2>) by finite differences
        (periodic wrap-around when ``periodic``, else one-sided interior differences)."""
        return float(np.sqrt(sum(np.mean(g * g) for g in _gradients(self))))

    def with_heights(self, z) -> "Surface":
        """Same grid, new heights."""
        return Surface(np.asarray(z, dtype=float), self.dx, self.dy, self.periodic)

    def detrended(self, mode: str = "plane") -> "Surface":
        """Levelled copy, see :func:`detrend`."""
        return self.with_heights(detrend(self.heights, mode))


def _gradients(s: Surface):
    z = s.heights
    axes = [(-1, s.dx)] if s.is_profile else [(1, s.dx), (0, s.dy)]
    out = []
    for ax, h in axes:
        if s.periodic:
            out.append((np.roll(z, -1, axis=ax) - z) / h)
        else:
            out.append(np.diff(z, axis=ax) / h)
    return out


DETREND_MODES = ("none", "mean", "plane", "quadratic")


def detrend(z, mode: str = "plane") -> np.ndarray:
    """Levelled heights: subtract the least-squares polynomial of the given order.

    ``mode``: ``"none"``; ``"mean"`` (order 0); ``"plane"`` (order 1: a tilt in x
    and y, or a line for a profile); ``"quadratic"`` (order 2: also removes a
    form curvature such as a cylinder or ball). The fit is over the whole grid
    with unit-free coordinates, so the result does not depend on the spacing.
    """
    if mode not in DETREND_MODES:
        raise InputError(f"detrend: {mode!r} is not allowed; allowed: {', '.join(DETREND_MODES)}")
    z = np.asarray(z, dtype=float)
    if mode == "none":
        return z.copy()
    if mode == "mean":
        return z - z.mean()
    order = 1 if mode == "plane" else 2
    if z.ndim == 1:
        t = np.linspace(-1.0, 1.0, z.size)
        cols = [t ** k for k in range(order + 1)]
    else:
        ny, nx = z.shape
        Y, X = np.meshgrid(np.linspace(-1, 1, ny), np.linspace(-1, 1, nx), indexing="ij")
        X, Y = X.ravel(), Y.ravel()
        cols = [np.ones_like(X), X, Y] + ([X * X, X * Y, Y * Y] if order == 2 else [])
    G = np.stack(cols, axis=1)
    coef, *_ = np.linalg.lstsq(G, z.ravel(), rcond=None)
    return z - (G @ coef).reshape(z.shape)


def load_topography(path, dx: float, dy: float | None = None, units: str = "um",
                    height_units: str | None = None, detrend_mode: str = "none",
                    periodic: bool = False, delimiter: str | None = None) -> Surface:
    """Read a height map or profile from ``.npy`` or text (``.csv``/``.txt``/``.dat``).

    Text files hold one line scan per row (comma, semicolon, tab or space
    separated; lines starting with ``#`` are comments); a single row or a single
    column is a profile. ``dx``/``dy`` are the spacings and ``units`` their unit
    (``m, mm, um, nm``); heights are in ``height_units`` (default: the same as
    ``units``). Everything is converted to metres. NaN/inf heights (missing data)
    are rejected with an :class:`InputError` that says where the first one is.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"file: {str(path)!r} does not exist or is not a file")
    f_len = unit_factor(units, "units")
    f_h = unit_factor(height_units or units, "height_units")
    dx_m = check_spacing(dx, "dx") * f_len
    dy_m = None if dy is None else check_spacing(dy, "dy") * f_len
    suffix = path.suffix.lower()
    try:
        if suffix == ".npy":
            z = np.load(path, allow_pickle=False)
        elif suffix in (".csv", ".txt", ".dat", ".asc"):
            text = path.read_text()
            if delimiter is None:
                delimiter = "," if "," in text else (";" if ";" in text else None)
            z = np.loadtxt(path, delimiter=delimiter, comments="#", ndmin=2)
        else:
            raise InputError(f"file: {path.name!r} has an unknown type; allowed: .npy, .csv, .txt, .dat, .asc")
    except (ValueError, OSError) as exc:
        raise InputError(f"file: {path.name!r} could not be read as numbers ({exc})") from exc
    z = np.asarray(z, dtype=float)
    if z.ndim == 2 and 1 in z.shape:
        z = z.ravel()
    z = check_heights(z, "heights") * f_h
    return Surface(detrend(z, detrend_mode), dx_m, dy_m, periodic)
