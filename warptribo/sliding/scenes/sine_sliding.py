"""Scene `sine_sliding`: a rigid (multi-scale) sinusoidal surface slides at constant speed
over a smooth viscoelastic half-space in plane strain until the friction is steady.

Contract::

    warptribo run sine_sliding --set material=FILE.json --set poisson=NU --set amplitude_um=A \\
        --set wavelength_um=L --set speed_mm_s=V --set pressure_MPa=P      (or penetration_um=D)

``material`` is a material JSON file or a built-in name (:data:`BUILTIN_MATERIALS`);
``temperature_C`` (optional) moves it along its shift law. Extra harmonics
(``harmonics_amplitude_um``/``harmonics_wavelength_um``) are added to the main sine; the
periodic cell is ``cell_length_um`` long (default: the main wavelength) and must hold a whole
number of every wavelength. The penetration is the approach of the highest crest below the
mean level of the deformed rubber surface (a half-space has no other finite datum); it
cannot exceed the crest height above the mean profile (full contact).

``summary.json``: ``mu_hysteresis`` (mean of the last period), ``mu_total`` (with the
interface coefficient), ``contact_fraction`` (fraction of grid points loaded, and
``contact_fraction_refined`` with sub-grid edges), ``mean_penetration_um``,
``mean_pressure_MPa``, ``steady_state_reached``, ``ramp_periods`` (``--set ramp_periods=N``: start from rest and reach
the speed after N periods, then slide until steady), ``discretisation`` (points, spacing, steps
per period, time step, CG iterations, residual), the excitation frequency and moduli of the
main wavelength, the full-contact closed form where it applies, the independent
steady-state solver's friction (``mu_steady_state_solver``) and the energy balance
(``power_ratio`` = dashpot dissipation / friction power over the last period).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ...errors import InputError
from ...fitting.catalogue import BUILTIN_MATERIALS, resolve_material
from ...params import param, validate
from .field_snapshots import SlidingSnapshots, budget_param, every_param


@dataclass(frozen=True)
class Params:
    material: str = param("standard_solid", doc="material JSON file or built-in name")
    temperature_C: Optional[float] = param(None, lo=-273.15, lo_open=True, units="C",
                                           doc="temperature (default: the material's reference)")
    poisson: float = param(0.5, lo=-1.0, hi=0.5, lo_open=True,
                           doc="Poisson's ratio nu of the viscoelastic half-space (plane strain)")
    amplitude_um: float = param(1.0, lo=0.0, lo_open=True, units="um", doc="main sine amplitude")
    wavelength_um: float = param(200.0, lo=0.0, lo_open=True, units="um", doc="main sine wavelength")
    harmonics_amplitude_um: list[float] = param([], lo=0.0, units="um", doc="extra sines: amplitudes")
    harmonics_wavelength_um: list[float] = param([], lo=0.0, lo_open=True, units="um",
                                                 doc="extra sines: wavelengths")
    cell_length_um: Optional[float] = param(None, lo=0.0, lo_open=True, units="um",
                                            doc="periodic cell (default: the main wavelength)")
    speed_mm_s: float = param(1.0, lo=0.0, lo_open=True, units="mm/s", doc="sliding speed v of the rigid surface")
    pressure_MPa: Optional[float] = param(None, lo=0.0, lo_open=True, units="MPa",
                                          doc="mean pressure (default 0.5 MPa when no penetration is given)")
    penetration_um: Optional[float] = param(None, lo=0.0, units="um",
                                            doc="approach of the highest crest below the mean rubber surface")
    interface_mu: float = param(0.0, lo=0.0, hi=10.0, hi_open=True, doc="interface Coulomb coefficient")
    n_points: int = param(1024, lo=16, hi=1 << 20, doc="grid points per cell (even)")
    steps_per_period: int = param(128, lo=4, hi=1 << 20, doc="time steps per sliding period (cell/speed)")
    min_periods: int = param(2, lo=2, hi=10000,
                             doc="least sliding periods (cell / speed) before the steady-state test may stop the run")
    max_periods: int = param(40, lo=2, hi=100000,
                             doc="most sliding periods (cell / speed) before giving up on a steady state")
    steady_tol: float = param(1e-3, lo=0.0, lo_open=True, hi=1.0,
                              doc="relative change of the period-mean friction that counts as steady")
    cg_tol: float = param(1e-8, lo=0.0, lo_open=True, hi=1e-2,
                          doc="relative pressure change at which the per-step CG contact solve stops")
    cg_max_iter: int = param(2000, lo=1, doc="CG iterations allowed per time step")
    snapshots: int = param(8, lo=0, hi=1000, doc="pressure snapshots per sliding period, every period (/arrays/pressure_snapshots_Pa, plot)")
    start: str = param("instant", choices=("instant", "relaxed"),
                       doc="load applied suddenly before sliding (glassy) or after a long dwell (relaxed)")
    ramp_periods: float = param(0.0, lo=0.0, hi=1e4,
                                doc="accelerate from rest to speed_mm_s over this many periods (cell/speed) "
                                    "before the steady-state periods; 0: constant speed from the start")
    steady_state_check: bool = param(True, doc="also run the independent steady-state solver (n_points <= 4096)")
    view_every_steps: int = every_param()
    view_budget_MB: float = budget_param()

    def __post_init__(self):
        validate(self)
        if self.n_points % 2:
            raise InputError(f"n_points: {self.n_points} must be even")
        if len(self.harmonics_amplitude_um) != len(self.harmonics_wavelength_um):
            raise InputError("harmonics_amplitude_um: needs as many entries as harmonics_wavelength_um")
        if self.pressure_MPa is not None and self.penetration_um is not None:
            raise InputError("penetration_um: give either pressure_MPa or penetration_um, not both")
        if self.min_periods > self.max_periods:
            raise InputError("min_periods: must be <= max_periods")
        ramp_steps = self.ramp_periods * self.steps_per_period
        if abs(ramp_steps - round(ramp_steps)) > 1e-9 * max(1.0, ramp_steps):
            raise InputError(f"ramp_periods: {self.ramp_periods:g} periods of {self.steps_per_period} steps is "
                             f"not a whole number of steps; allowed: multiples of 1/steps_per_period")
        L = self.cell_um
        for name, lam in [("wavelength_um", self.wavelength_um)] + \
                [(f"harmonics_wavelength_um[{k}]", w) for k, w in enumerate(self.harmonics_wavelength_um)]:
            q = L / lam
            if abs(q - round(q)) > 1e-6 * max(1.0, q):
                raise InputError(f"{name}: {lam:g} um does not divide the cell of {L:g} um into whole periods")
        if self.penetration_um is not None:
            crest = self.crest_height_um()
            if self.penetration_um >= crest * (1 - 1e-9):
                raise InputError(f"penetration_um: {self.penetration_um:g} um reaches full contact (crest "
                                 f"{crest:.6g} um above the mean profile); a half-space cannot be pushed further "
                                 f"- prescribe pressure_MPa instead or a smaller penetration")

    @property
    def cell_um(self) -> float:
        return self.cell_length_um if self.cell_length_um is not None else self.wavelength_um

    def components(self) -> list[tuple[float, float]]:
        """(amplitude, wavelength) pairs in metres."""
        return [(self.amplitude_um * 1e-6, self.wavelength_um * 1e-6)] + \
            [(a * 1e-6, w * 1e-6) for a, w in zip(self.harmonics_amplitude_um, self.harmonics_wavelength_um)]

    def heights(self, n: int | None = None) -> np.ndarray:
        from ...surfaces import sine_sum

        n = n or self.n_points
        L = self.cell_um * 1e-6
        return sine_sum(np.arange(n) * L / n, self.components())

    def crest_height_um(self) -> float:
        return float(self.heights(max(self.n_points, 4096)).max()) * 1e6


def simulate(p: Params, ctx=None, device: str = "cpu", quiet_series: bool = False) -> dict:
    """Run the sliding described by ``p``; returns the summary dict (SI inside, units in names).
    With ``ctx`` the series, arrays and plots are written to the results folder."""
    from .. import reference as vr
    from ..marcher import (Motion, SlidingContact, SolverOptions, contact_patches, patch_fraction,
                           refined_contact_fraction, run_to_steady)
    from ..steady_state import steady_state

    device = ctx.device if ctx is not None else device
    material = resolve_material(p.material, p.temperature_C)
    L = p.cell_um * 1e-6
    v = p.speed_mm_s * 1e-3
    h = p.heights()
    T = L / v
    dt = T / p.steps_per_period
    pressure = None
    penetration = None
    if p.penetration_um is not None:
        penetration = p.penetration_um * 1e-6
    else:
        pressure = (p.pressure_MPa if p.pressure_MPa is not None else 0.5) * 1e6
    motion = Motion("ramp", v, ramp_time=p.ramp_periods * T) if p.ramp_periods > 0 else Motion("constant", v)
    ramp_steps = int(round(p.ramp_periods * p.steps_per_period))
    sc = SlidingContact(material, h, L, dt=dt, motion=motion, poisson=p.poisson,
                        pressure=pressure, penetration=penetration, interface_mu=p.interface_mu,
                        options=SolverOptions(tol=p.cg_tol, max_iter=p.cg_max_iter), start=p.start,
                        device=device)
    series = ctx.writer.series("steps", list(sc_columns())) if ctx is not None else None
    snaps = SlidingSnapshots(sc, p.view_every_steps, p.view_budget_MB, p.steps_per_period) if ctx is not None else None
    prog = ctx.progress(ramp_steps + p.max_periods * p.steps_per_period, "sine_sliding", unit="steps") if ctx else None
    counter = {"n": 0}

    def on_step(r):
        if series is not None:
            series.append(r.row())
            snaps.on_step(r)
        counter["n"] += 1
        if prog is not None and counter["n"] % max(1, p.steps_per_period // 4) == 0:
            prog.update(counter["n"])

    run = run_to_steady(sc, p.steps_per_period, p.min_periods, p.max_periods, p.steady_tol, on_step,
                        p.snapshots)
    if prog is not None:
        prog.close()
    st = run.steady
    lam = p.wavelength_um * 1e-6
    w = 2 * math.pi * v / lam
    Es = complex(material.plane_strain(w, p.poisson))
    p_mean = st["p_mean"]
    p_last = sc.pressure()
    patch_frac = patch_fraction(p_last)
    out = {
        "mu_hysteresis": st["mu_hysteresis"],
        "mu_total": st["mu_total"],
        "mu_hysteresis_force_ratio": st["mu_hysteresis_force_ratio"],
        "contact_fraction": st["contact_fraction"],
        "contact_fraction_refined": refined_contact_fraction(p_last),
        "contact_patches": len(contact_patches(p_last)),
        "patch_fraction": patch_frac,
        "steps_per_patch_passage": patch_frac * p.steps_per_period,
        "mean_penetration_um": st["penetration"] * 1e6,
        "mean_pressure_MPa": p_mean * 1e-6,
        "steady_state_reached": bool(run.steady_state_reached),
        "periods": run.periods,
        "ramp_periods": p.ramp_periods,
        "control": sc.control,
        "power_friction_W_m2": st["power_friction"],
        "power_dissipated_W_m2": st["power_dissipated"],
        "power_ratio": st["power_dissipated"] / st["power_friction"] if st["power_friction"] > 0 else None,
        "excitation_rad_s": w,
        "storage_plane_strain_MPa": Es.real * 1e-6,
        "loss_plane_strain_MPa": Es.imag * 1e-6,
        "tan_delta": Es.imag / Es.real,
        "material_terms": material.n_terms,
        "solve_time_s": run.wall_time_s,
        "discretisation": {"n_points": p.n_points, "dx_um": p.cell_um / p.n_points,
                           "steps_per_period": p.steps_per_period, "dt_s": dt, "cell_length_um": p.cell_um,
                           "cg_iterations_mean": st["cg_iterations"], "residual_max": st["residual_max"],
                           "steps": sc.steps, "method": "exponential integrator + Polonsky-Keer CG, FFT"},
    }
    if not p.harmonics_amplitude_um and p.cell_um == p.wavelength_um:
        full_min = vr.full_contact_min_pressure(p.amplitude_um * 1e-6, lam, Es)
        out["full_contact_min_pressure_MPa"] = full_min * 1e-6
        if p_mean >= full_min:
            out["mu_full_contact_closed_form"] = vr.full_contact_mu(p.amplitude_um * 1e-6, lam, p_mean, Es.imag)
    if p.steady_state_check and p.n_points <= 4096:
        ss = steady_state(material, h, L, v, poisson=p.poisson, pressure=pressure, penetration=penetration)
        out["mu_steady_state_solver"] = ss.mu_hysteresis
        out["contact_fraction_steady_state_solver"] = ss.contact_fraction
        out["penetration_steady_state_solver_um"] = ss.penetration * 1e6
        out["mean_pressure_steady_state_solver_MPa"] = ss.p_mean * 1e-6
        out["steady_vs_marching_rel_diff"] = (st["mu_hysteresis"] / ss.mu_hysteresis - 1
                                              if ss.mu_hysteresis != 0 else None)
    if ctx is not None:
        _write(ctx, p, sc, run, h, L)
        snaps.write(ctx.writer, "snapshots", label=f"sine {p.amplitude_um:g} x {p.wavelength_um:g} um, "
                    f"{p.speed_mm_s:g} mm/s", x_m=np.arange(sc.n) * L / sc.n, period_s=T,
                    mu_steady=st["mu_hysteresis"], steady_state_reached=bool(run.steady_state_reached))
        ctx.writer.flush()
    return out


def sc_columns():
    from ..marcher import StepResult

    return StepResult.COLUMNS


def _write(ctx, p, sc, run, h, L):
    from ...plotting import figure

    x = np.arange(sc.n) * L / sc.n
    ctx.writer.array("x_m", x)
    ctx.writer.array("profile_m", h)
    if run.snapshots:
        ctx.writer.array("pressure_snapshots_Pa", np.array([s[2] for s in run.snapshots]),
                         attrs={"t_s": [s[0] for s in run.snapshots], "s_m": [s[1] for s in run.snapshots],
                                "note": "rubber-frame grid x_m; indenter shifted by s_m"})
    cols = ["period", "mu_hysteresis", "mu_total", "contact_fraction", "penetration", "p_mean",
            "power_friction", "power_dissipated"]
    ctx.writer.array("period_means", np.array([[m[c] for c in cols] for m in run.period_means]),
                     attrs={"columns": cols})
    t = np.array([r.t for r in run.steps])
    mu = np.array([r.mu_hysteresis for r in run.steps])
    with figure(ctx.plot_path("friction_vs_time")) as (fig, ax):
        ax.plot(t, mu, "b-", lw=1)
        ax.set_xlabel("time [s]"); ax.set_ylabel("hysteresis friction coefficient")
        ax.grid(alpha=0.3)
    if run.snapshots:
        with figure(ctx.plot_path("pressure_snapshots")) as (fig, ax):
            for (ts, s, pr) in run.snapshots:
                xi = ((x - s) % L) * 1e6
                o = np.argsort(xi)
                ax.plot(xi[o], pr[o] * 1e-6, lw=0.8)
            ax.set_xlabel("position on the indenter xi [um]"); ax.set_ylabel("pressure [MPa]")
            ax.grid(alpha=0.3)
    ctx.writer.flush()


def run(params: Params, ctx) -> dict:
    return simulate(params, ctx)
