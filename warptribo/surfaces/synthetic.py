"""Seeded, periodic, self-affine (fractal) rough profiles and surfaces.

The surface is built by Fourier filtering: a real white-noise field (seeded
``numpy.random.default_rng``) is transformed, multiplied by the square root of
the target PSD and transformed back, so the result is real and exactly periodic
over the grid. Target PSD in the thesis convention (spatial frequency f = |f|):

    A(f) = A0                         f_L <= f <  f_r      (roll-off plateau)
    A(f) = A0 (f / f_r)^(-2(1+H))     f_r <= f <= f_s      (self-affine range)
    A(f) = 0                          f < f_L, f > f_s, and at f = 0

for a surface; a profile uses the exponent ``-(1+2H)``. ``f_L`` (long-wavelength
cut-off), ``f_r`` (roll-off) and ``f_s`` (short-wavelength cut-off) are given as
wavelengths (``1/f``); the defaults are the system size (no plateau) and twice
the spacing (Nyquist). ``A0`` is then fixed by scaling the realised surface to
the requested rms height or rms slope *exactly* (the rms slope is the spectral
one, ``sqrt(sum (2 pi f)^2 A df)``, i.e. the exact gradient of the periodic
band-limited surface; finite differences give slightly less).

``random_amplitudes=True`` (default) gives a Gaussian random field (Rayleigh-
distributed Fourier amplitudes, the spectrum of one realisation scatters about
the target); ``False`` keeps the amplitudes at the target and randomises only
the phases (smoother spectra, heights still close to Gaussian).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..errors import InputError
from ..params import param, validate
from .topography import Surface, check_spacing


@dataclass(frozen=True)
class SelfAffineSpec:
    """What a synthetic self-affine surface looks like (SI units)."""

    hurst: float = param(0.8, lo=0.0, hi=1.0, lo_open=True, doc="Hurst exponent H (D_f = 3 - H for a surface)")
    rms_height: Optional[float] = param(None, lo=0.0, lo_open=True, units="m",
                                        doc="target rms height (give this or rms_slope)")
    rms_slope: Optional[float] = param(None, lo=0.0, lo_open=True, doc="target rms slope (give this or rms_height)")
    rolloff_wavelength: Optional[float] = param(None, lo=0.0, lo_open=True, units="m",
                                                doc="roll-off wavelength 1/f_r (default: long cut-off, no plateau)")
    long_cutoff_wavelength: Optional[float] = param(None, lo=0.0, lo_open=True, units="m",
                                                    doc="longest wavelength kept (default: system size)")
    short_cutoff_wavelength: Optional[float] = param(None, lo=0.0, lo_open=True, units="m",
                                                     doc="shortest wavelength kept (default: 2 x spacing)")

    def __post_init__(self):
        validate(self)
        if (self.rms_height is None) == (self.rms_slope is None):
            raise InputError("rms_height: give exactly one of rms_height and rms_slope")
        lc, ro, sc = self.long_cutoff_wavelength, self.rolloff_wavelength, self.short_cutoff_wavelength
        if lc is not None and ro is not None and ro > lc:
            raise InputError(f"rolloff_wavelength: {ro!r} m must be <= long_cutoff_wavelength {lc!r} m")
        if sc is not None and ro is not None and sc >= ro:
            raise InputError(f"short_cutoff_wavelength: {sc!r} m must be < rolloff_wavelength {ro!r} m")
        if sc is not None and lc is not None and sc >= lc:
            raise InputError(f"short_cutoff_wavelength: {sc!r} m must be < long_cutoff_wavelength {lc!r} m")

    def frequencies(self, size: float, dx: float) -> tuple[float, float, float]:
        """``(f_L, f_r, f_s)`` in 1/m for a grid of extent ``size`` and spacing ``dx``."""
        f_L = 1.0 / (self.long_cutoff_wavelength or size)
        f_r = 1.0 / self.rolloff_wavelength if self.rolloff_wavelength else f_L
        f_s = 1.0 / (self.short_cutoff_wavelength or 2.0 * dx)
        return f_L, max(f_r, f_L), f_s

    def shape(self, f, size: float, dx: float, dim: int = 2) -> np.ndarray:
        """Target PSD up to the constant ``A0`` (``A0 = 1``) at frequencies ``|f|``."""
        f = np.abs(np.asarray(f, dtype=float))
        f_L, f_r, f_s = self.frequencies(size, dx)
        expo = -2.0 * (1.0 + self.hurst) if dim == 2 else -(1.0 + 2.0 * self.hurst)
        tol = 1e-9
        a = np.where(f < f_r, 1.0, (np.where(f < f_r, f_r, f) / f_r) ** expo)
        keep = (f >= f_L * (1 - tol)) & (f <= f_s * (1 + tol)) & (f > 0)
        return np.where(keep, a, 0.0)


def _noise_phases(rng, shape):
    W = np.fft.fftn(rng.standard_normal(shape))
    mag = np.abs(W)
    return W, np.where(mag > 0, W / np.where(mag > 0, mag, 1.0), 0.0)


def _scale(z, k2_psd_sum, spec):
    """Scale ``z`` (mean zero) to the requested rms height or spectral rms slope."""
    if spec.rms_height is not None:
        rms = float(np.sqrt(np.mean(z * z)))
        if rms == 0:
            raise InputError("short_cutoff_wavelength: no Fourier mode lies inside the cut-offs; widen them")
        return z * (spec.rms_height / rms)
    slope = float(np.sqrt(k2_psd_sum))
    if slope == 0:
        raise InputError("short_cutoff_wavelength: no Fourier mode lies inside the cut-offs; widen them")
    return z * (spec.rms_slope / slope)


def self_affine_surface(nx: int, dx: float, spec: SelfAffineSpec, ny: int | None = None,
                        dy: float | None = None, seed: int = 0, random_amplitudes: bool = True) -> Surface:
    """Periodic self-affine height map of ``ny x nx`` points (``ny`` defaults to ``nx``).

    Isotropic in frequency space: the PSD depends on ``|f|`` only (with
    ``dx == dy``). Same ``seed`` and inputs give the same surface.
    """
    nx = _count(nx, "nx")
    ny = nx if ny is None else _count(ny, "ny")
    dx = check_spacing(dx, "dx")
    dy = dx if dy is None else check_spacing(dy, "dy")
    rng = np.random.default_rng(seed)
    W, phase = _noise_phases(rng, (ny, nx))
    fx, fy = np.fft.fftfreq(nx, dx), np.fft.fftfreq(ny, dy)
    FX, FY = np.meshgrid(fx, fy)
    target = spec.shape(np.hypot(FX, FY), min(nx * dx, ny * dy), max(dx, dy), dim=2)
    amp = (W / np.sqrt(nx * ny)) if random_amplitudes else phase
    Z = amp * np.sqrt(target)
    z = np.fft.ifftn(Z).real
    z -= z.mean()
    # spectral rms slope of z: sum (2 pi f)^2 A df df, A = dx dy |fft z|^2 / (M N)
    Fz = np.fft.fft2(z)
    k2 = (2 * np.pi) ** 2 * (FX ** 2 + FY ** 2)
    slope2 = float(np.sum(k2 * np.abs(Fz) ** 2)) / (nx * ny) ** 2
    return Surface(_scale(z, slope2, spec), dx, dy, periodic=True)


def self_affine_profile(n: int, dx: float, spec: SelfAffineSpec, seed: int = 0,
                        random_amplitudes: bool = True) -> Surface:
    """Periodic self-affine profile of ``n`` points with profile PSD
    ``~ f^(-(1+2H))`` inside the cut-offs (fractal dimension ``2 - H``)."""
    n = _count(n, "n")
    dx = check_spacing(dx, "dx")
    rng = np.random.default_rng(seed)
    W, phase = _noise_phases(rng, (n,))
    f = np.fft.fftfreq(n, dx)
    target = spec.shape(f, n * dx, dx, dim=1)
    amp = (W / np.sqrt(n)) if random_amplitudes else phase
    z = np.fft.ifft(amp * np.sqrt(target)).real
    z -= z.mean()
    Fz = np.fft.fft(z)
    slope2 = float(np.sum((2 * np.pi * f) ** 2 * np.abs(Fz) ** 2)) / n ** 2
    return Surface(_scale(z, slope2, spec), dx, periodic=True)


def _count(n, field):
    if isinstance(n, bool) or int(n) != n or n < 8:
        raise InputError(f"{field}: expected an integer >= 8, got {n!r}")
    return int(n)
