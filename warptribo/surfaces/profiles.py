"""Deterministic profiles and surfaces: sines, sums of sines, 2-D sine products,
cylinder and sphere (ball) caps.

Phase convention (the same as :mod:`warptribo.surfaces.harmonics`)::

    z(x) = A cos(2 pi x / lambda + phase)

so a component ``(A, lambda, phase)`` found by the harmonic decomposition can be
fed back here unchanged. Heights are in metres and grow towards the counter
body (a cylinder or ball cap has its apex, the highest point, at height 0).
All functions take coordinate arrays and are vectorised; ``*_surface`` helpers
build a :class:`~warptribo.surfaces.topography.Surface` on a regular grid.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

import numpy as np

from ..errors import InputError
from .topography import Surface, check_spacing


@dataclass(frozen=True)
class SineComponent:
    """One harmonic ``A cos(2 pi x / wavelength + phase)`` (SI: m, m, rad)."""

    amplitude: float
    wavelength: float
    phase: float = 0.0

    def __post_init__(self):
        if not np.isfinite(self.amplitude):
            raise InputError(f"amplitude: must be finite, got {self.amplitude!r}")
        if not (np.isfinite(self.wavelength) and self.wavelength > 0):
            raise InputError(f"wavelength: must be finite and > 0, got {self.wavelength!r}")
        if not np.isfinite(self.phase):
            raise InputError(f"phase: must be finite, got {self.phase!r}")


def _components(components) -> list[SineComponent]:
    out = []
    for c in components:
        out.append(c if isinstance(c, SineComponent) else SineComponent(*[float(v) for v in c]))
    if not out:
        raise InputError("components: needs at least one (amplitude, wavelength, phase) entry")
    return out


def sine(x, amplitude: float, wavelength: float, phase: float = 0.0):
    """``A cos(2 pi x / lambda + phase)``."""
    c = SineComponent(amplitude, wavelength, phase)
    return c.amplitude * np.cos(2 * np.pi * np.asarray(x, dtype=float) / c.wavelength + c.phase)


def sine_sum(x, components: Iterable) -> np.ndarray:
    """Sum of harmonics; ``components`` are :class:`SineComponent` or
    ``(amplitude, wavelength[, phase])`` tuples (e.g. the thesis' surface B =
    ``[(1e-6, 200e-6), (0.1e-6, 20e-6)]``)."""
    x = np.asarray(x, dtype=float)
    z = np.zeros_like(x)
    for c in _components(components):
        z = z + c.amplitude * np.cos(2 * np.pi * x / c.wavelength + c.phase)
    return z


def sine_product_2d(x, y, amplitude: float, wavelength_x: float, wavelength_y: float,
                    phase_x: float = 0.0, phase_y: float = 0.0):
    """Egg-box surface ``A cos(2 pi x/lx + phx) cos(2 pi y/ly + phy)``; ``x``/``y``
    broadcast (e.g. from ``np.meshgrid(x, y)``)."""
    cx = SineComponent(amplitude, wavelength_x, phase_x)
    cy = SineComponent(1.0, wavelength_y, phase_y)
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    return cx.amplitude * np.cos(2 * np.pi * x / cx.wavelength + cx.phase) * \
        np.cos(2 * np.pi * y / cy.wavelength + cy.phase)


def _check_radius(radius: float) -> float:
    if not (np.isfinite(radius) and radius > 0):
        raise InputError(f"radius: must be finite and > 0, got {radius!r}")
    return float(radius)


def cylinder(x, radius: float, center: float = 0.0, parabolic: bool = False):
    """Cylinder (axis along y) with its apex at ``x = center``, height 0:
    ``z = sqrt(R^2 - (x-c)^2) - R`` (or ``-(x-c)^2/(2R)`` when ``parabolic``).
    The exact shape needs ``|x - c| <= R`` everywhere."""
    R = _check_radius(radius)
    r2 = (np.asarray(x, dtype=float) - center) ** 2
    return _cap(r2, R, parabolic)


def sphere(x, y, radius: float, center=(0.0, 0.0), parabolic: bool = False):
    """Ball cap with its apex at ``center``, height 0: ``z = sqrt(R^2 - r^2) - R``
    (or ``-r^2/(2R)``); ``x``/``y`` broadcast."""
    R = _check_radius(radius)
    r2 = (np.asarray(x, dtype=float) - center[0]) ** 2 + (np.asarray(y, dtype=float) - center[1]) ** 2
    return _cap(r2, R, parabolic)


def _cap(r2, R, parabolic):
    if parabolic:
        return -r2 / (2 * R)
    if np.any(r2 > R * R):
        raise InputError(f"radius: the grid reaches {np.sqrt(r2.max()):.4g} m from the apex, beyond the radius "
                         f"{R:.4g} m; shrink the grid or use parabolic=True")
    return np.sqrt(R * R - r2) - R


# --- grid helpers returning Surface objects ---

def grid(n: int, dx: float) -> np.ndarray:
    """Coordinates ``0, dx, ..., (n-1) dx``."""
    if int(n) != n or n < 1:
        raise InputError(f"n: expected a positive integer, got {n!r}")
    return np.arange(int(n)) * check_spacing(dx, "dx")


def sine_sum_profile(n: int, dx: float, components: Iterable) -> Surface:
    """Profile of ``n`` points; periodic when every wavelength divides ``n*dx``."""
    comps = _components(components)
    x = grid(n, dx)
    L = n * dx
    periodic = all(abs(L / c.wavelength - round(L / c.wavelength)) < 1e-9 for c in comps)
    return Surface(sine_sum(x, comps), dx, periodic=periodic)


def sine_product_surface(nx: int, ny: int, dx: float, amplitude: float, wavelength_x: float,
                         wavelength_y: float, phase_x: float = 0.0, phase_y: float = 0.0,
                         dy: float | None = None) -> Surface:
    dy = dx if dy is None else dy
    X, Y = np.meshgrid(grid(nx, dx), grid(ny, dy))
    periodic = all(abs(L / lam - round(L / lam)) < 1e-9
                   for L, lam in ((nx * dx, wavelength_x), (ny * dy, wavelength_y)))
    return Surface(sine_product_2d(X, Y, amplitude, wavelength_x, wavelength_y, phase_x, phase_y),
                   dx, dy, periodic)
