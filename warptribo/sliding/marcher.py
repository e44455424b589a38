"""Time-marching viscoelastic sliding contact of a rigid periodic profile on rubber.

Model (1-D profile in plane strain, periodic with period ``L`` in the sliding direction x; or a
2-D surface ``(ny, nx)`` periodic over ``L`` x ``W``, 3-D contact, sliding along x):

* A rigid indenter with height profile ``h(xi)`` (heights grow towards the rubber, so the
  crests are the highest points) slides over a linear viscoelastic half-space. Its position
  is ``s(t)`` (:class:`warptribo.motion.Motion`, shared with the FE block); in the frame of the rubber the indenter occupies
  ``h(x - s(t))``, obtained from the samples of one period by an exact Fourier phase shift.
* Contact conditions on the surface normal displacement ``u`` (into the rubber, mean zero),
  the pressure ``p`` and the rigid approach ``D`` of the highest crest below the mean level
  of the deformed rubber surface::

      g = u - (h(x - s) - h_max + D) >= 0,   p >= 0,   p g = 0,

  with either the mean pressure ``mean(p)`` prescribed (``D`` is then an output) or ``D``.
  With a layer the mean mode has a finite compliance (zero for nu = 1/2) and ``u`` includes
  it: ``D`` is then the depth of the highest crest below the UNDEFORMED rubber surface (rigid
  base as datum, as in an FE model with a fixed bottom); for nu = 1/2, or a half-space, the
  mean displacement is zero / excluded and ``D`` is measured from the mean surface. A rigid
  mean mode cannot take a penetration at or beyond full contact (``InputError``).
* Rubber: for Fourier mode ``k`` the elastic half-space compliance is ``u_k = 2/(|k| E*) p_k``
  (E* = E/(1 - nu^2), Johnson, Contact Mechanics, ch. 2); for a 2-D surface the same with the
  wavevector length ``|q|`` (3-D half-space). With ``layer_thickness`` h the rubber is instead
  a layer bonded to a rigid base (frictionless top): ``u_k = (2/(|k| E*)) F(|k| h, nu) p_k``
  and a finite mean-mode compliance (uniaxial strain), see :mod:`.layer`. In general
  ``u_k = c_k p_k / E*``. With a Prony material and a constant
  Poisson ratio the pressure of mode ``k`` is the hereditary integral of the "strain"
  ``eps_k = u_k / c_k`` (``|k| u_k / 2`` for the half-space) with the plane-strain relaxation modulus
  ``E*(t) = E*_inf + sum_i E*_i exp(-t/tau_i)``: ``p_k = E*_inf eps_k + sum_i sigma_ik`` with
  ``d sigma_ik/dt + sigma_ik/tau_i = E*_i d eps_k/dt``.
* Time integration (exponential integrator): over a step ``dt`` with ``eps`` linear in time
  the arm equation is solved exactly::

      sigma_i(n+1) = a_i sigma_i(n) + E*_i g_i (eps(n+1) - eps(n)),
      a_i = exp(-dt/tau_i),  g_i = (tau_i/dt)(1 - a_i),

  so ``p_k(n+1) = E_eff eps_k(n+1) + H_k`` with ``E_eff = E*_inf + sum_i E*_i g_i`` and a
  history ``H_k`` known from step n. Each step is therefore an elastic contact problem with
  modulus ``E_eff`` and a known history displacement ``-2 H_k/(|k| E_eff)``; it is solved by the
  Polonsky–Keer constrained conjugate gradient (Wear 231, 1999) of :mod:`.constrained_cg`
  (shared with :mod:`.two_bodies`), each iteration two products with the FFT-diagonal
  compliance (:class:`.compliance.PeriodicCompliance`; ``SolverOptions.fft``: scipy on the
  host, or Warp kernels that keep the whole iteration on the device, :mod:`.fft`) and
  point-wise Warp kernels that also compute the CG scalars (:mod:`.sliding_cg_kernels`).
  The scheme is unconditionally stable and second
  order in ``dt`` for smooth strain histories (the piecewise-linear strain interpolation is
  the trapezoidal-type error), tested in ``tests/test_sliding_time.py``.
* Start (:meth:`SlidingContact.start`): the load is applied suddenly at ``s(0)`` (glassy
  response, the default) or after a long dwell (relaxed response); then sliding starts.

Outputs per step (:class:`StepResult`): mean pressure, approach ``D``, hysteresis friction
``mu_h = -sign(v) sum p h'(x - s) / sum p`` (the horizontal component of the pressure acting
on the inclined indenter surface over the normal force), total friction with an interface
Coulomb coefficient ``mu_i`` resolved on the inclined surface,
``mu = (mu_h + mu_i) / (1 - mu_i mu_h)`` (the tangential traction is assumed not to change
the normal displacement: exact for nu = 0.5, Goodman's approximation otherwise), contact
fraction, the power of the hysteresis friction ``-F_x v`` and the power dissipated in the
dashpots ``sum_k w_k c_k sum_i |sigma_ik|^2 / (E*_i tau_i)`` computed from the internal
variables (equal in steady state; per unit nominal area).

SI units throughout.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import fft as sfft

from ..errors import InputError
from ..materials import PronyModel
from ..motion import Motion  # the shared speed history (also importable from here)
from ..params import param, validate
from ..warp_util import ensure_kernels, resolve_device, warp
from .compliance import PeriodicCompliance
from .constrained_cg import ConstrainedCG, HostIO
from ..fft.warp_fft import BACKENDS
from .layer import check_layer_thickness, surface_compliance


# --------------------------------------------------------------------------------------
# motion and options
# --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class SolverOptions:
    """Numerical options of the per-step contact solve."""

    tol: float = param(1e-8, lo=0.0, lo_open=True, hi=1e-2,
                       doc="relative pressure change at which the CG stops")
    max_iter: int = param(2000, lo=1, doc="CG iterations allowed per step")
    gap_tol: float = param(1e-6, lo=0.0, lo_open=True,
                           doc="allowed gap residual relative to the profile height range")
    fft: str = param("auto", choices=BACKENDS,
                     doc="FFT of the CG: 'host' (scipy), 'warp' (Warp kernels on the device, power-of-two "
                         "grids), 'cupy' (cuFFT through CuPy, CUDA) or 'auto' (scipy on the CPU; cupy on "
                         "CUDA when installed, else warp where the grid allows)")

    def __post_init__(self):
        validate(self)


@dataclass
class StepResult:
    t: float
    s: float
    v: float
    p_mean: float
    penetration: float
    mu_hysteresis: float
    mu_total: float
    contact_fraction: float
    power_friction: float       # -F_x v of the hysteresis friction, W/m^2 of nominal area
    power_dissipated: float     # dashpot dissipation from the internal variables, W/m^2
    iterations: int
    residual: float

    COLUMNS = ("t_s", "s_m", "v_m_s", "p_mean_Pa", "penetration_m", "mu_hysteresis", "mu_total",
               "contact_fraction", "power_friction_W_m2", "power_dissipated_W_m2", "cg_iterations",
               "residual")

    def row(self) -> list[float]:
        return [self.t, self.s, self.v, self.p_mean, self.penetration, self.mu_hysteresis, self.mu_total,
                self.contact_fraction, self.power_friction, self.power_dissipated, float(self.iterations),
                self.residual]


def check_material(material: PronyModel, field_name: str = "material") -> None:
    if not isinstance(material, PronyModel):
        raise InputError(f"{field_name}: expected a PronyModel, got {type(material).__name__}")
    if material.E0 <= 0:  # pragma: no cover - PronyModel already refuses this
        raise InputError(f"{field_name}: the glassy modulus must be > 0")


def check_profile(heights, length: float):
    """Heights as a float array: 1-D (n,) with n even >= 8, or 2-D (ny, nx), both even, nx >= 8."""
    h = np.asarray(heights, dtype=float)
    if h.ndim == 1:
        if h.size < 8 or h.size % 2:
            raise InputError(f"heights: need an even number of points >= 8, got {h.size}")
    elif h.ndim == 2:
        ny, nx = h.shape
        if nx < 8 or nx % 2 or ny < 2 or ny % 2:
            raise InputError(f"heights: a 2-D surface needs an even nx >= 8 and an even ny >= 2, got {h.shape}")
    else:
        raise InputError(f"heights: expected a 1-D profile or a 2-D surface (ny, nx), got {h.ndim} dimensions")
    if not np.all(np.isfinite(h)):
        raise InputError("heights: contain NaN or infinite values")
    if not (math.isfinite(length) and length > 0):
        raise InputError(f"length: must be finite and > 0, got {length!r}")
    if np.ptp(h) <= 0:
        raise InputError("heights: the profile is flat; a flat indenter gives uniform pressure and no hysteresis")
    return h


def wavenumbers(n: int, length: float) -> np.ndarray:
    """Angular wavenumbers of the rfft modes 0..n/2 of a period ``length``."""
    return 2 * np.pi * np.arange(n // 2 + 1) / length


def mode_weights(n: int) -> np.ndarray:
    """Parseval weights: mean(a b) = sum_m w_m Re(conj(A_m) B_m) / n^2 for rfft amplitudes."""
    w = np.full(n // 2 + 1, 2.0)
    w[0] = 1.0
    w[-1] = 1.0
    return w


# --------------------------------------------------------------------------------------
# the solver
# --------------------------------------------------------------------------------------

def plane_strain_arms(material: PronyModel, poisson: float, dt: float):
    """Plane-strain Prony arms over a step ``dt`` of the exponential integrator (module doc):
    E*_inf = E_inf/(1 - nu^2), E*_i = E_i/(1 - nu^2) and tau_i of the arms with E_i > 0,
    a_i = exp(-dt/tau_i), g_i = (tau_i/dt)(1 - a_i), E_eff = E*_inf + sum_i E*_i g_i.
    Returns (E*_inf, E*_i, tau_i, a_i, g_i, E_eff)."""
    s = 1.0 / (1.0 - poisson ** 2)
    Ei = np.asarray(material.E, dtype=float) * s
    tau = np.asarray(material.tau, dtype=float)
    keep = Ei > 0
    Ei, tau = Ei[keep], tau[keep]
    x = dt / tau
    a = np.exp(-x)
    g = -np.expm1(-x) / x
    Einf = material.E_inf * s
    return Einf, Ei, tau, a, g, Einf + float(np.sum(Ei * g))


class PronyModes:
    """Per-mode Maxwell state on the device, shared by the sliding and the two-body solvers.

    ``_alloc_modes`` sets the plane-strain arms (:func:`plane_strain_arms`) and allocates, for
    ``n_modes`` Fourier modes, the arm stresses ``sig_re/sig_im`` (mode-major, ``nt`` per mode),
    the old/new strains, the history and the dissipation per mode, and the arm constants
    (``arm_E``, ``arm_a_w``, ``arm_g_w``, ``arm_eta`` = E_i tau_i). Without arms (an elastic
    material) every per-arm buffer keeps one harmless entry so the kernels need no special case.
    """

    def _alloc_modes(self, material: PronyModel, poisson: float, dt: float, n_modes: int, wp, device):
        self.Einf, self.Ei, self.tau, self.arm_a, self.arm_g, self.Eeff = plane_strain_arms(material, poisson, dt)
        self.nt = int(self.Ei.size)
        f64 = wp.float64
        z = lambda m: wp.zeros(m, dtype=f64, device=device)  # noqa: E731
        nt = max(self.nt, 1)
        self.sig_re, self.sig_im = z(n_modes * nt), z(n_modes * nt)
        self.eo_re, self.eo_im, self.en_re, self.en_im = (z(n_modes) for _ in range(4))
        self.H_re, self.H_im, self.diss = z(n_modes), z(n_modes), z(n_modes)
        arr = lambda a: wp.array(np.ascontiguousarray(a, dtype=float), dtype=f64, device=device)  # noqa: E731
        self.arm_E = arr(self.Ei if self.nt else [0.0])
        self.arm_a_w = arr(self.arm_a if self.nt else [0.0])
        self.arm_g_w = arr(self.arm_g if self.nt else [0.0])
        self.arm_eta = arr(self.Ei * self.tau if self.nt else [1.0])


class SlidingContact(PronyModes):
    """Time-marching solver (see the module docstring).

    ``heights``: ``N`` samples of one period of the indenter profile at ``x_j = j L / N`` [m],
    or a 2-D array ``(ny, nx)`` over ``length`` x ``width`` (rows along x, sliding along x;
    ``width`` defaults to square cells); ``length``: the period ``L`` [m]; ``material``: a :class:`PronyModel` (already at the
    temperature wanted); ``poisson``: constant Poisson ratio; exactly one of ``pressure``
    (mean pressure, Pa) and ``penetration`` (approach D, m); ``dt``: time step [s];
    ``interface_mu``: interface Coulomb coefficient; ``start``: ``instant`` or ``relaxed``
    (see :meth:`start`); ``layer_thickness``: None (half-space) or the thickness [m] of a rubber
    layer bonded to a rigid base; ``shape_fn``: optional ``s -> (h(x - s), dh/dx(x - s))`` on the grid
    (flat or shaped like ``heights``) used instead of the Fourier shift, e.g. for a ball cap
    whose periodic extension has kinks; ``device``: Warp device name.
    """

    def __init__(self, material: PronyModel, heights, length: float, *, dt: float, width: float | None = None,
                 motion: Motion | None = None, poisson: float = 0.5, pressure: float | None = None,
                 penetration: float | None = None, interface_mu: float = 0.0,
                 options: SolverOptions | None = None, start: str = "instant", shape_fn=None,
                 layer_thickness: float | None = None, device: str = "cpu"):
        check_material(material)
        self.h2 = check_profile(heights, length)
        self.h = self.h2.reshape(-1)
        self.L = float(length)
        if self.h2.ndim == 2:
            ny, nx = self.h2.shape
            self.W = float(width) if width is not None else self.L * ny / nx
            if not (math.isfinite(self.W) and self.W > 0):
                raise InputError(f"width: must be finite and > 0, got {width!r}")
        else:
            self.W = None
        if not (-1.0 < poisson <= 0.5):
            raise InputError(f"poisson: {poisson!r} is out of range; allowed: > -1 and <= 0.5")
        if (pressure is None) == (penetration is None):
            raise InputError("pressure: give exactly one of pressure (mean pressure) and penetration")
        if pressure is not None and not (math.isfinite(pressure) and pressure > 0):
            raise InputError(f"pressure: {pressure!r} Pa is out of range; allowed: > 0")
        if penetration is not None and not math.isfinite(penetration):
            raise InputError(f"penetration: must be finite, got {penetration!r}")
        if not (math.isfinite(dt) and dt > 0):
            raise InputError(f"dt: {dt!r} s is out of range; allowed: > 0")
        if not (math.isfinite(interface_mu) and 0 <= interface_mu < 10):
            raise InputError(f"interface_mu: {interface_mu!r} is out of range; allowed: >= 0 and < 10")
        if start not in ("instant", "relaxed"):
            raise InputError(f"start: {start!r} is not allowed; allowed: 'instant', 'relaxed'")
        self.start_mode = start
        self.shape_fn = shape_fn
        self.layer_thickness = check_layer_thickness(layer_thickness)
        if start == "relaxed" and material.E_inf <= 0:
            raise InputError("material: a relaxed start needs a relaxed modulus E_inf > 0 "
                             f"(got {material.E_inf:g} Pa); use start='instant'")
        self.material = material
        self.nu = float(poisson)
        self.motion = motion or Motion()
        self.options = options or SolverOptions()
        self.dt = float(dt)
        self.mu_i = float(interface_mu)
        self.control = "pressure" if pressure is not None else "penetration"
        self.p_target = float(pressure) if pressure is not None else None
        self.D_target = float(penetration) if penetration is not None else None
        self.device_name = device
        self.wp = warp()
        self.device = resolve_device(device)
        self._build()
        self._check_penetration()

    def _check_penetration(self):
        """A rigid (or excluded) mean mode fixes the mean surface: full contact is reached at
        D = crest height above the mean profile, and no pressure can push further."""
        if self.control != "penetration" or self.c[0] > 0:
            return
        crest = self.hmax - float(self.h.mean())
        if self.D_target >= crest * (1 - 1e-9):
            kind = "a half-space" if self.layer_thickness is None else "an incompressible layer (nu = 0.5)"
            raise InputError(f"penetration: {self.D_target:g} m reaches full contact (crest {crest:g} m above the "
                             f"mean profile); the mean surface of {kind} cannot move, so no pressure pushes "
                             f"further; prescribe the pressure or a smaller penetration")

    # -- set-up ---------------------------------------------------------------------
    def _build(self):
        wp, dev = self.wp, self.device
        n = self.h.size
        self.n = n
        self.shape = self.h2.shape
        nx = self.shape[-1]
        kx = wavenumbers(nx, self.L)
        if self.h2.ndim == 1:
            self.mshape = (nx // 2 + 1,)
            self.k = kx                                          # sliding-direction wavenumber
            q = np.abs(kx)
            wm = mode_weights(nx)
        else:
            ny = self.shape[0]
            ky = 2 * np.pi * np.fft.fftfreq(ny, d=self.W / ny)
            KX, KY = np.meshgrid(kx, ky)
            self.mshape = KX.shape
            self.k = KX.reshape(-1)
            q = np.hypot(KX, KY).reshape(-1)
            wm = np.tile(mode_weights(nx), ny)
        self.nm = int(np.prod(self.mshape))
        self.q = q
        # u_q = c_q p_q / E*: half-space 2/|q| (mean mode excluded, c_0 = 0) or a bonded layer
        self.c = surface_compliance(q, self.layer_thickness, self.nu)   # compliance per unit modulus
        self.hmax = float(self.h.max())
        self.hrange = float(np.ptp(self.h))
        self.hhat = self._fwd(self.h)
        self._alloc_modes(self.material, self.nu, self.dt, self.nm, wp, dev)
        # per point (the CG owns its own work arrays, the pressure among them)
        self.slope = wp.zeros(n, dtype=wp.float64, device=dev)
        self.forces = wp.zeros(4, dtype=wp.float64, device=dev)
        self.wm = wm
        self.time = 0.0
        self.steps = 0
        self.iterations_total = 0
        self.cpu = self.device.is_cpu
        self._build_cg()

    def _build_cg(self):
        """The constrained CG (:mod:`.constrained_cg`) with the FFT-diagonal compliance; the
        host product goes through ``_fwd``/``_inv`` (looked up per call), the Warp backend
        keeps a whole iteration on the device as one captured graph."""
        self._io = HostIO(self.device)
        op = PeriodicCompliance(self.shape, self.options.fft, self._io, self.device,
                                product=lambda spec, x: self._inv(spec * self._fwd(x)))
        self.fft_backend, self.fft_reason = op.backend, op.reason
        self.cg = ConstrainedCG(self.n, op, self.options, self.device, self._io)
        self.p = self.cg.p          # the contact pressure lives in the CG's array

    # host <-> device helpers (zero copy on the CPU)
    def _host(self, a):
        return self._io.host(a)

    def _put(self, a, values):
        self._io.put(a, values)

    def _fwd(self, x) -> np.ndarray:
        """Flat real field -> flat rfft(n) modes."""
        return sfft.rfftn(np.asarray(x).reshape(self.shape)).reshape(-1)

    def _inv(self, X) -> np.ndarray:
        """Flat rfft(n) modes -> flat real field."""
        return sfft.irfftn(np.asarray(X).reshape(self.mshape), s=self.shape).reshape(-1)

    def shifted_profile(self, s: float):
        """(h(x - s), dh/dx(x - s)) on the grid, by an exact Fourier phase shift."""
        ph = self.hhat * np.exp(-1j * self.k * s)
        return self._inv(ph), self._inv(1j * self.k * ph)

    # -- the constrained contact solve (Polonsky–Keer CG) --------------------------------
    def _solve_contact(self, spec: np.ndarray, g0: np.ndarray, p_mean: float | None):
        """Solve g = C p + g0 - D >= 0, p >= 0, p g = 0 with C = irfft(spec * rfft(.)).

        ``p_mean`` given: load control (D is the multiplier, returned); None: g0 already
        contains -D. Works in place on ``self.p``. Returns (D, iterations, residual).
        """
        n = self.n
        load = p_mean is not None
        # cold start every solve: a uniform pressure (load control) or the geometric
        # interference (penetration control). Measured: the conjugate gradient needs as many
        # iterations from the previous step's pressure, and a warm start can stall when a tiny
        # contact has moved by several cells.
        if load:
            p_init = np.full(n, p_mean)
        else:
            p_init = np.maximum(-np.asarray(g0), 0.0) * self.Eeff * 2 * np.pi / self.L
        return self.cg.solve(spec, g0, p_init, p_mean * n if load else None, self.hrange,
                             where=f"step {self.steps + 1} (t = {self.time:.4g} s)",
                             hint="raise max_iter or refine the grid/time step")

    # -- stepping -------------------------------------------------------------------
    def _eps_from(self, P: np.ndarray, H: np.ndarray, E: float) -> np.ndarray:
        eps = (P - H) / E
        if self.c[0] == 0.0:       # mean mode excluded (half-space) or rigid (nu = 0.5 layer)
            eps[0] = 0.0
        return eps

    def _target(self, s: float):
        if self.shape_fn is not None:                  # exact shifted shape from the caller
            hs, slope = self.shape_fn(s)
            hs = np.asarray(hs, dtype=float).reshape(-1)
            slope = np.asarray(slope, dtype=float).reshape(-1)
            f = hs - self.hmax
            return f, slope
        hs, slope = self.shifted_profile(s)
        f = hs - self.hmax
        return f, slope

    def start(self) -> StepResult:
        """Contact at s(0) before sliding starts; the arm stresses follow ``self.start_mode``:

        * ``instant`` (default): the load is applied suddenly to the stress-free rubber, so the
          response is glassy (modulus E0*) and every arm carries ``E*_i eps0``. Arms much slower
          than a sliding period then already hold what steady sliding asks of them, and arms
          much faster relax within a fraction of a period: the quickest way to steady state.
        * ``relaxed``: the indenter has rested long enough for full relaxation (modulus E*_inf,
          arm stresses zero). Arms slower than the run keep this memory as a pattern frozen
          into the rubber (physically right, but slow to forget).
        """
        self.time = 0.0
        self.steps = 0
        s0 = self.motion.position(0.0)
        f, slope = self._target(s0)
        E0 = self.Einf if self.start_mode == "relaxed" else self.Einf + float(self.Ei.sum())
        spec = self.c / E0
        g0 = -f if self.control == "pressure" else -f - self.D_target
        D, it, res = self._solve_contact(spec, g0, self.p_target)
        if self.control == "penetration":
            D = self.D_target
        P = self._fwd(self._host(self.p))
        eps = self._eps_from(P, np.zeros_like(P), E0)
        if self.start_mode == "relaxed" or not self.nt:
            for a in (self.sig_re, self.sig_im):
                a.zero_()
        else:
            self._put(self.sig_re, np.outer(eps.real, self.Ei).reshape(-1))
            self._put(self.sig_im, np.outer(eps.imag, self.Ei).reshape(-1))
        self._put(self.eo_re, eps.real); self._put(self.eo_im, eps.imag)
        self._put(self.en_re, eps.real); self._put(self.en_im, eps.imag)
        self._advance_arms()
        self.iterations_total += it
        return self._result(s0, self.motion.velocity(0.0), slope, D, it, res)

    def _advance_arms(self) -> None:
        """Exact update of the Prony arm stresses over one step (Warp kernel, one thread per mode)."""
        if self.nt:
            from . import sliding_kernels as K
            ensure_kernels(K, self.device)
            self.wp.launch(K.advance_arms, dim=self.nm,
                           inputs=[self.sig_re, self.sig_im, self.eo_re, self.eo_im, self.en_re, self.en_im,
                                   self.arm_E, self.arm_a_w, self.arm_g_w, self.arm_eta, self.nt,
                                   self.H_re, self.H_im, self.diss], device=self.device)

    def step(self) -> StepResult:
        """Advance one time step."""
        t1 = self.time + self.dt
        s1 = self.motion.position(t1)
        f, slope = self._target(s1)
        H = self._host(self.H_re) + 1j * self._host(self.H_im)
        spec = self.c / self.Eeff
        uh = self._inv(-spec * H)
        g0 = uh - f if self.control == "pressure" else uh - f - self.D_target
        D, it, res = self._solve_contact(spec, g0, self.p_target)
        if self.control == "penetration":
            D = self.D_target
        P = self._fwd(self._host(self.p))
        eps = self._eps_from(P, H, self.Eeff)
        self._put(self.en_re, eps.real); self._put(self.en_im, eps.imag)
        self._advance_arms()
        self.eo_re, self.en_re = self.en_re, self.eo_re
        self.eo_im, self.en_im = self.en_im, self.eo_im
        self.time = t1
        self.steps += 1
        self.iterations_total += it
        return self._result(s1, self.motion.velocity(t1), slope, D, it, res)

    def _result(self, s, v, slope, D, it, res) -> StepResult:
        wp = self.wp
        from . import sliding_kernels as K
        ensure_kernels(K, self.device)
        self._put(self.slope, slope)
        self.forces.zero_()
        wp.launch(K.surface_forces, dim=self.n, inputs=[self.p, self.slope, self.forces], device=self.device)
        F = self._host(self.forces)
        psum, psl, nc = float(F[0]), float(F[1]), float(F[2])
        n = self.n
        sgn = 1.0 if v > 0 else (-1.0 if v < 0 else 0.0)
        mu_h = -sgn * psl / psum if psum > 0 else 0.0
        mi = self.mu_i * abs(sgn)
        mu_t = (mu_h + mi) / (1.0 - mi * mu_h) if psum > 0 else 0.0
        p_mean = psum / n
        power_f = -psl / n * v
        diss = float(np.sum(self.wm * self.c * self._host(self.diss))) / n ** 2 if self.nt else 0.0
        return StepResult(self.time, s, v, p_mean, D, mu_h, mu_t, nc / n, power_f, diss, it, res)

    def pressure(self) -> np.ndarray:
        """Current pressure on the rubber grid x_j = j L / N (shape of the heights) [Pa]."""
        return np.array(self._host(self.p)).reshape(self.shape)

    def displacement(self) -> np.ndarray:
        """Current surface displacement on the rubber grid [m] (mean zero unless the rubber is a
        compressible layer, whose mean displacement is measured from the undeformed surface)."""
        eps = self._host(self.eo_re) + 1j * self._host(self.eo_im)   # latest strain (swapped in)
        return self._inv(self.c * eps).reshape(self.shape)


# --------------------------------------------------------------------------------------
# running to steady state
# --------------------------------------------------------------------------------------

@dataclass
class SlidingRun:
    """Result of :func:`run_to_steady`: per-step rows, per-period means, snapshots."""

    steps: list
    period_means: list            # dicts of period-averaged outputs
    steady: dict                  # the last period's means
    steady_state_reached: bool
    periods: int
    snapshots: list = field(default_factory=list)   # (t, s, pressure array)
    wall_time_s: float = 0.0
    iterations_total: int = 0


def _period_mean(rows: list[StepResult]) -> dict:
    """Trapezoidal time average over one period of rows (first and last at period ends)."""
    out = {}
    for name in ("p_mean", "penetration", "mu_hysteresis", "mu_total", "contact_fraction",
                 "power_friction", "power_dissipated"):
        y = np.array([getattr(r, name) for r in rows])
        out[name] = float(0.5 * (y[0] + y[-1]) + y[1:-1].sum()) / (len(rows) - 1)
    # friction as the ratio of the mean forces (what a force-averaging FE post-processor reports)
    fx = np.array([r.mu_hysteresis * r.p_mean for r in rows])
    pz = np.array([r.p_mean for r in rows])
    trap = lambda y: 0.5 * (y[0] + y[-1]) + y[1:-1].sum()  # noqa: E731
    out["mu_hysteresis_force_ratio"] = float(trap(fx) / trap(pz)) if trap(pz) > 0 else 0.0
    out["cg_iterations"] = float(np.mean([r.iterations for r in rows]))
    out["residual_max"] = float(max(r.residual for r in rows))
    return out


def run_to_steady(sc: SlidingContact, steps_per_period: int, min_periods: int = 2, max_periods: int = 20,
                  steady_tol: float = 1e-3, on_step=None, snapshots_per_period: int = 0,
                  max_wall_s: float | None = None) -> SlidingRun:
    """Slide at constant speed period by period until the period-averaged hysteresis
    friction changes by less than ``steady_tol`` (relative, or absolute 1e-7) between two
    successive periods (at least ``min_periods``). The period is ``L / |v|`` and ``sc.dt``
    must equal it divided by ``steps_per_period``. A ``ramp`` motion first accelerates from
    rest over ``ramp_time`` (a whole number of steps; these steps are kept in ``steps`` but
    belong to no period), then the periods at the final speed follow. Returns a
    :class:`SlidingRun`; ``steady_state_reached`` is False when ``max_periods`` (or
    ``max_wall_s``) ran out."""
    if sc.motion.kind not in ("constant", "ramp"):
        raise InputError("motion: run_to_steady needs constant-speed motion or a ramp to a constant speed")
    T = sc.L / abs(sc.motion.speed)
    if abs(sc.dt * steps_per_period / T - 1) > 1e-9:
        raise InputError(f"dt: must be the period {T:g} s / steps_per_period ({steps_per_period})")
    ramp_steps = 0
    if sc.motion.kind == "ramp":
        ramp_steps = int(round(sc.motion.ramp_time / sc.dt))
        if ramp_steps < 1 or abs(ramp_steps * sc.dt / sc.motion.ramp_time - 1) > 1e-9:
            raise InputError(f"ramp_time: {sc.motion.ramp_time:g} s must be a whole number of time steps "
                             f"of {sc.dt:g} s")
    t0 = time.perf_counter()
    rows = []

    def record(r: StepResult) -> StepResult:
        rows.append(r)
        if on_step:
            on_step(r)
        return r

    record(sc.start())
    for _ in range(ramp_steps):
        record(sc.step())
    means = []
    snaps = []
    reached = False
    every = max(1, steps_per_period // snapshots_per_period) if snapshots_per_period else 0
    for period in range(1, max_periods + 1):
        start = len(rows) - 1
        for j in range(steps_per_period):
            r = record(sc.step())
            if every and (j + 1) % every == 0:
                snaps.append((r.t, r.s, sc.pressure()))
        m = _period_mean(rows[start:])
        m["period"] = period
        means.append(m)
        if period >= min_periods:
            a, b = means[-2]["mu_hysteresis"], means[-1]["mu_hysteresis"]
            if abs(b - a) <= max(steady_tol * abs(b), 1e-7):
                reached = True
                break
        if max_wall_s is not None and time.perf_counter() - t0 > max_wall_s:
            break
    return SlidingRun(rows, means, means[-1], reached, len(means), snaps, time.perf_counter() - t0,
                      sc.iterations_total)


def contact_patches(p) -> list[tuple[float, float]]:
    """The contiguous loaded intervals of a periodic pressure array ``p`` (an interval may wrap
    around the cell's end): ``(width, load share)`` of each, the width as the fraction of grid
    points it holds (as ``contact_fraction``), the share as its part of the total load."""
    p = np.asarray(p, dtype=float)
    n = p.size
    on = p > 0
    if not on.any():
        return []
    if on.all():
        return [(1.0, 1.0)]
    start = int(np.flatnonzero(~on)[0])          # roll so that the array starts unloaded
    q, o = np.roll(p, -start), np.roll(on, -start)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], o.astype(np.int8), [0]])))
    total = float(q[o].sum())
    return [((b - a) / n, float(q[a:b].sum()) / total) for a, b in zip(edges[::2], edges[1::2])]


def patch_fraction(p) -> float:
    """Load-weighted mean width of the contact patches of ``p`` (:func:`contact_patches`), as a
    fraction of the cell: the width a point of the rubber spends in contact on a pass through
    the patch that carries the typical load; equals the contact fraction for one patch."""
    patches = contact_patches(p)
    return float(sum(w * f for w, f in patches)) if patches else 0.0


def refined_contact_fraction(p) -> float:
    """Contact fraction of a periodic pressure array with each contact edge located
    between grid points. Near the edge of a smooth indenter ``p^2`` is about linear in the
    distance to the edge (square-root edge), so the edge is found by extrapolating ``p^2``
    linearly through the two points inside the last loaded one (the last point itself is
    the least accurate of a discrete solution); each contact interval then spans
    ``(n_points - 1) dx`` plus the two edge offsets. Intervals of fewer than 3 points get
    half a cell at each end."""
    p = np.asarray(p, dtype=float)
    n = p.size
    on = p > 0
    if on.all() or not on.any():
        return float(on.mean())
    total = 0.0
    for direction in (1, -1):
        nxt = np.roll(on, -direction)
        for e in np.flatnonzero(on & ~nxt):           # last loaded point before a free one
            i1, i2 = (e - direction) % n, (e - 2 * direction) % n
            d = p[i2] ** 2 - p[i1] ** 2
            if on[i1] and on[i2] and d > 0:
                off = p[i1] ** 2 / d - 1.0
                total += min(max(off, -0.5), 1.0)
            else:
                total += 0.5
    n_intervals = int(np.count_nonzero(on & ~np.roll(on, -1)))
    return float((on.sum() - n_intervals + total) / n)
