"""Linear solves of the condensed, reduced Newton systems.

* ``scipy`` (CPU): SuperLU (``scipy.sparse.linalg.splu``; the column ordering, minimum
  degree on ``A^T + A`` or COLAMD, is the faster of the two on the first factorisation). With ``reuse`` the last factorisation is kept and used as the
  preconditioner of GMRES for the next systems (later Newton iterations, later steps:
  the tangent changes little from one to the next); the matrix is refactorised only when
  GMRES needs more than ``max_krylov`` iterations. A fresh factorisation is an exact solve.
* ``warp`` (any Warp device, meant for CUDA): the matrices stay ``warp.sparse`` BSR
  matrices; BiCGSTAB (non-symmetric: friction, load control) or CG from
  ``warp.optim.linear`` with a block-Jacobi (diagonal) preconditioner. Iterative solvers
  converge slowly for nearly incompressible rubber (the condensed ``K/G`` term dominates);
  the scipy path is the reference.
* ``layered`` (:mod:`.layered_lu`, CuPy on CUDA, LAPACK on the CPU): a direct
  block-tridiagonal LU over the mesh layers with dense blocks, the GPU's direct solver.

All report their counts (``LinearStats``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from ..errors import SimulationError


def bsr_to_scipy(A) -> sp.csr_matrix:
    """A ``warp.sparse`` BSR matrix as a scipy CSR matrix (host copy)."""
    nnz = int(A.nnz_sync()) if hasattr(A, "nnz_sync") else int(A.nnz)
    bs = tuple(A.block_shape)
    vals = A.values.numpy()[:nnz].reshape((nnz,) + bs)
    cols = A.columns.numpy()[:nnz]
    offs = A.offsets.numpy()[:A.nrow + 1]
    return sp.bsr_matrix((vals, cols, offs), shape=(A.nrow * bs[0], A.ncol * bs[1])).tocsr()


@dataclass
class LinearStats:
    factorisations: int = 0
    solves: int = 0
    krylov_iterations: int = 0
    refinements: int = 0      # iterative refinements with the same factors (layered LU)
    fallbacks: int = 0        # systems handed to SuperLU after the layered LU missed its residual

    def as_dict(self) -> dict:
        return {"factorisations": self.factorisations, "linear_solves": self.solves,
                "krylov_iterations": self.krylov_iterations, "refinements": self.refinements,
                "fallbacks": self.fallbacks}


class ScipySolver:
    """SuperLU, optionally reused as a GMRES preconditioner."""

    def __init__(self, reuse: bool = True, max_krylov: int = 8, rtol: float = 1e-11):
        self.reuse = reuse
        self.max_krylov = max_krylov
        self.rtol = rtol
        self.lu = None
        self.ordering = None
        self.stats = LinearStats()

    # Minimum degree on A + A^T in SuperLU's symmetric mode with diagonal pivots (threshold 1e-6:
    # off-diagonal only for a vanishing diagonal). The condensed Q2/P1 tangents are symmetric
    # without friction and nearly so with it, and definite away from instabilities, so diagonal
    # pivots are what a Cholesky would take. A 1 % threshold is as fast on a glassy block, but on
    # a relaxed near-incompressible one (bulk / shear modulus ~1e6: the cylinder at 5e-6 mm/s,
    # 24,896 dofs) it pivots off the diagonal: 10x the fill, 47x the time (5.1 s vs 0.11 s per
    # factorisation) and a 200x larger residual of a test solve (4.3e-6 vs 2.2e-8)
    # (bench/fem_pivot.py).
    ORDERINGS = {"MMD_AT_PLUS_A": {"permc_spec": "MMD_AT_PLUS_A", "diag_pivot_thresh": 1e-6,
                                   "options": {"SymmetricMode": True}},
                 "COLAMD": {"permc_spec": "COLAMD"}}

    def _factor(self, A):
        Ac = A.tocsc()
        try:
            if self.ordering is None:
                # the first factorisation tries both orderings and keeps the faster one (minimum
                # degree on A + A^T wins on small meshes, COLAMD on larger periodic cells)
                best = None
                for name, kw in self.ORDERINGS.items():
                    t0 = time.perf_counter()
                    lu = sla.splu(Ac, **kw)
                    dt = time.perf_counter() - t0
                    self.stats.factorisations += 1
                    if best is None or dt < best[0]:
                        best = (dt, name, lu)
                _, self.ordering, self.lu = best
                return
            self.lu = sla.splu(Ac, **self.ORDERINGS[self.ordering])
        except RuntimeError as exc:  # singular
            raise SimulationError(f"linear solve: the tangent matrix is singular ({exc}); "
                                  "is the block held (bottom bonded, a load and a contact)?") from exc
        self.stats.factorisations += 1

    def solve(self, A: sp.csr_matrix, B: np.ndarray) -> np.ndarray:
        """Solve ``A X = B`` (B: (n,) or (n, k))."""
        B = np.asarray(B, dtype=float)
        self.stats.solves += 1
        if self.reuse and self.lu is not None and self.lu.shape == A.shape:
            M = sla.LinearOperator(A.shape, matvec=self.lu.solve)
            cols = B.reshape(B.shape[0], -1)
            out = np.empty_like(cols)
            ok = True
            for k in range(cols.shape[1]):
                b = cols[:, k]
                nb = np.linalg.norm(b)
                if nb == 0:
                    out[:, k] = 0.0
                    continue
                count = [0]

                def cb(_):
                    count[0] += 1

                x, info = sla.gmres(A, b, x0=self.lu.solve(b), rtol=self.rtol, atol=0.0, restart=self.max_krylov,
                                    maxiter=1, M=M, callback=cb, callback_type="pr_norm")
                self.stats.krylov_iterations += count[0]
                if info != 0 or np.linalg.norm(A @ x - b) > 10 * self.rtol * nb:
                    ok = False
                    break
                out[:, k] = x
            if ok:
                return out.reshape(B.shape)
        self._factor(A)
        return self.lu.solve(B)

    def reset(self) -> None:
        self.lu = None


class WarpSolver:
    """``warp.optim.linear`` Krylov solvers on the model's device (CG for symmetric systems,
    BiCGSTAB otherwise), diagonal preconditioner."""

    def __init__(self, device, rtol: float = 1e-10, max_iter: int = 50000):
        self.device = device
        self.rtol = rtol
        self.max_iter = max_iter
        self.stats = LinearStats()

    def solve(self, A, B: np.ndarray, symmetric: bool = False) -> np.ndarray:
        """Solve with the warp BSR matrix ``A`` (scalar blocks); ``B`` host (n,) or (n, k)."""
        from ..warp_util import warp

        wp = warp()
        from warp.optim import linear as wl

        B = np.asarray(B, dtype=float)
        cols = B.reshape(B.shape[0], -1)
        out = np.empty_like(cols)
        M = wl.preconditioner(A, ptype="diag")
        for k in range(cols.shape[1]):
            b = wp.array(cols[:, k], dtype=wp.float64, device=self.device)
            x = wp.zeros_like(b)
            nb = float(np.linalg.norm(cols[:, k]))
            if nb == 0:
                out[:, k] = 0.0
                continue
            solver = wl.cg if symmetric else wl.bicgstab
            it, res, atol = solver(A, b, x, tol=self.rtol, maxiter=self.max_iter, M=M, check_every=10)
            it = int(it.numpy()[0]) if hasattr(it, "numpy") else int(it)
            res = float(res.numpy()[0]) if hasattr(res, "numpy") else float(res)
            self.stats.krylov_iterations += it
            self.stats.solves += 1
            if not np.isfinite(res) or res > 10 * max(float(atol), self.rtol * nb):
                raise SimulationError(f"linear solve: {'CG' if symmetric else 'BiCGSTAB'} reached residual "
                                      f"{res:.3e} (target {self.rtol * nb:.3e}) after {it} iterations; "
                                      "use linear_solver='scipy' or a smaller Poisson ratio")
            out[:, k] = x.numpy()
        return out.reshape(B.shape)

    def reset(self) -> None:
        pass
