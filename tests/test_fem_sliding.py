"""Sliding on the FE block: small-amplitude limit against the half-space/layer solvers and
the full-contact closed form, energy balance, mesh and time-step convergence, speed
histories, interface friction, the device (warp) linear-solver path (warptribo.fem, CPU).

Setting (thesis 1x200-type sine scaled to one cell): rigid sine A/lambda = 0.005 on a
periodic cell lambda wide and lambda high, bonded at the bottom; standard solid of the
thesis' two-cylinder case (E0 = 7.5 MPa, E_inf = 1.5 MPa, tau = 5.58 ms), glassy
nu = 0.49995; speed with w tau = 1 (w = 2 pi v / lambda: the loss peak).
"""

import math

import numpy as np
import pytest

from warptribo.fem import (BlockSpec, FESliding, HyperelasticLaw, Motion, SineSurface, SolverOptions,
                           ViscoHyperelastic, period_mean)
from warptribo.fem.contact import ContactOptions
from warptribo.materials import standard_solid

LAM = 100e-6
AMP = 0.005 * LAM
TAU = 5.58e-3
V = LAM / (2 * math.pi * TAU)
T = LAM / V
NU = 0.49995


def _fe(nx, ny, pressure, element="q2p1", grading=6.0, **kw):
    mat = ViscoHyperelastic.from_prony(standard_solid(), HyperelasticLaw(poisson=NU))
    block = BlockSpec(width=LAM, height=LAM, nx=nx, ny=ny, grading=grading, periodic=True, element=element)
    return FESliding(block, mat, SineSurface([(AMP, LAM)]), pressure=pressure, **kw)


def _two_periods(fe, spp):
    """Press (glassy), slide two periods; means over the second (the transient of the
    press decays as exp(-2 pi) per period at w tau = 1)."""
    fe.press(2, 1e-6)
    fe.slide(Motion(speed=V), T, spp)
    return period_mean(fe.slide(Motion(speed=V), T, spp))


# ------------------------------------------------------------------ partial contact
@pytest.fixture(scope="module")
def partial():
    """p = 0.05 MPa (about 43 % contact): Q2/P1 24 x 8 (48 node intervals per wavelength),
    16 steps per period, run until the period mean of mu changes by less than 0.2 %."""
    fe = _fe(24, 8, 0.05e6)
    run = fe.run_to_steady(Motion(speed=V), steps_per_period=16, min_periods=2, max_periods=5, tol=2e-3,
                           press_steps=2)
    return fe, run


@pytest.fixture(scope="module")
def layer_reference():
    """The independent steady-state (moving-frame) solver of warptribo.sliding on a layer of
    the same thickness bonded to a rigid base (the limit the half-space/layer marcher
    converges to), 512 points, the same Poisson ratio."""
    from warptribo.sliding.marcher import refined_contact_fraction
    from warptribo.sliding.steady_state import steady_state

    n = 512
    x = np.arange(n) * LAM / n
    k = 2 * math.pi / LAM
    ss = steady_state(standard_solid(), AMP * np.cos(k * x), LAM, V, poisson=NU, pressure=0.05e6,
                      layer_thickness=LAM, slope=-AMP * k * np.sin(k * x))
    return {"mu": ss.mu_hysteresis, "contact_fraction": refined_contact_fraction(ss.pressure),
            "penetration": ss.penetration}


def test_small_amplitude_sine_matches_the_layer_solver(partial, layer_reference):
    """A/lambda = 0.005 in partial contact: mu, contact fraction and penetration (from the
    undeformed top) within 2 % of the small-strain layer solution (measured: mu +0.01 %,
    contact fraction -1.2 %, penetration -0.3 %); the run reached a steady state."""
    fe, run = partial
    assert run.steady
    m = run.mean
    for key in ("mu", "contact_fraction", "penetration"):
        assert abs(m[key] / layer_reference[key] - 1) <= 0.02, (key, m[key], layer_reference[key])
    assert abs(m["p_mean"] / 0.05e6 - 1) <= 1e-9


def test_energy_balance_and_reactions(partial):
    """Steady sliding: the friction power F_x v equals the dashpot dissipation computed from
    the internal variables within 1 % (measured 0.45 %), and the power of the viscous
    overstress within 5 % (measured 3.5 % at 16 steps per period, 0.9 % at 32: its strain rate
    is a difference quotient, second order in the step); the friction coefficient from the
    bonded base's reactions equals the one from the contact forces to 1e-6; residuals and
    gap errors are reported and small."""
    fe, run = partial
    m = run.mean
    assert abs(m["dissipation"] / m["friction_power"] - 1) <= 0.01
    assert abs(m["viscous_power"] / m["friction_power"] - 1) <= 0.05
    mu = run.series("mu")
    assert np.abs(run.series("mu_reaction") - mu).max() <= 1e-6 * np.abs(mu).max()
    s = fe.summary()
    assert s["max_residual"] <= 1e-8 and s["max_gap_error"] <= 1e-8
    assert s["newton_iterations"] > 0 and s["factorisations"] > 0


def test_snapshot(partial):
    """Snapshots carry the top pressure (loaded where the gap is zero) and the deformed mesh."""
    fe, run = partial
    snap = fe.snapshot()
    assert snap["vertices"].shape == fe.model.mesh.vertices.shape
    on = snap["pressure"] > 0
    assert 0 < on.sum() < on.size
    assert np.abs(snap["gap"][on]).max() <= 1e-12 * fe.model.h_top
    assert abs(np.sum(snap["pressure"] * fe.contact.w) / (0.05e6 * LAM) - 1) < 1e-3   # normal force / nominal


# ------------------------------------------------------------------ full contact
def _full_contact_mu():
    """Closed form (warptribo.sliding.reference): mu = pi^2 A^2 E*''(w) / (lambda^2 p) for full
    contact on a half-space; the layer factor F(k h = 2 pi) is 1 to 1e-5."""
    w = 2 * math.pi * V / LAM
    E = standard_solid().plane_strain(w, 0.5)
    return math.pi ** 2 * AMP ** 2 * E.imag / (LAM ** 2 * 0.5e6)


@pytest.fixture(scope="module")
def full_contact_runs():
    """p = 0.5 MPa (full contact): meshes 6x2, 12x4, 24x8 at 12 steps per period and
    12x4 at 6, 12, 24 steps per period."""
    out = {}
    for nx, ny, spp in ((6, 2, 12), (12, 4, 12), (24, 8, 12), (12, 4, 6), (12, 4, 24)):
        out[(nx, spp)] = _two_periods(_fe(nx, ny, 0.5e6), spp)
    return out


def test_full_contact_closed_form(full_contact_runs):
    """Full contact of the sine: mu within 1 % of the closed form (12x4, 24 steps; measured
    +0.18 %), contact fraction 1."""
    m = full_contact_runs[(12, 24)]
    assert abs(m["mu"] / _full_contact_mu() - 1) <= 0.01
    assert m["contact_fraction"] == 1.0


def test_mesh_convergence_of_mu(full_contact_runs):
    """Mesh halving at fixed time step: the changes of mu fall with an observed order of at
    least 2 (measured 4.7 for the Q2 element); the finest two meshes agree to 0.1 %."""
    mu = [full_contact_runs[(n, 12)]["mu"] for n in (6, 12, 24)]
    order = math.log2(abs(mu[0] - mu[1]) / abs(mu[1] - mu[2]))
    assert order >= 2.0, (mu, order)
    assert abs(mu[2] / mu[1] - 1) <= 1e-3


def test_time_step_convergence_of_mu(full_contact_runs):
    """Step halving on the 12x4 mesh: the changes of mu fall with an observed order of at
    least 1.8 (measured 2.1; the quadratic Maxwell recurrence is third order for a smooth
    homogeneous history, tests/test_fem_material.py, but here the contact nodes slide over
    the rigid surface); at 24 steps per period the dashpot dissipation balances the friction
    power to 0.5 % (measured 0.1 %), the viscous overstress power to 1.5 % (measured 1.2 %),
    its error falling at least 3-fold per step halving (measured 3.8)."""
    mu = [full_contact_runs[(12, s)]["mu"] for s in (6, 12, 24)]
    order = math.log2(abs(mu[0] - mu[1]) / abs(mu[1] - mu[2]))
    assert order >= 1.8, (mu, order)
    m = full_contact_runs[(12, 24)]
    assert abs(m["dissipation"] / m["friction_power"] - 1) <= 5e-3
    ev = [abs(full_contact_runs[(12, s)]["viscous_power"] / full_contact_runs[(12, s)]["friction_power"] - 1)
          for s in (6, 12, 24)]
    assert ev[2] <= 0.015 and ev[0] >= 3 * ev[1] >= 9 * ev[2], ev


# ------------------------------------------------------------------ speed histories, friction
def test_speed_histories():
    """From rest (a ramp over one period) the friction settles on the constant-speed value
    (2nd period after the ramp within 0.5 %); reciprocating motion: zero friction at the
    stroke ends' turning points are crossed with mu following the sign convention (mu >= 0
    dissipation: F_x has the sign of v, i.e. mu > 0 in both directions)."""
    const = _two_periods(_fe(8, 3, 0.5e6), 12)
    fe = _fe(8, 3, 0.5e6)
    fe.press(2, 1e-6)
    ramp = Motion(kind="ramp", speed=V, ramp_time=T)
    fe.slide(ramp, T, 12)
    fe.slide(ramp, T, 12)
    m = period_mean(fe.slide(ramp, T, 12))
    assert abs(m["mu"] / const["mu"] - 1) <= 5e-3
    fe = _fe(8, 3, 0.5e6)
    fe.press(2, 1e-6)
    rec = Motion(kind="reciprocating", speed=V, amplitude=LAM / 4)
    rows = fe.slide(rec, rec.cycle_time(LAM), 24)
    v = np.array([r.v for r in rows])
    fx = np.array([r.Fx for r in rows])
    moving = np.abs(v) > 0.5 * V
    assert np.all(np.sign(fx[moving]) == np.sign(v[moving]))
    assert np.all(np.array([r.mu for r in rows])[moving] > 0)


def test_interface_friction_adds():
    """Interface Coulomb mu_i = 0.1 on the full-contact case: the total friction is the
    hysteresis part plus mu_i within 1 % (measured 0.08 %; the thesis' FE: 0.1023 with
    mu_i = 0.1 against 0.0028 without). The interface shear makes the bonded block creep
    (retardation time E0/E_inf tau = 5 tau, about one period), so the energy balance
    friction power = dashpots + interface is checked in the 4th period: within 1 %
    (measured 0.1 %; 1.4 % in the 2nd period, while mu is already steady)."""
    base = _two_periods(_fe(8, 3, 0.5e6), 12)
    fe = _fe(8, 3, 0.5e6, contact=ContactOptions(interface_mu=0.1))
    fe.press(2, 1e-6)
    for _ in range(3):
        fe.slide(Motion(speed=V), T, 12)
    fric = period_mean(fe.slide(Motion(speed=V), T, 12))
    assert abs(fric["mu"] / (base["mu"] + 0.1) - 1) <= 0.01
    assert fric["interface_power"] > 0
    assert abs((fric["dissipation"] + fric["interface_power"]) / fric["friction_power"] - 1) <= 0.01


def test_warp_linear_solver_matches_scipy():
    """The device path (warp.fem bilinear forms, warp.sparse products, warp.optim BiCGSTAB/CG)
    against the default (element assembly, SuperLU) on the CPU: the same steps to 1e-8 in
    mu and penetration (nu = 0.45: a Krylov-friendly bulk modulus)."""
    out = []
    for opts in (SolverOptions(), SolverOptions(linear_solver="warp", krylov_rtol=1e-12)):
        mat = ViscoHyperelastic.from_prony(standard_solid(), HyperelasticLaw(poisson=0.45))
        block = BlockSpec(width=LAM, height=LAM, nx=4, ny=2, grading=3.0, periodic=True)
        fe = FESliding(block, mat, SineSurface([(AMP, LAM)]), pressure=0.05e6, solver=opts)
        out.append(fe.press(2, 1e-6) + fe.slide(Motion(speed=V), T / 4, 2))
    for a, b in zip(*out):
        assert abs(a.penetration / b.penetration - 1) <= 1e-8
        assert abs(a.mu - b.mu) <= 1e-8 * max(abs(a.mu), 1e-3)


def test_pressure_tolerance_is_met_and_does_not_move_mu():
    """The Newton test on the mixed pressure (``pressure_rtol``): every converged step of a
    partial-contact slide has its largest pressure error below the tolerance (measured 4e-6 and
    8e-10), and tightening the default 1e-4 to 1e-9 changes the period-mean mu by less than
    1e-8 relative (measured 1.1e-10) while costing more Newton iterations (50 against 43)."""
    out = {}
    for tol in (1e-4, 1e-9):
        fe = _fe(12, 4, 0.05e6, solver=SolverOptions(pressure_rtol=tol))
        fe.press(2, 1e-6)
        rows = fe.slide(Motion(speed=V), T, 8)
        assert all(r.pressure_error <= tol for r in rows)
        out[tol] = (period_mean(rows), sum(r.newton for r in rows))
    (m6, n6), (m9, n9) = out[1e-4], out[1e-9]
    assert abs(m9["mu"] / m6["mu"] - 1) < 1e-8
    assert n9 > n6


def test_carried_contact_set_saves_iterations_not_accuracy():
    """A sliding step that moves the surface by a top-node spacing or more starts from the
    last active set carried with the surface (``SolverOptions.carry_contact``): the same
    converged steps (mu and penetration to 1e-8 relative; measured 1e-10) in fewer Newton
    iterations (measured 92 against 112 at 4 node spacings per step); a step shorter than
    a node spacing keeps the last set, so the iteration counts there are the same."""
    # 24 Q2 elements: 48 top-node spacings per wavelength; (duration, steps) of the slide
    for duration, steps, fewer in ((T, 12, True), (T / 8, 8, False)):    # 4 / 0.75 spacings per step
        out = {}
        for carry in (False, True):
            fe = _fe(24, 4, 0.02e6, solver=SolverOptions(carry_contact=carry))
            fe.press(2, 1e-6)
            out[carry] = fe.slide(Motion(speed=V), duration, steps)
        kept, carried = out[False], out[True]
        for a, b in zip(kept, carried):
            assert abs(a.mu / b.mu - 1) <= 1e-8
            assert abs(a.penetration / b.penetration - 1) <= 1e-8
        n_kept, n_carried = sum(r.newton for r in kept), sum(r.newton for r in carried)
        if fewer:
            assert n_carried < 0.9 * n_kept
        else:
            assert n_carried == n_kept
