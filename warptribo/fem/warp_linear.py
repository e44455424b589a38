"""The Newton direction with ``warp.sparse`` matrices on the model's device (meant for CUDA).

Same algebra as the scipy path of :class:`.solver.BlockModel` — condensation
``K_uu + K B^T M^-1 B``, reduction ``T^T (.) T`` (periodic ties, bonded dofs, active contact
nodes), bordered system for load control — but the assembled matrices never leave the
device: products with ``warp.sparse.bsr_mm``, the solve with the Krylov solvers of
``warp.optim.linear`` (:class:`.linsolve.WarpSolver`). The reduction matrix, the dead-dof
diagonal and the contact curvature terms are built on the host (they change with the active
set; a few entries per top node) and uploaded. Differences from the scipy path: the friction
tangent keeps its diagonal (stick) term only, so Newton converges more slowly with an
interface friction coefficient.

tests/test_fem_sliding.py checks this path against scipy on the CPU; on one H100
(``bench/fem.py --compare cuda``) it gives the same mu and penetration to round-off. The
Krylov solvers carry a diagonal preconditioner only: at nu = 0.4999 the condensed tangent is
too ill-conditioned for them (the bench case stops with a SimulationError), which is why
``linear_solver="auto"`` takes scipy on every device.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import SimulationError
from ..warp_util import warp


def _csr_to_warp(M: sp.spmatrix, device):
    wp = warp()
    import warp.sparse as wsp

    M = M.tocoo()
    return wsp.bsr_from_triplets(int(M.shape[0]), int(M.shape[1]),
                                 wp.array(M.row.astype(np.int32), dtype=int, device=device),
                                 wp.array(M.col.astype(np.int32), dtype=int, device=device),
                                 wp.array(M.data.astype(np.float64), dtype=wp.float64, device=device),
                                 prune_numerical_zeros=False)


def _mv(A, x: np.ndarray, device) -> np.ndarray:
    wp = warp()
    import warp.sparse as wsp

    xw = wp.array(np.ascontiguousarray(x, dtype=np.float64), dtype=wp.float64, device=device)
    y = wp.zeros(A.nrow * A.block_shape[0], dtype=wp.float64, device=device)
    wsp.bsr_mv(A, xw, y)
    return y.numpy()


def newton_direction(model, state: dict, ctl: dict):
    """``(du nodes, dp, dd)`` as :meth:`.solver.BlockModel._solve_system`, on the device."""
    import warp.sparse as wsp

    dev = model.device
    disc = model.disc
    kappa = model.material.K
    cache = model.__dict__.setdefault("_warp_cache", {})
    Kw, Bw = disc.tangent()
    K1 = wsp.bsr_copy(Kw, block_shape=(1, 1))
    Rt = state["R"].ravel().copy()
    B1 = None
    if disc.mixed:
        if "Minv" not in cache:
            cache["Minv"] = _csr_to_warp(model.Minv, dev)
        Minv = cache["Minv"]
        B1 = wsp.bsr_copy(Bw, block_shape=(1, 1))
        BT = wsp.bsr_transposed(B1)
        wsp.bsr_mm(BT, wsp.bsr_mm(Minv, B1), K1, alpha=kappa, beta=1.0)
        Rt += kappa * _mv(BT, _mv(Minv, state["Rp"], dev), dev)
    T = _csr_to_warp(state["T"], dev)
    TT = wsp.bsr_transposed(T)
    A = wsp.bsr_mm(TT, wsp.bsr_mm(K1, T))
    extra = _host_terms(model, state)
    if extra is not None:
        wsp.bsr_axpy(_csr_to_warp(extra, dev), A)
    rr = -(state["TT"] @ Rt)
    symmetric = not (model.contact is not None and model.contact.options.interface_mu > 0)
    dd = 0.0
    s_vec = None
    if ctl["load"] is not None and model.contact is not None:
        s_vec = model._follow_vector(state["active"])
        Ks = _mv(K1, s_vec, dev)
        b = -(state["TT"] @ Ks)
        e = float(s_vec @ Ks)
        Z = model.linear.solve(A, np.stack([rr, b], axis=1), symmetric=symmetric)
        den = e - float(b @ Z[:, 1])
        if not abs(den) > 1e-14 * max(abs(e), 1e-300):
            raise SimulationError(f"step {model.step_count + 1}: load control has no loaded node")
        fr = np.zeros((disc.n_nodes, 2))
        np.add.at(fr, model.contact.nodes, state["cs"].friction)
        dd = (ctl["load"] + float(s_vec @ (Rt + fr.ravel())) - float(b @ Z[:, 0])) / den
        x = Z[:, 0] - Z[:, 1] * dd
    else:
        x = model.linear.solve(A, rr, symmetric=symmetric)
    dead = state["dead"]
    if dead.size:
        x[dead] = 0.0
    du_full = state["T"] @ x
    if s_vec is not None:
        du_full -= s_vec * dd
    dp = None
    if disc.mixed:
        dp = kappa * _mv(cache["Minv"], _mv(B1, du_full, dev) + state["Rp"], dev)
    return du_full.reshape(-1, 2), dp, dd


def _host_terms(model, state) -> sp.csr_matrix | None:
    """Dead-dof unit diagonal (scaled), contact curvature and the friction stick term (host)."""
    n = model.n_red
    mats = []
    dead = state["dead"]
    if dead.size:
        # the dead rows decouple (zero right-hand side), any positive scale works; a bulk-like
        # stiffness keeps the diagonal preconditioner balanced
        scale = model.material.K
        mats.append(sp.csr_matrix((np.full(dead.size, scale), (dead, dead)), shape=(n, n)))
    diag = model._contact_diagonal(state)
    if diag is not None:
        _, _, rows, curv, fric = diag
        vals = curv if fric is None else curv + fric
        mats.append(sp.csr_matrix((vals, (rows, rows)), shape=(n, n)))
    if not mats:
        return None
    out = mats[0]
    for m in mats[1:]:
        out = out + m
    return out.tocsr()
