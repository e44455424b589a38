"""Benchmark: time per sliding period of the FE block (warptribo.fem) vs mesh size, each
with its error against the mesh-converged friction coefficient.

Case: the thesis' Table 4.1 cell for surface A (Chapter 4.3.5): a one-wavelength periodic
cell (lambda = 100 um, A = 4 um, 500 um high, bonded at the bottom), mean pressure 1 MPa,
10 mm/s, 25 C; the synthetic EPDM-like rubber of warptribo.materials (the thesis' measured
EPDM is not available) with 2 Prony terms per decade (49 arms; the thesis used 40), glassy
Mooney-Rivlin C10, C01 from E0 with C01/C10 = 1/4, nu = 0.4999, Q2/P1 elements. The mesh:
nx elements across the cell, the element height at the top equal to the element width,
growing geometrically (ratio about 1.25) to the bottom.

For each nx the block is pressed (glassy), slid until the period mean of mu changes by less
than --steady-tol (at most --max-periods), and the row reports: dofs, wall time of the last
period, Newton iterations per step, mu, contact fraction, penetration, the energy balance
(dashpot dissipation / friction power - 1, and the same with the viscous-overstress power)
and the error of mu against the Richardson extrapolation of the two finest meshes (observed
order from the three finest; the finest mesh's own row then shows the extrapolation's
estimate of its error; ``--dt-check`` adds the finest mesh on twice the steps per period, the
time-step error). When mu is not monotone in the mesh, no order is claimed and the
finest mesh's error is estimated by its difference from the next coarser one.

Measured on this CPU (2 cores, no other job running; nx = 32 / 64 / 128, 4352 / 10240 /
23552 dofs): 5.3 / 15.2 / 58 s per period, mu 0.015827 / 0.015660 / 0.015699 (not
monotone; nx = 64 differs by 0.25 % and nx = 32 by 0.82 % from nx = 128), 5.0 / 5.0 / 7.0
Newton iterations per step; under 5 minutes for ``--nx 32 64 128``. The time step
(``--dt-check``): nx = 64 on 32 / 64 / 128 steps per period gives mu
0.015660 / 0.015686 / 0.015704 (15.2 / 20.2 / 47 s per period), so its 32-step value lies
0.28 % below the 128-step one; nx = 32 on 32 / 64 steps gives 0.015827 / 0.015580 (its
contact, 16 % of the cell, passes a point in 5 steps at 32 steps per period). Energy balance
(dashpot / viscous overstress) at nx = 64: +3.9 % / -4.3 % on 32 steps, +1.3 % / -1.3 % on 64,
+0.43 % / -0.41 % on 128.

Measured on one NVIDIA H100 80GB (warp-lang 1.20.1; ``--device cuda --nx 32 64 128
--max-periods 3``: element kernels on the GPU, SuperLU on the host): 6.28 / 16.63 / 53.06 s
per period, the same mu, contact and penetration to six digits; that host's CPU alone
(``--device cpu``) 6.52 / 17.14 / 59.22 s. The host factorisation is most of a period on the
GPU too (docs/fem.md, Speed), so the GPU gains 3-10 % and nx = 64 stays above 10 s.

    python bench/fem.py                    # nx = 16 32 64 (a few minutes on this CPU)
    python bench/fem.py --nx 16 32 64 128  # adds the 0.4 um node spacing
    python bench/fem.py --nx 32 --dt-check # and nx = 32 on 64 steps: the time-step error
    python bench/fem.py --device cuda                 # element kernels on the GPU, SuperLU on its host
    python bench/fem.py --device cuda --solver layered   # element kernels and the layered LU on the GPU
    python bench/fem.py --device cuda --solver warp   # the device path (warp.fem + warp.sparse)
    python bench/fem.py --compare cuda               # the device path against the CPU reference

``--compare DEVICE`` runs a small sine case (press, a few sliding steps) with the default
CPU path (element assembly, SuperLU) and with the warp path on DEVICE and prints the largest
differences of mu and penetration and the wall time per step of each. Measured on one NVIDIA
H100 80GB (warp-lang 1.20.1; the CPU row on that machine's host; both include the first-use
kernel compilation): mu and penetration agree to 1.3e-14 / 1.0e-13, 2.7 s per step on the GPU
(19,020 Krylov iterations in 30 Newton iterations) against 0.62 s on the host. ``--device cuda
--solver warp`` on the bench case (nu = 0.4999) stops: the diagonally preconditioned CG reaches
a relative residual of 0.12 in 50,000 iterations (bench/fem_device_solvers.py times the GPU
direct solvers instead).

Prints a table; never a pass/fail test.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from warptribo.fem import (BlockSpec, FESliding, HyperelasticLaw, Motion, SineSurface, SolverOptions,  # noqa: E402
                           ViscoHyperelastic, period_mean)
from warptribo.materials import epdm_like  # noqa: E402
from warptribo.sliding.scenes.fe_cases import graded_column  # noqa: E402

LAM, AMP, HEIGHT, P, V = 100e-6, 4e-6, 500e-6, 1e6, 10e-3


def vertical_mesh(h_top: float, height: float = HEIGHT, ratio: float = 1.25) -> tuple[int, float]:
    """(ny, grading) with the top element height h_top and a growth ratio near ``ratio``."""
    return graded_column(height, h_top, ratio)


def run(nx: int, args, steps_per_period: int | None = None) -> dict:
    mat = ViscoHyperelastic.from_prony(epdm_like(terms_per_decade=2), HyperelasticLaw(poisson=0.4999))
    ny, grading = vertical_mesh(LAM / nx)
    block = BlockSpec(width=LAM, height=HEIGHT, nx=nx, ny=ny, grading=grading, periodic=True)
    opts = SolverOptions(linear_solver=args.solver, reuse_factorisation=args.reuse)
    fe = FESliding(block, mat, SineSurface([(AMP, LAM)]), pressure=P, solver=opts, device=args.device)
    fe.press(args.press_steps, 1e-6)
    T = LAM / V
    means, walls = [], []
    for k in range(args.max_periods):
        t0 = time.perf_counter()
        rows = fe.slide(Motion(speed=V), T, steps_per_period or args.steps_per_period)
        walls.append(time.perf_counter() - t0)
        means.append(period_mean(rows))
        if k >= 1 and abs(means[-1]["mu"] - means[-2]["mu"]) <= args.steady_tol * abs(means[-1]["mu"]):
            break
    m = means[-1]
    s = fe.summary()
    lin = fe.model.linear
    solver = fe.model.linear_choice
    if hasattr(lin, "timing") and s["factorisations"]:
        solver += (f" ({1e3 * lin.timing['factor'] / s['factorisations']:.1f} ms per factorisation, "
                   f"{s['fallbacks']} to SuperLU)")
    return {"nx": nx, "ny": ny, "dofs": s["dofs"], "wall": walls[-1], "periods": len(means), "solver": solver,
            "newton": m["newton_per_step"], "mu": m["mu"], "cf": m["contact_fraction"], "pen": m["penetration"],
            "energy": m["dissipation"] / m["friction_power"] - 1,
            "energy_visc": m["viscous_power"] / m["friction_power"] - 1, "steady": len(means) < args.max_periods}


def compare(device: str, nu: float) -> None:
    """The warp (device) path against the CPU reference on a small case."""
    from warptribo.materials import standard_solid

    lam, A = 100e-6, 0.5e-6
    v = lam / (2 * math.pi * 5.58e-3)
    out = {}
    for name, dev, opts in (("cpu/scipy", "cpu", SolverOptions()),
                            (f"{device}/warp", device, SolverOptions(linear_solver="warp", krylov_rtol=1e-12))):
        mat = ViscoHyperelastic.from_prony(standard_solid(), HyperelasticLaw(poisson=nu))
        block = BlockSpec(width=lam, height=lam, nx=16, ny=6, grading=6.0, periodic=True)
        fe = FESliding(block, mat, SineSurface([(A, lam)]), pressure=0.05e6, solver=opts, device=dev)
        t0 = time.perf_counter()
        rows = fe.press(2, 1e-6) + fe.slide(Motion(speed=v), lam / v / 4, 4)
        wall = time.perf_counter() - t0
        out[name] = rows
        s = fe.summary()
        print(f"  {name:12s} {wall / len(rows):7.3f} s/step  newton {s['newton_iterations']}  "
              f"krylov {s['krylov_iterations']}  mu {rows[-1].mu:.8f}  penetration {rows[-1].penetration:.6e}",
              flush=True)
    a, b = out.values()
    dmu = max(abs(x.mu - y.mu) for x, y in zip(a, b))
    dpen = max(abs(x.penetration / y.penetration - 1) for x, y in zip(a, b))
    print(f"  largest difference: mu {dmu:.2e}, penetration {dpen:.2e} (relative)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nx", type=int, nargs="+", default=[16, 32, 64])
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--solver", choices=("auto", "scipy", "layered", "warp"), default="auto")
    ap.add_argument("--reuse", action="store_true", help="reuse the LU factorisation as GMRES preconditioner")
    ap.add_argument("--steps-per-period", type=int, default=32)
    ap.add_argument("--press-steps", type=int, default=6)
    ap.add_argument("--max-periods", type=int, default=5)
    ap.add_argument("--steady-tol", type=float, default=2e-3)
    ap.add_argument("--dt-check", action="store_true",
                    help="also run the finest mesh on twice the steps per period: the time-step error of mu")
    ap.add_argument("--compare", metavar="DEVICE", default=None,
                    help="only compare the warp path on DEVICE with the CPU reference (small case)")
    ap.add_argument("--nu", type=float, default=0.45, help="Poisson ratio of the --compare case")
    args = ap.parse_args(argv)
    if args.compare:
        print(f"warp path on {args.compare} vs CPU (scipy), nu = {args.nu}")
        compare(args.compare, args.nu)
        return 0
    rows = []
    print(f"Table 4.1 cell A (lambda {LAM * 1e6:g} um, A {AMP * 1e6:g} um, {P / 1e6:g} MPa, {V * 1e3:g} mm/s), "
          f"EPDM-like 49 arms, Q2/P1, {args.steps_per_period} steps/period, device {args.device}")
    for nx in sorted(args.nx):
        r = run(nx, args)
        rows.append(r)
        print(f"  nx {r['nx']:4d} ny {r['ny']:3d}  dofs {r['dofs']:7d}  {r['wall']:8.2f} s/period  "
              f"{r['newton']:4.1f} Newton/step  mu {r['mu']:.6f}  contact {r['cf']:.4f}  "
              f"penetration {r['pen'] * 1e6:.4f} um  energy dashpot {r['energy']:+.2e} viscous {r['energy_visc']:+.2e}"
              f"  periods {r['periods']}"
              f"{'' if r['steady'] else ' (not steady)'}  solver {r['solver']}", flush=True)
    mu = np.array([r["mu"] for r in rows])
    if len(rows) >= 3 and (mu[-3] - mu[-2]) * (mu[-2] - mu[-1]) <= 0:
        print("mu is not monotone in the mesh (not yet asymptotic): no observed order; the error of the finest "
              f"mesh is taken as its difference from the next coarser one, {abs(mu[-1] / mu[-2] - 1):.3%}")
        for r in rows:
            print(f"  nx {r['nx']:4d}: mu {r['mu']:.6f} ({r['mu'] / mu[-1] - 1:+.3%} from the finest), "
                  f"{r['wall']:.2f} s per period")
    elif len(rows) >= 3:
        order = math.log(abs(mu[-3] - mu[-2]) / abs(mu[-2] - mu[-1])) / math.log(rows[-2]["nx"] / rows[-3]["nx"])
        r_ = rows[-1]["nx"] / rows[-2]["nx"]
        mu_inf = mu[-1] + (mu[-1] - mu[-2]) / (r_ ** order - 1)
        print(f"observed order of mu {order:.2f}; Richardson-extrapolated mu {mu_inf:.6f}")
        for r in rows:
            print(f"  nx {r['nx']:4d}: error of mu {r['mu'] / mu_inf - 1:+.3%}, {r['wall']:.2f} s per period")
    if args.dt_check:
        r1 = rows[-1]
        r2 = run(r1["nx"], args, 2 * args.steps_per_period)
        print(f"time step: nx {r1['nx']} on {2 * args.steps_per_period} steps/period: mu {r2['mu']:.6f} "
              f"({r1['mu'] / r2['mu'] - 1:+.3%} for {args.steps_per_period} steps), energy dashpot "
              f"{r2['energy']:+.2e} viscous {r2['energy_visc']:+.2e}, {r2['wall']:.2f} s per period"
              f"{'' if r2['steady'] else ' (not steady)'}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
