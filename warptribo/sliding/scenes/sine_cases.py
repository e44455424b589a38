"""Thesis cases of docs/reference.md §2 for sinusoidal surfaces, run with the sine_sliding solver.

One runner, several scenes (``scenes/sine_pressures.toml``, ``sine_interface.toml``,
``sine_amplitude.toml``, ``surfaces_abc.toml``, ``table41_fits.toml``); ``case`` picks the table
of runs. Every run is a :class:`warptribo.sliding.scenes.sine_sliding.Params` (the sine_sliding
contract) and its summary is stored under its label beside the published number.

Substitutes and conventions (stated, never tuned):

* Material: the thesis' EPDM master curves are not available; ``material`` (default the
  synthetic EPDM-like rubber, :func:`warptribo.materials.epdm_like`) replaces them. Table 4.1
  uses the 40-term fits ``epdm_fit_storage40`` (to E') and ``epdm_fit_joint40`` (E' and E''
  jointly; the thesis' second model was adjusted to tan delta, ``epdm_fit_tandelta40`` is
  run too) of the synthetic master curve (:func:`warptribo.fitting.catalogue.resolve_material`).
* Rubber: linear viscoelastic half-space, small strain, plane strain, nu = 0.5, frictionless
  unless stated. The thesis used finite blocks (2 mm or 500 um high, bottom fixed) with
  Mooney–Rivlin large-strain elasticity.
* Penetration: ours is the approach of the highest crest below the MEAN deformed rubber
  surface (it cannot exceed the crest height). The thesis' "penetration depth" is measured
  in a finite block from its undeformed surface, so it can exceed the amplitude; the two are
  not the same quantity. The surfaces A/B/C runs were penetration-controlled at 2 um in the
  thesis; 2 um is beyond full contact on a half-space, so we load them with the mean pressure
  that the thesis' normal force F_n = 0.0131 N gives on the 4 mm long block with an assumed
  1 mm depth (3.3 kPa) - an assumption, stated in the results - and, to keep the thesis'
  constant-penetration character, also at a fixed approach of 0.5 um in our convention.
* Table 4.1 surface B uses lambda = 100/9 um (11.11 um in the thesis) so that A+B is periodic
  on the 100 um cell.

``model = "fe"`` (:mod:`.fe_cases`) runs every case instead on the large-strain FE block as
the thesis did (bonded base; the 2 mm height of the thesis' 4 x 2 mm block for the sines as a
periodic cell, or the whole block with ``fe_geometry = "block"``; the 500 um Table 4.1 cell),
with the half-space answer of the same case beside it (``halfspace``); ``surfaces_abc`` is
not set up for FE (its 2 um penetration into a 1 um sine needs a compressible block,
docs/fem.md). ``only`` restricts a run to some of the case labels.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

from ...errors import InputError
from ...params import param, validate
from .fe_cases import SineFEOptions

CASES = ("sine_pressures", "sine_interface", "sine_amplitude", "surfaces_abc", "table41")
# the thesis' block heights (um): the 4 x 2 mm block of the sine cases (stated for the amplitude
# study, taken for the other sine cases of the same section), the 500 um Table 4.1 cell
THESIS_HEIGHT_UM = {"sine_pressures": 2000.0, "sine_interface": 2000.0, "sine_amplitude": 2000.0, "table41": 500.0}

# published numbers (docs/reference.md §2)
TABLE41 = {  # (fit, T_C): (mu_A, mu_B, mu_AB, h_A, h_B, h_AB)
    ("storage", -50): (0.025, 0.028, 0.028, 0.70, 0.09, 0.97),
    ("storage", 25): (0.044, 0.062, 0.092, 4.83, 0.71, 5.52),
    ("storage", 150): (0.038, 0.059, 0.075, 5.32, 0.80, 6.07),
    ("tandelta", -50): (0.028, 0.026, 0.030, 0.48, 0.06, 0.72),
    ("tandelta", 25): (0.054, 0.071, 0.119, 5.67, 0.87, 6.44),
    ("tandelta", 150): (0.046, 0.085, 0.111, 7.12, 1.39, 8.26),
}


@dataclass(frozen=True)
class Params(SineFEOptions):
    case: str = param("sine_pressures", choices=CASES, doc="which table of thesis runs to make (each scene fixes one)")
    material: str = param("epdm_like", doc="material for the cases that do not fix one (built-in or JSON)")
    n_points_min: int = param(256, lo=16, hi=1 << 20, doc="lower bound of the grid points per cell")
    points_per_min_wavelength: int = param(32, lo=4, hi=4096,
                                           doc="grid points per shortest wavelength (at least n_points_min, rounded "
                                               "up to a power of 2)")
    steps_per_period_min: int = param(128, lo=4, hi=1 << 20,
                                      doc="lower bound of the time steps per sliding period (cell / speed)")
    steps_per_min_wavelength: int = param(16, lo=2, hi=4096,
                                          doc="time steps while the indenter moves one shortest wavelength")
    steps_per_contact: int = param(12, lo=0, hi=4096,
                                   doc="half-space: least time steps in which a contact patch (the load-weighted mean "
                                       "patch width) passes a point of the rubber; a case with fewer is run again on "
                                       "ceil(steps_per_contact / patch fraction) steps per period (0: off)")
    max_periods: int = param(20, lo=2, hi=10000,
                             doc="most sliding periods (cell / speed) per run before giving up on a steady state")
    steady_tol: float = param(2e-3, lo=0.0, lo_open=True, hi=1.0,
                              doc="relative change of the period-mean friction between two periods that counts as "
                                  "steady")
    temperatures_C: list[float] = param([-50.0, 25.0, 150.0], lo=-273.0, units="C",
                                        doc="temperatures of the table41 runs and of surface A in surfaces_abc "
                                            "(shift law of the material)")
    fits: list[str] = param(["storage", "joint", "tandelta"], doc="Table 4.1 material fits")
    abc_pressure_kPa: float = param(3.275, lo=0.0, lo_open=True, units="kPa",
                                    doc="surfaces A/B/C mean pressure (0.0131 N on 4 mm x 1 mm)")
    abc_penetration_um: float = param(0.5, lo=0.0, hi=0.99, units="um",
                                      doc="surfaces A/B/C also at this approach below the mean rubber surface (0: off)")
    steady_state_check: bool = param(False, doc="also run the dense steady-state solver per case")
    only: list[str] = param([], doc="run only the cases with these labels (empty: all of the table)")

    def __post_init__(self):
        validate(self)
        self.check_fe()
        for f in self.fits:
            if f not in ("storage", "joint", "tandelta"):
                raise InputError(f"fits: {f!r} is not allowed; allowed: storage, joint, tandelta")
        if self.model == "fe" and self.case == "surfaces_abc":
            raise InputError("model: 'fe' is not set up for surfaces_abc (the thesis' 2 um penetration into a 1 um "
                             "sine needs a compressible block, docs/fem.md); allowed there: 'halfspace'")
        if self.fe_geometry == "block" and self.case == "table41":
            raise InputError("fe_geometry: the thesis ran Table 4.1 on a periodic cell; allowed: 'cell'")
        if self.only:
            labels = [c[0] for c in case_list(self)]
            for name in self.only:
                if name not in labels:
                    raise InputError(f"only: {name!r} is not a case of {self.case}; allowed: {', '.join(labels)}")


def _grid(p: Params, cell_um: float, lam_min_um: float) -> tuple[int, int]:
    ratio = cell_um / lam_min_um
    n = max(p.n_points_min, int(round(p.points_per_min_wavelength * ratio)))
    n = 1 << (n - 1).bit_length()                 # next power of two
    spp = max(p.steps_per_period_min, int(round(p.steps_per_min_wavelength * ratio)))
    return n, spp


def case_list(p: Params) -> list[tuple[str, dict, dict]]:
    """(label, sine_sliding overrides, published numbers) for ``p.case``."""
    m = p.material
    out = []
    if p.case == "sine_pressures":
        for P in (0.05, 0.5, 5.0):
            out.append((f"1x200_p{P:g}MPa", dict(material=m, amplitude_um=1.0, wavelength_um=200.0, speed_mm_s=1.0,
                                                 pressure_MPa=P),
                        {"note": "mu grows with p, < 0.0025; full contact at 5 MPa"}))
    elif p.case == "sine_interface":
        for mu_i, pub in ((0.0, 0.0028), (0.1, 0.1023)):
            out.append((f"1x200_mu_i{mu_i:g}", dict(material=m, amplitude_um=1.0, wavelength_um=200.0,
                                                   speed_mm_s=10.0, pressure_MPa=0.2, interface_mu=mu_i),
                        {"mu_total": pub}))
    elif p.case == "sine_amplitude":
        for A, lam in ((1.0, 200.0), (2.0, 200.0), (1.0, 400.0)):
            out.append((f"{A:g}x{lam:g}", dict(material=m, amplitude_um=A, wavelength_um=lam, speed_mm_s=1.0,
                                              pressure_MPa=0.5),
                        {"note": "2x200 about 5x the friction of 1x200"}))
    elif p.case == "surfaces_abc":
        surf = {"A": ([], []), "B": ([0.1], [20.0]), "C": ([0.1, 0.01], [20.0, 2.0])}
        pub = {"A": 0.0032, "B": 0.0066, "C": 0.0077}
        loads = [("p", {"pressure_MPa": p.abc_pressure_kPa * 1e-3})]
        if p.abc_penetration_um > 0:
            loads.append(("d", {"penetration_um": p.abc_penetration_um}))
        for tag, load in loads:
            for name, (ha, hw) in surf.items():
                temps = p.temperatures_C if name == "A" else [25.0]
                for T in temps:
                    out.append((f"{name}_T{T:g}C_{tag}", dict(material=m, temperature_C=T, amplitude_um=1.0,
                                                              wavelength_um=200.0, harmonics_amplitude_um=ha,
                                                              harmonics_wavelength_um=hw, speed_mm_s=0.1, **load),
                                {"mu": pub[name] if T == 25.0 else None,
                                 "note": "A at -50 C > 3x room value; 150 C slightly above 25 C"
                                 if name == "A" else ""}))
    elif p.case == "table41":
        lamB = 100.0 / 9.0
        surf = {"A": (4.0, 100.0, [], [], 100.0), "B": (1.0, lamB, [], [], lamB),
                "A+B": (4.0, 100.0, [1.0], [lamB], 100.0)}
        names = {"storage": "epdm_fit_storage40", "joint": "epdm_fit_joint40", "tandelta": "epdm_fit_tandelta40"}
        for fit in p.fits:
            for T in p.temperatures_C:
                for k, (name, (A, lam, ha, hw, cell)) in enumerate(surf.items()):
                    key = ("tandelta" if fit == "tandelta" else "storage", int(T))
                    pubrow = TABLE41.get(key) if fit != "joint" else None
                    pubs = {"mu": pubrow[k], "h_um": pubrow[3 + k]} if pubrow else {}
                    out.append((f"{fit}_T{T:g}C_{name}",
                                dict(material=names[fit], temperature_C=T, amplitude_um=A, wavelength_um=lam,
                                     harmonics_amplitude_um=ha, harmonics_wavelength_um=hw, cell_length_um=cell,
                                     speed_mm_s=10.0, pressure_MPa=1.0), pubs))
    return out


def selected_cases(p: Params) -> list[tuple[str, dict, dict]]:
    """:func:`case_list` restricted to ``p.only`` (its labels are checked in ``Params``)."""
    cases = case_list(p)
    return [c for c in cases if c[0] in p.only] if p.only else cases


def halfspace_case(p: Params, kw: dict, pub: dict, device: str) -> tuple[dict, list]:
    """One case on the half-space solver (sine_sliding's ``simulate``): the summary entry and
    the row of the ``cases`` series."""
    from .sine_sliding import Params as SineParams
    from .sine_sliding import simulate

    lam_all = [kw["wavelength_um"]] + list(kw.get("harmonics_wavelength_um", []))
    cell = kw.get("cell_length_um") or kw["wavelength_um"]
    n, spp = _grid(p, cell, min(lam_all))
    sp = SineParams(**kw, n_points=n, steps_per_period=spp, max_periods=p.max_periods,
                    steady_tol=p.steady_tol, snapshots=0,
                    steady_state_check=p.steady_state_check and n <= 2048)
    t0 = time.perf_counter()
    s = simulate(sp, None, device=device)
    raised_from = None
    if p.steps_per_contact and 0 < s["patch_fraction"] < 1 and s["steps_per_patch_passage"] < p.steps_per_contact:
        # narrow patches (several per cell, or a glassy contact): each step would move the contact
        # edges by a large part of a patch; run the case again on enough steps (the steady-state
        # solver's answer does not depend on the marcher's steps: kept from the first run)
        raised_from, spp = spp, int(math.ceil(p.steps_per_contact / s["patch_fraction"]))
        ss = {k: v for k, v in s.items() if "steady_state_solver" in k}
        s = simulate(dataclasses.replace(sp, steps_per_period=spp, steady_state_check=False), None, device=device)
        s.update(ss)
    wall = time.perf_counter() - t0
    res = {"mu_hysteresis": s["mu_hysteresis"], "mu_total": s["mu_total"],
           "contact_fraction": s["contact_fraction"], "mean_penetration_um": s["mean_penetration_um"],
           "mean_pressure_MPa": s["mean_pressure_MPa"], "steady_state_reached": s["steady_state_reached"],
           "periods": s["periods"], "n_points": n, "steps_per_period": spp, "wall_s": wall,
           "tan_delta_main": s["tan_delta"], "storage_plane_strain_MPa": s["storage_plane_strain_MPa"],
           "power_ratio": s["power_ratio"], "contact_patches": s["contact_patches"],
           "patch_fraction": s["patch_fraction"], "steps_per_patch_passage": s["steps_per_patch_passage"],
           "steps_per_period_raised_from": raised_from}
    if "mu_steady_state_solver" in s:
        res["mu_steady_state_solver"] = s["mu_steady_state_solver"]
    res.update({f"published_{k}": v for k, v in pub.items() if v is not None and k != "note"})
    if pub.get("note"):
        res["published_note"] = pub["note"]
    row = [s["mu_hysteresis"], s["mu_total"], s["contact_fraction"], s["mean_penetration_um"],
           s["mean_pressure_MPa"], float(s["steady_state_reached"]), s["periods"], n, spp, wall]
    return res, row


def passage_fraction(hs: dict) -> float:
    """The part of the cell a point of the rubber spends in contact on one pass through a patch,
    from a half-space answer ``hs`` (:func:`halfspace_case`): the period-mean contact fraction
    for one patch per cell, the load-weighted mean patch width (``patch_fraction``) for several
    (the total contact of A+B's three patches would overstate each patch's width 2.2x)."""
    if hs.get("contact_patches", 1) > 1 and hs.get("patch_fraction"):
        return float(hs["patch_fraction"])
    return float(hs["contact_fraction"])


def run(p: Params, ctx) -> dict:
    cases = selected_cases(p)
    if p.model == "fe":
        return run_fe(p, ctx, cases)
    prog = ctx.progress(len(cases), p.case, unit="cases")
    rows, out = [], {}
    series = ctx.writer.series("cases", ["index", "mu_hysteresis", "mu_total", "contact_fraction",
                                         "mean_penetration_um", "mean_pressure_MPa", "steady", "periods",
                                         "n_points", "steps_per_period", "wall_s"])
    t_all = time.perf_counter()
    for i, (label, kw, pub) in enumerate(cases):
        res, row = halfspace_case(p, kw, pub, ctx.device)
        out[label] = res
        series.append([i] + row)
        rows.append((label, res))
        prog.update(i + 1)
    prog.close()
    _plot(ctx, p, rows)
    out["case_labels"] = [r[0] for r in rows]
    out["total_wall_s"] = time.perf_counter() - t_all
    return out


FE_CASE_COLUMNS = ["index", "mu_fe", "mu_halfspace", "contact_fraction_fe", "contact_fraction_halfspace",
                   "penetration_fe_um", "approach_halfspace_um", "mean_pressure_fe_MPa", "energy_balance_fe",
                   "newton_per_step_fe", "periods_fe", "steady_fe", "dofs_fe", "wall_fe_s", "wall_halfspace_s"]


def run_fe(p: Params, ctx, cases) -> dict:
    """model = fe: every case on the FE block (:mod:`.fe_cases`), its half-space answer beside."""
    from . import fe_cases

    prog = ctx.progress(len(cases), f"{p.case} (FE)", unit="cases")
    series = ctx.writer.series("fe_cases", FE_CASE_COLUMNS)
    steps = ctx.writer.series("fe_steps", list(fe_cases.STEP_COLUMNS))
    out, rows = {}, []
    t_all = time.perf_counter()
    height = THESIS_HEIGHT_UM[p.case]
    for i, (label, kw, pub) in enumerate(cases):
        hs, _ = halfspace_case(p, kw, pub, ctx.device)
        cf = passage_fraction(hs)
        fe = fe_cases.run_sine_case(p, kw, height, label=label, index=i, ctx=ctx, series=steps, device=ctx.device,
                                    contact_fraction=cf)
        if p.fe_mesh_check:
            coarse = dataclasses.replace(p, fe_elements_per_wavelength=max(2, p.fe_elements_per_wavelength // 2),
                                         fe_steps_per_wavelength=max(4, p.fe_steps_per_wavelength // 2))
            c = fe_cases.run_sine_case(coarse, kw, height, label=f"{label} (mesh check)", index=i, device=ctx.device,
                                       view=False, contact_fraction=cf)
            fe["mesh_check"] = fe_cases.mesh_check(fe, c)
        if p.fe_time_check:
            t = fe_cases.run_sine_case(p.time_refined(), kw, height, label=f"{label} (time check)", index=i,
                                       device=ctx.device, view=False, contact_fraction=cf)
            fe["time_check"] = fe_cases.time_check(fe, t)
        fe_cases.report_warnings(ctx, label, fe)
        res = {"model": "fe", **fe, "mu_halfspace": hs["mu_total"],
               "mu_fe_over_halfspace": fe["mu"] / hs["mu_total"] if hs["mu_total"] else None,
               "halfspace": {k: v for k, v in hs.items() if not k.startswith("published_")}}
        res.update({k: v for k, v in hs.items() if k.startswith("published_")})
        out[label] = res
        m = fe["mesh"]
        series.append([i, fe["mu"], hs["mu_total"], fe["contact_fraction"], hs["contact_fraction"],
                       fe["penetration_um"], hs["mean_penetration_um"], fe["mean_pressure_MPa"],
                       fe["energy_balance"] if fe["energy_balance"] is not None else float("nan"),
                       fe["newton_per_step"], fe["periods"], float(fe["steady_state_reached"]), m["dofs"],
                       fe["wall_s"], hs["wall_s"]])
        ctx.writer.flush()
        rows.append((label, res))
        prog.update(i + 1)
    prog.close()
    _plot(ctx, p, rows)
    out["case_labels"] = [r[0] for r in rows]
    out["model"] = "fe"
    out["total_wall_s"] = time.perf_counter() - t_all
    out["physics_added"] = ["large-strain visco-hyperelastic FE block (warptribo.fem): plane strain, bonded base, "
                            "Mooney-Rivlin x Prony, mixed u-p elements, active-set contact with the rigid sine"]
    return out


def _plot(ctx, p, rows):
    from ...plotting import figure

    with figure(ctx.plot_path("friction"), size=(max(6.0, 0.5 * len(rows)), 4.2)) as (fig, ax):
        labels = [r[0] for r in rows]
        pub = [r[1].get("published_mu", r[1].get("published_mu_total")) for r in rows]
        x = range(len(rows))
        if p.model == "fe":
            ax.bar([i - 0.27 for i in x], [r[1]["mu"] for r in rows], 0.27, label="warptribo FE (large strain)")
            ax.bar(list(x), [r[1]["mu_halfspace"] for r in rows], 0.27, label="warptribo half-space (small strain)")
            ax.bar([i + 0.27 for i in x], [v if v is not None else 0 for v in pub], 0.27, label="thesis (FE)")
        else:
            ours = [r[1]["mu_total"] for r in rows]
            ax.bar([i - 0.2 for i in x], ours, 0.4, label="warptribo (half-space, small strain)")
            ax.bar([i + 0.2 for i in x], [v if v is not None else 0 for v in pub], 0.4, label="thesis (FE)")
        ax.set_xticks(list(x)); ax.set_xticklabels(labels, rotation=60, ha="right", fontsize=7)
        ax.set_ylabel("friction coefficient"); ax.legend(fontsize=8); ax.grid(alpha=0.3, axis="y")
