"""Scene `ball_reciprocating`: a rigid ball reciprocating over a viscoelastic half-space
(3-D contact), hysteresis friction vs peak speed, with the Greenwood–Tabor cross-check.

Thesis case (REFERENCE.md §2, Tables 4.2/4.3): steel ball d = 2 mm on an EPDM plate
10 x 4 x 2 mm (fixed bottom), stroke amplitude A = 0.3 mm with sinusoidal speed, six cycles,
F_n = 100 mN, v_max = 0.01 ... 100 mm/s; excitation f = v_max / (2 pi A).

Model (stated substitutes): the plate is a half-space, periodic over a cell ``cell_x_um`` x
``cell_y_um`` (the images of the ball are a cell away: the stroke plus the contact fit inside,
and the images' pressure fields change the contact by O((a/L)^2)); the ball is the parabolic
cap -r^2/(2R), evaluated exactly at each position (``shape_fn``), the motion
s(t) = A sin(v_max t / A). Friction: the mean of mu_h over the last cycle where
|v| > v_max / 2 (the thesis' mu_hysteresis are means of the reaction-force ratio). Contact
radius: sqrt(contact area / pi); approach: crest below the mean surface of the cell (not the
thesis' penetration of a 2 mm plate). Greenwood–Tabor: mu_GT = (3/16) tan(delta) a / R with our
contact radius, tan delta at the thesis' excitation w = v_max / A.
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
    material: str = param("epdm_fit_storage40")
    temperature_C: Optional[float] = param(25.0, lo=-273.15, lo_open=True, units="C")
    poisson: float = param(0.5, lo=-1.0, hi=0.5, lo_open=True)
    radius_um: float = param(1000.0, lo=0.0, lo_open=True, units="um")
    force_mN: float = param(100.0, lo=0.0, lo_open=True, units="mN")
    amplitude_um: float = param(300.0, lo=0.0, lo_open=True, units="um")
    vmax_mm_s: list[float] = param([0.01, 0.1, 1.0, 10.0, 100.0], lo=0.0, lo_open=True, units="mm/s")
    cycles: int = param(3, lo=1, hi=100)
    cell_x_um: float = param(2000.0, lo=0.0, lo_open=True, units="um")
    cell_y_um: float = param(1000.0, lo=0.0, lo_open=True, units="um")
    nx: int = param(128, lo=8)
    ny: int = param(64, lo=2)
    steps_per_cycle: int = param(256, lo=8)

    def __post_init__(self):
        validate(self)
        if self.nx % 2 or self.ny % 2:
            raise InputError("nx: nx and ny must be even")
        if self.cell_x_um < 2 * self.amplitude_um + 400.0:
            raise InputError("cell_x_um: must exceed the stroke (2 x amplitude_um) by at least 400 um")


def ball_shape(X, Y, R, Lx):
    """s -> (h, dh/dx) of the parabolic cap centred at x = s, wrapped into the periodic cell."""
    def fn(s):
        dxp = (X - s + Lx / 2) % Lx - Lx / 2
        return -(dxp ** 2 + Y ** 2) / (2 * R), -dxp / R
    return fn


def run(p: Params, ctx) -> dict:
    from ..plotting import figure
    from .sliding import Motion, SlidingContact, SolverOptions
    from .sliding_scene import resolve_material
    from .viscoelastic_reference import greenwood_tabor_ball

    m = resolve_material(p.material, p.temperature_C)
    R = p.radius_um * 1e-6
    Lx, Ly = p.cell_x_um * 1e-6, p.cell_y_um * 1e-6
    A = p.amplitude_um * 1e-6
    x = np.arange(p.nx) * Lx / p.nx - Lx / 2
    y = np.arange(p.ny) * Ly / p.ny - Ly / 2
    X, Y = np.meshgrid(x, y)
    fn = ball_shape(X, Y, R, Lx)
    h0, _ = fn(0.0)
    F = p.force_mN * 1e-3
    pm = F / (Lx * Ly)
    series = ctx.writer.series("speeds", ["vmax_m_s", "mu_hysteresis", "contact_radius_m", "penetration_m",
                                          "tan_delta", "mu_greenwood_tabor", "wall_s"])
    out = {"cell": f"{p.cell_x_um:g} x {p.cell_y_um:g} um, {p.nx} x {p.ny} points", "dx_um": p.cell_x_um / p.nx}
    labels = []
    prog = ctx.progress(len(p.vmax_mm_s), "ball", unit="speeds")
    for k, vmm in enumerate(p.vmax_mm_s):
        v = vmm * 1e-3
        T = 2 * math.pi * A / v
        t0 = time.perf_counter()
        sc = SlidingContact(m, h0, Lx, width=Ly, dt=T / p.steps_per_cycle,
                            motion=Motion("reciprocating", v, amplitude=A), poisson=p.poisson, pressure=pm,
                            options=SolverOptions(max_iter=20000), shape_fn=fn, device=ctx.device)
        sc.start()
        rows = [sc.step() for _ in range(p.cycles * p.steps_per_cycle)]
        last = rows[-p.steps_per_cycle:]
        sel = [r for r in last if abs(r.v) > 0.5 * v]
        mu = float(np.mean([r.mu_hysteresis for r in sel]))
        a = float(np.sqrt(np.mean([r.contact_fraction for r in sel]) * Lx * Ly / math.pi))
        D = float(np.mean([r.penetration for r in sel]))
        w = v / A
        td = float(m.tan_delta(w))
        mu_gt = 3.0 / 16.0 * td * a / R
        pc = F / (math.pi * a * a)
        Es = abs(complex(m.plane_strain(w, p.poisson)))
        wall = time.perf_counter() - t0
        lab = f"v{vmm:g}mm_s"
        labels.append(lab)
        out[lab] = {"mu_hysteresis": mu, "contact_radius_um": a * 1e6, "penetration_um": D * 1e6,
                    "tan_delta": td, "mu_greenwood_tabor": mu_gt,
                    "mu_greenwood_tabor_pressure_form": greenwood_tabor_ball(pc, Es, td),
                    "ratio_to_greenwood_tabor": mu / mu_gt if mu_gt > 0 else None, "wall_s": wall,
                    "excitation_Hz": w / (2 * math.pi)}
        series.append([v, mu, a, D, td, mu_gt, wall])
        prog.update(k + 1)
    prog.close()
    with figure(ctx.plot_path("mu_vs_vmax")) as (fig, ax):
        ax.semilogx(p.vmax_mm_s, [out[l]["mu_hysteresis"] for l in labels], "bo-", label="time-marching (3-D)")
        ax.semilogx(p.vmax_mm_s, [out[l]["mu_greenwood_tabor"] for l in labels], "r^--",
                    label="Greenwood-Tabor, alpha = tan delta")
        ax.set_xlabel("v_max [mm/s]"); ax.set_ylabel("hysteresis friction"); ax.grid(alpha=0.3); ax.legend()
    out["speed_labels"] = labels
    return out
