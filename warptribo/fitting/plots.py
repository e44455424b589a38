"""Data-vs-model plots for Prony fits."""

from __future__ import annotations

import numpy as np

from ..plotting import figure


def plot_fit(path, frequency_Hz, storage, loss, models: dict, title: str = "", truth=None) -> None:
    """Three panels: E' and E'' (log-log), tan(delta), and the relative error of tan(delta).

    ``models`` maps a label to a PronyModel; ``truth`` (optional PronyModel) is drawn as a
    thin black line and is what the errors are measured against when given (else the data).
    """
    f = np.asarray(frequency_Hz, float)
    order = np.argsort(f)
    f, s, l = f[order], np.asarray(storage, float)[order], np.asarray(loss, float)[order]
    fg = np.logspace(np.log10(f.min()), np.log10(f.max()), 600)
    wg = 2 * np.pi * fg
    with figure(path, 1, 3, size=(15, 4.3)) as (fig, axs):
        axs[0].loglog(f, s, ".", color="0.6", ms=3, label="data E'")
        axs[0].loglog(f, l, "x", color="0.6", ms=3, label="data E''")
        axs[1].semilogx(f, l / s, ".", color="0.6", ms=3, label="data")
        ref_td = truth.tan_delta(wg) if truth is not None else None
        if truth is not None:
            ts, tl = truth.moduli(wg)
            axs[0].loglog(fg, ts, "k-", lw=0.8, label="truth")
            axs[0].loglog(fg, tl, "k--", lw=0.8)
            axs[1].semilogx(fg, tl / ts, "k-", lw=0.8, label="truth")
        for label, m in models.items():
            ms, ml = m.moduli(wg)
            line, = axs[0].loglog(fg, ms, "-", lw=1.2, label=f"{label} E'")
            axs[0].loglog(fg, ml, "--", lw=1.2, color=line.get_color())
            axs[1].semilogx(fg, ml / ms, "-", lw=1.2, color=line.get_color(), label=label)
            if truth is not None:
                axs[2].semilogx(fg, 100 * (ml / ms / ref_td - 1), "-", lw=1.0, color=line.get_color(), label=label)
            else:
                ds, dl = m.moduli(2 * np.pi * f)
                axs[2].semilogx(f, 100 * ((dl / ds) / (l / s) - 1), ".", ms=3, color=line.get_color(), label=label)
        axs[0].set_xlabel("frequency [Hz]"); axs[0].set_ylabel("E' (solid), E'' (dashed) [Pa]")
        axs[1].set_xlabel("frequency [Hz]"); axs[1].set_ylabel("tan delta")
        axs[2].set_xlabel("frequency [Hz]")
        axs[2].set_ylabel("tan delta error vs " + ("truth" if truth is not None else "data") + " [%]")
        for ax in axs:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        axs[0].set_title(title)
