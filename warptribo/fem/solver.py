"""The quasi-static finite-element model of the block: boundary conditions, Newton steps.

:class:`BlockModel` holds the mesh and its warp.fem discretisation (:mod:`.discretisation`),
the visco-hyperelastic material and its internal variables (:mod:`.material`), the
boundary conditions and an optional rigid contact (:mod:`.contact`). :meth:`BlockModel.step`
advances time by ``dt`` (inertia neglected) and solves the equilibrium at the end of it:

1. the Maxwell history ``H`` is formed for the step (:data:`.fem_kernels.history_kernel`),
   so the step is a hyperelastic problem with the consistent tangent ``gamma C0 + C_vol``;
2. predictor: the last state, or its linear extrapolation in time (steps of comparable
   length), with the active contact nodes put on the moved surface; a sliding step that moves
   the surface by a top-node spacing or more carries the last active set with it
   (:meth:`BlockModel._carried_active`); nodes the predictor pushes into the surface join;
3. Newton iterations with a backtracking (Armijo) line search on the force residual. The
   mixed pressure is condensed element by element,
   ``(K_uu + K B^T M^-1 B) du = -(R_u + K B^T M^-1 R_p)``, ``dp = K M^-1 (B du + R_p)``
   (``M`` block diagonal); periodic ties, bonded/prescribed dofs and the vertical dofs of
   the active contact nodes (they follow their horizontal dof along the rigid surface) are
   eliminated with a reduction matrix ``T`` (``u = T u_r``, ``A_r = T^T A T``); with load
   control the penetration ``d`` is one more unknown (a bordered system: two solves with
   one factorisation). Between iterations penetrating nodes join the active set; nodes in
   tension leave it once the force residual is below ``release_below``; at convergence the
   active set is checked (primal-dual active set, :mod:`.contact`);
4. the arms are advanced over the step (:data:`.fem_kernels.advance_kernel`), which also
   returns two measures of the dissipation from the internal variables: the dashpot power
   ``sum_i |F Q_i F^T|^2 / (2 G_i tau_i)`` (exact at small strain; algebraic in the Q_i, so
   as accurate in time as they are) and the power of the viscous overstress
   ``int (sum_i Q_i) : dE/dt dV`` (trapezoidal over the step; the equilibrium stresses are
   hyperelastic, so in a steady state it equals the dissipated power at any strain, but the
   strain rate is a difference quotient: second order in the step).

Newton converges when ``|R_r| <= rtol * F_ref`` with ``F_ref`` the larger of the norms of
the contact forces, the reactions and the prescribed load (and a floor ``1e-9 E h_top``),
and the largest pressure error ``K M^-1 R_p`` is below ``pressure_rtol`` (1e-4) of the largest
pressure (or has stopped falling below 1e-4: its round-off floor for tiny deformations). The
pressure error is the bulk modulus times the error of the volume constraint, so 1e-4 of a
1 MPa pressure is a volumetric strain error of 1e-4 MPa / K (about 2e-11 for the glassy
rubber); the force residual holds the equilibrium. (On Table 4.1 B, 6,912 dofs: 1e-4 takes
3.68 factorisations per step, 1e-6 4.17 and 1e-7 a quarter more than 1e-6; against 1e-6 the
period-mean mu moves by 5e-11 relative, and by at most 3e-9 at any step.) A step that does
not converge raises :class:`~warptribo.errors.SimulationError` with the step number, the
iteration and the residual (:class:`.sliding.FESliding` first halves the step, up to six
times).

Tangent assembly (``SolverOptions.assembly``): ``element`` (the condensed element matrices
of :mod:`.element_assembly`, scipy CSR, SuperLU) on the CPU; ``fem`` (warp.fem bilinear
forms, ``warp.sparse`` products, :mod:`.warp_linear`, Krylov solvers) for the device path.

Units: plane strain — forces per unit thickness (N/m), energies J/m, powers W/m;
axisymmetric — totals over the ring (N, J, W).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..errors import InputError, SimulationError
from ..params import param, validate
from ..warp_util import resolve_device, warp
from . import fem_kernels as FK
from .contact import ContactOptions, ContactState, NodeContact
from .discretisation import Discretisation
from .linsolve import ScipySolver, WarpSolver, bsr_to_scipy
from .material import ViscoHyperelastic
from .mesh import BlockSpec, block_mesh
from .rigid import RigidSurface


@dataclass(frozen=True)
class SolverOptions:
    """Newton and linear-solver settings."""

    rtol: float = param(1e-9, lo=0.0, lo_open=True, hi=1e-2,
                        doc="Newton tolerance: residual norm / force scale (dimensionless)")
    pressure_rtol: float = param(1e-4, lo=0.0, lo_open=True, hi=1e-2,
                                 doc="Newton tolerance of the mixed pressure: largest pressure error K M^-1 R_p / "
                                     "largest pressure (dimensionless)")
    max_newton: int = param(40, lo=1, hi=10000, doc="most Newton iterations per solve")
    line_search: bool = param(True, doc="backtracking (Armijo) line search on the residual norm")
    linear_solver: str = param("auto", choices=("auto", "scipy", "layered", "warp"),
                               doc="scipy: SuperLU on the host (element assembly on the device); layered: block-"
                                   "tridiagonal LU over the mesh layers on the model's device (CuPy on CUDA, LAPACK "
                                   "on the CPU; fem.layered_lu); warp: Krylov with a diagonal preconditioner on the "
                                   "device (stalls for nu -> 1/2); auto: scipy on every device")
    reuse_factorisation: bool = param(False, doc="keep the last LU factorisation as the GMRES preconditioner of "
                                                  "the next systems (scipy); refactorised when GMRES needs > 8 iterations")
    krylov_rtol: float = param(1e-11, lo=0.0, lo_open=True, hi=1e-3,
                               doc="relative tolerance of the Krylov solves (reused LU, warp solver)")
    assembly: str = param("auto", choices=("auto", "element", "fem"),
                          doc="tangent assembly: element (condensed element matrices, a Warp kernel, scipy CSR), "
                              "fem (warp.fem bilinear forms and warp.sparse products); auto: element with the scipy "
                              "solver, fem with the warp solver")
    release_below: float = param(5e-2, lo=0.0,
                                 doc="release contact nodes in tension once the relative force residual is below this "
                                     "(adding penetrating nodes happens at every iteration)")
    predictor: str = param("extrapolate", choices=("extrapolate", "none"),
                           doc="first Newton iterate of a step: linear extrapolation in time of the last two states "
                               "(steps of comparable length), or the last state")
    carry_contact: bool = param(True, doc="a sliding step that moves the surface by a top-node spacing or more starts "
                                          "from the last active set carried with the surface (else from the last set; "
                                          "penetrating nodes are added either way)")
    time_integration: str = param("quadratic", choices=("quadratic", "linear"),
                                  doc="Maxwell-arm recurrence: S0_iso quadratic in time through three states "
                                      "(third order; linear after a step 4 times longer or shorter than the last) "
                                      "or linear over the step (second order, as the half-space marcher)")

    def __post_init__(self):
        validate(self)


@dataclass
class StepInfo:
    """What one converged step did and produced."""

    step: int
    t: float
    dt: float
    newton_iterations: int
    active_set_changes: int
    residual: float           # force residual at convergence / force scale
    pressure_error: float     # largest pressure error K M^-1 R_p / largest pressure
    gap_error: float          # largest penetration of a free node / top element height (loaded nodes: 0)
    penetration: float        # d [m]
    force: np.ndarray         # total contact force on the rubber (Fx, Fy) [N/m]
    friction_force: np.ndarray  # its interface-friction part
    reaction: np.ndarray      # total reaction of the bonded dofs on the rubber (Fx, Fy)
    dissipation: float        # dashpot power sum |F Q_i F^T|^2/(2 G_i tau_i) dV at the step end [W/m]
    viscous_power: float      # power of the viscous overstress int sum Q_i : dE/dt dV, step mean [W/m]
    interface_power: float    # mean power of the interface friction over the step (>= 0) [W/m]
    contact_nodes: int
    wall_time: float
    contact: ContactState | None = field(default=None, repr=False)


class BlockModel:
    """Quasi-static Total-Lagrangian FE model of a visco-hyperelastic block (see module doc)."""

    def __init__(self, block: BlockSpec, material: ViscoHyperelastic, *, device: str = "cpu",
                 options: SolverOptions | None = None, vertices: np.ndarray | None = None):
        if not isinstance(block, BlockSpec):
            raise InputError(f"block: expected a BlockSpec, got {type(block).__name__}")
        if not isinstance(material, ViscoHyperelastic):
            raise InputError(f"material: expected a ViscoHyperelastic, got {type(material).__name__}")
        self.spec = block
        self.material = material
        self.options = options or SolverOptions()
        self.device = resolve_device(device)
        self.wp = warp()
        self.mesh = block_mesh(block, vertices)
        self.disc = Discretisation(self.mesh, self.device)
        d = self.disc
        X, Y = d.node_positions[:, 0], d.node_positions[:, 1]
        tol = 1e-9 * max(block.width, block.height)
        self.h_top = self.mesh.top_element_height
        self.top_nodes = np.flatnonzero(np.abs(Y - block.height) < tol)
        self.bottom_nodes = np.flatnonzero(np.abs(Y) < tol)
        self.left_nodes = np.flatnonzero(np.abs(X - block.x0) < tol)
        self.right_nodes = np.flatnonzero(np.abs(X - block.x0 - block.width) < tol)
        n = d.n_nodes
        self.master = np.arange(n)
        if block.periodic:
            lo = self.left_nodes[np.argsort(Y[self.left_nodes])]
            hi = self.right_nodes[np.argsort(Y[self.right_nodes])]
            if lo.size != hi.size or np.abs(Y[lo] - Y[hi]).max() > tol:
                raise InputError("periodic: left and right edges do not carry matching nodes")
            self.master[hi] = lo
        self.fixed = np.zeros(2 * n, dtype=bool)
        self.u_fixed = np.zeros(2 * n)
        if block.bottom == "bonded":
            self.fixed[2 * self.bottom_nodes] = True
            self.fixed[2 * self.bottom_nodes + 1] = True
        if block.axisymmetric and block.x0 == 0.0:
            self.fixed[2 * self.left_nodes] = True        # u_r = 0 on the axis
        self.u = np.zeros((n, 2))
        self.p = np.zeros(d.n_p)
        self._build_reduction()
        self._setup_arms()
        self._setup_pressure_mass()
        self.linear = self._make_linear_solver()
        self.assembly = self.options.assembly
        if self.assembly == "auto":
            self.assembly = "element" if self.linear_choice in ("scipy", "layered") else "fem"
        if self.assembly == "element" and self.linear_choice not in ("scipy", "layered"):
            raise InputError("assembly: 'element' builds a host (scipy) matrix; use it with linear_solver='scipy' "
                             "or 'layered'")
        self.elem = None
        if self.assembly == "element":
            from .element_assembly import ElementAssembly

            self.elem = ElementAssembly(self.disc, getattr(self, "_Minv_blocks", None), self.quadrature_points()[:, 0])
        self.t = 0.0
        self.step_count = 0
        self.contact: NodeContact | None = None
        self.d = 0.0               # penetration of the rigid surface [m]
        self.s = 0.0               # its sliding position [m]
        self.total_newton = 0
        self._prev = None
        self._dt_last = None

    # -- set-up -------------------------------------------------------------------------
    def _make_linear_solver(self):
        choice = self.options.linear_solver
        if choice == "auto":
            # measured on an H100: the diagonally preconditioned Krylov path is 4x slower than the
            # host factorisation at nu = 0.45 and does not converge at 0.4999 (docs/fem.md); the
            # layered LU is not yet timed on a GPU, so auto keeps SuperLU on every device
            choice = "scipy"
        self.linear_choice = choice
        if choice == "scipy":
            return ScipySolver(reuse=self.options.reuse_factorisation, rtol=self.options.krylov_rtol)
        if choice == "layered":
            from .layered_lu import LayeredLU

            return LayeredLU(self._red_y, backend="numpy" if self.device.is_cpu else "cupy",
                             device_ordinal=None if self.device.is_cpu else self.device.ordinal)
        return WarpSolver(self.device, rtol=self.options.krylov_rtol)

    def _build_reduction(self) -> None:
        """Base reduction ``u = T u_r``: a right-edge node takes the dofs of the left-edge node at
        the same height (periodic), bonded/prescribed dofs are removed. Each full dof maps to
        at most one reduced dof (``self._col``, -1 for a removed one)."""
        n = self.disc.n_nodes
        dof_master = (2 * self.master[:, None] + np.arange(2)[None, :]).ravel()
        independent = np.flatnonzero((dof_master == np.arange(2 * n)) & ~self.fixed)
        red = -np.ones(2 * n, dtype=np.int64)
        red[independent] = np.arange(independent.size)
        col = np.where(self.fixed, -1, red[dof_master])
        if np.any((col < 0) & ~self.fixed):
            raise InputError("periodic: a tied node's partner is constrained differently")
        self.n_red = independent.size
        self._col = col
        self._red_y = self.disc.node_positions[independent // 2, 1]    # reference height of each reduced dof
        nn = np.arange(2 * n)
        self._fold_matrix = sp.csr_matrix((np.ones(2 * n), (dof_master, nn)), shape=(2 * n, 2 * n))
        self._T_cache = None
        if getattr(self, "linear", None) is not None:
            self.linear.reset()
            if hasattr(self.linear, "key"):
                self.linear.key = self._red_y

    def reduction(self, active_nodes: np.ndarray, slope: np.ndarray):
        """``(T, T^T, dead)`` for the active contact nodes: the y dof of an active node follows its
        x dof (row ``z'``); its own reduced column becomes dead (unit diagonal in the system)."""
        n2 = self._col.size
        col = self._col.copy()
        val = np.ones(n2)
        dead = np.zeros(0, dtype=np.int64)
        if active_nodes.size:
            ycols = self._col[2 * active_nodes + 1]
            xcols = self._col[2 * active_nodes]
            ok = ycols >= 0
            dead = ycols[ok]
            # every full dof tied to the y dof of an active node (itself, a periodic copy) follows x
            lut = -np.ones(self.n_red, dtype=np.int64)
            lut[ycols[ok]] = np.flatnonzero(ok)
            hit = np.flatnonzero(self._col >= 0)
            hit = hit[lut[self._col[hit]] >= 0]
            k = lut[self._col[hit]]
            col[hit] = xcols[k]
            val[hit] = slope[k]
        rows = np.flatnonzero(col >= 0)
        T = sp.csr_matrix((val[rows], (rows, col[rows])), shape=(n2, self.n_red))
        return T, T.T.tocsr(), dead

    def _setup_arms(self) -> None:
        wp = self.wp
        m = self.material
        nq = self.disc.n_qp
        na = max(m.n_arms, 1)
        with wp.ScopedDevice(self.device):
            self.Q = wp.zeros((na, nq), dtype=FK.vec4d)
            self.s0_old = wp.zeros(nq, dtype=FK.vec4d)
            self.ds0_prev = wp.zeros(nq, dtype=FK.vec4d)
            self.qsum_old = wp.zeros(nq, dtype=FK.vec4d)
            self.defgrad_old = wp.array(np.tile([1.0, 0.0, 0.0, 1.0, 1.0], (nq, 1)), dtype=FK.vec5d)
            self.visc = wp.zeros(nq, dtype=wp.float64)
            self.hist = wp.zeros(nq, dtype=FK.vec4d)
            self.diss = wp.zeros(nq, dtype=wp.float64)
        with np.errstate(divide="ignore"):
            inv = np.where(m.e > 0, 1.0 / (2.0 * m.e * m.G0 * m.tau), 0.0) if m.n_arms else np.zeros(1)
        self._inv_2g_tau = wp.array(inv, dtype=wp.float64, device=self.device)

    def _setup_pressure_mass(self) -> None:
        self.Minv = None
        if not self.disc.mixed:
            return
        M = bsr_to_scipy(self.disc.pressure_mass()).tocsr()
        npd = self.disc.n_p
        nb = npd // self.mesh.n_cells
        rows, cols = M.nonzero()
        if nb * self.mesh.n_cells != npd or np.any(rows // nb != cols // nb):
            raise SimulationError("pressure space: expected element-local pressure dofs")  # pragma: no cover
        blocks = np.zeros((self.mesh.n_cells, nb, nb))
        blocks[rows // nb, rows % nb, cols % nb] = np.asarray(M[rows, cols]).ravel()
        inv = np.linalg.inv(blocks)
        self._Minv_blocks = inv
        e = np.repeat(np.arange(self.mesh.n_cells), nb * nb)
        r = e * nb + np.tile(np.repeat(np.arange(nb), nb), self.mesh.n_cells)
        c = e * nb + np.tile(np.tile(np.arange(nb), nb), self.mesh.n_cells)
        self.Minv = sp.csr_matrix((inv.ravel(), (r, c)), shape=(npd, npd))
        self.M = M
        self.M_diag = np.asarray(M.diagonal()).ravel()

    # -- boundary conditions ------------------------------------------------------------
    def prescribe(self, nodes, component: int, values) -> None:
        """Prescribe displacement component ``component`` (0: x, 1: y) of ``nodes`` to ``values``
        [m] (applied at the next step; call again to change them)."""
        nodes = np.asarray(nodes, dtype=int).reshape(-1)
        if component not in (0, 1):
            raise InputError(f"component: {component!r} is not allowed; allowed: 0 (x) or 1 (y)")
        dofs = 2 * nodes + component
        new = ~self.fixed[dofs]
        self.fixed[dofs] = True
        self.u_fixed[dofs] = np.broadcast_to(np.asarray(values, dtype=float), dofs.shape)
        if np.any(new):
            self._build_reduction()

    def release(self, nodes, component: int) -> None:
        """Remove prescribed displacements again (the dofs become free)."""
        dofs = 2 * np.asarray(nodes, dtype=int).reshape(-1) + component
        self.fixed[dofs] = False
        self._build_reduction()

    def attach_contact(self, surface: RigidSurface, options: ContactOptions | None = None) -> NodeContact:
        """Put a rigid surface above the top edge (:mod:`.contact`); returns the contact object."""
        if not isinstance(surface, RigidSurface):
            raise InputError(f"surface: expected a rigid surface (SineSurface, CylinderSurface, FlatSurface), "
                             f"got {type(surface).__name__}")
        w = self.disc.top_weights()
        nodes = self.top_nodes[self.master[self.top_nodes] == self.top_nodes]
        slaves = self.top_nodes[self.master[self.top_nodes] != self.top_nodes]
        np.add.at(w, self.master[slaves], w[slaves])
        X = self.disc.node_positions[nodes, 0]
        self.contact = NodeContact(surface, nodes, X, self.spec.height, w[nodes], self.h_top,
                                   options or ContactOptions())
        self._top_spacing = float(np.median(np.diff(np.sort(X)))) if X.size > 1 else math.inf
        return self.contact

    # -- evaluation ---------------------------------------------------------------------
    def _arms_history(self, dt: float) -> float:
        wp = self.wp
        # the quadratic recurrence needs a smooth history: steps of comparable length
        quad = (self.options.time_integration == "quadratic" and self._dt_last is not None
                and 0.25 <= dt / self._dt_last <= 4.0)
        a, eg, ec, gamma = self.material.arms(dt, self._dt_last if quad else None)
        if self.material.n_arms:
            self._a = wp.array(a, dtype=wp.float64, device=self.device)
            self._eg = wp.array(eg, dtype=wp.float64, device=self.device)
            self._ec = wp.array(ec, dtype=wp.float64, device=self.device)
            wp.launch(FK.history_kernel, dim=self.disc.n_qp,
                      inputs=[self.Q, self.s0_old, self.ds0_prev, self._a, float(eg.sum()), float(ec.sum()),
                              self.material.n_arms, self.hist], device=self.device)
        return gamma

    def _contact_xy(self, u):
        c = self.contact
        return self.disc.node_positions[c.nodes] + u[c.nodes]

    def _snap(self, u, d, active) -> None:
        """Put the active contact nodes back on the rigid surface (in place)."""
        c = self.contact
        if c is None or not active.any():
            return
        nodes = c.nodes[active]
        x = self.disc.node_positions[nodes, 0] + u[nodes, 0]
        ys, _, _ = c.surface_y(x, self.s, d)
        u[nodes, 1] = ys - self.spec.height
        slaves = np.flatnonzero(np.isin(self.master, nodes) & (self.master != np.arange(self.master.size)))
        u[slaves] = u[self.master[slaves]]

    def _fold(self, f: np.ndarray) -> np.ndarray:
        """Node forces with each periodic copy added to its master node."""
        if not self.spec.periodic:
            return f
        out = np.zeros_like(f)
        np.add.at(out, self.master, f)
        return out

    def _follow_vector(self, active) -> np.ndarray:
        """Full-dof indicator of the y dofs of the active nodes and their periodic copies."""
        s_vec = np.zeros(2 * self.disc.n_nodes)
        nodes = self.contact.nodes[active]
        s_vec[2 * np.flatnonzero(np.isin(self.master, nodes)) + 1] = 1.0
        return s_vec

    def _evaluate(self, u, p, d, active, ctl):
        """Material pass, internal forces, contact state and residuals at (u, p, d)."""
        m = self.material
        disc = self.disc
        disc.set_state(u, p)
        disc.update_material(self.hist, ctl["gamma"], m.C10, m.C01, m.K)
        fint = disc.internal_forces()
        R = fint.copy()
        cs = None
        rD = 0.0
        slope = np.zeros(0)
        if self.contact is not None:
            c = self.contact
            fold = self._fold(fint)
            cs = c.state(self._contact_xy(u), fold[c.nodes], active, self.s, d)
            np.subtract.at(R, c.nodes, cs.friction)
            slope = cs.slope[active]
            if ctl["load"] is not None:
                rD = -float(fold[c.nodes[active], 1].sum()) - ctl["load"]
        T, TT, dead = self.reduction(self.contact.nodes[active] if self.contact is not None else np.zeros(0, int),
                                     slope)
        Rr = TT @ R.ravel()
        sq = float(Rr @ Rr) + rD * rD
        force_norm = math.sqrt(sq)
        Rp = None
        p_err = 0.0
        if disc.mixed:
            Rp = disc.dilatation() - (self.M @ p) / m.K          # int q (J - 1 - p/K) dV
            ep = m.K * (self.Minv @ Rp)                           # pressure error [Pa]
            sq += float(np.sum(ep * ep * self.M_diag))            # its L2 norm: a force
            p_err = float(np.abs(ep).max()) / max(float(np.abs(p).max()), 1e-6 * ctl["E"])
        ref = float(np.linalg.norm(fint.ravel()[self.fixed]))
        if cs is not None and active.any():
            ref = max(ref, float(np.linalg.norm(self._fold(fint)[self.contact.nodes[active]])))
        if ctl["load"] is not None:
            ref = max(ref, abs(ctl["load"]))
        ref = max(ref, 1e-9 * ctl["E"] * self.h_top)
        return {"R": R, "Rp": Rp, "cs": cs, "rD": rD, "norm": math.sqrt(sq), "force_norm": force_norm, "p_err": p_err,
                "ref": ref, "fint": fint,
                "T": T, "TT": TT, "dead": dead, "active": active}

    def _condensed(self, state):
        """Condensed stiffness ``K_uu + K B^T M^-1 B``, ``B`` and the condensed residual
        ``R_u + K B^T M^-1 R_p`` (scipy)."""
        m = self.material
        Rt = state["R"].ravel()
        if self.elem is not None:
            Kf = self.elem.assemble(m.K)
            if self.disc.mixed:
                Rt = Rt + m.K * self.elem.BT_apply(self.Minv @ state["Rp"])
            return Kf, self.elem, Rt
        Kw, Bw = self.disc.tangent()
        Kf = bsr_to_scipy(Kw)
        B = None
        if self.disc.mixed:
            B = bsr_to_scipy(Bw)
            Kf = Kf + m.K * (B.T @ (self.Minv @ B))
            Rt = Rt + m.K * (B.T @ (self.Minv @ state["Rp"]))
        return Kf.tocsr(), B, Rt

    def _solve_system(self, state: dict, ctl: dict):
        """One Newton direction ``(du nodes, dd)`` for the current active set."""
        if self.linear_choice == "warp":
            from . import warp_linear

            return warp_linear.newton_direction(self, state, ctl)
        Kf, B, Rt = self._condensed(state)
        T, TT = state["T"], state["TT"]
        A = (TT @ Kf @ T).tocsr()
        extra = self._contact_tangent(state, Kf, T)
        if extra is not None:
            A = A + extra
        dead = state["dead"]
        if dead.size:
            diag = A.diagonal()
            scale = float(np.abs(diag).mean()) if diag.size else 1.0
            A = A + sp.csr_matrix((np.full(dead.size, scale), (dead, dead)), shape=A.shape)
        rr = -(TT @ Rt)
        if self.contact is not None and self.contact.options.interface_mu > 0 and state["active"].any():
            # the friction force follows the normal force, whose linearisation also carries the
            # pressure correction g = K B^T M^-1 R_p of the condensed system
            g = self._fold((Rt - state["R"].ravel()).reshape(-1, 2))
            cs, act = state["cs"], state["active"]
            nodes = self.contact.nodes[act]
            xcol = self._col[2 * nodes]
            ok = xcol >= 0
            z1 = cs.slope[act]
            val = self.contact.options.interface_mu * cs.phi[act] * (z1 * g[nodes, 0] - g[nodes, 1])
            np.subtract.at(rr, xcol[ok], val[ok])
        dd = 0.0
        s_vec = None
        if ctl["load"] is not None and self.contact is not None:
            s_vec = self._follow_vector(state["active"])
            Ks = Kf @ s_vec
            c_row = -(TT @ Ks)                     # load equation: d(-s.f_int)/du_r (K symmetric)
            e = float(s_vec @ Ks)
            b = c_row + self._friction_d_column(state, Ks)     # d(reduced residual)/dd
            Z = self.linear.solve(A, np.stack([rr, b], axis=1))
            # load equation linearised: -s.(R~ + K (T du - s dd)) = P  ->  c.du + e dd = P + s.R~;
            # with A du + b dd = rr:  du = Z0 - Z1 dd
            # the load is the vertical internal force of the loaded nodes: R~ without the friction
            fr = np.zeros((self.disc.n_nodes, 2))
            np.add.at(fr, self.contact.nodes, state["cs"].friction)
            rhs_D = ctl["load"] + float(s_vec @ (Rt + fr.ravel()))
            den = e - float(c_row @ Z[:, 1])
            if not abs(den) > 1e-14 * max(abs(e), 1e-300):
                raise SimulationError(f"step {self.step_count + 1}: load control has no loaded node; "
                                      "the load may be too small or the surface too far")
            dd = (rhs_D - float(c_row @ Z[:, 0])) / den
            x = Z[:, 0] - Z[:, 1] * dd
        else:
            x = self.linear.solve(A, rr)
        if dead.size:
            x[dead] = 0.0
        du_full = T @ x
        if s_vec is not None:
            du_full -= s_vec * dd
        dp = None
        if self.disc.mixed:
            Bdu = B.B_apply(du_full) if self.elem is not None else B @ du_full
            dp = self.material.K * (self.Minv @ (Bdu + state["Rp"]))
        return du_full.reshape(-1, 2), dp, dd

    def _contact_diagonal(self, state):
        """The diagonal contact terms of the reduced tangent, on the x dofs of the active nodes
        that are free: the surface curvature (f_int,y z''), and with interface friction
        d(mu |n|^2 f_a phi)/dxi_a through phi' (f_a fixed). Returns (nodes, ok, rows, curvature
        values, friction values or None) with ``ok`` the active nodes whose x dof is free, or None
        without active nodes. Both linear paths (scipy and warp) add these. (Periodic cells map two
        nodes to one dof: the two value arrays stay apart so that each path keeps its order of sums.)"""
        cs = state["cs"]
        if cs is None or not state["active"].any():
            return None
        c = self.contact
        act = state["active"]
        nodes = c.nodes[act]
        xcol = self._col[2 * nodes]
        ok = xcol >= 0
        fy = self._fold(state["fint"])[nodes, 1]
        curv = (fy * cs.curvature[act])[ok]
        fric = None
        mu = c.options.interface_mu
        if mu > 0:
            # friction term of the tangential residual r_a = f_int.(1, z') + mu f_a phi |n|^2:
            # d/dxi_a (mu |n|^2 f_a phi) = mu |n|^2 (f_a phi' |n| + phi df_a/du) (z'' terms dropped);
            # here the first part, the second couples through K (_contact_tangent)
            z1 = cs.slope[act]
            n2 = 1.0 + z1 * z1
            fric = (mu * n2 * cs.normal[act] * cs.dphi[act] * np.sqrt(n2))[ok]
        return nodes, ok, xcol[ok], curv, fric

    def _contact_tangent(self, state, Kf, T):
        """Curvature and friction terms of the reduced tangent (None without active nodes)."""
        diag = self._contact_diagonal(state)
        if diag is None:
            return None
        nodes, ok, rows, curv, fric = diag
        mats = [sp.csr_matrix((curv, (rows, rows)), shape=(self.n_red, self.n_red))]
        mu = self.contact.options.interface_mu
        if fric is not None:
            mats.append(sp.csr_matrix((fric, (rows, rows)), shape=(self.n_red, self.n_red)))
            # the phi df_a/du part: d f_a = (z' d f_int,x - d f_int,y) / (1 + z'^2) with d f_int = K du
            cs, act = state["cs"], state["active"]
            z1 = cs.slope[act]
            phi = cs.phi[act][ok]
            Kfold = self._fold_matrix[np.concatenate([2 * nodes[ok], 2 * nodes[ok] + 1]), :] @ Kf
            nk = int(ok.sum())
            KT = sp.diags(z1[ok]) @ (Kfold[:nk] @ T) - Kfold[nk:] @ T
            mats.append(_row_scatter(sp.diags(mu * phi) @ KT, rows, self.n_red))
        out = mats[0]
        for mtx in mats[1:]:
            out = out + mtx
        return out

    def _friction_d_column(self, state, Ks: np.ndarray) -> np.ndarray:
        """d r_a / d d of the friction term for the bordered (load-control) system: through the
        slip (the loaded nodes move with the surface: d slip / d d = -z'/|n|) and the normal
        force (d f_int / d d = -K s)."""
        out = np.zeros(self.n_red)
        c = self.contact
        cs = state["cs"]
        if c is None or c.options.interface_mu <= 0 or not state["active"].any():
            return out
        act = state["active"]
        nodes = c.nodes[act]
        xcol = self._col[2 * nodes]
        ok = xcol >= 0
        z1 = cs.slope[act]
        n2 = 1.0 + z1 * z1
        mu = c.options.interface_mu
        dslip = -z1 / np.sqrt(n2)
        Ksf = self._fold(Ks.reshape(-1, 2))
        dfx, dfy = -Ksf[nodes, 0], -Ksf[nodes, 1]
        df = (z1 * dfx - dfy) / n2
        val = mu * n2 * (cs.normal[act] * cs.dphi[act] * dslip + cs.phi[act] * df)
        np.add.at(out, xcol[ok], val[ok])
        return out

    # -- a step -------------------------------------------------------------------------
    def step(self, dt: float, *, penetration: float | None = None, load: float | None = None,
             slide_to: float | None = None) -> StepInfo:
        """Advance by ``dt`` [s] and solve equilibrium. With a contact attached give the rigid
        surface's ``penetration`` d [m] (from the undeformed top) or the normal ``load`` [N/m
        plane strain, N axisymmetric], and its sliding position ``slide_to`` [m]."""
        t0 = time.perf_counter()
        if not (dt > 0 and math.isfinite(dt)):
            raise InputError(f"dt: {dt!r} s is out of range; allowed: > 0")
        if self.contact is None and (penetration is not None or load is not None):
            raise InputError("penetration: attach a contact surface first (attach_contact)")
        if penetration is not None and load is not None:
            raise InputError("penetration: give either penetration or load, not both")
        if load is not None and not (load > 0 and math.isfinite(load)):
            raise InputError(f"load: {load!r} is out of range; allowed: > 0")
        if slide_to is not None:
            self.s = float(slide_to)
        d = self.d if penetration is None else float(penetration)
        gamma = self._arms_history(dt)
        E_step = 3.0 * self.material.G0 * gamma
        ctl = {"gamma": gamma, "E": E_step, "load": load}
        attempts = []
        if self.options.predictor == "extrapolate" and self._prev is not None and 0.5 <= dt / self._prev[3] <= 2.0:
            attempts.append("extrapolate")
        attempts.append("plain")
        for attempt in attempts:
            try:
                u, p, d, state, newton_total, changes, active, gap_err = self._solve_step(
                    dt, d, load, ctl, E_step, attempt)
                break
            except SimulationError:
                if attempt == "plain":
                    raise
        c = self.contact
        # accept: advance the arms
        wp = self.wp
        diss = 0.0
        visc = 0.0
        if self.material.n_arms:
            wp.launch(FK.advance_kernel, dim=self.disc.n_qp,
                      inputs=[self.Q, self.s0_old, self.disc.s0, self.ds0_prev, self._a, self._eg, self._ec,
                              self._inv_2g_tau, self.material.n_arms, self.disc.defgrad, self.defgrad_old,
                              self.qsum_old, self.disc.dvol, self.visc, self.diss], device=self.device)
            diss = float(self.diss.numpy().sum())
            visc = float(self.visc.numpy().sum()) / dt
        else:
            wp.copy(self.s0_old, self.disc.s0)
        force = np.zeros(2)
        fric = np.zeros(2)
        pow_i = 0.0
        n_contact = 0
        cs = state["cs"]
        fint = state["fint"]
        if c is not None:
            force = self._fold(fint)[c.nodes[active]].sum(axis=0) if active.any() else np.zeros(2)
            fric = cs.friction.sum(axis=0)
            xy = self._contact_xy(u)
            if c.options.interface_mu > 0:
                # work of the interface friction over the step (trapezoidal in the force)
                rel = xy - c.prev_xy
                rel[:, 0] -= self.s - c.prev_s
                pow_i = float(-np.sum(0.5 * (cs.friction + c.prev_friction) * rel)) / dt
            n_contact = int(active.sum())
            c.commit(xy, self.s, active, cs.friction)
        fixed_x, fixed_y = self.fixed[0::2], self.fixed[1::2]
        reac = np.array([fint[fixed_x, 0].sum(), fint[fixed_y, 1].sum()])
        self._prev = (self.u, self.p, self.d, dt)
        self._dt_last = dt
        self.u, self.p, self.d = u, p, d
        self.t += dt
        self.step_count += 1
        self.total_newton += newton_total
        return StepInfo(self.step_count, self.t, dt, newton_total, changes, state["force_norm"] / state["ref"],
                        state["p_err"], gap_err / self.h_top, d, force, fric, reac, diss, visc, pow_i, n_contact,
                        time.perf_counter() - t0, cs)

    def _solve_step(self, dt, d, load, ctl, E_step, predictor: str):
        """Predictor, then Newton with the active-set updates; returns the converged state."""
        u = self.u.copy()
        p = self.p.copy()
        c = self.contact
        active = c.active.copy() if c is not None else np.zeros(0, dtype=bool)
        if predictor == "extrapolate":
            # linear extrapolation of the last two converged states
            u_prev, p_prev, d_prev, dt_prev = self._prev
            r = dt / dt_prev
            u += r * (self.u - u_prev)
            p += r * (self.p - p_prev)
            if load is not None:
                d += r * (self.d - d_prev)
        u.reshape(-1)[self.fixed] = self.u_fixed[self.fixed]
        if c is None:
            u, p, d, state, its, changes, _ = self._newton(u, p, d, active, ctl, E_step)
            return u, p, d, state, its, changes, active, 0.0
        tol_g = c.options.gap_tol * self.h_top
        if predictor == "extrapolate" and self.options.carry_contact and self.s != c.prev_s:
            active = self._carried_active(u)
        self._snap(u, d, active)
        xy = self._contact_xy(u)
        g = c.surface_y(xy[:, 0], self.s, d)[0] - xy[:, 1]
        active |= g < -tol_g
        if load is not None and not active.any():      # first touch: the closest node
            k = int(np.argmin(g))
            d += float(g[k])
            active[k] = True
        self._snap(u, d, active)
        u, p, d, state, its, changes, active = self._newton(u, p, d, active, ctl, E_step)
        cs = state["cs"]
        gap_err = float(max(-cs.gap[~active].min(), 0.0)) if (~active).any() else 0.0
        return u, p, d, state, its, changes, active, gap_err

    def _carried_active(self, u) -> np.ndarray:
        """The last active set carried with the sliding surface, when the surface moved by at
        least one top-node spacing since the last step: a node is predicted in contact when its
        coordinate along the surface, ``xi = x - s`` at the predicted position, falls where the
        last converged contact was (the nearest of the last step's nodes in ``xi``; periodic
        cells modulo the width). With smaller steps the last set is kept: rounding a shift of
        part of a node spacing to whole nodes mispredicts the rear edge every other step (Table
        4.1 B, 0.5 node spacings per step, pressure tolerance 1e-6: 4.4 factorisations per step
        carried, 4.2 kept; A+B, 1.2 spacings, 1e-4: 3.8 carried, 4.25 kept)."""
        c = self.contact
        ds = self.s - c.prev_s
        if not c.active.any() or abs(ds) < self._top_spacing:
            return c.active.copy()
        xi_old = c.prev_xy[:, 0] - c.prev_s
        xi_new = self.disc.node_positions[c.nodes, 0] + u[c.nodes, 0] - self.s
        o = np.argsort(xi_old)
        ind = c.active[o].astype(float)
        if self.spec.periodic:
            return np.interp(xi_new, xi_old[o], ind, period=self.spec.width) >= 0.5
        return np.interp(xi_new, xi_old[o], ind, left=0.0, right=0.0) >= 0.5

    @staticmethod
    def _free_penetration(state, active) -> float:
        cs = state["cs"]
        free = ~active
        return float(max(-cs.gap[free].min(), 0.0)) if free.any() else 0.0

    def _violations(self, state, active, release_too: bool = True):
        """Nodes to release (tension) and to add (penetration) for the current state."""
        c = self.contact
        cs = state["cs"]
        fmax = float(np.abs(cs.normal).max()) if active.any() else 0.0
        release = active & (cs.normal < -1e-10 * fmax) & release_too
        add = ~active & (cs.gap < -c.options.gap_tol * self.h_top)
        if state["ctl_load"] and release.any() and release.sum() == active.sum() and not add.any():
            release[int(np.argmax(cs.normal))] = False          # load control keeps one node loaded
        return release, add, fmax

    def _propose(self, state, active, seen, E_step, release_too: bool = True, converged: bool = False):
        """The next active set (None: keep it): release nodes in tension (when ``release_too``),
        add penetrating ones. At a converged state a set already converged to before is changed
        by its worst node only; if that one was seen too the set is kept when the violation is
        marginal (tension < 1e-6 of the largest force, penetration < 1e-6 h_top), else the step
        stops with a SimulationError."""
        c = self.contact
        cs = state["cs"]
        release, add, fmax = self._violations(state, active, release_too)
        if not release.any() and not add.any():
            return None
        new = active.copy()
        new[release] = False
        new[add] = True
        if converged and new.tobytes() in seen:
            new = active.copy()
            viol_r = np.where(release, -cs.normal, -np.inf)
            viol_a = np.where(add, -cs.gap * E_step * c.w / self.h_top, -np.inf)
            if viol_r.max() >= viol_a.max():
                new[int(np.argmax(viol_r))] = False
            else:
                new[int(np.argmax(viol_a))] = True
            if new.tobytes() in seen:
                tension = float(-cs.normal[release].min()) / max(fmax, 1e-300) if release.any() else 0.0
                pen = float(-cs.gap[add].min()) / self.h_top if add.any() else 0.0
                if tension <= 1e-6 and pen <= 1e-6:
                    return None
                raise SimulationError(
                    f"step {self.step_count + 1}: the contact active set cycles (a node in tension "
                    f"{tension:.2e} of the largest force, a free node penetrating {pen:.2e} h_top); use smaller steps")
        return new

    def _newton(self, u, p, d, active, ctl, E_step):
        """Newton iterations with a line search; with a contact the active set is updated between
        iterations once the residual is below 1e-3 of the force scale (and at convergence)."""
        opts = self.options
        c = self.contact
        state = self._evaluate(u, p, d, active, ctl)
        state["ctl_load"] = ctl["load"] is not None
        seen = set()
        changes = 0
        early = 0
        it = 0
        p_err_prev = math.inf
        while True:
            if not np.isfinite(state["norm"]):
                raise SimulationError(f"step {self.step_count + 1}: the residual is not finite at Newton iteration "
                                      f"{it} (an element inverted?); use smaller steps")
            rel = state["norm"] / state["ref"]
            # converged: force residual below rtol and pressure error below pressure_rtol of the largest
            # pressure, or (round-off floor of the K/G-amplified pressure error, reached for tiny
            # deformations) below 1e-4 and no longer falling
            pe = state["p_err"]
            converged = state["force_norm"] <= opts.rtol * state["ref"] and (
                pe <= max(opts.pressure_rtol, opts.rtol) or (pe <= 1e-4 and pe >= 0.5 * p_err_prev))
            p_err_prev = pe
            if c is not None and (converged or early < 20):
                # between iterations: add penetrating nodes, release nodes in tension once the force
                # residual is small; at convergence: the active-set test (cycles checked there only)
                frel = state["force_norm"] / state["ref"]
                if converged:
                    seen.add(active.tobytes())
                new = self._propose(state, active, seen, E_step,
                                    release_too=converged or frel <= self.options.release_below, converged=converged)
                if new is not None:
                    changes += 1
                    early += 0 if converged else 1
                    if changes > c.options.max_active_set_iterations:
                        raise SimulationError(
                            f"step {self.step_count + 1}: the contact active set did not settle after {changes - 1} "
                            f"changes (Newton iteration {it}, relative residual {rel:.3e}); use smaller steps")
                    active = new
                    self._snap(u, d, active)
                    state = self._evaluate(u, p, d, active, ctl)
                    state["ctl_load"] = ctl["load"] is not None
                    continue
            if converged:
                return u, p, d, state, it, changes, active
            if it >= opts.max_newton:
                raise SimulationError(f"step {self.step_count + 1}: Newton did not converge in {opts.max_newton} "
                                      f"iterations (relative residual {rel:.3e} > rtol {opts.rtol:g}); "
                                      "use smaller steps or a finer mesh")
            du, dp, dd = self._solve_system(state, ctl)
            it += 1
            alpha = 1.0
            best = None
            accepted = None
            st = None
            for _ls in range(12 if opts.line_search else 1):
                ut = u + alpha * du
                pt = p + alpha * dp if dp is not None else p
                dtr = d + alpha * dd
                self._snap(ut, dtr, active)
                st = self._evaluate(ut, pt, dtr, active, ctl)
                if np.isfinite(st["norm"]):
                    if best is None or st["force_norm"] < best[0]["force_norm"]:
                        best = (st, ut, pt, dtr)
                    # Armijo on the force residual or on the whole residual: the pressure error is
                    # slaved to the displacements (its second-order part, amplified by K/G, would
                    # reject good Newton steps), and near convergence the force part is round-off
                    armijo = 1.0 - 1e-4 * alpha
                    # a trial step may not push free nodes deeper than a quarter of the top element
                    # (snapping them onto the surface would then distort or invert the top layer)
                    deep = c is not None and self._free_penetration(st, active) > max(
                        0.25 * self.h_top, self._free_penetration(state, active))
                    if not deep and (st["force_norm"] <= armijo * state["force_norm"]
                                     or st["norm"] <= armijo * state["norm"] or not opts.line_search):
                        accepted = (st, ut, pt, dtr)
                        break
                alpha *= 0.5
            if accepted is None:
                if best is None:
                    raise SimulationError(f"step {self.step_count + 1}: Newton iteration {it} gives a non-finite "
                                          f"residual for every line-search step (relative residual {rel:.3e}); "
                                          "use smaller steps")
                accepted = best
                if accepted[0] is not st:
                    accepted = (self._evaluate(accepted[1], accepted[2], accepted[3], active, ctl),) + accepted[1:]
            state, u, p, d = accepted
            state["ctl_load"] = ctl["load"] is not None

    # -- outputs ------------------------------------------------------------------------
    def node_positions(self) -> np.ndarray:
        """Current positions of all displacement nodes (n, 2) [m]."""
        return self.disc.node_positions + self.u

    def cauchy_stress(self) -> np.ndarray:
        """Cauchy stress at the quadrature points, (n_qp, 3, 3) [Pa], from the last evaluation."""
        P = self.disc.stress.numpy()
        F = self.disc.defgrad.numpy()
        def mat(v):
            z = np.zeros(v.shape[0])
            return np.stack([np.stack([v[:, 0], v[:, 1], z], 1), np.stack([v[:, 2], v[:, 3], z], 1),
                             np.stack([z, z, v[:, 4]], 1)], 1)
        Pm, Fm = mat(P), mat(F)
        J = np.linalg.det(Fm)
        return np.einsum("qik,qjk->qij", Pm, Fm) / J[:, None, None]

    def quadrature_points(self) -> np.ndarray:
        """Reference positions of the quadrature points (n_qp, 2)."""
        import warp.fem as fem

        wp = self.wp
        out = wp.zeros(self.disc.n_qp, dtype=wp.vec2d, device=self.device)
        fem.interpolate(FK.qp_position, at=self.disc.quadrature, values={"out": out}, device=self.device)
        return out.numpy()


def _row_scatter(M: sp.csr_matrix, rows: np.ndarray, n: int) -> sp.csr_matrix:
    """Place the rows of ``M`` (k x n) at the row indices ``rows`` of an n x n matrix."""
    M = M.tocoo()
    return sp.csr_matrix((M.data, (rows[M.row], M.col)), shape=(n, n))
