"""Warp kernels of the viscoelastic sliding-contact time-marcher (one Warp module).

Two kinds of work run here, both in float64:

* per mode (Fourier mode ``m`` of the rubber surface, ``n_terms`` Prony arms each):
  the exact exponential-integrator update of the arm stresses and the history term
  of the next step (:func:`advance_arms`);
* per surface point: the steps of the Polonsky–Keer constrained conjugate gradient
  (gap, direction, step, projection, load scaling) with the few scalar sums each step
  needs accumulated in a small ``sums`` array.

Complex modal amplitudes are stored as separate real and imaginary float64 arrays;
arm ``i`` of mode ``m`` sits at ``m * n_terms + i``.
"""

import warp as wp

# slots of the scalar-sum array used by the contact kernels
S_GSUM = 0      # sum of g over the contact set
S_NC = 1        # number of contact points
S_GG = 2        # sum of g^2 over the contact set
S_RSUM = 3      # sum of r over the contact set
S_TSUM = 4      # sum of t over the contact set
S_GT = 5        # sum of g t over the contact set
S_RT = 6        # sum of r t over the contact set
S_NOL = 7       # number of points that entered contact (overlap set)
S_PSUM = 8      # sum of p after the step
S_DP = 9        # sum |p_new - p_old| after scaling
S_PSUM2 = 10    # sum of p after scaling
N_SUMS = 12


@wp.kernel
def advance_arms(sig_re: wp.array(dtype=wp.float64), sig_im: wp.array(dtype=wp.float64),
                 eps_old_re: wp.array(dtype=wp.float64), eps_old_im: wp.array(dtype=wp.float64),
                 eps_new_re: wp.array(dtype=wp.float64), eps_new_im: wp.array(dtype=wp.float64),
                 arm_E: wp.array(dtype=wp.float64), arm_a: wp.array(dtype=wp.float64),
                 arm_g: wp.array(dtype=wp.float64), arm_eta: wp.array(dtype=wp.float64),
                 n_terms: int,
                 hist_re: wp.array(dtype=wp.float64), hist_im: wp.array(dtype=wp.float64),
                 diss: wp.array(dtype=wp.float64)):
    """One step of every Maxwell arm of mode m, exact for a strain linear in time:

        sigma_i <- a_i sigma_i + E_i g_i (eps_new - eps_old),  a_i = exp(-dt/tau_i),
        g_i = (tau_i/dt)(1 - a_i);
    then the history of the next step H = sum_i (a_i sigma_i - E_i g_i eps_new) and the
    dissipation density sum_i |sigma_i|^2 / eta_i (eta_i = E_i tau_i)."""
    m = wp.tid()
    dre = eps_new_re[m] - eps_old_re[m]
    dim = eps_new_im[m] - eps_old_im[m]
    hre = wp.float64(0.0)
    him = wp.float64(0.0)
    dsum = wp.float64(0.0)
    base = m * n_terms
    for i in range(n_terms):
        E = arm_E[i]
        a = arm_a[i]
        g = arm_g[i]
        sr = a * sig_re[base + i] + E * g * dre
        si = a * sig_im[base + i] + E * g * dim
        sig_re[base + i] = sr
        sig_im[base + i] = si
        hre = hre + a * sr - E * g * eps_new_re[m]
        him = him + a * si - E * g * eps_new_im[m]
        dsum = dsum + (sr * sr + si * si) / arm_eta[i]
    hist_re[m] = hre
    hist_im[m] = him
    diss[m] = dsum


@wp.kernel
def pk_gap(u: wp.array(dtype=wp.float64), g0: wp.array(dtype=wp.float64), p: wp.array(dtype=wp.float64),
           g: wp.array(dtype=wp.float64), sums: wp.array(dtype=wp.float64)):
    """g = u + g0 (g0 = history displacement - target); sums of g and count over p > 0."""
    i = wp.tid()
    gi = u[i] + g0[i]
    g[i] = gi
    if p[i] > wp.float64(0.0):
        wp.atomic_add(sums, S_GSUM, gi)
        wp.atomic_add(sums, S_NC, wp.float64(1.0))


@wp.kernel
def pk_shift(g: wp.array(dtype=wp.float64), p: wp.array(dtype=wp.float64), shift: wp.float64,
             sums: wp.array(dtype=wp.float64)):
    """g -= shift everywhere; sum of g^2 over the contact set."""
    i = wp.tid()
    gi = g[i] - shift
    g[i] = gi
    if p[i] > wp.float64(0.0):
        wp.atomic_add(sums, S_GG, gi * gi)


@wp.kernel
def pk_direction(g: wp.array(dtype=wp.float64), p: wp.array(dtype=wp.float64), beta: wp.float64,
                 t: wp.array(dtype=wp.float64)):
    """Conjugate direction t = g + beta t on the contact set, 0 elsewhere."""
    i = wp.tid()
    if p[i] > wp.float64(0.0):
        t[i] = g[i] + beta * t[i]
    else:
        t[i] = wp.float64(0.0)


@wp.kernel
def pk_dots(r: wp.array(dtype=wp.float64), t: wp.array(dtype=wp.float64), g: wp.array(dtype=wp.float64),
            p: wp.array(dtype=wp.float64), sums: wp.array(dtype=wp.float64)):
    i = wp.tid()
    if p[i] > wp.float64(0.0):
        wp.atomic_add(sums, S_RSUM, r[i])
        wp.atomic_add(sums, S_TSUM, t[i])
        wp.atomic_add(sums, S_GT, g[i] * t[i])
        wp.atomic_add(sums, S_RT, r[i] * t[i])


@wp.kernel
def pk_step(p: wp.array(dtype=wp.float64), t: wp.array(dtype=wp.float64), g: wp.array(dtype=wp.float64),
            tau: wp.float64, p_old: wp.array(dtype=wp.float64), sums: wp.array(dtype=wp.float64)):
    """p <- max(p - tau t, 0) on the contact set; points with p = 0 and a negative gap
    enter the contact with p = -tau g (Polonsky–Keer overlap correction)."""
    i = wp.tid()
    pi = p[i]
    p_old[i] = pi
    pn = wp.float64(0.0)
    if pi > wp.float64(0.0):
        pn = wp.max(pi - tau * t[i], wp.float64(0.0))
    if pn <= wp.float64(0.0) and g[i] < wp.float64(0.0):
        pn = -tau * g[i]
        wp.atomic_add(sums, S_NOL, wp.float64(1.0))
    p[i] = pn
    wp.atomic_add(sums, S_PSUM, pn)


@wp.kernel
def pk_scale(p: wp.array(dtype=wp.float64), p_old: wp.array(dtype=wp.float64), scale: wp.float64,
             sums: wp.array(dtype=wp.float64)):
    """p *= scale (load control; scale = 1 under penetration control); |p - p_old| sum."""
    i = wp.tid()
    pn = p[i] * scale
    p[i] = pn
    wp.atomic_add(sums, S_DP, wp.abs(pn - p_old[i]))
    wp.atomic_add(sums, S_PSUM2, pn)


@wp.kernel
def surface_forces(p: wp.array(dtype=wp.float64), slope: wp.array(dtype=wp.float64),
                   out: wp.array(dtype=wp.float64)):
    """Sums for the forces on the indenter: sum p, sum p h'(x - s), contact count."""
    i = wp.tid()
    pi = p[i]
    if pi > wp.float64(0.0):
        wp.atomic_add(out, 0, pi)
        wp.atomic_add(out, 1, pi * slope[i])
        wp.atomic_add(out, 2, wp.float64(1.0))
