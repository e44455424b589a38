"""Scene `cylinder_rigid`: a rigid cylinder sliding over a viscoelastic half-space (plane
strain), friction coefficient vs speed beside the loss factor at the excitation f = v/(2R).

Thesis case (docs/reference.md §2): R = 0.25 mm cylinder on a 2 mm thick rubber plane with a
fixed bottom, penetration 0.042 mm, speeds 5e-6 .. 5e7 mm/s, a 15-term EPDM model; published
finding: mu vs f = v/2R follows the measured tan delta in shape and size.

Two ways to load it:

* half-space (default presets; stated substitute): a penetration has no finite meaning for a
  2-D half-space, so the load per unit length is the one that gives a relaxed-Hertz
  half-width ``halfwidth_relaxed_um`` (default 102 um = sqrt(R x 0.042 mm), the half-chord
  scale of the thesis' indentation), on a periodic cell ``cell_factor`` half-widths long
  (the images of the periodic array change the pressure by O((a/L)^2));
* the thesis' plate (preset ``thesis_layer``): a rubber layer ``layer_thickness_um`` thick
  bonded to a rigid base (:mod:`.layer`) and the prescribed penetration ``penetration_um`` of
  the cylinder's crest below the undeformed rubber surface (for nu = 0.5 also the mean
  surface). The periodic cell ``cell_length_um`` must be many layer thicknesses long so that
  neighbouring cylinders do not feel each other through the layer; ``cell_check_um`` reruns
  every speed on other cell lengths (same grid spacing, steady-state solver) and reports the
  relative changes. The profile is evaluated exactly at each position (the Fourier shift
  would ring at the kink of the periodic parabola at the cell ends).

The cylinder is the parabola -x^2/(2R) (small-slope theory). At 0.042 mm on R = 0.25 mm
(a/R about 0.3, D/R = 0.17) linear small-strain theory is an approximation; the thesis' FE
followed the large deformation. ``solver``: ``marching`` (time-marcher, cross-checked by the
steady-state solver when ``steady_state_check``) or ``steady_state`` (the moving-frame solver
alone: the choice for long cells, where the marcher needs ~n/2 steps per period of n points).
The material defaults to a 15-term fit to E' of the synthetic EPDM (``epdm_fit_storage15``),
as in the thesis; any material name works.

``model = "fe"`` (:mod:`.fe_cases`) adds at every speed the same case on the large-strain FE
plate: ``layer_thickness_um`` thick (the thesis' 2 mm where the preset has no layer), bonded to
a rigid base, free sides ``fe_block_width_um`` apart, the exact circle slid over a fine zone of
``fe_max_periods`` periods of 2 a, under the preset's loading: ``-p thesis_layer`` prescribes
``penetration_um`` (the thesis' 42 um) below the undeformed top, a = sqrt(2 R d - d^2); the
half-space presets hold the half-space's load per unit length (the penetration an unknown), a =
the half-space's contact half-width at that speed. The half-space (or layer) answer stays
beside it; under load control the FE's finite plate against the half-space is the difference
left.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ...errors import InputError
from ...fitting.catalogue import resolve_material
from ...params import param
from .cylinder_sweep import CylinderSweep
from .fe_cases import CylinderFEOptions


@dataclass(frozen=True)
class Params(CylinderSweep, CylinderFEOptions):
    halfwidth_relaxed_um: float = param(102.0, lo=0.0, lo_open=True, units="um",
                                        doc="sets the load: relaxed-Hertz half-width (without penetration_um)")
    cell_factor: float = param(8.0, lo=3.0, doc="cell length / half-width (without cell_length_um)")
    layer_thickness_um: Optional[float] = param(None, lo=0.0, lo_open=True, units="um",
                                                doc="rubber layer on a rigid base; None = half-space")
    penetration_um: Optional[float] = param(None, lo=0.0, lo_open=True, units="um",
                                            doc="crest depth below the undeformed surface (needs a layer)")
    cell_length_um: Optional[float] = param(None, lo=0.0, lo_open=True, units="um",
                                            doc="periodic cell; default cell_factor half-widths (8 layer "
                                                "thicknesses with a layer)")
    cell_check_um: list[float] = param([], lo=0.0, lo_open=True, units="um",
                                       doc="other cell lengths for the sensitivity check")
    solver: str = param("marching", choices=("marching", "steady_state"),
                        doc="marching = time-marcher (cross-checked when steady_state_check); steady_state = "
                            "moving-frame solver alone")
    n_points: int = param(1024, lo=64, hi=1 << 20, doc="grid points per periodic cell (even)")
    steps_per_period: int = param(256, lo=8,
                                  doc="marching: time steps per sliding period (cell / speed); keep "
                                      "n_points/steps_per_period <= 2 cells per step")
    max_periods: int = param(12, lo=2,
                             doc="marching: most sliding periods (cell length / speed) before giving up on a steady "
                                 "state")
    steady_tol: float = param(2e-3, lo=0.0, lo_open=True,
                              doc="marching: relative change of the period-mean friction between two periods that "
                                  "counts as steady")
    steady_state_check: bool = param(True,
                                     doc="marching: also run the steady-state solver at each speed (load control: "
                                         "n_points <= 2048 only)")

    def __post_init__(self):
        super().__post_init__()
        self.check_fe()
        if self.halfwidth_relaxed_um >= self.radius_um:
            raise InputError("halfwidth_relaxed_um: must be below radius_um (small-strain contact)")
        if self.n_points % 2:
            raise InputError("n_points: must be even")
        if self.penetration_um is not None:
            if self.layer_thickness_um is None:
                raise InputError("penetration_um: a prescribed penetration needs layer_thickness_um "
                                 "(a 2-D half-space has no finite datum for it)")
            if self.penetration_um >= self.radius_um:
                raise InputError("penetration_um: must be below radius_um (small-strain contact)")
        if self.layer_thickness_um is not None:
            lim = 2 * self.layer_thickness_um      # below this the neighbours interact through the layer
            if self.cell_length_um is not None and self.cell_length_um < lim:
                raise InputError(f"cell_length_um: {self.cell_length_um:g} um is out of range; allowed: >= 2 layer "
                                 f"thicknesses ({lim:g} um)")
            if any(Lc < lim for Lc in self.cell_check_um):
                raise InputError(f"cell_check_um: every length must be >= 2 layer thicknesses ({lim:g} um)")
        elif self.cell_check_um:
            raise InputError("cell_check_um: the cell-length check is for a layer (set layer_thickness_um)")
        if self.model == "fe":
            from .fe_cases import cylinder_halfwidth, cylinder_path

            H, D = fe_plate(self)
            # load control: the relaxed half-width is the widest contact the sweep can have
            a = (cylinder_halfwidth(self.radius_um * 1e-6, D, H) if D is not None
                 else self.halfwidth_relaxed_um * 1e-6)
            cylinder_path(self, a)


def cylinder_shape(x, radius: float, length: float):
    """s -> (h, dh/dx) of the parabola -xi^2/(2R), xi = x - s wrapped into the periodic cell."""
    def fn(s):
        xi = (x - s + length / 2) % length - length / 2
        return -xi ** 2 / (2 * radius), -xi / radius
    return fn


def cell_grid(length: float, n: int, radius: float):
    """Grid x_j = j L/n - L/2, heights -x^2/(2R) and the exact slope -x/R."""
    x = np.arange(n) * length / n - length / 2
    return x, -x ** 2 / (2 * radius), -x / radius


def run(p: Params, ctx) -> dict:
    from ...plotting import figure
    from ..marcher import Motion, SlidingContact, SolverOptions, refined_contact_fraction, run_to_steady
    from ..steady_state import steady_state

    m = resolve_material(p.material, p.temperature_C)
    R = p.radius_um * 1e-6
    layer = p.layer_thickness_um * 1e-6 if p.layer_thickness_um is not None else None
    D = p.penetration_um * 1e-6 if p.penetration_um is not None else None
    a0 = p.halfwidth_relaxed_um * 1e-6
    E_relaxed = m.E_inf / (1 - p.poisson ** 2)
    if E_relaxed <= 0:
        E_relaxed = float(m.storage(1e-12)) / (1 - p.poisson ** 2)
    load = None if D is not None else math.pi * E_relaxed * a0 ** 2 / (4 * R)   # N/m, Hertz a = sqrt(4PR/(pi E*))
    if p.cell_length_um is not None:
        L = p.cell_length_um * 1e-6
    else:
        L = 8 * layer if layer is not None else p.cell_factor * a0
    n = p.n_points
    x, h, slope = cell_grid(L, n, R)
    control = dict(penetration=D) if D is not None else dict(pressure=load / L)
    exact = layer is not None                     # long cells: exact shape instead of the Fourier shift
    speeds = p.speeds_m_s()
    series = ctx.writer.series("speeds", ["speed_m_s", "f_Hz", "mu_hysteresis", "tan_delta", "contact_halfwidth_m",
                                          "mu_steady_state_solver", "load_N_per_m", "penetration_m", "steady",
                                          "periods", "wall_s"])

    def steady(Lc, nc, v):
        xc, hc, sc_ = cell_grid(Lc, nc, R)
        ctl = control if D is not None else dict(pressure=load / Lc)
        return steady_state(m, hc, Lc, float(v), poisson=p.poisson, layer_thickness=layer,
                            slope=sc_ if exact else None, **ctl)

    checks = [(Lc * 1e-6, 2 * max(4, int(round(Lc * 1e-6 / L * n / 2)))) for Lc in p.cell_check_um]
    fe_series = fe_steps = None
    if p.model == "fe":
        from .fe_cases import STEP_COLUMNS

        fe_series = ctx.writer.series("fe_speeds", FE_SPEED_COLUMNS)
        fe_steps = ctx.writer.series("fe_steps", list(STEP_COLUMNS))
    prog = ctx.progress(len(speeds), "cylinder_rigid", unit="speeds")
    rows = []
    for i, v in enumerate(speeds):
        t0 = time.perf_counter()
        mu_ss, st = None, None
        if p.solver == "marching":
            sc = SlidingContact(m, h, L, dt=L / v / p.steps_per_period, motion=Motion("constant", float(v)),
                                poisson=p.poisson, options=SolverOptions(max_iter=20000), layer_thickness=layer,
                                shape_fn=cylinder_shape(x, R, L) if exact else None, device=ctx.device, **control)
            r = run_to_steady(sc, p.steps_per_period, max_periods=p.max_periods, steady_tol=p.steady_tol)
            mu, reached, periods = r.steady["mu_hysteresis"], r.steady_state_reached, r.periods
            p_mean, pen = r.steady["p_mean"], r.steady["penetration"]
            half = refined_contact_fraction(sc.pressure()) * L / 2
            # the dense load-control start is O(n^3); penetration control starts from the interference
            if p.steady_state_check and (D is not None or n <= 2048):
                st = steady(L, n, v)
                mu_ss = st.mu_hysteresis
        else:
            st = steady(L, n, v)
            mu, reached, periods = st.mu_hysteresis, True, 0
            p_mean, pen = st.p_mean, st.penetration
            half = refined_contact_fraction(st.pressure) * L / 2
        f = v / (2 * R)
        td = float(m.tan_delta(2 * math.pi * f))
        cell = {}
        for Lc, nc in checks:
            sc_ = steady(Lc, nc, v)
            base = st if st is not None else steady(L, n, v)
            cell[f"{Lc * 1e6:g}um"] = {"mu": sc_.mu_hysteresis, "load_N_per_m": sc_.p_mean * Lc,
                                       "mu_rel_change": sc_.mu_hysteresis / base.mu_hysteresis - 1,
                                       "load_rel_change": sc_.p_mean * Lc / (base.p_mean * L) - 1}
        wall = time.perf_counter() - t0
        row = {"speed_mm_s": v * 1e3, "f_Hz": f, "mu_hysteresis": mu, "tan_delta": td,
               "contact_halfwidth_um": half * 1e6, "mu_steady_state_solver": mu_ss,
               "load_N_per_m": p_mean * L, "penetration_um": pen * 1e6,
               "steady_state_reached": reached, "periods": periods, "wall_s": wall}
        if cell:
            row["cell_check"] = cell
        if p.model == "fe":
            row["fe"] = _fe_speed(p, ctx, m, R, float(v), i, fe_series, fe_steps, row)
        rows.append(row)
        series.append([v, f, mu, td, half, mu_ss if mu_ss is not None else np.nan, p_mean * L, pen,
                       float(reached), periods, wall])
        prog.update(i + 1)
    prog.close()
    mu = np.array([r["mu_hysteresis"] for r in rows])
    td = np.array([r["tan_delta"] for r in rows])
    fs = np.array([r["f_Hz"] for r in rows])
    with figure(ctx.plot_path("mu_vs_f")) as (fig, ax):
        label = "steady-state solver" if p.solver == "steady_state" else "time-marching"
        ax.semilogx(fs, mu, "bo-", label=f"hysteresis friction ({label})")
        if p.model == "fe":
            ax.semilogx(fs, [r["fe"]["mu"] for r in rows], "ks--", label="FE plate (large strain)")
        ax.set_xlabel("excitation f = v / 2R [Hz]"); ax.set_ylabel("friction coefficient")
        ax2 = ax.twinx()
        fg = np.logspace(np.log10(fs.min()), np.log10(fs.max()), 200)
        ax2.semilogx(fg, m.tan_delta(2 * np.pi * fg), "r-", label="tan delta(2 pi f)")
        ax2.set_ylabel("tan delta", color="r")
        if layer is not None:
            ax.set_title(f"{layer * 1e3:g} mm layer on a rigid base, cell {L * 1e3:g} mm", fontsize=9)
        ax.grid(alpha=0.3); ax.legend(loc="upper left", fontsize=8)
    k = int(np.argmax(mu))
    corr = float(np.corrcoef(np.log(np.maximum(mu, 1e-12)), np.log(td))[0, 1]) if len(mu) > 2 else None
    out = {"load_N_per_m": load, "control": "penetration" if D is not None else "load",
           "layer_thickness_um": p.layer_thickness_um, "solver": p.solver,
           "cell_length_um": L * 1e6, "n_points": n, "dx_um": L / n * 1e6, "steps_per_period": p.steps_per_period,
           "material_terms": m.n_terms, **{f"v{r['speed_mm_s']:.3g}mm_s": r for r in rows},
           "speed_labels": [f"v{r['speed_mm_s']:.3g}mm_s" for r in rows],
           "mu_max": float(mu[k]), "f_at_mu_max_Hz": float(fs[k]), "f_at_tan_delta_max_Hz": float(fs[int(np.argmax(td))]),
           "log_correlation_mu_tan_delta": corr, "mu_over_tan_delta": (mu / td).tolist()}
    if D is not None:
        a_max = max(r["contact_halfwidth_um"] for r in rows) * 1e-6
        out["small_strain_note"] = (f"linear small-strain theory is an approximation here: D/R = {D / R:.3f}, "
                                    f"a/R up to {a_max / R:.2f}")
    if p.model == "fe":
        out.update(_fe_summary(p, rows))
    if checks:
        out["cell_sensitivity"] = {
            key: {"max_abs_mu_rel_change": max(abs(r["cell_check"][key]["mu_rel_change"]) for r in rows),
                  "max_abs_load_rel_change": max(abs(r["cell_check"][key]["load_rel_change"]) for r in rows)}
            for key in rows[0]["cell_check"]}
    return out


FE_SPEED_COLUMNS = ["speed_m_s", "f_Hz", "mu_fe", "mu_halfspace", "tan_delta", "contact_halfwidth_fe_m",
                    "normal_force_fe_N_per_m", "energy_balance_fe", "newton_per_step_fe", "steady_fe", "periods_fe",
                    "dofs_fe", "wall_fe_s"]


def fe_plate(p: Params) -> tuple[float, Optional[float]]:
    """(plate thickness, penetration or None) [m] of the FE set-up: the preset's layer (else the
    thesis' 2 mm plate) and its prescribed penetration; None under load control (the half-space
    presets), where the FE plate carries the half-space's load."""
    from .fe_cases import THESIS_PLATE_UM

    H = (p.layer_thickness_um if p.layer_thickness_um is not None else THESIS_PLATE_UM) * 1e-6
    D = p.penetration_um * 1e-6 if p.penetration_um is not None else None
    return H, D


def _fe_speed(p: Params, ctx, m, R: float, v: float, i: int, series, steps, row: dict) -> dict:
    """The FE plate at speed ``v`` under the preset's loading: its penetration, or the load per
    unit length of the half-space row ``row`` with the mesh and period sized from that row's
    contact half-width."""
    import dataclasses

    from . import fe_cases

    H, D = fe_plate(p)
    label = f"v{v * 1e3:.3g}mm_s"
    ctl = (dict(penetration=D) if D is not None else
           dict(load=row["load_N_per_m"], halfwidth=row["contact_halfwidth_um"] * 1e-6))
    fe = fe_cases.run_cylinder_speed(p, m, R, H, v, **ctl, label=label, index=i, ctx=ctx, series=steps,
                                     device=ctx.device)
    fe_cases.report_warnings(ctx, label, fe)
    if p.fe_mesh_check:
        coarse = dataclasses.replace(p, fe_elements_per_halfwidth=max(2, p.fe_elements_per_halfwidth // 2),
                                     fe_steps_per_halfwidth=max(2, p.fe_steps_per_halfwidth // 2))
        c = fe_cases.run_cylinder_speed(coarse, m, R, H, v, **ctl, label=f"{label} (mesh check)", index=i,
                                        device=ctx.device, view=False)
        fe["mesh_check"] = fe_cases.mesh_check(fe, c)
    if p.fe_time_check:
        t = fe_cases.run_cylinder_speed(p.time_refined(), m, R, H, v, **ctl, label=f"{label} (time check)", index=i,
                                        device=ctx.device, view=False)
        fe["time_check"] = fe_cases.time_check(fe, t)
    fe["mu_over_tan_delta"] = fe["mu"] / row["tan_delta"] if row["tan_delta"] else None
    series.append([v, row["f_Hz"], fe["mu"], row["mu_hysteresis"], row["tan_delta"],
                   fe["contact_halfwidth_um"] * 1e-6, fe["normal_force_N_per_m"],
                   fe["energy_balance"] if fe["energy_balance"] is not None else float("nan"), fe["newton_per_step"],
                   float(fe["steady_state_reached"]), fe["periods"], fe["mesh"]["dofs"], fe["wall_s"]])
    ctx.writer.flush()
    return fe


def _fe_summary(p: Params, rows: list) -> dict:
    H, D = fe_plate(p)
    mu = np.array([r["fe"]["mu"] for r in rows])
    td = np.array([r["tan_delta"] for r in rows])
    loading = "an exact circle at a prescribed penetration" if D is not None else \
        "an exact circle under the half-space's load per unit length"
    out = {"model": "fe", "fe_plate_um": H * 1e6, "fe_control": "penetration" if D is not None else "load",
           "fe_mu_max": float(mu.max()), "fe_f_at_mu_max_Hz": float(rows[int(np.argmax(mu))]["f_Hz"]),
           "physics_added": ["large-strain visco-hyperelastic FE plate (warptribo.fem): plane strain, bonded base, "
                             f"free sides, Mooney-Rivlin x Prony, {loading}"]}
    if D is not None:
        out["fe_penetration_um"] = D * 1e6
    else:
        out["fe_penetration_um_by_speed"] = [r["fe"]["penetration_um"] for r in rows]
    if len(mu) > 2 and np.all(mu > 0):
        out["fe_log_correlation_mu_tan_delta"] = float(np.corrcoef(np.log(mu), np.log(td))[0, 1])
    return out
