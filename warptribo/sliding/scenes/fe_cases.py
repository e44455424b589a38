"""The thesis scenes on the large-strain FE block (``--set model=fe``): set-ups shared by the
sine-case family (:mod:`.sine_cases`) and the rigid cylinder (:mod:`.cylinder_rigid`).

``model = "halfspace"`` (the default) runs the scenes' small-strain half-space / bonded-layer
solvers unchanged; ``model = "fe"`` runs each case on :class:`warptribo.fem.FESliding` as the
thesis set it up (Chapter 4.3) and reports the half-space answer beside it:

* rubber: a plane-strain block bonded to a rigid base, the thesis' height (2 mm for the sines
  and the cylinder plate, 500 um for the Table 4.1 cell); glassy Mooney-Rivlin law
  (C10, C01 from E0 = 6 (C10 + C01), C01/C10 = 1/4) scaled by the scene's Prony model at the
  case's temperature, bulk modulus from ``fe_poisson`` (not relaxing);
* mesh: quadratic elements (``fe_element``), ``nx`` across the block, the top element
  ``fe_top_aspect`` times as high as wide, element heights growing by ``fe_growth`` per row
  towards the base (:func:`graded_column`);
* load: a glassy press (``fe_press_steps`` steps over 1 us, the half-space's sudden start) to
  the mean pressure, or to the penetration measured from the undeformed top where the thesis
  prescribes one (the cylinder's 0.042 mm), then sliding at constant speed period by period
  until the period mean of mu changes by less than ``fe_steady_tol``;
* outputs per case (:func:`fe_result`): mu (total horizontal over vertical contact force),
  its normal-force part, contact fraction, penetration below the undeformed top, mean
  pressure, the energy balance (dashpot dissipation + interface power over the friction power,
  and the viscous-overstress power over it; both over the last period, meaningful once the
  penetration no longer creeps: ``normal_power_ratio``, the work of the normal load on the
  penetration's creep over the friction power, says how far from that a run is), Newton
  iterations, cut-backs, gap error, mesh, wall time; every step in the series ``fe_steps``; the mesh and its deformed snapshots in the
  viewer's ``fem_mesh`` layout under ``/arrays/fe/<case>`` (:class:`MeshSnapshots`);
* ``fe_mesh_check``: the case again on a mesh half as fine (and half the steps per period),
  the relative change of mu as the mesh-convergence estimate;
* ``fe_time_check``: the case again on the same mesh with twice the steps per period
  (:meth:`SineFEOptions.time_refined`, :meth:`CylinderFEOptions.time_refined`), the relative
  change of mu as the time-step estimate (the run's own error for a first-order-or-better step).

A step that does not converge after the FE solver's step halvings raises
:class:`~warptribo.errors.SimulationError` naming the case; what was written before (the
series, the snapshots so far) stays in the results folder.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ...errors import InputError, SimulationError
from ...params import param

MODELS = ("halfspace", "fe")
PRESS_DURATION_S = 1e-6          # the glassy press (the half-space solvers' sudden start)

STEP_COLUMNS = ("case", "t_s", "s_m", "mu", "mu_h", "p_mean_Pa", "penetration_m", "contact_fraction",
                "dissipation_W_m", "viscous_power_W_m", "friction_power_W_m", "interface_power_W_m", "newton",
                "residual", "gap_error", "wall_s")


def model_param():
    return param("halfspace", choices=MODELS,
                 doc="halfspace: the small-strain half-space / layer solver (default); fe: the large-strain FE block "
                     "(warptribo.fem) set up as the thesis, with the half-space answer beside")


@dataclass(frozen=True)
class FEOptions:
    """FE parameters common to the thesis scenes (a base of their ``Params``; used when model = fe)."""

    model: str = model_param()
    fe_growth: float = param(1.25, lo=1.0, hi=2.0,
                             doc="FE: height ratio of vertically adjacent elements from the top row down to the "
                                 "bonded base (1: uniform; 1.1-1.4 typical)")
    fe_top_aspect: float = param(1.0, lo=0.25, hi=4.0, doc="FE: top element height / element width (0.25-4)")
    fe_element: str = param("q2p1", choices=("q2p1", "q1p0"),
                            doc="FE: q2p1 (9-node, discontinuous linear pressure) or q1p0 (4-node mean dilatation)")
    fe_poisson: float = param(0.4999, lo=0.45, hi=0.49999,
                              doc="FE: glassy small-strain Poisson ratio; sets the bulk modulus, which does not relax "
                                  "(0.45-0.49999)")
    fe_min_periods: int = param(2, lo=2, hi=1000, doc="FE: least sliding periods before the steady test may stop")
    fe_max_periods: int = param(8, lo=2, hi=1000,
                                doc="FE: most sliding periods before giving up on a steady state (2-1000)")
    fe_steady_tol: float = param(2e-3, lo=0.0, lo_open=True, hi=0.5,
                                 doc="FE: relative change of the period mean of mu that counts as steady")
    fe_press_steps: int = param(4, lo=1, hi=1000,
                                doc="FE: load steps of the glassy press (over 1 us) before sliding (1-1000)")
    fe_rtol: float = param(1e-9, lo=1e-13, hi=1e-4, doc="FE: Newton tolerance, force residual / force scale")
    fe_gap_tol: float = param(1e-8, lo=1e-12, hi=1e-2,
                              doc="FE: penetration of a free top node that makes it active / top element height "
                                  "(1e-12-1e-2; a larger value tolerates that much penetration at contact edges, "
                                  "the reported gap error stays below it)")
    fe_view_per_period: int = param(8, lo=0, hi=1024,
                                    doc="FE: deformed-mesh snapshots per sliding period for warptribo view (0: the "
                                        "pressed and the final state only)")
    fe_view_max: int = param(48, lo=2, hi=100000,
                             doc="FE: most mesh snapshots kept per case (beyond it every second is dropped and the "
                                 "interval doubles)")
    fe_mesh_check: bool = param(False,
                                doc="FE: rerun each case on a mesh half as fine (half the steps per period) and report "
                                    "the relative change of mu, a mesh-convergence estimate")

    fe_time_check: bool = param(False,
                                doc="FE: rerun each case on the same mesh with twice the steps per period and report "
                                    "the relative change of mu, a time-step convergence estimate")

    def check_fe(self) -> None:
        """Cross-field checks of the FE options (after ``validate``)."""
        if self.fe_min_periods > self.fe_max_periods:
            raise InputError(f"fe_min_periods: {self.fe_min_periods} must be <= fe_max_periods "
                             f"({self.fe_max_periods})")


# ------------------------------------------------------------------------------ set-ups
def graded_column(height: float, h_top: float, growth: float) -> tuple[int, float]:
    """``(ny, grading)`` of a column of element rows from the top element height ``h_top`` [m]
    growing by about ``growth`` per row down to ``height`` [m] (:class:`warptribo.fem.BlockSpec`'s
    ``grading`` = bottom / top element height; the ratio is adjusted so the rows fill the height)."""
    if not (0 < h_top <= height):
        raise InputError(f"fe_top_aspect: the top element ({h_top:.3g} m) must fit the block height {height:.3g} m")
    if growth <= 1.0 + 1e-12:
        ny = max(1, int(round(height / h_top)))
        return ny, 1.0
    from ...fem.mesh import geometric_ratio

    ny = max(2, int(math.ceil(math.log(1 + height * (growth - 1) / h_top) / math.log(growth))))
    q = geometric_ratio(height, h_top, ny, hi=growth)
    return ny, float(q ** (ny - 1))


def fe_material(prony, opts: FEOptions):
    """The FE rubber of a Prony model (already at the case's temperature)."""
    from ...fem import HyperelasticLaw, ViscoHyperelastic

    return ViscoHyperelastic.from_prony(prony, HyperelasticLaw(poisson=opts.fe_poisson))


def solver_options(opts: FEOptions):
    from ...fem import SolverOptions

    return SolverOptions(rtol=opts.fe_rtol)


def contact_options(opts: FEOptions, interface_mu: float = 0.0):
    from ...fem import ContactOptions

    return ContactOptions(interface_mu=interface_mu, gap_tol=opts.fe_gap_tol)


def coarser(opts: FEOptions, **halved):
    """``opts`` with the fields ``halved`` (name -> value) replaced, for the mesh check."""
    import dataclasses

    return dataclasses.replace(opts, **halved)


# ------------------------------------------------------------------------------ fields for the viewer
class MeshSnapshots:
    """Deformed-mesh snapshots of one FE case in the viewer's ``fem_mesh`` layout (docs/viewer.md):
    ``nodes`` (n, 2) and ``quads`` (m, 4) of the block's vertex mesh (Q2 elements: their corners),
    per snapshot ``displacement`` (n, 2) and the fields ``contact_pressure``, ``gap`` (per node, top
    nodes; 0 elsewhere), ``von_mises``, ``hydrostatic_pressure`` (Cauchy, per element, mean over
    its quadrature points) and ``dissipation_density`` (dashpot power per volume, per element).
    At most ``limit`` are kept: beyond it every second one is dropped and the interval doubles."""

    def __init__(self, fe, every: int, limit: int):
        self.fe = fe
        self.every = max(int(every), 1)
        self.limit = max(int(limit), 2)
        self.kept: list[tuple[int, dict, dict]] = []
        self.last = -1
        m = fe.model
        mesh = m.mesh
        self.nodes = np.asarray(mesh.vertices, dtype=float)
        self.quads = np.asarray(mesh.quads, dtype=np.int64)
        qp = m.quadrature_points()
        ny = fe.block.ny
        i = np.clip(np.searchsorted(mesh.x_nodes, qp[:, 0]) - 1, 0, fe.block.nx - 1)
        j = np.clip(np.searchsorted(mesh.y_nodes, qp[:, 1]) - 1, 0, ny - 1)
        self.qp_cell = i * ny + j
        self.n_cells = mesh.n_cells
        self.top = np.flatnonzero(np.abs(self.nodes[:, 1] - fe.block.height) <= 1e-9 * fe.block.height)

    def _per_cell(self, values: np.ndarray, weights: np.ndarray) -> np.ndarray:
        num = np.bincount(self.qp_cell, values * weights, minlength=self.n_cells)
        den = np.bincount(self.qp_cell, weights, minlength=self.n_cells)
        return num / np.where(den > 0, den, 1.0)

    def fields(self) -> dict:
        fe, m = self.fe, self.fe.model
        snap = fe.snapshot()
        disp = snap["vertices"] - self.nodes
        pn = np.zeros(len(self.nodes))
        gn = np.zeros(len(self.nodes))
        X = np.asarray(snap["X_top"])
        xv = self.nodes[self.top, 0]
        if fe.block.periodic:
            xv = fe.block.x0 + np.mod(xv - fe.block.x0, fe.block.width)
        pn[self.top] = np.interp(xv, X, snap["pressure"])
        gn[self.top] = np.interp(xv, X, snap["gap"])
        dvol = m.disc.dvol.numpy()
        sig = m.cauchy_stress()
        s11, s22, s33, s12 = sig[:, 0, 0], sig[:, 1, 1], sig[:, 2, 2], sig[:, 0, 1]
        vm = np.sqrt(0.5 * ((s11 - s22) ** 2 + (s22 - s33) ** 2 + (s33 - s11) ** 2) + 3 * s12 ** 2)
        hyd = -(s11 + s22 + s33) / 3.0
        diss = m.diss.numpy() if m.material.n_arms else np.zeros(dvol.size)
        return {"displacement": disp, "contact_pressure": pn, "gap": gn,
                "von_mises": self._per_cell(vm, dvol), "hydrostatic_pressure": self._per_cell(hyd, dvol),
                "dissipation_density": self._per_cell(diss / np.where(dvol > 0, dvol, 1.0), dvol)}

    def add(self, step: int, force: bool = False, **scalars) -> None:
        """Keep the current state as a snapshot if ``step`` is on the interval (or ``force``)."""
        if step == self.last:                     # already kept: only a forced label changes
            if force and self.kept and "label" in scalars:
                self.kept[-1][2]["label"] = scalars["label"]
            return
        if not (force or step % self.every == 0):
            return
        if len(self.kept) >= self.limit - 1:            # one place stays free for the final state
            self.kept = self.kept[::2]
            self.every *= 2
            if not force and step % self.every:
                return
        self.kept.append((int(step), {k: np.asarray(v, dtype=np.float32) for k, v in self.fields().items()},
                          dict(scalars)))
        self.last = int(step)

    UNITS = {"contact_pressure": ("Pa", "node"), "gap": ("m", "node"), "von_mises": ("Pa", "element"),
             "hydrostatic_pressure": ("Pa", "element"), "dissipation_density": ("W/m^3", "element")}

    def write(self, writer, group: str, label: str, attrs: dict | None = None) -> None:
        """``/arrays/GROUP`` in the ``fem_mesh`` layout (replacing what an earlier call wrote)."""
        h5 = writer.h5.require_group("arrays")
        if group in h5:
            del h5[group]
        writer.array(f"{group}/nodes", self.nodes)
        writer.array(f"{group}/quads", self.quads)
        for k, (step, fields, scalars) in enumerate(self.kept):
            for name, v in fields.items():
                units, loc = self.UNITS.get(name, ("m", "node"))
                writer.array(f"{group}/snapshots/{k}/{name}", v,
                             attrs=None if name == "displacement" else {"units": units, "location": loc})
            writer.attrs(f"{group}/snapshots/{k}", {"t_s": float(scalars.get("t_s", 0.0)), "step": step,
                                                    "label": scalars.get("label", f"step {step}"),
                                                    **{n: float(v) for n, v in scalars.items()
                                                       if n not in ("t_s", "label")}})
        writer.attrs(group, {"layout": "fem_mesh", "label": label, "snapshots": len(self.kept),
                             "every_steps": self.every, **(attrs or {})})
        writer.flush()


# ------------------------------------------------------------------------------ one FE run
@dataclass
class FERun:
    """What :func:`slide_to_steady` returns: the per-period means, the steady flag, the rows."""

    means: list
    steady: bool
    periods: int
    rows: list
    period_walls: list
    start: tuple = (0.0, 0.0)     # (t, penetration) when the sliding started


def slide_to_steady(fe, motion, period_s: float, steps_per_period: int, opts: FEOptions, *, on_step=None,
                    on_period=None, distance_period: float | None = None) -> FERun:
    """Slide ``fe`` (already pressed) period by period (``steps_per_period`` equal steps of
    ``period_s`` / ``steps_per_period``) until the period means of mu differ by less than
    ``fe_steady_tol`` (relative, floor 1e-6) after at least ``fe_min_periods`` periods, at most
    ``fe_max_periods``; ``on_step(row)`` is called after every step, ``on_period(k, means,
    wall_s)`` after every period."""
    from ...fem import period_mean

    dt = period_s / steps_per_period
    start = (fe.steps[-1].t, fe.steps[-1].penetration) if fe.steps else (0.0, 0.0)
    means, walls, rows_all = [], [], []
    steady = False
    k = 0
    for k in range(1, opts.fe_max_periods + 1):
        t0 = time.perf_counter()
        rows = []
        for _ in range(steps_per_period):
            r = fe.slide(motion, dt, 1)[-1]
            rows.append(r)
            if on_step is not None:
                on_step(r)
        walls.append(time.perf_counter() - t0)
        rows_all += rows
        means.append(period_mean(rows))
        if on_period is not None:
            on_period(k, means[-1], walls[-1])
        if k >= opts.fe_min_periods:
            a, b = means[-1]["mu"], means[-2]["mu"]
            if abs(a - b) <= opts.fe_steady_tol * max(abs(a), 1e-6):
                steady = True
                break
    return FERun(means, steady, k, rows_all, walls, start)


def run_case(fe, motion, period_s: float, steps_per_period: int, opts: FEOptions, *, label: str, index: int,
             ctx=None, series=None, view_group: str | None = None, view_label: str = "", view_attrs=None) -> dict:
    """Press, slide to steady and summarise one FE case; the steps go to ``series`` and the mesh
    snapshots to ``/arrays/VIEW_GROUP`` as the run goes. Non-convergence: SimulationError naming
    ``label`` after the snapshots so far were written."""
    t_start = time.perf_counter()
    every = max(1, steps_per_period // opts.fe_view_per_period) if opts.fe_view_per_period else 1 << 30
    snaps = MeshSnapshots(fe, every, opts.fe_view_max) if ctx is not None and view_group else None
    count = {"n": 0}
    # an FE case can take minutes: its own progress over the most steps it may take (it stops
    # earlier when the friction is steady)
    prog = (ctx.progress(opts.fe_press_steps + opts.fe_max_periods * steps_per_period, f"{label} (FE)",
                         unit="steps") if ctx is not None else None)

    def row_of(r):
        return [index, r.t, r.s, r.mu, r.mu_h, r.p_mean, r.penetration, r.contact_fraction, r.dissipation,
                r.viscous_power, r.friction_power, r.interface_power, r.newton, r.residual, r.gap_error, r.wall_time]

    def on_step(r):
        count["n"] += 1
        if prog is not None:
            prog.update(opts.fe_press_steps + count["n"], f"mu {r.mu:.4g}")
        if series is not None:
            series.append(row_of(r))
        if snaps is not None:
            snaps.add(count["n"], t_s=r.t, s_m=r.s, mu=r.mu, penetration_m=r.penetration)

    def on_period(k, m, wall_s):
        # the period means as they come: a long case shows its approach to the steady state
        if ctx is not None and not ctx.quiet:
            lead = "\n" if prog is not None and prog.tty else ""       # off the redrawn bar line
            print(f"{lead}warptribo: {period_line(label, k, m, wall_s)}", file=sys.stderr, flush=True)

    def flush():
        if snaps is not None:
            snaps.write(ctx.writer, view_group, view_label or label, view_attrs)
        elif ctx is not None:
            ctx.writer.flush()

    try:
        if prog is not None:
            prog.update(0)
        for r in fe.press(opts.fe_press_steps, PRESS_DURATION_S):
            if series is not None:
                series.append(row_of(r))
        if snaps is not None:
            snaps.add(0, force=True, t_s=fe.steps[-1].t, s_m=0.0, mu=0.0, penetration_m=fe.steps[-1].penetration,
                      label="pressed")
        run = slide_to_steady(fe, motion, period_s, steps_per_period, opts, on_step=on_step, on_period=on_period)
    except SimulationError as exc:
        flush()
        raise SimulationError(f"{label} (model=fe): {exc}") from exc
    finally:
        if prog is not None:
            prog.close()
    if snaps is not None:
        last = fe.steps[-1]
        snaps.add(count["n"], force=True, t_s=last.t, s_m=last.s, mu=last.mu, penetration_m=last.penetration,
                  label="final")
    flush()
    return fe_result(fe, run, steps_per_period, time.perf_counter() - t_start)


def energy_balance(m: dict) -> Optional[float]:
    """Dissipated power (dashpots + interface) over the friction power of one period's means
    ``m`` (1 in a steady state); None without friction power."""
    fp = m["friction_power"]
    return (m["dissipation"] + m["interface_power"]) / fp if fp > 0 else None


def period_line(label: str, k: int, m: dict, wall_s: float) -> str:
    """One line on a finished sliding period of an FE case: its mean mu, :func:`energy_balance`,
    Newton iterations per step and wall time."""
    eb = energy_balance(m)
    energy = f"{eb:.4f}" if eb is not None else "n/a"
    return (f"{label} (FE): period {k}: mean mu {m['mu']:.5g}, energy balance {energy}, "
            f"{m['newton_per_step']:.2f} Newton iterations per step, {wall_s:.0f} s")


ENERGY_WARN = 0.02      # relative miss of the energy balance that adds a warning to an FE case


def energy_warning(energy_balance: Optional[float], tol: float = ENERGY_WARN) -> Optional[str]:
    """A warning when the dissipated power of a steady period (dashpots + interface) misses the
    friction power by more than ``tol``: in a steady state they are equal, so the miss measures
    the discretisation error (mostly the time step at narrow contacts); None otherwise."""
    if energy_balance is None or abs(energy_balance - 1) <= tol:
        return None
    return (f"energy balance {energy_balance:.3f} (dissipation / friction power): off by more than "
            f"{tol:.0%}; mu may carry a time-step or mesh error of that order: rerun on more steps per "
            "period or a finer mesh to check")


def report_warnings(ctx, label: str, result: dict) -> None:
    """The warnings of one FE case on stderr (unless the run is quiet); they stay in the summary."""
    if ctx is None or ctx.quiet:
        return
    for w in result.get("warnings", []):
        print(f"warptribo: warning: {label} (FE): {w}", file=sys.stderr)


def fe_result(fe, run: FERun, steps_per_period: int, wall_s: float) -> dict:
    """The summary of one FE case (SI inside; units in the names)."""
    m = run.means[-1]
    s = fe.summary()
    fp = m["friction_power"]
    rows = run.rows[-steps_per_period:]
    t0, d0 = ((run.rows[-steps_per_period - 1].t, run.rows[-steps_per_period - 1].penetration)
              if len(run.rows) > steps_per_period else run.start)
    # work of the normal load on the creep of the penetration over the period (load control;
    # zero under a prescribed penetration): not part of the friction power
    normal_power = m["N"] * (rows[-1].penetration - d0) / (rows[-1].t - t0)
    b = fe.block
    energy = energy_balance(m)
    warnings = list(s["warnings"])
    energy_note = energy_warning(energy) if run.steady else None
    if energy_note:
        warnings.append(energy_note)
    return {
        "mu": m["mu"], "mu_h": m["mu_h"], "mu_reaction": m["mu_reaction"],
        "contact_fraction": m["contact_fraction"],
        "penetration_um": m["penetration"] * 1e6,
        "penetration_note": "lowest point of the rigid surface below the undeformed top of the block",
        "mean_pressure_MPa": m["p_mean"] * 1e-6,
        "normal_force_N_per_m": m["N"],
        "energy_balance": energy,
        "viscous_power_ratio": (m["viscous_power"] + m["interface_power"]) / fp if fp > 0 else None,
        "dissipation_W_m": m["dissipation"], "friction_power_W_m": fp, "interface_power_W_m": m["interface_power"],
        "normal_power_W_m": normal_power, "normal_power_ratio": normal_power / fp if fp > 0 else None,
        "newton_per_step": m["newton_per_step"], "newton_iterations": s["newton_iterations"],
        "newton_max": int(max(r.newton for r in rows)),
        "steps": s["steps"], "cutbacks": s["cutbacks"], "max_residual": s["max_residual"],
        "max_gap_error": s["max_gap_error"], "factorisations": s.get("factorisations"),
        "steady_state_reached": bool(run.steady), "periods": run.periods,
        "period_mu": [pm["mu"] for pm in run.means],
        "steps_per_period": steps_per_period, "wall_s": wall_s,
        "wall_last_period_s": run.period_walls[-1] if run.period_walls else None,
        "mesh": {"nx": b.nx, "ny": b.ny, "grading": b.grading, "element": b.element, "periodic": b.periodic,
                 "width_um": b.width * 1e6, "height_um": b.height * 1e6,
                 "top_element_height_um": fe.model.h_top * 1e6,
                 "element_width_um": fe.model.mesh.min_element_width * 1e6,
                 "dofs": s["dofs"], "pressure_dofs": s["pressure_dofs"]},
        "warnings": warnings,
    }


def _rel(a: float, b: float) -> float | None:
    """``a / b - 1``, None where ``b`` is zero (the relative change of a check)."""
    return a / b - 1 if b else None


def mesh_check(fine: dict, coarse: dict) -> dict:
    """The mesh-convergence estimate: the relative change of mu (and contact fraction,
    penetration) from the coarse to the fine mesh."""
    return {"mu_coarse": coarse["mu"], "mu_rel_change": _rel(fine["mu"], coarse["mu"]),
            "energy_balance_coarse": coarse["energy_balance"],
            "steps_per_period_coarse": coarse["steps_per_period"],
            "contact_fraction_coarse": coarse["contact_fraction"],
            "penetration_coarse_um": coarse["penetration_um"],
            "penetration_rel_change": _rel(fine["penetration_um"], coarse["penetration_um"]),
            "coarse_mesh": coarse["mesh"], "coarse_wall_s": coarse["wall_s"],
            "coarse_warnings": coarse["warnings"]}


def time_check(run: dict, finer: dict) -> dict:
    """The time-step estimate: the relative change of mu (energy balance, contact fraction,
    penetration beside) from the run to the same case on twice the steps per period."""
    return {"mu_2x_steps": finer["mu"], "mu_rel_change": _rel(finer["mu"], run["mu"]),
            "energy_balance_2x_steps": finer["energy_balance"],
            "steps_per_period_2x": finer["steps_per_period"],
            "contact_fraction_2x_steps": finer["contact_fraction"],
            "penetration_rel_change": _rel(finer["penetration_um"], run["penetration_um"]),
            "wall_s_2x_steps": finer["wall_s"], "warnings_2x_steps": finer["warnings"]}


# ------------------------------------------------------------------------------ the sine cases
@dataclass(frozen=True)
class SineFEOptions(FEOptions):
    """FE parameters of the sine-case family (:mod:`.sine_cases`)."""

    fe_elements_per_wavelength: int = param(32, lo=2, hi=4096,
                                            doc="FE: elements across the shortest wavelength of the surface (2-4096; "
                                                "q2p1: twice as many node intervals)")
    fe_steps_per_wavelength: int = param(32, lo=4, hi=4096,
                                         doc="FE: time steps while the surface slides one shortest wavelength "
                                             "(4-4096)")
    fe_steps_per_contact: int = param(12, lo=0, hi=4096,
                                      doc="FE: least time steps while a contact patch passes a point of the rubber; "
                                          "the steps per period are raised to it from the half-space's contact "
                                          "(its patch width for several patches per cell; 0: off; fewer than ~10 and "
                                          "the contact edges jump from node to node: energy balance off, mu drifting)")
    fe_geometry: str = param("cell", choices=("cell", "block"),
                             doc="FE: cell = one periodic cell of the case on the thesis' block height (the interior "
                                 "of a long block); block = the thesis' whole block with free sides (fe_block_width_um; "
                                 "sine_pressures, sine_interface, sine_amplitude)")
    fe_block_width_um: float = param(4000.0, lo=1.0, hi=1e6, units="um",
                                     doc="FE, fe_geometry = block: width of the block (thesis: 4 mm)")
    fe_height_um: Optional[float] = param(None, lo=1.0, hi=1e6, units="um",
                                          doc="FE: block height (None: the thesis' - 2 mm for the sines, 500 um for "
                                              "the Table 4.1 cell)")

    def time_refined(self):
        """The same options on twice the steps per period (``fe_time_check``): both the steps per
        wavelength and the least steps per contact passage doubled."""
        import dataclasses

        return dataclasses.replace(self, fe_steps_per_wavelength=2 * self.fe_steps_per_wavelength,
                                   fe_steps_per_contact=2 * self.fe_steps_per_contact)


def sine_block(opts: SineFEOptions, cell: float, lam_min: float, height: float):
    """The :class:`warptribo.fem.BlockSpec` of a sine case: the periodic cell ``cell`` [m] wide or
    the whole block (``fe_geometry``), ``fe_elements_per_wavelength`` elements per shortest
    wavelength ``lam_min`` [m], the graded column down to ``height`` [m]."""
    from ...fem import BlockSpec

    periodic = opts.fe_geometry == "cell"
    width = cell if periodic else opts.fe_block_width_um * 1e-6
    nx = max(2, int(round(opts.fe_elements_per_wavelength * width / lam_min)))
    ny, grading = graded_column(height, opts.fe_top_aspect * width / nx, opts.fe_growth)
    return BlockSpec(width=width, height=height, nx=nx, ny=ny, grading=grading, periodic=periodic,
                     element=opts.fe_element)


def steps_per_period(opts: SineFEOptions, cell: float, lam_min: float, contact_fraction: Optional[float]) -> int:
    """Time steps per period of a sine case: ``fe_steps_per_wavelength`` per shortest wavelength
    ``lam_min`` over the cell ``cell`` [m], raised so that a contact patch (``contact_fraction`` of
    the cell wide, e.g. from the half-space's answer of the same case:
    :func:`.sine_cases.passage_fraction`) passes a point of the rubber in at least
    ``fe_steps_per_contact`` steps."""
    spp = max(4, int(round(opts.fe_steps_per_wavelength * cell / lam_min)))
    if opts.fe_steps_per_contact and contact_fraction and 0 < contact_fraction < 1:
        spp = max(spp, int(math.ceil(opts.fe_steps_per_contact / contact_fraction)))
    return spp


def run_sine_case(opts: SineFEOptions, kw: dict, thesis_height_um: float, *, label: str, index: int = 0, ctx=None,
                  series=None, device: str = "cpu", view: bool = True,
                  contact_fraction: Optional[float] = None) -> dict:
    """One sine case (``kw``: the :class:`.sine_sliding.Params` fields of the case) on the FE block;
    ``contact_fraction``: the expected one (the half-space's), for :func:`steps_per_period`."""
    from ...fem import FESliding, SineSurface
    from ...fitting.catalogue import resolve_material
    from ...motion import Motion

    if kw.get("penetration_um") is not None:
        raise InputError("model: the FE sine cases are load-controlled (pressure_MPa); a penetration from the mean "
                         "deformed surface has no FE counterpart")
    prony = resolve_material(kw["material"], kw.get("temperature_C"))
    comps = [(kw["amplitude_um"] * 1e-6, kw["wavelength_um"] * 1e-6)] + \
        [(a * 1e-6, w * 1e-6) for a, w in zip(kw.get("harmonics_amplitude_um", []),
                                              kw.get("harmonics_wavelength_um", []))]
    lam_min = min(w for _, w in comps)
    cell = (kw.get("cell_length_um") or kw["wavelength_um"]) * 1e-6
    height = (opts.fe_height_um if opts.fe_height_um is not None else thesis_height_um) * 1e-6
    block = sine_block(opts, cell, lam_min, height)
    spp = steps_per_period(opts, cell, lam_min, contact_fraction)
    v = kw["speed_mm_s"] * 1e-3
    pressure = kw.get("pressure_MPa")
    pressure = (0.5 if pressure is None else pressure) * 1e6
    fe = FESliding(block, fe_material(prony, opts), SineSurface(comps), pressure=pressure,
                   contact=contact_options(opts, kw.get("interface_mu", 0.0)), solver=solver_options(opts),
                   device=device)
    desc = " + ".join(f"{a * 1e6:g} x {w * 1e6:g} um" for a, w in comps)
    res = run_case(fe, Motion(speed=v), cell / v, spp, opts, label=label, index=index, ctx=ctx, series=series,
                   view_group=f"fe/{label}" if view else None,
                   view_label=f"{label}: sine {desc}, {pressure * 1e-6:g} MPa, {v * 1e3:g} mm/s",
                   view_attrs={"case": label, "period_s": cell / v})
    res.update({"material_terms": prony.n_terms, "geometry": opts.fe_geometry})
    return res


# ------------------------------------------------------------------------------ the rigid cylinder
THESIS_PLATE_UM = 2000.0          # the thesis' rubber plate under the cylinder (bottom fixed)


@dataclass(frozen=True)
class CylinderFEOptions(FEOptions):
    """FE parameters of the rigid cylinder on the plate (:mod:`.cylinder_rigid`)."""

    fe_elements_per_halfwidth: int = param(12, lo=2, hi=1024,
                                           doc="FE: elements across the contact half-width a in the fine zone "
                                               "(penetration control: a = sqrt(2 R d - d^2); load control: the "
                                               "half-space's at that speed) (2-1024)")
    fe_steps_per_halfwidth: int = param(12, lo=2, hi=4096,
                                        doc="FE: time steps while the cylinder slides one half-width a (2-4096)")
    fe_block_width_um: float = param(8000.0, lo=100.0, hi=1e6, units="um",
                                     doc="FE: width of the plate, free sides (4 plate thicknesses by default)")
    fe_side_grading: float = param(30.0, lo=1.0, hi=1e4,
                                   doc="FE: element width at the plate's sides / in the fine zone (1-1e4)")
    fe_side_cells_max: int = param(96, lo=1, hi=100000,
                                   doc="FE: most element columns on each side of the fine zone; where "
                                       "fe_side_grading would need more (a contact much narrower than the plate), "
                                       "the side cells grow faster, still starting at the fine zone's width")

    def time_refined(self):
        """The same options on twice the steps per half-width (``fe_time_check``)."""
        import dataclasses

        return dataclasses.replace(self, fe_steps_per_halfwidth=2 * self.fe_steps_per_halfwidth)


def cylinder_halfwidth(radius: float, penetration: float, height: float) -> float:
    """The geometric contact half-width ``a = sqrt(2 R d - d^2)`` [m] of the circle pressed ``d``
    below the undeformed top; InputError naming ``penetration_um`` when it does not fit."""
    if not (0 < penetration < min(radius, height)):
        raise InputError(f"penetration_um: {penetration * 1e6:g} um must lie between 0 and the radius "
                         f"({radius * 1e6:g} um) and the plate thickness ({height * 1e6:g} um)")
    return math.sqrt(2 * radius * penetration - penetration ** 2)


def cylinder_path(opts: CylinderFEOptions, a: float):
    """``(slide, fine)`` [m] for the contact half-width ``a`` [m]: the sliding path
    (``fe_max_periods`` periods of 2 a) and the fine zone (path + 4 a); InputError naming the
    field when the plate is too narrow for them (checked before a run)."""
    slide = opts.fe_max_periods * 2 * a
    W = opts.fe_block_width_um * 1e-6
    wf = slide + 4 * a
    if wf >= 0.9 * W:
        raise InputError(f"fe_block_width_um: {W * 1e6:g} um is too narrow for the sliding path and the contact "
                         f"({wf * 1e6:.4g} um); allowed: > {wf / 0.9 * 1e6:.4g} um (or fewer fe_max_periods)")
    return slide, wf


def side_grading_for(side: float, h: float, n: int) -> float:
    """Outermost / first cell width ratio ``q^(n-1)`` of ``n`` cells in geometric progression
    (ratio ``q`` per cell) that fill ``side`` [m] starting with a cell of width ``h`` [m]:
    ``side = h (q^n - 1) / (q - 1)`` (:func:`warptribo.fem.mesh.geometric_ratio`; 1 when ``n h >= side``)."""
    from ...fem.mesh import geometric_ratio

    if n <= 1 or n * h >= side:
        return 1.0
    return float(geometric_ratio(side, h, n) ** (n - 1))


def cylinder_block(opts: CylinderFEOptions, a: float, height: float):
    """``(BlockSpec, slide)``: the plate with a uniform fine zone around its centre that holds
    the whole sliding path (``fe_max_periods`` periods of 2 a) plus 2 a on either side, graded
    towards the free sides (from about the fine width to ``fe_side_grading`` times it, in at most
    ``fe_side_cells_max`` columns per side), ``fe_elements_per_halfwidth`` elements per ``a`` [m]
    in the fine zone; ``slide`` the path [m]."""
    from ...fem import BlockSpec

    slide, wf = cylinder_path(opts, a)
    W = opts.fe_block_width_um * 1e-6
    h = a / opts.fe_elements_per_halfwidth
    n_f = max(2, int(round(wf / h)))
    h = wf / n_f
    side = (W - wf) / 2
    g = opts.fe_side_grading
    n_s = max(1, int(round(side / h))) if g <= 1 else 1
    if g > 1:                                    # side cells from about h to g h
        best = None
        for n in range(1, 100000):
            q = g ** (1.0 / max(n - 1, 1))
            first = side * (q - 1) / (q ** n - 1) if q > 1 else side / n
            err = abs(math.log(first / h))
            if best is None or err < best[0]:
                best = (err, n)
            if first < h:
                break
        n_s = best[1]
        if n_s > opts.fe_side_cells_max:
            n_s = opts.fe_side_cells_max
            g = side_grading_for(side, h, n_s)
    nx = n_f + 2 * n_s
    ny, grading = graded_column(height, opts.fe_top_aspect * h, opts.fe_growth)
    block = BlockSpec(width=W, height=height, nx=nx, ny=ny, grading=grading, periodic=False,
                      x_grading=max(g, 1.0) if nx >= 3 else 1.0, x_fine_fraction=wf / W, element=opts.fe_element)
    return block, slide


def run_cylinder_speed(opts: CylinderFEOptions, prony, radius: float, height: float, speed: float, *,
                       penetration: Optional[float] = None, load: Optional[float] = None,
                       halfwidth: Optional[float] = None, label: str, index: int = 0, ctx=None, series=None,
                       device: str = "cpu", view: bool = True) -> dict:
    """The rigid cylinder slid over the plate at ``speed`` [m/s] on the FE block under one of two
    loadings: the ``penetration`` [m] below the undeformed top held (the thesis' loading; the mesh
    and the period from the geometric half-width a = sqrt(2 R d - d^2)), or the normal ``load``
    [N/m] held (the half-space presets' loading; penetration an unknown; mesh and period from the
    expected contact half-width ``halfwidth`` [m], e.g. the half-space's at that speed). A period
    is 2 a of sliding; the cylinder starts ``slide / 2`` left of the plate's centre."""
    from ...fem import CylinderSurface, FESliding
    from ...motion import Motion

    if (penetration is None) == (load is None):
        raise InputError("penetration_um: give exactly one of a penetration and a load for the FE cylinder")
    if load is None:
        a = cylinder_halfwidth(radius, penetration, height)
    elif halfwidth and halfwidth > 0 and load > 0:
        a = float(halfwidth)
    else:
        raise InputError("halfwidth_relaxed_um: load control needs a positive load and contact half-width")
    block, slide = cylinder_block(opts, a, height)
    control = {"penetration": penetration} if load is None else {"pressure": load / block.width}
    x_start = block.x0 + block.width / 2 - slide / 2
    spp = max(2, 2 * opts.fe_steps_per_halfwidth)
    fe = FESliding(block, fe_material(prony, opts), CylinderSurface(radius, center=x_start), **control,
                   contact=contact_options(opts), solver=solver_options(opts), device=device)
    res = run_case(fe, Motion(speed=speed), 2 * a / speed, spp, opts, label=label, index=index, ctx=ctx,
                   series=series, view_group=f"fe/{label}" if view else None,
                   view_label=f"cylinder R = {radius * 1e3:g} mm, "
                              + (f"d = {penetration * 1e6:g} um, " if load is None else f"{load:.4g} N/m, ")
                              + f"{speed * 1e3:.3g} mm/s",
                   view_attrs={"case": label, "period_s": 2 * a / speed})
    res.update({("geometric_halfwidth_um" if load is None else "mesh_halfwidth_um"): a * 1e6,
                "control": "penetration" if load is None else "load", "slide_um": slide * 1e6,
                "contact_halfwidth_um": res["contact_fraction"] * block.width / 2 * 1e6})
    return res
