"""Block-tridiagonal LU over the level sets of the matrix graph: the direct solver of the FE
block's Newton systems on a CUDA GPU (CuPy), with a NumPy/SciPy backend for the CPU tests.

Why: the sparse direct solvers CuPy offers (``cupyx.scipy.sparse.linalg.spsolve``,
``factorized``) are 5-10x slower on these 2-D cells than SuperLU on the host
(bench/fem_device_solvers.py), and the diagonally preconditioned Krylov solvers of
``warp.optim.linear`` do not converge for nu -> 1/2. The FE block is a structured strip, so
its unknowns fall into layers (node rows) that couple only to the next layer up and down.
Ordered by layer the matrix is block tridiagonal with dense blocks of a few hundred rows,
and its LU is a sequence of dense factorisations and matrix products (cuSOLVER ``getrf`` /
``getrs`` and cuBLAS ``gemm`` through CuPy): dense work of the kind a GPU is built for (its
measured speed, where there is one: docs/fem.md).

The layers are the breadth-first level sets of the matrix graph started from the lowest
unknowns (smallest reference ``y``, the bonded bottom of the block): by construction an
edge of the graph joins only equal or neighbouring levels, whatever the mesh, so the
partition is always block tridiagonal (a dense matrix is the worst case: one level). For
the periodic Q2 cell a level is two node rows (one element row), 4 x nx unknowns. With
``D_k`` the diagonal blocks, ``L_k`` the blocks below and ``U_k`` above the diagonal, the
factorisation is the block Thomas algorithm (Golub & Van Loan, Matrix Computations,
4th ed., Johns Hopkins, 2013, section 4.5, block tridiagonal systems)::

    S_0 = D_0,  S_k = D_k - L_{k-1} X_{k-1},  X_k = S_k^-1 U_k      (S_k by LU, partial pivoting)
    w_k = S_k^-1 (b_k - L_{k-1} w_{k-1}),     x_k = w_k - X_k x_{k+1}

It pivots inside the blocks only, which is stable for block diagonally dominant and for
symmetric positive definite matrices (Golub & Van Loan, section 4.5, block diagonal
dominance): the condensed Q2/P1 tangents are symmetric up to friction and definite away
from instabilities (the same reason SuperLU keeps diagonal pivots on them, :mod:`.linsolve`).
Every solve is checked on the host (``||A x - b|| / ||b||``) and refined once with the same
factors when the residual exceeds ``rtol``; a system that still misses goes to SuperLU
(``fallbacks`` in the stats), so the answer is as exact as the host path's.

Cost per factorisation: about ``4.7 sum_k n_k^3`` flops for levels of ``n_k`` unknowns
(nx = 64 periodic cell: 2 levels of 256 and 19 of 512 unknowns, 1.2e10 flops); memory
``3 sum_k n_k^2`` numbers.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from ..errors import InputError, SimulationError


def _backend(name: str):
    """(array module, LU module) of ``name``: ``"cupy"`` (cupy, cupyx.scipy.linalg) or
    ``"numpy"`` (numpy, scipy.linalg)."""
    if name == "numpy":
        import scipy.linalg as la

        return np, la
    if name == "cupy":
        try:
            import cupy as cp
            import cupyx.scipy.linalg as cla

            if cp.cuda.runtime.getDeviceCount() < 1:
                raise RuntimeError("no CUDA device")
        except Exception as exc:  # noqa: BLE001 - ImportError, CUDARuntimeError, missing libraries
            raise InputError(f"linear_solver: 'layered' on a CUDA device needs CuPy ({type(exc).__name__}: "
                             f"{str(exc)[:80]}); install the extra warptribo[cuda] or use 'scipy'") from exc
        return cp, cla
    raise InputError(f"backend: {name!r} is not one of 'cupy', 'numpy'")


def level_sets(A: sp.csr_matrix, key: np.ndarray) -> np.ndarray:
    """Breadth-first level of every unknown in the graph of ``A`` (``A_ij != 0`` joins i and j),
    started from the unknowns with the smallest ``key`` (the reference height). Unknowns the
    search does not reach (isolated ones, e.g. the dead rows of active contact nodes) take the
    level of the reached unknown nearest in ``key``."""
    n = A.shape[0]
    G = A.copy().tocsr()
    G.data = np.ones_like(G.data)
    G = (G + G.T).tocsr()
    key = np.asarray(key, dtype=float)
    span = float(key.max() - key.min()) if n else 0.0
    frontier = key <= key.min() + 1e-12 * max(span, 1e-300)
    level = np.full(n, -1, dtype=np.int64)
    k = 0
    while frontier.any():
        level[frontier] = k
        reach = (G @ frontier.astype(np.float64)) > 0
        frontier = reach & (level < 0)
        k += 1
    lost = level < 0
    if lost.any():
        reached = np.flatnonzero(~lost)
        order = reached[np.argsort(key[reached], kind="stable")]
        pos = np.clip(np.searchsorted(key[order], key[lost]), 0, order.size - 1)
        level[lost] = level[order[pos]]
    return level


class _LevelsMisfit(Exception):
    """A matrix entry joins levels that are not neighbours (the levels of another pattern)."""


class _Structure:
    """Levels, permutation and scatter map of one sparsity pattern; raises :class:`_LevelsMisfit`
    when ``level`` does not make ``A`` block tridiagonal."""

    def __init__(self, A: sp.csr_matrix, level: np.ndarray):
        self.indptr = A.indptr.copy()
        self.indices = A.indices.copy()
        self.level = level
        n = A.shape[0]
        m = int(level.max()) + 1 if n else 0
        self.perm = np.argsort(level, kind="stable")             # new position -> old unknown
        sizes = np.bincount(level, minlength=m)
        self.sizes = sizes
        self.starts = np.concatenate([[0], np.cumsum(sizes)])
        local = np.empty(n, dtype=np.int64)
        local[self.perm] = np.arange(n) - self.starts[level[self.perm]]
        # flat buffer: D_k (n_k x n_k) for all k, then L_k (n_{k+1} x n_k), then U_k (n_k x n_{k+1})
        d_off = np.concatenate([[0], np.cumsum(sizes * sizes)])
        lu_sz = sizes[1:] * sizes[:-1] if m > 1 else np.zeros(0, dtype=np.int64)
        l_off = d_off[-1] + np.concatenate([[0], np.cumsum(lu_sz)])
        u_off = l_off[-1] + np.concatenate([[0], np.cumsum(lu_sz)])
        self.d_off, self.l_off, self.u_off = d_off, l_off, u_off
        self.size = int(u_off[-1])
        rows = np.repeat(np.arange(n), np.diff(A.indptr))
        cols = A.indices.astype(np.int64)
        li, lj = level[rows], level[cols]
        diff = lj - li
        if diff.size and np.abs(diff).max() > 1:
            raise _LevelsMisfit()
        ri, cj = local[rows], local[cols]
        flat = np.empty(rows.size, dtype=np.int64)
        s = diff == 0
        flat[s] = d_off[li[s]] + ri[s] * sizes[li[s]] + cj[s]
        s = diff == -1                                           # row level k+1, column level k: L_k
        flat[s] = l_off[lj[s]] + ri[s] * sizes[lj[s]] + cj[s]
        s = diff == 1                                            # row level k, column level k+1: U_k
        flat[s] = u_off[li[s]] + ri[s] * sizes[lj[s]] + cj[s]
        self.flat = flat
        self.m = m

    def matches(self, A: sp.csr_matrix) -> bool:
        return (A.indptr.size == self.indptr.size and A.indices.size == self.indices.size
                and np.array_equal(A.indptr, self.indptr) and np.array_equal(A.indices, self.indices))


class LayeredLU:
    """Direct solver ``A X = B`` for scipy CSR matrices by block-tridiagonal LU over level sets
    (module docstring), dense blocks on the array backend; interface of :class:`.linsolve.ScipySolver`."""

    def __init__(self, key: np.ndarray, backend: str = "cupy", rtol: float = 1e-10, max_level_size: int = 20000,
                 device_ordinal: int | None = None):
        from .linsolve import LinearStats

        self.key = np.asarray(key, dtype=float)
        self.backend = backend
        self.xp, self.la = _backend(backend)
        self.rtol = rtol
        self.max_level_size = max_level_size
        self.stats = LinearStats()
        self.structure: _Structure | None = None
        self._flat_dev = None
        self._factors = None
        self._A = None
        self._fallback = None
        self.last_fallback: str | None = None      # why the last system went to SuperLU
        self.timing = {"scatter": 0.0, "factor": 0.0, "solve": 0.0, "check": 0.0}
        self._ordinal = device_ordinal

    def _on_device(self):
        """Context that makes the model's CUDA device current for CuPy (a no-op for NumPy)."""
        import contextlib

        if self.xp is np or self._ordinal is None:
            return contextlib.nullcontext()
        return self.xp.cuda.Device(self._ordinal)

    def reset(self) -> None:
        self.structure = None
        self._factors = None
        self._A = None

    # -- structure ------------------------------------------------------------------------
    def _prepare(self, A: sp.csr_matrix) -> _Structure:
        old = self.structure
        if old is not None and old.matches(A):
            return old
        st = None
        if old is not None and old.level.size == A.shape[0]:
            try:                      # a new pattern (another contact set) usually keeps the levels
                st = _Structure(A, old.level)
            except _LevelsMisfit:
                pass
        if st is None:
            st = _Structure(A, level_sets(A, self.key))
        big = int(st.sizes.max()) if st.sizes.size else 0
        if big > self.max_level_size:
            raise SimulationError(f"layered LU: a level of {big} unknowns exceeds max_level_size "
                                  f"{self.max_level_size}; the mesh is not a layered strip, use linear_solver='scipy'")
        self.structure = st
        self._flat_dev = self.xp.asarray(st.flat)
        return st

    # -- factorisation --------------------------------------------------------------------
    def factor(self, A: sp.csr_matrix) -> None:
        """Factorise ``A`` (scipy sparse, square)."""
        xp, la = self.xp, self.la
        A = sp.csr_matrix(A)
        A.sum_duplicates()
        t0 = time.perf_counter()
        st = self._prepare(A)
        buf = xp.zeros(st.size, dtype=np.float64)
        buf[self._flat_dev] = xp.asarray(A.data)
        t1 = time.perf_counter()
        sz, m = st.sizes, st.m
        D = [buf[st.d_off[k]:st.d_off[k + 1]].reshape(sz[k], sz[k]) for k in range(m)]
        L = [buf[st.l_off[k]:st.l_off[k + 1]].reshape(sz[k + 1], sz[k]) for k in range(m - 1)]
        U = [buf[st.u_off[k]:st.u_off[k + 1]].reshape(sz[k], sz[k + 1]) for k in range(m - 1)]
        F, X = [], []
        for k in range(m):
            S = D[k] if k == 0 else D[k] - L[k - 1] @ X[k - 1]
            F.append(la.lu_factor(S, overwrite_a=True, check_finite=False))
            if k < m - 1:
                X.append(la.lu_solve(F[k], U[k], check_finite=False))
        self._factors = (F, X, L)
        self._A = A
        self.stats.factorisations += 1
        if xp is not np:
            xp.cuda.get_current_stream().synchronize()
        t2 = time.perf_counter()
        self.timing["scatter"] += t1 - t0
        self.timing["factor"] += t2 - t1

    def _apply(self, B: np.ndarray) -> np.ndarray:
        """``A^-1 B`` with the current factors (B host, (n, k)), result on the host."""
        xp, la = self.xp, self.la
        st = self.structure
        F, X, L = self._factors
        Bd = xp.asarray(B[st.perm])
        w = []
        for k in range(st.m):
            bk = Bd[st.starts[k]:st.starts[k + 1]]
            if k:
                bk = bk - L[k - 1] @ w[k - 1]
            w.append(la.lu_solve(F[k], bk, check_finite=False))
        for k in range(st.m - 2, -1, -1):
            w[k] = w[k] - X[k] @ w[k + 1]
        xperm = xp.concatenate(w, axis=0) if st.m else Bd
        xh = xperm.get() if xp is not np else xperm
        out = np.empty_like(B)
        out[st.perm] = xh
        return out

    def solve(self, A: sp.csr_matrix, B: np.ndarray) -> np.ndarray:
        """Solve ``A X = B`` (B: (n,) or (n, k)); A is factorised afresh."""
        with self._on_device():
            return self._solve(A, B)

    def _solve(self, A, B):
        B = np.asarray(B, dtype=float)
        cols = B.reshape(B.shape[0], -1)
        self.stats.solves += 1
        try:
            self.factor(A)
        except np.linalg.LinAlgError as exc:  # scipy's singular block
            return self._fall_back(A, B, f"factorisation failed ({exc})")
        t0 = time.perf_counter()
        X = self._apply(cols)
        t1 = time.perf_counter()
        Ac = self._A
        nb = np.maximum(np.linalg.norm(cols, axis=0), 1e-300)

        def relative_residual(X):
            r = np.linalg.norm(Ac @ X - cols, axis=0) / nb
            return np.where(np.isfinite(r), r, np.inf)

        rel = relative_residual(X)
        if np.any(rel > self.rtol) and np.all(np.isfinite(X)):
            X = X + self._apply(cols - Ac @ X)                       # one refinement with the same factors
            self.stats.refinements += 1
            rel = relative_residual(X)
        self.timing["solve"] += t1 - t0
        self.timing["check"] += time.perf_counter() - t1
        if np.any(rel > self.rtol):
            return self._fall_back(A, B, f"relative residual {float(rel.max()):.2e}")
        return X.reshape(B.shape)

    def _fall_back(self, A, B, why: str) -> np.ndarray:
        from .linsolve import ScipySolver

        if self._fallback is None:
            self._fallback = ScipySolver(reuse=False)
        self.stats.fallbacks += 1
        self.last_fallback = why
        return self._fallback.solve(A, B)
