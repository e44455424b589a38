"""Harmonic decomposition of a profile: its K strongest Fourier components.

The thesis (Ch. 4.3) replaces a measured micro-topography by a few harmonics
found with the DFT, so that the friction of each one can be estimated. With
``x_n = n dx`` and the DFT ``F_k = sum_n z_n exp(-2 pi i k n / M)``, a component
``A cos(2 pi x / lambda + phase)`` with ``lambda = M dx / k`` shows up as

    A = 2 |F_k| / M   (A = |F_k| / M at k = 0 or the Nyquist index),   phase = arg F_k

— the same phase convention as :mod:`warptribo.surfaces.profiles`, so
``sine_sum(x, strongest_harmonics(...))`` reproduces the profile from those
components. The recovery is exact for a wavelength that fits a whole number of
times into the scan; otherwise its power leaks into neighbouring bins (use
a longer scan, or treat the output as an approximation).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .profiles import SineComponent
from .topography import Surface, check_heights, check_spacing, detrend as _detrend


def strongest_harmonics(z, dx: float | None = None, k: int = 5, detrend: str = "mean") -> list[SineComponent]:
    """The ``k`` largest-amplitude components of a profile, largest first.

    ``z``: 1-D heights with spacing ``dx`` or a profile :class:`Surface`;
    ``detrend`` is applied first (``mean`` by default: the DC term is never
    returned). Returns :class:`SineComponent` (amplitude [m], wavelength [m],
    phase [rad]).
    """
    if isinstance(z, Surface):
        if not z.is_profile:
            raise InputError("heights: strongest_harmonics needs a profile (1-D); take a row of the map")
        arr, d = z.heights, z.dx
    else:
        if dx is None:
            raise InputError("dx: a grid spacing is required when heights are given as an array")
        arr, d = check_heights(z), check_spacing(dx, "dx")
        if arr.ndim != 1:
            raise InputError(f"heights: strongest_harmonics needs a profile (1-D), got shape {arr.shape}")
    M = arr.size
    if isinstance(k, bool) or int(k) != k or k < 1 or k > M // 2:
        raise InputError(f"k: expected an integer between 1 and {M // 2} (half the points), got {k!r}")
    F = np.fft.rfft(_detrend(arr, detrend))
    amp = 2.0 * np.abs(F) / M
    amp[0] = 0.0  # the mean is not a harmonic
    if M % 2 == 0:
        amp[-1] *= 0.5
    order = np.argsort(-amp[1:], kind="stable")[: int(k)] + 1
    return [SineComponent(float(amp[i]), float(M * d / i), float(np.angle(F[i]))) for i in order]


def scene_table(components, units: str = "um") -> dict:
    """Components as scene-ready lists: ``{"amplitude_<u>": [...],
    "wavelength_<u>": [...], "phase_rad": [...]}`` with lengths in ``units``."""
    from .topography import unit_factor

    f = unit_factor(units)
    comps = list(components)
    return {f"amplitude_{units}": [c.amplitude / f for c in comps],
            f"wavelength_{units}": [c.wavelength / f for c in comps],
            "phase_rad": [c.phase for c in comps]}
