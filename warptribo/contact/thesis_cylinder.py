"""Scene `cylinder_rigid`: a rigid cylinder sliding over a viscoelastic half-space (plane
strain), friction coefficient vs speed beside the loss factor at the excitation f = v/(2R).

Thesis case (REFERENCE.md §2): R = 0.25 mm cylinder on a 2 mm thick rubber plane with a
fixed bottom, penetration 0.042 mm, speeds 5e-6 .. 5e7 mm/s, a 15-term EPDM model; published
finding: mu vs f = v/2R follows the measured tan delta in shape and size.

Substitutes (stated, not tuned): the rubber is a half-space, so a penetration has no finite
meaning in 2-D; the load per unit length is the one that gives a relaxed-Hertz half-width
``halfwidth_relaxed_um`` (default 102 um = sqrt(R x 0.042 mm), the half-chord scale of the
thesis' indentation). The cylinder is the parabola -x^2/(2R) on a periodic cell
``cell_factor`` half-widths long (the images of the periodic array change the pressure by
O((a/L)^2)). The material defaults to a 15-term fit to E' of the synthetic EPDM
(``epdm_fit_storage15``), as in the thesis; any material name works.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..errors import InputError
from ..params import param, validate


@dataclass(frozen=True)
class Params:
    material: str = param("epdm_fit_storage15")
    temperature_C: Optional[float] = param(None, lo=-273.15, lo_open=True, units="C")
    poisson: float = param(0.5, lo=-1.0, hi=0.5, lo_open=True)
    radius_um: float = param(250.0, lo=0.0, lo_open=True, units="um")
    halfwidth_relaxed_um: float = param(102.0, lo=0.0, lo_open=True, units="um",
                                        doc="sets the load: relaxed-Hertz half-width")
    cell_factor: float = param(8.0, lo=3.0, doc="cell length / half-width")
    speed_min_mm_s: float = param(5e-6, lo=0.0, lo_open=True, units="mm/s")
    speed_max_mm_s: float = param(5e7, lo=0.0, lo_open=True, units="mm/s")
    speeds_per_decade: float = param(1.0, lo=0.1, hi=20.0)
    n_points: int = param(1024, lo=64, hi=1 << 20)
    steps_per_period: int = param(256, lo=8, doc="keep n_points/steps_per_period <= 2 cells per step")
    max_periods: int = param(12, lo=2)
    steady_tol: float = param(2e-3, lo=0.0, lo_open=True)
    steady_state_check: bool = param(True)

    def __post_init__(self):
        validate(self)
        if self.speed_max_mm_s < self.speed_min_mm_s:
            raise InputError("speed_max_mm_s: must be >= speed_min_mm_s")
        if self.halfwidth_relaxed_um >= self.radius_um:
            raise InputError("halfwidth_relaxed_um: must be below radius_um (small-strain contact)")
        if self.n_points % 2:
            raise InputError("n_points: must be even")


def run(p: Params, ctx) -> dict:
    from ..plotting import figure
    from .sliding import Motion, SlidingContact, SolverOptions, refined_contact_fraction, run_to_steady
    from .sliding_scene import resolve_material
    from .steady_state import steady_state

    m = resolve_material(p.material, p.temperature_C)
    R = p.radius_um * 1e-6
    a0 = p.halfwidth_relaxed_um * 1e-6
    E_relaxed = m.E_inf / (1 - p.poisson ** 2)
    if E_relaxed <= 0:
        E_relaxed = float(m.storage(1e-12)) / (1 - p.poisson ** 2)
    load = math.pi * E_relaxed * a0 ** 2 / (4 * R)               # N/m, Hertz a = sqrt(4 P R/(pi E*))
    L = p.cell_factor * a0
    n = p.n_points
    x = np.arange(n) * L / n - L / 2
    h = -x ** 2 / (2 * R)
    nd = max(1, int(round(math.log10(p.speed_max_mm_s / p.speed_min_mm_s) * p.speeds_per_decade)))
    speeds = np.logspace(math.log10(p.speed_min_mm_s), math.log10(p.speed_max_mm_s), nd + 1) * 1e-3
    series = ctx.writer.series("speeds", ["speed_m_s", "f_Hz", "mu_hysteresis", "tan_delta", "contact_halfwidth_m",
                                          "mu_steady_state_solver", "steady", "periods", "wall_s"])
    prog = ctx.progress(len(speeds), "cylinder_rigid", unit="speeds")
    rows = []
    for i, v in enumerate(speeds):
        t0 = time.perf_counter()
        sc = SlidingContact(m, h, L, dt=L / v / p.steps_per_period, motion=Motion("constant", float(v)),
                            poisson=p.poisson, pressure=load / L, options=SolverOptions(max_iter=20000),
                            device=ctx.device)
        r = run_to_steady(sc, p.steps_per_period, max_periods=p.max_periods, steady_tol=p.steady_tol)
        f = v / (2 * R)
        td = float(m.tan_delta(2 * math.pi * f))
        half = refined_contact_fraction(sc.pressure()) * L / 2
        mu_ss = None
        if p.steady_state_check and n <= 2048:
            mu_ss = steady_state(m, h, L, float(v), poisson=p.poisson, pressure=load / L).mu_hysteresis
        wall = time.perf_counter() - t0
        rows.append({"speed_mm_s": v * 1e3, "f_Hz": f, "mu_hysteresis": r.steady["mu_hysteresis"], "tan_delta": td,
                     "contact_halfwidth_um": half * 1e6, "mu_steady_state_solver": mu_ss,
                     "steady_state_reached": r.steady_state_reached, "periods": r.periods, "wall_s": wall})
        series.append([v, f, r.steady["mu_hysteresis"], td, half, mu_ss if mu_ss is not None else np.nan,
                       float(r.steady_state_reached), r.periods, wall])
        prog.update(i + 1)
    prog.close()
    mu = np.array([r["mu_hysteresis"] for r in rows])
    td = np.array([r["tan_delta"] for r in rows])
    fs = np.array([r["f_Hz"] for r in rows])
    with figure(ctx.plot_path("mu_vs_f")) as (fig, ax):
        ax.semilogx(fs, mu, "bo-", label="hysteresis friction (time-marching)")
        ax.set_xlabel("excitation f = v / 2R [Hz]"); ax.set_ylabel("friction coefficient")
        ax2 = ax.twinx()
        fg = np.logspace(np.log10(fs.min()), np.log10(fs.max()), 200)
        ax2.semilogx(fg, m.tan_delta(2 * np.pi * fg), "r-", label="tan delta(2 pi f)")
        ax2.set_ylabel("tan delta", color="r")
        ax.grid(alpha=0.3); ax.legend(loc="upper left", fontsize=8)
    k = int(np.argmax(mu))
    corr = float(np.corrcoef(np.log(np.maximum(mu, 1e-12)), np.log(td))[0, 1]) if len(mu) > 2 else None
    return {"load_N_per_m": load, "cell_length_um": L * 1e6, "n_points": n, "steps_per_period": p.steps_per_period,
            "material_terms": m.n_terms, **{f"v{r['speed_mm_s']:.3g}mm_s": r for r in rows},
            "speed_labels": [f"v{r['speed_mm_s']:.3g}mm_s" for r in rows],
            "mu_max": float(mu[k]), "f_at_mu_max_Hz": float(fs[k]), "f_at_tan_delta_max_Hz": float(fs[int(np.argmax(td))]),
            "log_correlation_mu_tan_delta": corr, "mu_over_tan_delta": (mu / td).tolist()}
