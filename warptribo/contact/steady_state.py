"""Independent steady-state (moving-frame) solver for constant-speed sliding.

In steady sliding at speed ``v`` every field depends only on ``xi = x - v t`` (the indenter
frame). A surface mode ``exp(i k xi)`` then oscillates in every rubber point at the angular
frequency ``|k| v``, and the linear viscoelastic response of the half-space is that of the
complex plane-strain modulus at that frequency: for a rigid profile moving towards +x,

    u_k = 2 / (|k| E~_k) p_k,   E~_k = conj(E*(|k| v)) for k > 0,  E*(|k| v) for k < 0

(E* = (E' + i E'')/(1 - nu^2), the e^{+i w t} convention of the material model; a real
kernel since the spectrum is Hermitian). This is the same physics as the time-marcher but
an entirely separate algorithm and code path: no time stepping, no internal variables, and
instead of the conjugate gradient an active-set method (in the spirit of Kalker's
contact algorithms) on the dense, non-symmetric circulant influence matrix
``M_ij = c(xi_i - xi_j)``:

1. start from full contact;
2. solve ``M_II p_I - D = f_I`` (with ``sum p = N p_mean`` under load control, or with ``D``
   given) for the points ``I`` in contact;
3. drop points with ``p < 0``, add points with a negative gap; repeat until the set is
   stable (a repeated set switches to dropping only the most negative pressure).

Returns :class:`SteadyState` with the pressure, displacement, gap, approach, friction
(``mu = -sign(v) sum p h' / sum p``), contact fraction and the active-set iterations.
Dense: use it up to a few thousand points (the reference for tests and benchmarks).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, SimulationError
from ..materials import PronyModel


@dataclass
class SteadyState:
    xi: np.ndarray
    pressure: np.ndarray
    displacement: np.ndarray
    gap: np.ndarray
    penetration: float
    p_mean: float
    mu_hysteresis: float
    contact_fraction: float
    iterations: int
    residual: float

    def mu_total(self, interface_mu: float) -> float:
        m = self.mu_hysteresis
        return (m + interface_mu) / (1.0 - interface_mu * m)


def influence_kernel(material: PronyModel, n: int, length: float, speed: float, poisson: float = 0.5,
                     modulus: str = "complex") -> np.ndarray:
    """Real-space kernel c(xi_j) of the steady moving-frame compliance (see module doc).

    ``modulus``: ``complex`` (viscoelastic at |k| v), ``relaxed`` or ``glassy`` (elastic)."""
    kk = 2 * np.pi * np.fft.fftfreq(n, d=length / n)
    s = 1.0 / (1.0 - poisson ** 2)
    w = np.abs(kk) * abs(speed)
    if modulus == "complex":
        E = material.complex_modulus(w) * s
    elif modulus == "relaxed":
        E = np.full(n, material.E_inf * s, dtype=complex)
    elif modulus == "glassy":
        E = np.full(n, material.E0 * s, dtype=complex)
    else:
        raise InputError(f"modulus: {modulus!r} is not allowed; allowed: complex, relaxed, glassy")
    sgn = 1.0 if speed >= 0 else -1.0
    Et = np.where(sgn * kk > 0, np.conj(E), E)
    spec = np.zeros(n, dtype=complex)
    nz = kk != 0
    spec[nz] = 2.0 / (np.abs(kk[nz]) * Et[nz])
    spec[n // 2] = spec[n // 2].real             # Nyquist: the real part keeps the kernel real
    return np.fft.ifft(spec).real


def steady_state(material: PronyModel, heights, length: float, speed: float, *, poisson: float = 0.5,
                 pressure: float | None = None, penetration: float | None = None, modulus: str = "complex",
                 max_iter: int = 300) -> SteadyState:
    """Steady sliding of the periodic profile ``heights`` (samples at xi_j = j L/N, heights
    towards the rubber) at ``speed`` under mean ``pressure`` or approach ``penetration``."""
    h = np.asarray(heights, dtype=float).reshape(-1)
    n = h.size
    if n < 4:
        raise InputError(f"heights: need at least 4 points, got {n}")
    if (pressure is None) == (penetration is None):
        raise InputError("pressure: give exactly one of pressure and penetration")
    if pressure is not None and not (pressure > 0 and math.isfinite(pressure)):
        raise InputError(f"pressure: {pressure!r} Pa is out of range; allowed: > 0")
    if not math.isfinite(speed):
        raise InputError(f"speed: must be finite, got {speed!r}")
    c = influence_kernel(material, n, length, speed, poisson, modulus)
    idx = (np.arange(n)[:, None] - np.arange(n)[None, :]) % n
    M = c[idx]
    f = h - h.max()
    load = pressure is not None
    # start: full contact under load control, the geometric interference under penetration
    # control (full contact is singular there: the mean pressure is then undetermined)
    active = np.ones(n, dtype=bool) if load else (f + float(penetration) > 0)
    seen = set()
    p = np.zeros(n)
    D = 0.0 if load else float(penetration)
    if not load and D <= 0:
        p[:] = 0.0
        u = np.zeros(n)
        return SteadyState(np.arange(n) * length / n, p, u, u - f - D, D, 0.0, 0.0, 0.0, 0, 0.0)
    scale = float(np.ptp(h))
    it = 0
    for it in range(1, max_iter + 1):
        I = np.flatnonzero(active)
        m = I.size
        if m == 0:
            raise SimulationError("steady_state: the contact set became empty")
        if load:
            K = np.zeros((m + 1, m + 1))
            K[:m, :m] = M[np.ix_(I, I)]
            K[:m, m] = -1.0
            K[m, :m] = 1.0
            rhs = np.concatenate([f[I], [n * pressure]])
            sol = np.linalg.solve(K, rhs)
            pI, D = sol[:m], float(sol[m])
        else:
            if m == n:
                raise SimulationError("steady_state: the penetration gives full contact, where the mean "
                                      "pressure is undetermined on a half-space; prescribe the pressure")
            pI = np.linalg.solve(M[np.ix_(I, I)], f[I] + D)
        p = np.zeros(n)
        p[I] = pI
        u = M @ p
        gap = u - f - D
        neg = active & (p < 0)
        pen = (~active) & (gap < -1e-12 * scale)
        if not neg.any() and not pen.any():
            break
        key = active.tobytes()
        seen.add(key)
        new = (active & ~neg) | pen
        if new.tobytes() in seen and neg.any():        # cycling: remove the most negative only
            new = active.copy()
            new[np.argmin(np.where(active, p, np.inf))] = False
        active = new
    else:
        raise SimulationError(f"steady_state: active set did not settle in {max_iter} iterations")
    kk = 2 * np.pi * np.fft.fftfreq(n, d=length / n)
    slope = np.fft.ifft(1j * kk * np.fft.fft(h)).real
    P = p.sum()
    sgn = 1.0 if speed > 0 else (-1.0 if speed < 0 else 0.0)
    mu = float(-sgn * (p @ slope) / P) if P > 0 else 0.0
    on = p > 0
    res = max(float(np.abs(gap[on]).max()) if on.any() else 0.0,
              float(max(0.0, -gap[~on].min())) if (~on).any() else 0.0) / scale
    return SteadyState(np.arange(n) * length / n, p, u, gap, D, float(P / n), mu, float(on.mean()), it, res)
