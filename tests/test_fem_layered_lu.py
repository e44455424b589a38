"""The layered (block-tridiagonal) LU of warptribo.fem.layered_lu on its NumPy/LAPACK
backend: the level sets of the FE block's tangent, exact solves against SuperLU, the
hand-over of a system its block pivoting cannot take, and a sliding run on it against the
SuperLU run; the CuPy backend's calls on a strict NumPy stand-in (its speed on CUDA:
bench/fem.py)."""

import math
import warnings

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from warptribo.fem import (BlockSpec, FESliding, HyperelasticLaw, Motion, SineSurface, SolverOptions,
                           ViscoHyperelastic)
from warptribo.fem.layered_lu import LayeredLU, level_sets
from warptribo.materials import standard_solid

LAM = 100e-6
AMP = 0.005 * LAM
TAU = 5.58e-3
V = LAM / (2 * math.pi * TAU)


def _fe(nx=8, ny=4, solver="scipy"):
    mat = ViscoHyperelastic.from_prony(standard_solid(), HyperelasticLaw(poisson=0.49995))
    block = BlockSpec(width=LAM, height=LAM, nx=nx, ny=ny, grading=4.0, periodic=True)
    return FESliding(block, mat, SineSurface([(AMP, LAM)]), pressure=0.05e6,
                     solver=SolverOptions(linear_solver=solver), device="cpu")


@pytest.fixture(scope="module")
def tangent():
    """The last Newton matrix of a pressed and slid Q2/P1 periodic cell (8 x 4 elements) with
    the reference height of each unknown."""
    fe = _fe()
    got = {}
    orig = fe.model.linear.solve

    def keep(A, b):
        got["A"], got["b"] = A.tocsr(), np.asarray(b)
        return orig(A, b)

    fe.model.linear.solve = keep
    fe.press(2, 1e-6)
    fe.slide(Motion(speed=V), LAM / V / 8, 2)
    return got["A"], got["b"], fe.model._red_y


def test_levels_are_element_rows(tangent):
    """Breadth-first levels from the lowest unknowns of the bonded Q2 cell: the first two node
    rows above the base alone, then two node rows (one element row) per level, 2 x (2 nx)
    unknowns each, and every matrix entry joins equal or neighbouring levels."""
    A, _, y = tangent
    lev = level_sets(A, y)
    sizes = np.bincount(lev)
    nx, ny = 8, 4
    assert sizes.tolist() == [2 * 2 * nx, 2 * 2 * nx] + [4 * 2 * nx] * (ny - 1)
    r, c = A.nonzero()
    assert np.abs(lev[r] - lev[c]).max() == 1
    # a level is the set of nodes between two heights: the levels never interleave in y
    order = np.argsort(lev, kind="stable")
    assert np.all(np.diff(y[order][np.r_[0, np.flatnonzero(np.diff(lev[order])) + 1]]) > 0)


def test_solve_matches_superlu(tangent):
    """Two right-hand sides of the FE tangent: relative residual below 1e-12 and the same
    solution as SuperLU to 1e-9 of its largest entry (the condensed near-incompressible
    tangent amplifies round-off by about 1e4); the structure is reused for the same pattern."""
    A, B, y = tangent
    s = LayeredLU(y, backend="numpy")
    X = s.solve(A, B)
    ref = sla.spsolve(A.tocsc(), B)
    for k in range(B.shape[1]):
        assert np.linalg.norm(A @ X[:, k] - B[:, k]) <= 1e-12 * np.linalg.norm(B[:, k])
        assert np.abs(X[:, k] - ref[:, k]).max() <= 1e-9 * np.abs(ref[:, k]).max()
    st = s.structure
    s.solve(A, B[:, 0])
    assert s.structure is st and s.stats.factorisations == 2 and s.stats.fallbacks == 0


def test_random_block_tridiagonal_with_shuffled_unknowns():
    """A nonsymmetric, diagonally dominant block-tridiagonal matrix (6 layers of 5 to 9
    unknowns) whose unknowns are shuffled: the levels recover the layers from the heights
    and the solve agrees with a dense solve to 1e-12."""
    rng = np.random.default_rng(3)
    sizes = rng.integers(5, 10, 6)
    starts = np.r_[0, np.cumsum(sizes)]
    n = int(starts[-1])
    M = np.zeros((n, n))
    for k in range(sizes.size):
        a, b = starts[k], starts[k + 1]
        M[a:b, a:b] = rng.normal(size=(b - a, b - a))
        if k:
            M[a:b, starts[k - 1]:a] = rng.normal(size=(b - a, a - starts[k - 1]))
            M[starts[k - 1]:a, a:b] = rng.normal(size=(a - starts[k - 1], b - a))
    M += np.diag(np.abs(M).sum(axis=1) + 1)
    layer = np.repeat(np.arange(sizes.size), sizes).astype(float)
    p = rng.permutation(n)
    Mp = M[np.ix_(p, p)]
    b = rng.normal(size=n)
    s = LayeredLU(layer[p], backend="numpy")
    x = s.solve(sp.csr_matrix(Mp), b)
    assert np.abs(x - np.linalg.solve(Mp, b)).max() <= 1e-12 * np.abs(x).max()
    assert np.bincount(level_sets(sp.csr_matrix(Mp), layer[p])).tolist() == sizes.tolist()
    # a new pattern that joins the first and the last layer no longer fits the kept levels:
    # they are recomputed and the solve stays exact
    first, last = p.tolist().index(0), p.tolist().index(n - 1)
    Mq = Mp.copy()
    Mq[first, last] = Mq[last, first] = 1.0
    x = s.solve(sp.csr_matrix(Mq), b)
    assert np.abs(x - np.linalg.solve(Mq, b)).max() <= 1e-12 * np.abs(x).max()
    assert s.structure.m < sizes.size and s.stats.fallbacks == 0


def test_singular_leading_block_goes_to_superlu():
    """[[0, 1], [1, 0]] in two levels: the first diagonal block is singular, the matrix is not.
    The block pivoting cannot take it; the solve hands the system to SuperLU, which solves it,
    and counts the hand-over. A truly singular matrix stops with SuperLU's message."""
    A = sp.csr_matrix(np.array([[0.0, 1.0], [1.0, 0.0]]))
    s = LayeredLU(np.array([0.0, 1.0]), backend="numpy")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        x = s.solve(A, np.array([2.0, 3.0]))
        assert np.allclose(x, [3.0, 2.0], rtol=0, atol=1e-15)
        assert s.stats.fallbacks == 1
        from warptribo.errors import SimulationError

        with pytest.raises(SimulationError, match="singular"):
            s.solve(sp.csr_matrix(np.array([[1.0, 1.0], [1.0, 1.0]])), np.array([1.0, 2.0]))


def test_sliding_run_on_the_layered_lu_matches_superlu():
    """Press and four sliding steps with ``linear_solver="layered"`` (LAPACK backend on the
    CPU) against the SuperLU run: the same Newton iterations and mu, penetration and contact
    fraction to 1e-8 relative (both solve to round-off; the Newton tolerance is 1e-9)."""
    rows = {}
    for solver in ("scipy", "layered"):
        fe = _fe(solver=solver)
        fe.press(2, 1e-6)
        rows[solver] = (fe.slide(Motion(speed=V), LAM / V / 8, 4), fe.summary())
    a, b = rows["scipy"][0], rows["layered"][0]
    assert [r.newton for r in a] == [r.newton for r in b]
    for key in ("mu", "penetration", "contact_fraction"):
        va, vb = np.array([getattr(r, key) for r in a]), np.array([getattr(r, key) for r in b])
        assert np.abs(va - vb).max() <= 1e-8 * np.abs(va).max(), key
    s = rows["layered"][1]
    assert s["fallbacks"] == 0 and s["factorisations"] == s["linear_solves"]


class _DeviceArray(np.ndarray):
    """A NumPy array standing in for a CuPy one: arithmetic with a plain host array raises, as
    CuPy's does (it refuses implicit host-device transfers), and ``get()`` copies to the host."""

    def get(self):
        return np.array(self.view(np.ndarray))

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        if any(type(x) is np.ndarray for x in inputs):
            raise TypeError(f"{ufunc.__name__}: a host array mixed with a device array")
        plain = [x.view(np.ndarray) if isinstance(x, _DeviceArray) else x for x in inputs]
        out = getattr(ufunc, method)(*plain, **kwargs)
        return out.view(_DeviceArray) if isinstance(out, np.ndarray) else out


def _fake_cupy():
    """Modules ``cupy`` and ``cupyx.scipy.linalg`` with the calls the layered LU makes, on NumPy
    and SciPy, strict about host/device arrays and about cupyx's keyword names."""
    import contextlib
    import types

    import scipy.linalg as sla_dense

    def dev(x):
        if type(x) is not _DeviceArray:
            raise TypeError(f"a {type(x).__name__} passed where CuPy needs a device array")
        return x.view(np.ndarray)

    cp = types.ModuleType("cupy")
    cp.asarray = lambda x: np.array(x, dtype=getattr(x, "dtype", None)).view(_DeviceArray)
    cp.zeros = lambda n, dtype=float: np.zeros(n, dtype=dtype).view(_DeviceArray)
    cp.concatenate = lambda xs, axis=0: np.concatenate([dev(x) for x in xs], axis=axis).view(_DeviceArray)
    used = {"devices": [], "syncs": 0}

    @contextlib.contextmanager
    def device(ordinal):
        used["devices"].append(ordinal)
        yield

    class _Stream:
        def synchronize(self):
            used["syncs"] += 1

    cp.cuda = types.SimpleNamespace(runtime=types.SimpleNamespace(getDeviceCount=lambda: 1), Device=device,
                                    get_current_stream=_Stream)
    la = types.ModuleType("cupyx.scipy.linalg")

    def lu_factor(a, overwrite_a=False, check_finite=True):          # cupyx.scipy.linalg's signature
        lu, piv = sla_dense.lu_factor(dev(a), overwrite_a=overwrite_a, check_finite=check_finite)
        return lu.view(_DeviceArray), piv.view(_DeviceArray)

    def lu_solve(lu_and_piv, b, trans=0, overwrite_b=False, check_finite=True):
        lu, piv = lu_and_piv
        x = sla_dense.lu_solve((dev(lu), dev(piv)), dev(b), trans=trans, overwrite_b=overwrite_b,
                               check_finite=check_finite)
        return x.view(_DeviceArray)

    la.lu_factor, la.lu_solve = lu_factor, lu_solve
    cupyx = types.ModuleType("cupyx")
    cupyx.scipy = types.ModuleType("cupyx.scipy")
    cupyx.scipy.linalg = la
    return {"cupy": cp, "cupyx": cupyx, "cupyx.scipy": cupyx.scipy, "cupyx.scipy.linalg": la}, used


def test_cupy_backend_on_a_strict_stand_in(tangent, monkeypatch):
    """The CuPy code path (array transfers, cupyx.scipy.linalg calls, device context, stream
    synchronisation) on a NumPy stand-in that refuses host arrays where CuPy would: the solve
    equals the LAPACK backend's to round-off and no system goes to SuperLU. (Not a GPU test: it
    checks the calls, not CuPy itself.)"""
    import sys

    mods, used = _fake_cupy()
    for name, mod in mods.items():
        monkeypatch.setitem(sys.modules, name, mod)
    A, B, y = tangent
    s = LayeredLU(y, backend="cupy", device_ordinal=0)
    X = s.solve(A, B)
    ref = LayeredLU(y, backend="numpy").solve(A, B)
    assert type(X) is np.ndarray
    assert np.abs(X - ref).max() <= 1e-12 * np.abs(ref).max()
    assert s.stats.fallbacks == 0 and used["devices"] == [0] and used["syncs"] == 1
    # the stand-in is strict: a host right-hand side in a device solve raises
    with pytest.raises(TypeError, match="device array"):
        mods["cupyx.scipy.linalg"].lu_solve(s._factors[0][0], B)
