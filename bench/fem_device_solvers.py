"""Benchmark: sparse direct solves of the FE block's Newton matrix on the host (SuperLU, as
warptribo.fem.linsolve.ScipySolver factorises it) and on a CUDA GPU (CuPy's
``cupyx.scipy.sparse.linalg.spsolve`` and ``factorized``, and ``spilu``; warptribo's layered LU
on both), speed and error.

The matrices are the tangents of bench/fem.py's case (the Table 4.1 cell A, 1 MPa, 10 mm/s,
EPDM-like 49 arms, nu = 0.4999, Q2/P1): pressed in 6 steps and slid two steps of 1/32 period,
the last matrix the solver was given (condensed and reduced; symmetric to round-off). Each row
prints the wall time of one solve (the third of three calls, so that CuPy's set-up is not
counted) and the relative residual ||A x - b|| / ||b|| for the first right-hand side of that
Newton step (its error measure).

Measured on one NVIDIA H100 80GB HBM3 (CuPy 14.2, CUDA runtime 13.2; SuperLU on the same
machine's CPU), nx = 64 / 128 (10,240 / 23,552 unknowns, 318,538 / 735,438 nonzeros):
SuperLU 0.120 / 0.223 s (residual 2.9e-14 / 1.4e-13), cupy spsolve 0.60 / 1.63 s (5.2e-14 /
2.3e-13), cupy factorized 0.85 / 2.12 s (9.3e-14 / 5.6e-13); cupy spilu takes 0.73 s at
nx = 64 and stops with "Factor is exactly singular" at nx = 128. On these 2-D cells the GPU
direct solvers are 5-10x slower than SuperLU on the host. That is why warptribo.fem has its own
GPU direct solver, the layered LU (warptribo.fem.layered_lu: block-tridiagonal LU over the
mesh layers with dense cuSOLVER/cuBLAS blocks through CuPy); its rows here ("layered LU cupy",
and "layered LU host" with LAPACK) time one factorisation, the solve and the host residual check.
On this CPU (one BLAS thread, beside another FE job) at nx = 32 / 64: SuperLU 0.015 / 0.052 s,
the layered LU on LAPACK 0.051 / 0.392 s (18 levels of up to 256 / 21 of up to 512 unknowns;
residuals 2e-14 / 1.5e-13): on a CPU it is 3-8x slower than SuperLU and only the GPU backend is
meant to be used.

    python bench/fem_device_solvers.py                      # build the matrices, host + CuPy (if present)
    python bench/fem_device_solvers.py --save-npz DIR       # also keep them (K64.npz, K128.npz)
    python bench/fem_device_solvers.py --from-npz DIR       # a machine with CuPy but no warp-lang

Prints a table; never a pass/fail test.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))


def build(nx: int):
    """The last Newton matrix and right-hand side of bench/fem.py's case after 6 press steps
    and 2 sliding steps of 1/32 period."""
    import fem as case
    from warptribo.fem import linsolve

    saved = {}
    orig = linsolve.ScipySolver.solve

    def solve(self, A, b):
        saved["A"], saved["b"] = A.tocsr(), np.asarray(b)
        return orig(self, A, b)

    linsolve.ScipySolver.solve = solve
    try:
        mat = case.ViscoHyperelastic.from_prony(case.epdm_like(terms_per_decade=2),
                                                case.HyperelasticLaw(poisson=0.4999))
        ny, grading = case.vertical_mesh(case.LAM / nx)
        block = case.BlockSpec(width=case.LAM, height=case.HEIGHT, nx=nx, ny=ny, grading=grading, periodic=True)
        fe = case.FESliding(block, mat, case.SineSurface([(case.AMP, case.LAM)]), pressure=case.P,
                            solver=case.SolverOptions(), device="cpu")
        fe.press(6, 1e-6)
        fe.slide(case.Motion(speed=case.V), 2 * case.LAM / case.V / 32, 2)
    finally:
        linsolve.ScipySolver.solve = orig
    b = saved["b"]
    return saved["A"], (b[:, 0] if b.ndim == 2 else b), fe.model._red_y


def host(A, b) -> tuple[float, float]:
    """SuperLU with ScipySolver's options (their copy where warptribo cannot be imported: a
    machine without warp-lang, ``--from-npz``)."""
    try:
        from warptribo.fem.linsolve import ScipySolver

        kw = ScipySolver.ORDERINGS["MMD_AT_PLUS_A"]
    except ImportError:
        kw = {"permc_spec": "MMD_AT_PLUS_A", "diag_pivot_thresh": 1e-6, "options": {"SymmetricMode": True}}
    t = time.perf_counter()
    lu = sla.splu(A.tocsc(), **kw)
    t = time.perf_counter() - t
    x = lu.solve(b)
    return t, float(np.linalg.norm(A @ x - b) / np.linalg.norm(b))


def layered(A, b, key, backend: str) -> tuple[float, float, str]:
    """warptribo.fem.layered_lu on ``backend``: (seconds of the third factorisation + solve,
    relative residual, level sizes)."""
    from warptribo.fem.layered_lu import LayeredLU

    s = LayeredLU(key, backend=backend)
    for _ in range(3):
        t = time.perf_counter()
        x = s.solve(A, b)
        t = time.perf_counter() - t
    sz = s.structure.sizes
    return t, float(np.linalg.norm(A @ x - b) / np.linalg.norm(b)), f"{sz.size} levels of up to {sz.max()}"


def device_rows(A, b, key=None) -> list[str]:
    try:
        import cupy as cp
        import cupyx.scipy.sparse as csp
        import cupyx.scipy.sparse.linalg as cla
    except ImportError:
        return ["  CuPy not installed: no GPU rows"]
    try:
        Ad, bd = csp.csr_matrix(A), cp.asarray(b)
    except Exception as exc:  # no CUDA device
        return [f"  CuPy present but no usable GPU: {type(exc).__name__}: {str(exc)[:120]}"]
    nb = float(np.linalg.norm(b))
    out = []
    for name, f in (("cupy spsolve", lambda: cla.spsolve(Ad, bd)),
                    ("cupy factorized", lambda: cla.factorized(Ad)(bd))):
        try:
            for _ in range(3):
                cp.cuda.Device().synchronize()
                t = time.perf_counter()
                xd = f()
                cp.cuda.Device().synchronize()
                t = time.perf_counter() - t
            out.append(f"  {name:16s} {t:8.3f} s   residual {float(cp.linalg.norm(Ad @ xd - bd)) / nb:.1e}")
        except Exception as exc:
            out.append(f"  {name:16s} failed: {type(exc).__name__}: {str(exc)[:160]}")
    if key is not None:
        try:
            t, r, lv = layered(A, b, key, "cupy")
            out.append(f"  {'layered LU cupy':16s} {t:8.3f} s   residual {r:.1e}   ({lv}; factorisation, solve "
                       "and the host residual check)")
        except Exception as exc:
            out.append(f"  {'layered LU cupy':16s} failed: {type(exc).__name__}: {str(exc)[:160]}")
    try:
        t = time.perf_counter()
        cla.spilu(Ad)
        out.append(f"  {'cupy spilu':16s} {time.perf_counter() - t:8.3f} s   (incomplete factor only)")
    except Exception as exc:
        out.append(f"  {'cupy spilu':16s} failed: {type(exc).__name__}: {str(exc)[:160]}")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nx", type=int, nargs="+", default=[64, 128])
    ap.add_argument("--save-npz", metavar="DIR", default=None)
    ap.add_argument("--from-npz", metavar="DIR", default=None)
    args = ap.parse_args(argv)
    for nx in args.nx:
        if args.from_npz:
            z = np.load(Path(args.from_npz) / f"K{nx}.npz")
            A = sp.csr_matrix((z["data"], z["indices"], z["indptr"]), shape=tuple(z["shape"]))
            b = z["b"][:, 0] if z["b"].ndim == 2 else z["b"]
            key = z["y"] if "y" in z else None
        else:
            A, b, key = build(nx)
            if args.save_npz:
                Path(args.save_npz).mkdir(parents=True, exist_ok=True)
                np.savez_compressed(Path(args.save_npz) / f"K{nx}.npz", data=A.data, indices=A.indices,
                                    indptr=A.indptr, shape=A.shape, b=b, y=key)
        t, r = host(A, b)
        print(f"nx {nx}: {A.shape[0]} unknowns, {A.nnz} nonzeros, asymmetry "
              f"{abs(A - A.T).max() / abs(A).max():.1e}", flush=True)
        print(f"  {'host SuperLU':16s} {t:8.3f} s   residual {r:.1e}", flush=True)
        if key is not None:
            try:
                t, r, lv = layered(A, b, key, "numpy")
                print(f"  {'layered LU host':16s} {t:8.3f} s   residual {r:.1e}   ({lv}; LAPACK)", flush=True)
            except ImportError:
                pass
        for line in device_rows(A, b, key):
            print(line, flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
