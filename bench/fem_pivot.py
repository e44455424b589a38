"""Benchmark: SuperLU's diagonal pivot threshold on the FE block's Newton matrices, speed
and error.

The FE solver (warptribo.fem.linsolve.ScipySolver) factorises the condensed, reduced tangent
with minimum degree on A + A^T in symmetric mode; SuperLU takes the diagonal pivot unless it is
below ``threshold`` times the largest entry of its column. This script runs two states, takes
the last tangent the solver factorised, factorises it again with each threshold and prints the
fill (nnz of L + U), the factorisation time and the relative residual ||A x - b|| / ||b|| of a
solve with a random right-hand side (its error measure), and |x - x_ref| / |x_ref| against the
solve of the smallest threshold:

* ``glassy``: the Table 4.1 cell (bench/fem.py's case, nx = 32) pressed and slid one step at
  10 mm/s: the rubber is near its glassy modulus;
* ``relaxed``: the rigid cylinder R = 0.25 mm pressed 42 um into the 2 mm plate
  (cylinder_rigid -p thesis_layer --set model=fe, 8 elements per contact half-width) and slid one
  step at 5e-6 mm/s: the shear modulus has relaxed about 144x, the bulk modulus has not
  (bulk / shear ~ 1e6).

Measured on this CPU (2 cores, another job on the second core), thresholds 0.1 / 0.01 / 1e-3 /
1e-6: glassy, 4352 dofs: fill 0.77 / 0.48 / 0.48 / 0.48 M, 0.033 / 0.020 / 0.016 / 0.019 s,
residual 4.6e-8 / 3.7e-8 / 3.7e-8 / 3.7e-8; relaxed, 24,896 dofs: fill 37.6 / 24.0 / 2.40 /
2.40 M, 10.7 / 5.1 / 0.13 / 0.11 s, residual 2.9e-7 / 4.3e-6 / 2.2e-8 / 2.2e-8 (31 s in all).
The solver uses 1e-6.

    python bench/fem_pivot.py                  # both states (about 30 s)
    python bench/fem_pivot.py --states glassy  # one

Prints a table; never a pass/fail test.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import scipy.sparse.linalg as sla

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import warptribo.fem.linsolve as L  # noqa: E402

THRESHOLDS = (0.1, 0.01, 1e-3, 1e-6)


class Capture:
    """Wraps splu to keep the last matrix the FE solver factorised."""

    def __init__(self):
        self.A = None
        self.orig = L.sla.splu

    def __call__(self, A, **kw):
        self.A = A
        return self.orig(A, **kw)


def table41_state():
    """bench/fem.py's Table 4.1 A cell at nx = 32, pressed and slid one step at 10 mm/s."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_fem", Path(__file__).with_name("fem.py"))
    bf = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bf)
    mat = bf.ViscoHyperelastic.from_prony(bf.epdm_like(terms_per_decade=2), bf.HyperelasticLaw(poisson=0.4999))
    ny, grading = bf.vertical_mesh(bf.LAM / 32)
    block = bf.BlockSpec(width=bf.LAM, height=bf.HEIGHT, nx=32, ny=ny, grading=grading, periodic=True)
    fe = bf.FESliding(block, mat, bf.SineSurface([(bf.AMP, bf.LAM)]), pressure=bf.P)
    fe.press(4, 1e-6)
    fe.slide(bf.Motion(speed=bf.V), bf.LAM / bf.V / 32, 1)


def cylinder_state():
    """The thesis' cylinder on the 2 mm plate at 5e-6 mm/s, pressed and slid one step."""
    from warptribo.fem import CylinderSurface, FESliding
    from warptribo.fitting.catalogue import resolve_material
    from warptribo.motion import Motion
    from warptribo.sliding.scenes import fe_cases
    from warptribo.sliding.scenes.cylinder_rigid import Params

    p = Params(layer_thickness_um=2000.0, penetration_um=42.0, cell_length_um=16000.0, model="fe",
               fe_elements_per_halfwidth=8, fe_steps_per_halfwidth=8)
    m = resolve_material(p.material, p.temperature_C)
    R, H, D, v = 250e-6, 2e-3, 42e-6, 5e-9
    a = fe_cases.cylinder_halfwidth(R, D, H)
    block, slide = fe_cases.cylinder_block(p, a, H)
    fe = FESliding(block, fe_cases.fe_material(m, p), CylinderSurface(R, center=block.x0 + block.width / 2 - slide / 2),
                   penetration=D, contact=fe_cases.contact_options(p), solver=fe_cases.solver_options(p))
    fe.press(p.fe_press_steps, fe_cases.PRESS_DURATION_S)
    fe.slide(Motion(speed=v), 2 * a / v / 16, 1)


STATES = {"glassy": table41_state, "relaxed": cylinder_state}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--states", nargs="+", choices=sorted(STATES), default=["glassy", "relaxed"])
    args = ap.parse_args(argv)
    print("| state | dofs | threshold | fill nnz(L+U) | factorisation [s] | residual | x vs smallest threshold |")
    print("|---|---|---|---|---|---|---|")
    for name in args.states:
        cap = Capture()
        L.sla.splu = cap
        try:
            t0 = time.perf_counter()
            STATES[name]()
            setup = time.perf_counter() - t0
        finally:
            L.sla.splu = cap.orig
        A = cap.A.tocsc()
        b = np.random.default_rng(0).standard_normal(A.shape[0])
        rows, xs = [], {}
        for th in THRESHOLDS:
            t0 = time.perf_counter()
            lu = sla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=th, options={"SymmetricMode": True})
            dt = time.perf_counter() - t0
            x = lu.solve(b)
            xs[th] = x
            rows.append((th, lu.L.nnz + lu.U.nnz, dt, np.linalg.norm(A @ x - b) / np.linalg.norm(b)))
        ref = xs[THRESHOLDS[-1]]
        for th, fill, dt, res in rows:
            dx = np.linalg.norm(xs[th] - ref) / np.linalg.norm(ref)
            print(f"| {name} | {A.shape[0]} | {th:g} | {fill / 1e6:.2f} M | {dt:.3f} | {res:.1e} | {dx:.1e} |")
        print(f"({name}: state reached in {setup:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
