"""Benchmark: Prony-series fitting, warptribo vs pyvisco, on the same synthetic data.

Data: the synthetic EPDM-like rubber (warptribo.materials.epdm_like, 241-term ground truth)
at 25 C, as (A) its exact master curve, 10 points per decade from 10^-3.5 to 10^12 Hz, and
(B) a master curve built by warptribo from DMA-like isotherms (1-100 Hz, -50..150 C every
5 C, 1 % log-normal noise), and (C) the exact master curve from 1e-8 to 1e16 Hz, which
reaches both the relaxed and the glassy plateau (pyvisco takes E_inf and E0 from the end
points of the data, so C is its fair case). Every fit is scored against the truth on a grid of 20 points
per decade over the data range (so errors between data points count): max relative error
of E' and of tan delta, rms relative error of tan delta, and max absolute error of tan delta. Time: wall time of the fit
call (best of 3 for calls under a second), on this machine's CPU.

pyvisco (https://github.com/NREL/pyvisco) is optional: ``pip install pyvisco`` (it pulls
Jupyter packages; ``pip install --no-deps pyvisco`` plus pandas is enough here). Without it
the pyvisco rows are skipped with a message. pyvisco's frequency-domain fit: relaxation times
one per decade (or N) on rounded decades of the data window, generalized collocation with
NNLS (Kraus & Niederwald 2017), optional L-BFGS-B optimisation of moduli and times
(``opt=True``); E0 and E_inf are taken from the highest- and lowest-frequency data points.

Run: ``PYTHONPATH=. python bench/fit_vs_pyvisco.py`` (prints a markdown table).
"""

from __future__ import annotations

import contextlib
import io
import platform
import time
import warnings

import numpy as np

from warptribo.fitting import fit_metrics, fit_prony
from warptribo.materials import PronyModel, build_master_curve, epdm_like, isotherms, master_curve_data


def timed(fn, repeat=3):
    best, out = np.inf, None
    for k in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        dt = time.perf_counter() - t0
        best = min(best, dt)
        if dt > 1.0:
            break
    return out, best


def score(model, truth, f):
    fg = np.logspace(np.log10(f.min()), np.log10(f.max()), int(20 * np.log10(f.max() / f.min())) + 1)
    s, l = truth.moduli(2 * np.pi * fg)
    m = fit_metrics(model, fg, s, l)
    m["tandelta_max_abs_err"] = float(np.max(np.abs(model.tan_delta(2 * np.pi * fg) - l / s)))
    return m


def pyvisco_fit(f, s, l, nprony, opt):
    import pandas as pd
    from pyvisco import master, prony

    order = np.argsort(f)
    df = pd.DataFrame({"f": f[order], "E_stor": s[order] / 1e6, "E_loss": l[order] / 1e6})  # MPa, as pyvisco expects
    df["omega"] = 2 * np.pi * df["f"]
    df["t"] = 1 / df["f"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        df.RefT = 25.0
        df.domain = "freq"
        df.modul = "E"
        df = master.smooth(df, win=1)
        df.RefT, df.domain, df.modul = 25.0, "freq", "E"
        dis = prony.discretize(df, window="round", nprony=nprony)
        with contextlib.redirect_stdout(io.StringIO()):
            pr, _ = prony.fit(dis, df, opt=opt)
    terms = pr["df_terms"]
    E0 = pr["E_0"] * 1e6
    alpha = terms["alpha_i"].to_numpy()
    return PronyModel(E0 * (1 - alpha.sum()), E0 * alpha, terms["tau_i"].to_numpy())


def main():
    truth = epdm_like()
    fA, sA, lA = master_curve_data(truth, 10 ** -3.5, 1e12, 10)
    iso = isotherms(truth, -50, 150, 5, 1, 100, 9, noise_rel=0.01, seed=1)
    mc = build_master_curve(iso.frequency_Hz, iso.temperature, iso.storage, iso.loss, 298.15)
    fC, sC, lC = master_curve_data(truth, 1e-8, 1e16, 10)
    datasets = {"A exact": (fA, sA, lA), "B isotherms 1% noise": (mc.frequency_Hz, mc.storage, mc.loss),
                "C exact, plateau to plateau": (fC, sC, lC)}
    try:
        import pyvisco  # noqa: F401
        have_pyvisco = True
        pv_version = getattr(pyvisco, "__version__", "?")
    except ImportError:
        have_pyvisco = False
        pv_version = None
    print(f"# Prony fit benchmark on {platform.processor() or platform.machine()} ({platform.python_version()})")
    if not have_pyvisco:
        print("pyvisco is not installed: its rows are skipped (pip install pyvisco)")
    else:
        print(f"pyvisco {pv_version}")
    print()
    print("| data | method | terms (nonzero) | time [s] | max err E' [%] | max err tan d [%] | rms err tan d [%] | max abs err tan d |")
    print("|---|---|---|---|---|---|---|---|")
    for dname, (f, s, l) in datasets.items():
        rows = [
            ("warptribo NNLS joint", lambda: fit_prony(f, s, l, 40, "joint").model, 40),
            ("warptribo NNLS joint + tau opt.", lambda: fit_prony(f, s, l, 40, "joint", optimize_tau=True).model, 40),
            ("warptribo NNLS storage only", lambda: fit_prony(f, s, l, 40, "storage").model, 40),
            ("warptribo NNLS joint", lambda: fit_prony(f, s, l, 16, "joint").model, 16),
        ]
        if have_pyvisco:
            rows += [
                ("pyvisco collocation (opt=False)", lambda: pyvisco_fit(f, s, l, 40, False), 40),
                ("pyvisco collocation, 1/decade", lambda: pyvisco_fit(f, s, l, 0, False), "1/dec"),
                ("pyvisco L-BFGS-B (opt=True)", lambda: pyvisco_fit(f, s, l, 40, True), 40),
            ]
        for name, fn, n in rows:
            try:
                model, dt = timed(fn)
            except Exception as exc:  # a failing competitor is reported, not fatal
                print(f"| {dname} | {name} | {n} | failed: {type(exc).__name__}: {exc} | | | |")
                continue
            m = score(model, truth, f)
            print(f"| {dname} | {name} | {n} ({model.n_terms if hasattr(model, 'n_terms') else '?'}"
                  f"{'' if not hasattr(model, 'E') else ', ' + str(int((model.E > 1e-12 * model.E0).sum()))}) "
                  f"| {dt:.3f} | {100 * m['storage_max_rel_err']:.2f} | {100 * m['tandelta_max_rel_err']:.2f} "
                  f"| {100 * m['tandelta_rms_rel_err']:.2f} | {m['tandelta_max_abs_err']:.4f} |")


if __name__ == "__main__":
    main()
