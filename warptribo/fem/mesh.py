"""Structured quadrilateral mesh of a rectangular rubber block, graded towards its top.

The block occupies ``x0 <= X <= x0 + width``, ``0 <= Y <= height`` in the reference
(undeformed) configuration; the rigid counter surface acts on the top edge ``Y = height``.
The mesh is the tensor product of two node-coordinate lists:

* along ``Y`` the element heights grow geometrically from the top to the bottom,
  ``h_j = h_top q^j`` with ``q = grading^(1/(ny-1))`` (``grading`` = bottom / top element
  height; 1 gives a uniform mesh), so the contact zone is resolved finely and the bulk
  coarsely, as in the thesis' FE models (Chapter 4.3: 0.25 um elements at the surface);
* along ``X`` the nodes are uniform, or (``x_grading > 1``) uniform over a central fine
  zone of width ``x_fine_fraction * width`` and geometrically coarser towards both sides
  (a cylinder pressed into a long block).

Why ``warp.fem.Quadmesh2D`` and not ``Grid2D``: ``Grid2D`` only has uniform cells (one
cell size per axis), so a graded mesh would need a deformed-geometry field on top of it;
a ``Quadmesh2D`` takes the graded vertex positions directly (float64 positions give
float64 integrands throughout) and works for any quadrilateral mesh, e.g. the distorted
patch-test mesh. Every cell is a rectangle here, so the bilinear map is affine per cell.

Public API::

    mesh = block_mesh(BlockSpec(width=..., height=..., nx=..., ny=..., grading=...))
    mesh.vertices (n, 2), mesh.quads (m, 4, counter-clockwise), mesh.x_nodes, mesh.y_nodes
    graded_coordinates(length, n, ratio)   # 0 .. length, n cells, last/first cell ratio
    geometric_ratio(length, first, n)      # the per-cell ratio that fills length from a first cell
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..params import param, validate


@dataclass(frozen=True)
class BlockSpec:
    """Geometry, mesh and boundary conditions of the rubber block (SI)."""

    width: float = param(100e-6, lo=0.0, lo_open=True, units="m",
                         doc="block width along x (the sliding direction); one wavelength for a periodic cell")
    height: float = param(500e-6, lo=0.0, lo_open=True, units="m",
                          doc="block height along y (bottom to contact surface) [m]")
    nx: int = param(40, lo=1, hi=100000, doc="number of elements along x")
    ny: int = param(16, lo=1, hi=100000, doc="number of elements along y")
    grading: float = param(1.0, lo=1.0, hi=1e6,
                           doc="bottom / top element height ratio (1: uniform; > 1: fine at the contact surface)")
    x_grading: float = param(1.0, lo=1.0, hi=1e6,
                             doc="outermost / central element width ratio along x (1: uniform)")
    x_fine_fraction: float = param(0.2, lo=0.0, hi=1.0, lo_open=True,
                                   doc="width fraction of the uniform central zone when x_grading > 1")
    periodic: bool = param(True, doc="tie the left and right edges node by node (a one-wavelength periodic cell)")
    bottom: str = param("bonded", choices=("bonded", "free"),
                        doc="bottom edge: bonded to a rigid base (u = 0) or free (the caller prescribes what it needs)")
    element: str = param("q2p1", choices=("q2p1", "q1p0", "q1", "q2"),
                         doc="element: q2p1 (9-node displacement / discontinuous linear pressure, inf-sup stable), "
                             "q1p0 (4-node / constant pressure, mean dilatation, MSC.Marc element 80 type), "
                             "q1 or q2 (displacement only; lock for nu -> 0.5)")
    axisymmetric: bool = param(False, doc="axisymmetric instead of plane strain: x is the radius r, y the axis z")
    x0: float = param(0.0, lo=0.0, units="m", doc="x (radius) of the left edge; 0 puts the left edge on the axis")

    def __post_init__(self):
        validate(self)
        if self.periodic and self.axisymmetric:
            raise InputError("periodic: a periodic cell is plane strain only; "
                             "set periodic=false for axisymmetric blocks")
        if self.x_grading > 1.0 and self.x_fine_fraction >= 1.0:
            raise InputError("x_fine_fraction: must be < 1 when x_grading > 1")
        if self.x_grading > 1.0 and self.periodic:
            raise InputError("x_grading: a periodic cell needs a uniform x spacing (x_grading = 1)")

    @property
    def degree(self) -> int:
        """Polynomial degree of the displacement interpolation."""
        return 2 if self.element in ("q2p1", "q2") else 1

    @property
    def mixed(self) -> bool:
        """True for the mixed displacement-pressure elements."""
        return self.element in ("q2p1", "q1p0")


def graded_coordinates(length: float, n: int, ratio: float) -> np.ndarray:
    """``n + 1`` coordinates from 0 to ``length`` with cell sizes in geometric progression,
    ``h_{j+1} / h_j = ratio^(1/(n-1))`` (last cell / first cell = ``ratio``)."""
    if n < 1:
        raise InputError(f"n: {n!r} is out of range; allowed: >= 1")
    if not (ratio >= 1.0 and math.isfinite(ratio)):
        raise InputError(f"ratio: {ratio!r} is out of range; allowed: >= 1")
    if n == 1 or ratio == 1.0:
        return np.linspace(0.0, length, n + 1)
    q = ratio ** (1.0 / (n - 1))
    h = q ** np.arange(n)
    x = np.concatenate([[0.0], np.cumsum(h)])
    return x * (length / x[-1])


def geometric_ratio(length: float, first: float, n: int, hi: float | None = None) -> float:
    """The ratio ``q >= 1`` of ``n`` cells in geometric progression that start with ``first`` [m]
    and fill ``length`` [m]: the root of ``first (q^n - 1) / (q - 1) = length`` on ``[1, hi]``
    (scipy's Brent solver; ``hi`` doubled from 2 until it brackets the root when not given);
    1 when ``n`` cells of ``first`` already fill ``length``."""
    from scipy.optimize import brentq

    def excess(q):
        return first * (n if q == 1 else (q ** n - 1) / (q - 1)) - length

    if excess(1.0) >= 0:
        return 1.0
    if hi is None:
        hi = 2.0
        while excess(hi) < 0:
            hi *= 2
    if excess(hi) <= 0:
        return float(hi)
    return float(brentq(excess, 1.0, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps))


def _x_coordinates(spec: BlockSpec) -> np.ndarray:
    L = spec.width
    if spec.x_grading <= 1.0 or spec.nx < 3:
        return spec.x0 + np.linspace(0.0, L, spec.nx + 1)
    wf = spec.x_fine_fraction * L
    # split the elements: n_f uniform ones of size h in the fine zone, n_s graded ones per side
    # chosen so that the side cells start at about h and end at x_grading * h.
    best = None
    for n_f in range(1, spec.nx - 1):
        if (spec.nx - n_f) % 2:
            continue
        n_s = (spec.nx - n_f) // 2
        h = wf / n_f
        side = (L - wf) / 2
        q = spec.x_grading ** (1.0 / max(n_s - 1, 1))
        first = side * (q - 1) / (q ** n_s - 1) if q > 1 else side / n_s
        err = abs(math.log(first / h))
        if best is None or err < best[0]:
            best = (err, n_f, n_s)
    if best is None:
        return spec.x0 + np.linspace(0.0, L, spec.nx + 1)
    _, n_f, n_s = best
    side = (L - wf) / 2
    right = graded_coordinates(side, n_s, spec.x_grading)
    fine = np.linspace(0.0, wf, n_f + 1)
    x = np.concatenate([side - right[::-1], side + fine[1:], side + wf + right[1:]])
    return spec.x0 + x


@dataclass(frozen=True)
class BlockMesh:
    """Vertices and cells of a structured block mesh (vertex ``(i, j)`` has index ``i (ny+1) + j``)."""

    spec: BlockSpec
    x_nodes: np.ndarray
    y_nodes: np.ndarray
    vertices: np.ndarray
    quads: np.ndarray

    @property
    def top_element_height(self) -> float:
        return float(self.y_nodes[-1] - self.y_nodes[-2])

    @property
    def min_element_width(self) -> float:
        return float(np.diff(self.x_nodes).min())

    @property
    def n_cells(self) -> int:
        return int(self.quads.shape[0])


def block_mesh(spec: BlockSpec, vertices: np.ndarray | None = None) -> BlockMesh:
    """The structured mesh of ``spec``; the top element height is
    ``height * (q - 1) / (q^ny - 1)`` for grading ``q^(ny-1)``. ``vertices`` may replace
    the vertex positions (same numbering), e.g. to distort the interior for a patch test."""
    x = _x_coordinates(spec)
    y = spec.height - graded_coordinates(spec.height, spec.ny, spec.grading)[::-1]   # fine at the top
    y[0] = 0.0
    X, Y = np.meshgrid(x, y, indexing="ij")
    verts = np.stack([X.ravel(), Y.ravel()], axis=1)
    if vertices is not None:
        vertices = np.asarray(vertices, dtype=float)
        if vertices.shape != verts.shape:
            raise InputError(f"vertices: expected shape {verts.shape}, got {vertices.shape}")
        verts = vertices
    ny1 = spec.ny + 1
    i, j = np.meshgrid(np.arange(spec.nx), np.arange(spec.ny), indexing="ij")
    v00 = (i * ny1 + j).ravel()
    quads = np.stack([v00, v00 + ny1, v00 + ny1 + 1, v00 + 1], axis=1).astype(np.int32)  # counter-clockwise
    return BlockMesh(spec, x, y, verts, quads)
