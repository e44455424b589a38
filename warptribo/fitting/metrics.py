"""Fit-quality measures for a Prony model against E', E'' data.

For the data points (frequency f_k, E'_k, E''_k) and model values:

* ``storage_max_rel_err`` / ``storage_rms_rel_err``: max and rms of |E'_model/E'_data - 1|;
  likewise ``loss_*`` and ``tandelta_*`` (tan d = E''/E');
* ``tandelta_bias``: mean of tan d_model/tan d_data - 1 (negative: underestimated);
* ``tandelta_under10_fraction``: share of points where the model's tan d is more than
  10 % below the data;
* ``tandelta_oscillation``: the wiggle of the model's tan d between relaxation times,
  independent of the data: log tan d_model on a fine grid (50 points per decade over the
  data's frequency range) minus a local cubic fit to it (Savitzky-Golay) over a window of
  two relaxation-time spacings (twice the median spacing of log10 tau, at least 0.5
  decades), which follows the smooth trend but not the wiggle of period one spacing; the
  largest absolute deviation, away from the ends, as a relative amplitude (exp(.) - 1).
"""

from __future__ import annotations

import numpy as np
from scipy.signal import savgol_filter


def tandelta_oscillation(model, f_min_Hz: float, f_max_Hz: float, per_decade: int = 50) -> float:
    dec = np.log10(f_max_Hz / f_min_Hz)
    if model.n_terms < 2 or dec <= 0:
        return 0.0
    lt = np.sort(np.log10(model.tau))
    spacing = max(float(np.median(np.diff(lt))), 0.25)
    win = 2 * max(int(round(spacing * per_decade)), 3) + 1
    n = int(dec * per_decade) + 1
    if n < 3 * win:
        return 0.0
    f = np.logspace(np.log10(f_min_Hz), np.log10(f_max_Hz), n)
    L = np.log(model.tan_delta(2 * np.pi * f))
    sm = savgol_filter(L, win, 3, mode="interp")
    core = slice(win, n - win)
    return float(np.expm1(np.max(np.abs(L[core] - sm[core]))))


def fit_metrics(model, frequency_Hz, storage, loss) -> dict:
    f = np.asarray(frequency_Hz, float)
    s = np.asarray(storage, float)
    l = np.asarray(loss, float)
    ms, ml = model.moduli(2 * np.pi * f)
    es = ms / s - 1
    el = ml / l - 1
    et = (ml / ms) / (l / s) - 1
    out = {}
    for name, e in (("storage", es), ("loss", el), ("tandelta", et)):
        out[f"{name}_max_rel_err"] = float(np.max(np.abs(e)))
        out[f"{name}_rms_rel_err"] = float(np.sqrt(np.mean(e * e)))
    out["tandelta_bias"] = float(np.mean(et))
    out["tandelta_under10_fraction"] = float(np.mean(et < -0.10))
    out["tandelta_oscillation"] = tandelta_oscillation(model, f.min(), f.max())
    out["n_terms"] = int(model.n_terms)
    return out


def format_metrics(m: dict) -> str:
    """Human-readable lines for the CLI."""
    lines = [f"terms: {m['n_terms']}"]
    for name, label in (("storage", "E'"), ("loss", "E''"), ("tandelta", "tan d")):
        lines.append(f"{label:6s} max rel error {100 * m[name + '_max_rel_err']:8.3f} %   "
                     f"rms {100 * m[name + '_rms_rel_err']:8.3f} %")
    lines.append(f"tan d oscillation amplitude {100 * m['tandelta_oscillation']:.3f} %, "
                 f"bias {100 * m['tandelta_bias']:+.3f} %, "
                 f"share of points >10 % low {100 * m['tandelta_under10_fraction']:.1f} %")
    return "\n".join(lines)
