"""Benchmark: warptribo's PSD against SurfaceTopography's on the same surfaces.

    PYTHONPATH=. python bench/psd_vs_surfacetopography.py [--sizes 256 1024 2048] [--repeat 3]

Conventions. SurfaceTopography (Jacobs, Junge & Pastewka 2017) returns angular
wavevectors q = 2 pi f and C2D = |dx dy sum h e^{-i q.x}|^2 / (Lx Ly), i.e. the
thesis' A(p, q) numerically (Lx Ly = M N dx dy); its C1D = |dx sum h e^{-iqx}|^2 / L
is our two-sided profile PSD A1. So after f = q / (2 pi) the values should agree
to round-off; Persson's angular C is C2D / (2 pi)^2. SurfaceTopography stores maps as
heights[x, y]; ours are z[y, x], so the map is transposed on the way in.

Compared per size (periodic synthetic surfaces, H = 0.8, no window in 2-D because
SurfaceTopography's 2-D window is radial while ours is separable; Hann in 1-D,
where both use the periodic Hann window scaled to unit mean square):
  * the full 2-D PSD map, element by element (max relative difference);
  * the radial average with identical bin edges (max relative difference of the bin
    values; SurfaceTopography reports the arithmetic-mean |q| of a bin, we report the
    geometric mean, so the abscissae differ by design and are not compared);
  * H fitted by `fit_hurst` to each library's own default log-binned curve;
  * the line-scan PSD with a Hann window, element by element;
  * wall time (median of --repeat) of each library's call(s) for the radial PSD.
SurfaceTopography is optional: without it the benchmark says so and exits 0.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import numpy as np


def _cpu() -> str:
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                import os

                return f"{line.split(':', 1)[1].strip()} ({os.cpu_count()} cores)"
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def _timed(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 1024, 2048])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--bins", type=int, default=30)
    args = ap.parse_args(argv)

    try:
        import SurfaceTopography as ST
        from SurfaceTopography import Topography
    except ImportError as exc:
        print(f"SKIPPED: SurfaceTopography is not installed ({exc}); `pip install SurfaceTopography` to run this benchmark")
        return 0

    from warptribo.surfaces import SelfAffineSpec, fit_hurst, psd_1d, psd_2d, radial_average, self_affine_surface
    from warptribo.surfaces.spectra import log_bins

    print(f"device: {_cpu()}, numpy {np.__version__}, SurfaceTopography {ST.__version__}")
    hdr = ("n", "map max rel diff", "radial max rel diff", "H ours", "H ST", "1-D hann max rel diff",
           "ours [s]", "ST [s]", "ST/ours")
    rows = []
    t_start = time.perf_counter()
    for n in args.sizes:
        dx = 1e-6
        surf = self_affine_surface(n, dx, SelfAffineSpec(hurst=0.8, rms_height=1e-6), seed=n)
        z = surf.heights
        topo = Topography(z.T.copy(), (n * dx, n * dx), periodic=True)

        # 2-D map, element by element (both in fft2 layout; ST's is [x, y])
        ours = psd_2d(z, dx=dx, detrend="none")
        _, _, C_map = topo.power_spectrum_from_area(window=None, return_map=True)
        C_map = np.asarray(C_map).T
        big = ours.psd > 1e-30 * ours.psd.max()
        map_err = float(np.max(np.abs(C_map[big] / ours.psd[big] - 1)))

        # radial average with the same bin edges (in 1/m and in rad/m)
        centres = log_bins(1 / (n * dx), 1 / (2 * dx), args.bins)
        r = (centres[-1] / centres[0]) ** (1 / (args.bins - 1))
        edges_f = np.concatenate([centres / np.sqrt(r), [centres[-1]]])
        curve = radial_average(ours, n_bins=args.bins)
        q_st, C_st = topo.power_spectrum_from_area(window=None, collocation=2 * np.pi * edges_f,
                                                   reliable=False)
        C_st = np.ma.filled(np.ma.masked_invalid(np.ma.asarray(C_st, dtype=float)), np.nan)
        idx = np.searchsorted(centres, curve.centres * (1 - 1e-9))  # our non-empty bins
        theirs = C_st[idx]
        ok = np.isfinite(theirs)
        rel = np.abs(theirs[ok] / curve.psd[ok] - 1)
        rad_err, rad_inner = float(rel.max()), float(rel[:-1].max())
        n_cmp = int(ok.sum())

        # Hurst exponent from each library's default curve
        H_ours = curve.fit().hurst
        q_d, C_d = topo.power_spectrum_from_area(window=None)
        q_d, C_d = np.ma.filled(q_d, np.nan), np.ma.filled(C_d, np.nan)
        keep = np.isfinite(q_d) & np.isfinite(C_d) & (q_d > 0)
        H_st = fit_hurst(q_d[keep] / (2 * np.pi), C_d[keep]).hurst

        # line scans with a Hann window
        line = psd_1d(z, dx=dx, window="hann", detrend="none")
        q1, C1 = topo.power_spectrum_from_profile(window="hann", resampling_method=None, reliable=False)
        m = min(len(q1), len(line.f))
        sel = slice(1, m)
        np.testing.assert_allclose(q1[sel] / (2 * np.pi), line.f[sel], rtol=1e-12)
        line_err = float(np.max(np.abs(np.asarray(C1)[sel] / line.psd[sel] - 1)))

        # speed: the radial PSD as a user would call it
        t_ours, _ = _timed(lambda: radial_average(psd_2d(z, dx=dx, detrend="none"), n_bins=args.bins), args.repeat)
        t_st, _ = _timed(lambda: topo.power_spectrum_from_area(window=None, nb_points=args.bins), args.repeat)
        rows.append((n, map_err, f"{rad_err:.1e} (all {n_cmp} bins), {rad_inner:.0e} (without the last)", H_ours, H_st, line_err, t_ours, t_st, t_st / t_ours))

    print("| " + " | ".join(hdr) + " |")
    print("|" + "---|" * len(hdr))
    for n, me, re_, ho, hs, le, to, ts, ratio in rows:
        print(f"| {n}x{n} | {me:.1e} | {re_} | {ho:.4f} | {hs:.4f} | {le:.1e} | {to:.3f} | {ts:.3f} | {ratio:.2f} |")
    print("(radial: the last bin differs because we include the DFT points at exactly |f| = 1/(2 dx) and "
          "SurfaceTopography stops just below q = pi/dx)")
    print(f"(H: synthetic target 0.8; each library's own default binning, same unweighted fit. "
          f"total benchmark time {time.perf_counter() - t_start:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
