"""Power spectral densities (PSD) of rough surfaces and what is read off them.

Two conventions are used and converted explicitly (never mixed silently):

**Spatial-frequency PSD (the thesis, Appendix B).** For heights ``z[d, c]`` on an
``N x M`` grid (``M`` points per line along x with spacing dx, ``N`` lines with
spacing dy), the DFT is ``F(p_k, q_l) = dx dy sum_c sum_d z e^{-i 2 pi (x_c p_k + y_d q_l)}``
with spatial frequencies ``p_k = k/(M dx)``, ``q_l = l/(N dy)`` (unit 1/m), and

    A(p, q) = |F(p, q)|^2 / (M N dx dy)                                [m^4]

Parseval: ``sum_{k,l} A(p_k, q_l) dp dq = <z^2>`` with ``dp = 1/(M dx)``,
``dq = 1/(N dy)``, i.e. ``integral A d^2f = <z^2>``. For a profile (one line),
``A1(p) = |F(p)|^2 / (M dx)`` [m^3] with ``sum_k A1 dp = <z^2>``; it is two-sided
(defined for negative p as well, even in p), and we store its values for p >= 0.

**Angular-wavenumber PSD (contact theories: Persson, Yang & Persson).** Wave
vector ``q = 2 pi f`` (rad/m) and ``C`` normalised so that ``integral C d^2q = <z^2>``
(2-D) or ``integral_{-inf}^{inf} C1 dq = <z^2>`` (1-D). Since ``d^2q = (2 pi)^2 d^2f``:

    q = 2 pi f,     C2(q) = A(f) / (2 pi)^2,     C1(q) = A1(f) / (2 pi)

(:func:`spatial_to_angular`, :func:`angular_to_spatial`). In the angular
convention the rms slope is ``<|grad z|^2> = integral q^2 C d^2q = 2 pi integral q^3 C(q) dq``.

For an isotropic surface the profile PSD is the line integral of the areal one,
``A1(p) = integral A(p, q) dq`` (exact for the DFT of any grid: summing ``A`` over
the y-frequencies gives the line-averaged profile PSD), and a power law
``A ~ f^(-2(1+H))`` gives ``A1 ~ f^(-(1+2H))``.

The isotropic curve ``C(q)`` of the thesis is the average of ``A`` over rings
``|f| = sqrt(p^2 + q^2)`` with log-spaced centres from ``f_min = 1/(M dx)`` to
``f_max = 1/(2 dx)``, ratio ``(f_max/f_min)^(1/(n-1))`` (Appendix B, eqs. B.8-B.9).
A straight line fitted to ``log A`` vs ``log f`` has slope ``-2(H+1)`` for a
surface (``-(1+2H)`` for a profile); fractal dimension ``D_f = 3 - H`` for a
surface (``2 - H`` for a profile).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .topography import Surface, check_heights, check_spacing, detrend as _detrend

WINDOWS = ("none", "hann", "blackman")


# ---------------------------------------------------------------- conventions

def spatial_to_angular(f, psd, dim: int = 2):
    """``(f [1/m], A)`` in the thesis convention -> ``(q [rad/m], C)`` in the
    contact-theory convention: ``q = 2 pi f``, ``C = A / (2 pi)^dim``."""
    _check_dim(dim)
    return 2 * np.pi * np.asarray(f, dtype=float), np.asarray(psd, dtype=float) / (2 * np.pi) ** dim


def angular_to_spatial(q, C, dim: int = 2):
    """Inverse of :func:`spatial_to_angular`: ``f = q/(2 pi)``, ``A = (2 pi)^dim C``."""
    _check_dim(dim)
    return np.asarray(q, dtype=float) / (2 * np.pi), np.asarray(C, dtype=float) * (2 * np.pi) ** dim


def _check_dim(dim):
    if dim not in (1, 2):
        raise InputError(f"dim: must be 1 (profile) or 2 (surface), got {dim!r}")


# ---------------------------------------------------------------- windows

def window_1d(n: int, window: str) -> np.ndarray:
    """Taper of length ``n`` scaled to unit mean square (so power is preserved on
    average): ``"none"``, ``"hann"`` or ``"blackman"`` (periodic/DFT-even forms)."""
    if window not in WINDOWS:
        raise InputError(f"window: {window!r} is not allowed; allowed: {', '.join(WINDOWS)}")
    if window == "none":
        return np.ones(n)
    k = np.arange(n)
    if window == "hann":
        w = 0.5 - 0.5 * np.cos(2 * np.pi * k / n)
    else:
        w = 0.42 - 0.5 * np.cos(2 * np.pi * k / n) + 0.08 * np.cos(4 * np.pi * k / n)
    return w / np.sqrt(np.mean(w * w))


def _grid_input(z, dx, dy):
    """(heights, dx, dy, periodic) from a Surface or an array + spacing."""
    if isinstance(z, Surface):
        return z.heights, z.dx, z.dy, z.periodic
    if dx is None:
        raise InputError("dx: a grid spacing is required when heights are given as an array")
    dx = check_spacing(dx, "dx")
    dy = dx if dy is None else check_spacing(dy, "dy")
    return check_heights(z), dx, dy, False


# ---------------------------------------------------------------- 2-D PSD

@dataclass(frozen=True, eq=False)
class Spectrum2D:
    """Areal PSD ``A(p, q)`` on the DFT grid (thesis convention, m^4).

    ``fx`` (``M``) and ``fy`` (``N``) are the DFT frequencies in numpy's
    (unshifted) order, ``psd[l, k] = A(fx[k], fy[l])``; ``dx``/``dy``/``M``/``N``
    describe the grid it came from.
    """

    fx: np.ndarray
    fy: np.ndarray
    psd: np.ndarray
    dx: float
    dy: float

    @property
    def M(self) -> int:
        return self.fx.size

    @property
    def N(self) -> int:
        return self.fy.size

    @property
    def df(self) -> tuple[float, float]:
        """Frequency steps ``(1/(M dx), 1/(N dy))``."""
        return 1.0 / (self.M * self.dx), 1.0 / (self.N * self.dy)

    def mean_square(self) -> float:
        """``sum A dp dq`` = mean square height (Parseval)."""
        dp, dq = self.df
        return float(self.psd.sum() * dp * dq)

    def angular(self):
        """``(qx, qy, C)`` with ``q = 2 pi f`` and ``C = A/(2 pi)^2``."""
        return 2 * np.pi * self.fx, 2 * np.pi * self.fy, self.psd / (2 * np.pi) ** 2

    def shifted(self):
        """``(fx, fy, psd)`` with zero frequency in the centre (for images)."""
        return np.fft.fftshift(self.fx), np.fft.fftshift(self.fy), np.fft.fftshift(self.psd)

    def profile_psd(self, axis: str = "x"):
        """Line-averaged profile PSD along ``axis`` from the areal one,
        ``A1(p) = sum_l A(p, q_l) dq`` (exact DFT identity); returns ``(f >= 0, A1)``."""
        dp, dq = self.df
        if axis == "x":
            a1, f, n = self.psd.sum(axis=0) * dq, self.fx, self.M
        elif axis == "y":
            a1, f, n = self.psd.sum(axis=1) * dp, self.fy, self.N
        else:
            raise InputError(f"axis: {axis!r} is not allowed; allowed: 'x', 'y'")
        keep = np.arange(n // 2 + 1)
        return np.abs(f[keep]), a1[keep]


def psd_2d(z, dx: float | None = None, dy: float | None = None, window: str = "none",
           detrend: str = "mean") -> Spectrum2D:
    """Areal PSD of a height map in the thesis convention (see module docstring).

    ``z``: a 2-D :class:`Surface` or an ``(N, M)`` array with spacings ``dx``
    (along the rows, x) and ``dy``. ``detrend``: levelling applied first
    (``none, mean, plane, quadratic``). ``window``: separable taper against
    leakage for non-periodic data (``none, hann, blackman``), scaled to unit mean
    square so that the PSD of a stationary surface keeps its level.
    """
    z, dx, dy, _ = _grid_input(z, dx, dy)
    if z.ndim != 2:
        raise InputError(f"heights: psd_2d needs a 2-D height map, got shape {z.shape}; use psd_1d for a profile")
    N, M = z.shape
    z = _detrend(z, detrend)
    w = np.outer(window_1d(N, window), window_1d(M, window))
    F = np.fft.fft2(z * w) * dx * dy
    A = (F.real ** 2 + F.imag ** 2) / (M * N * dx * dy)
    return Spectrum2D(np.fft.fftfreq(M, dx), np.fft.fftfreq(N, dy), A, dx, dy)


# ---------------------------------------------------------------- 1-D PSD

@dataclass(frozen=True, eq=False)
class LineSpectrum:
    """Profile PSD ``A1(f)`` (thesis convention, two-sided density, m^3) at
    ``f = 0, 1/(M dx), ..., 1/(2 dx)``, averaged over ``n_lines`` line scans."""

    f: np.ndarray
    psd: np.ndarray
    dx: float
    n_points: int
    n_lines: int
    window: str

    def mean_square(self) -> float:
        """``sum over all DFT frequencies of A1 dp`` (= <z^2> without window)."""
        M, df = self.n_points, 1.0 / (self.n_points * self.dx)
        w = np.full(self.f.size, 2.0)
        w[0] = 1.0
        if M % 2 == 0:
            w[-1] = 1.0
        return float(np.sum(w * self.psd) * df)

    def angular(self):
        """``(q, C1)`` with ``q = 2 pi f`` and ``C1 = A1/(2 pi)``."""
        return spatial_to_angular(self.f, self.psd, 1)


def psd_1d(z, dx: float | None = None, window: str = "hann", detrend: str = "mean",
           axis: str = "x") -> LineSpectrum:
    """Profile PSD averaged over a series of finite line scans.

    ``z``: a 1-D profile, or a 2-D map whose rows (``axis="x"``) or columns
    (``axis="y"``) are the line scans, or a :class:`Surface`. Each line is
    levelled on its own (``detrend``: ``none, mean, plane`` = a straight line,
    ``quadratic``), tapered (``window``) and transformed; the two-sided densities
    ``|F|^2/(M dx)`` are averaged over the lines. With ``window="none"`` and
    ``detrend="none"`` the result sums exactly to the mean square height.
    """
    if isinstance(z, Surface):
        heights, dxx, dyy, _ = z.heights, z.dx, z.dy, z.periodic
        d = dxx if (heights.ndim == 1 or axis == "x") else dyy
        arr = heights
    else:
        if dx is None:
            raise InputError("dx: a grid spacing is required when heights are given as an array")
        d = check_spacing(dx, "dx")
        arr = check_heights(z)
    if axis not in ("x", "y"):
        raise InputError(f"axis: {axis!r} is not allowed; allowed: 'x', 'y'")
    lines = np.atleast_2d(arr)
    if arr.ndim == 2 and axis == "y":
        lines = lines.T
    n_lines, M = lines.shape
    if detrend != "none":
        lines = np.stack([_detrend(row, detrend) for row in lines])
    w = window_1d(M, window)
    F = np.fft.rfft(lines * w, axis=1) * d
    A1 = (F.real ** 2 + F.imag ** 2).mean(axis=0) / (M * d)
    return LineSpectrum(np.fft.rfftfreq(M, d), A1, d, M, n_lines, window)


# ---------------------------------------------------------------- radial average

@dataclass(frozen=True, eq=False)
class RadialSpectrum:
    """Binned PSD curve (thesis convention; m^4 for ``dim=2``, m^3 for ``dim=1``).

    ``psd``: mean of the DFT values whose ``|f|`` falls in each bin; ``f``: the
    geometric mean of those ``|f|`` (where the bin mean sits on a power law, to
    first order, for bins the discrete grid fills unevenly); ``centres``: the
    nominal log-spaced bin centres (thesis eq. B.8-B.9); ``counts``: DFT points
    per bin. Bins span a factor ``r`` around their centres, except the last,
    which stops at ``f_max``. Empty bins are dropped."""

    f: np.ndarray
    psd: np.ndarray
    counts: np.ndarray
    dim: int
    centres: np.ndarray | None = None

    def angular(self):
        """``(q, C)`` in the contact-theory convention."""
        return spatial_to_angular(self.f, self.psd, self.dim)

    def fit(self, f_range=None, weighted: bool = False) -> "HurstFit":
        """:func:`fit_hurst` of this curve; ``weighted`` weights bins by ``counts``."""
        return fit_hurst(self.f, self.psd, f_range=f_range, dim=self.dim,
                         weights=self.counts if weighted else None)


def log_bins(f_min: float, f_max: float, n_bins: int) -> np.ndarray:
    """Log-spaced centres ``f_i = f_min r^(i-1)``, ``r = (f_max/f_min)^(1/(n-1))``."""
    if int(n_bins) != n_bins or n_bins < 2:
        raise InputError(f"n_bins: needs an integer >= 2, got {n_bins!r}")
    if not (0 < f_min < f_max):
        raise InputError(f"f_range: needs 0 < f_min < f_max, got [{f_min!r}, {f_max!r}]")
    return f_min * (f_max / f_min) ** (np.arange(int(n_bins)) / (int(n_bins) - 1))


def _bin_average(fmag, values, centres):
    r = (centres[-1] / centres[0]) ** (1.0 / (centres.size - 1))
    edges = np.concatenate([centres / np.sqrt(r), [centres[-1]]])
    edges[-1] *= 1 + 1e-12  # the last bin ends at f_max (beyond it rings are incomplete)
    idx = np.searchsorted(edges, fmag, side="right") - 1
    ok = (idx >= 0) & (idx < centres.size) & (fmag > 0)
    counts = np.bincount(idx[ok], minlength=centres.size)
    sums = np.bincount(idx[ok], weights=values[ok], minlength=centres.size)
    logf = np.bincount(idx[ok], weights=np.log(fmag[ok]), minlength=centres.size)
    keep = counts > 0
    return RadialSpectrum(np.exp(logf[keep] / counts[keep]), sums[keep] / counts[keep], counts[keep], 0,
                          centres[keep])


def radial_average(spec, n_bins: int = 30, f_min: float | None = None, f_max: float | None = None) -> RadialSpectrum:
    """Isotropic PSD curve from a :class:`Spectrum2D` (ring averages of ``A`` at
    ``|f|``) or log re-binning of a :class:`LineSpectrum`.

    Defaults follow the thesis: ``f_min = 1/(M dx)``, ``f_max = 1/(2 dx)`` (for
    ``dy > dx`` the smaller Nyquist frequency ``1/(2 dy)``, so every ring is complete),
    ``n_bins`` log-spaced centres; each bin spans a factor ``r`` centred
    (geometrically) on its centre, the last one stops at ``f_max``. DC is never
    included.
    """
    if isinstance(spec, Spectrum2D):
        f_lo = 1.0 / (spec.M * spec.dx) if f_min is None else f_min
        f_hi = 1.0 / (2.0 * max(spec.dx, spec.dy)) if f_max is None else f_max
        FX, FY = np.meshgrid(spec.fx, spec.fy)
        fmag, values, dim = np.hypot(FX, FY).ravel(), spec.psd.ravel(), 2
    elif isinstance(spec, LineSpectrum):
        f_lo = 1.0 / (spec.n_points * spec.dx) if f_min is None else f_min
        f_hi = 1.0 / (2.0 * spec.dx) if f_max is None else f_max
        fmag, values, dim = spec.f, spec.psd, 1
    else:
        raise InputError(f"spec: expected a Spectrum2D or LineSpectrum, got {type(spec).__name__}")
    out = _bin_average(fmag, values, log_bins(f_lo, f_hi, n_bins))
    return RadialSpectrum(out.f, out.psd, out.counts, dim, out.centres)


# ---------------------------------------------------------------- Hurst exponent

@dataclass(frozen=True)
class HurstFit:
    """Least-squares line through ``log10 psd`` vs ``log10 f`` on ``[f_lo, f_hi]``.

    ``slope = -2(1+H)`` (surface, ``dim=2``) or ``-(1+2H)`` (profile, ``dim=1``);
    ``hurst_err``/``slope_err`` are 1-sigma standard errors from the residual
    scatter (ordinary least squares; they assume independent scatter and do not
    contain the bias from a spectrum that is not a power law).
    ``fractal_dimension = 3 - H`` (surface) or ``2 - H`` (profile).
    """

    hurst: float
    hurst_err: float
    slope: float
    slope_err: float
    intercept: float
    fractal_dimension: float
    n_points: int
    f_lo: float
    f_hi: float
    dim: int

    def psd_line(self, f):
        """The fitted power law ``10^intercept f^slope``."""
        return 10.0 ** self.intercept * np.asarray(f, dtype=float) ** self.slope


def fit_hurst(f, psd, f_range=None, dim: int = 2, min_points: int = 3, weights=None) -> HurstFit:
    """Hurst exponent and fractal dimension from a power-law fit of a PSD curve.

    ``f_range = (f_lo, f_hi)`` in 1/m selects the points (default: all).
    ``weights`` (optional, one per point): weighted least squares in log space;
    pass the bin ``counts`` of a :class:`RadialSpectrum` to weight each bin by the
    number of DFT points it averages (the variance of the log of a mean of ``n``
    exponentially distributed periodogram values falls like ``1/n``). The thesis
    fits unweighted (the default).
    Needs at least ``min_points`` positive points in the range (InputError
    naming ``f_range`` otherwise).
    """
    _check_dim(dim)
    f = np.asarray(f, dtype=float)
    psd = np.asarray(psd, dtype=float)
    if f.shape != psd.shape or f.ndim != 1:
        raise InputError(f"psd: expected 1-D arrays of equal length, got {f.shape} and {psd.shape}")
    if f_range is None:
        f_lo, f_hi = float(np.min(f[f > 0])) if np.any(f > 0) else 0.0, float(np.max(f))
    else:
        f_lo, f_hi = (float(v) for v in f_range)
        if not (math.isfinite(f_lo) and math.isfinite(f_hi) and 0 < f_lo < f_hi):
            raise InputError(f"f_range: needs 0 < f_lo < f_hi, got [{f_lo!r}, {f_hi!r}]")
    sel = (f >= f_lo * (1 - 1e-12)) & (f <= f_hi * (1 + 1e-12)) & (f > 0) & (psd > 0) & np.isfinite(psd)
    n = int(sel.sum())
    if n < min_points:
        raise InputError(f"f_range: only {n} spectrum point(s) between {f_lo:.4g} and {f_hi:.4g} 1/m "
                         f"(data span {np.min(f[f > 0]) if np.any(f > 0) else 0:.4g} to {np.max(f):.4g} 1/m); "
                         f"need at least {min_points}: widen the range, use more bins or a larger scan")
    X, Y = np.log10(f[sel]), np.log10(psd[sel])
    if weights is None:
        wts = np.ones(n)
    else:
        wts = np.asarray(weights, dtype=float)
        if wts.shape != f.shape or np.any(~np.isfinite(wts)) or np.any(wts < 0):
            raise InputError("weights: expected one finite weight >= 0 per spectrum point")
        wts = wts[sel] / wts[sel].mean()
    (slope, intercept), cov = np.polyfit(X, Y, 1, w=np.sqrt(wts), cov="unscaled")
    resid = Y - (slope * X + intercept)
    dof = n - 2
    s2 = float(wts @ (resid * resid)) / dof if dof > 0 else float("nan")
    slope_err = math.sqrt(cov[0, 0] * s2) if dof > 0 else float("nan")
    if dim == 2:
        H, H_err, D = -slope / 2.0 - 1.0, slope_err / 2.0, 3.0
    else:
        H, H_err, D = (-slope - 1.0) / 2.0, slope_err / 2.0, 2.0
    return HurstFit(float(H), float(H_err), float(slope), float(slope_err), float(intercept),
                    float(D - H), n, float(f[sel].min()), float(f[sel].max()), dim)


# ---------------------------------------------------------------- anisotropy

@dataclass(frozen=True)
class Anisotropy:
    """Second spectral moments of a surface and what they say about its lay.

    ``rms_slope_x``/``rms_slope_y``: sqrt(<(dz/dx)^2>), sqrt(<(dz/dy)^2>) from the
    spectrum (exact derivatives of the periodic interpolant); ``ratio_xy`` =
    ``rms_slope_x / rms_slope_y`` (1 for isotropy; > 1: rougher across x, i.e.
    grooves run along y); ``eigen_ratio`` = sqrt(lambda_min/lambda_max) of the
    slope tensor ``<grad z grad z^T>`` (1: isotropic, 0: perfectly one-directional),
    independent of how the grid is rotated; ``angle_deg``: direction of the
    steepest mean slope (the eigenvector of lambda_max) from the x axis, in [0, 180).
    """

    rms_slope_x: float
    rms_slope_y: float
    ratio_xy: float
    eigen_ratio: float
    angle_deg: float


def anisotropy(spec) -> Anisotropy:
    """Anisotropy measure of a :class:`Spectrum2D` (or a 2-D Surface/array is not
    accepted here: call :func:`psd_2d` first, choosing window and levelling)."""
    if not isinstance(spec, Spectrum2D):
        raise InputError(f"spec: expected a Spectrum2D (from psd_2d), got {type(spec).__name__}")
    dp, dq = spec.df
    FX, FY = np.meshgrid(spec.fx, spec.fy)
    w = spec.psd * dp * dq * (2 * np.pi) ** 2
    mxx, myy, mxy = float((FX * FX * w).sum()), float((FY * FY * w).sum()), float((FX * FY * w).sum())
    lam, vec = np.linalg.eigh(np.array([[mxx, mxy], [mxy, myy]]))
    ratio_xy = math.sqrt(mxx / myy) if myy > 0 else math.inf
    eig = math.sqrt(max(lam[0], 0.0) / lam[1]) if lam[1] > 0 else float("nan")
    v = vec[:, 1]
    angle = math.degrees(math.atan2(v[1], v[0])) % 180.0
    return Anisotropy(math.sqrt(mxx), math.sqrt(myy), ratio_xy, eig, angle)


# ---------------------------------------------------------------- one call for files / CLI

def analyse(surface: Surface, n_bins: int = 30, f_range=None, window: str | None = None,
            detrend: str | None = None, weighted: bool = False):
    """PSD curve and Hurst fit of a profile or height map, the way ``warptribo psd``
    does it: 2-D maps get the areal PSD and its ring average; profiles the
    line-scan PSD. ``window``/``detrend`` default to ``"none"``/``"mean"`` for
    periodic surfaces (a tilt removal would break the periodicity) and to
    ``"hann"``/``"plane"`` otherwise. Returns ``(RadialSpectrum, HurstFit)``."""
    if window is None:
        window = "none" if surface.periodic else "hann"
    if detrend is None:
        detrend = "mean" if surface.periodic else "plane"
    if surface.is_profile:
        spec = psd_1d(surface, window=window, detrend=detrend)
    else:
        spec = psd_2d(surface, window=window, detrend=detrend)
    curve = radial_average(spec, n_bins=n_bins)
    return curve, curve.fit(f_range, weighted=weighted)
