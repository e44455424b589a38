"""Time-marching sliding solver (Warp kernels on the CPU) against closed forms, the
independent steady-state solver and conservation of energy. Tolerances stated per test."""

import math

import numpy as np
import pytest

from warptribo.sliding import reference as vr
from warptribo.sliding.marcher import (Motion, SlidingContact, SolverOptions, refined_contact_fraction,
                                       run_to_steady)
from warptribo.sliding.steady_state import steady_state
from warptribo.errors import InputError, SimulationError
from warptribo.materials import PronyModel, standard_solid

A, LAM, NU = 1e-6, 200e-6, 0.5
TAU = 5.58e-3


def sine(n, amp=A):
    return amp * np.cos(2 * np.pi * np.arange(n) / n)


def speed_for(wtau, tau=TAU):
    return wtau * LAM / (2 * np.pi * tau)


def broad_model(n_terms, decades):
    """A smooth broad spectrum: E0 = 100 MPa, E_inf = 2 MPa, arms log-spaced over ``decades``."""
    tau = np.logspace(-decades / 2, decades / 2, n_terms) * 1e-2
    w = np.exp(-0.5 * ((np.log10(tau) + 2) / (decades / 5)) ** 2)
    E = 98e6 * w / w.sum()
    return PronyModel(2e6, E, tau)


def march(m, h, v, spp, pressure=None, penetration=None, periods=40, tol=1e-4, mu_i=0.0, nu=NU, **kw):
    sc = SlidingContact(m, h, LAM, dt=LAM / v / spp, motion=Motion(speed=v), poisson=nu, pressure=pressure,
                        penetration=penetration, interface_mu=mu_i, **kw)
    return sc, run_to_steady(sc, spp, max_periods=periods, steady_tol=tol)


@pytest.mark.parametrize("n_terms,decades", [(1, 0), (40, 8), (100, 12)])
def test_full_contact_vs_closed_form(n_terms, decades):
    # steady full contact vs p = p_mean + (kA/2)(E' cos + E'' sin), mu = pi^2 A^2 E''/(lambda^2 p): 0.5 %
    m = standard_solid() if n_terms == 1 else broad_model(n_terms, decades)
    assert m.n_terms == n_terms
    v = speed_for(1.0) if n_terms == 1 else LAM / (2 * np.pi * 1e-2)
    Es = complex(m.plane_strain(2 * np.pi * v / LAM, NU))
    p = 1.5 * vr.full_contact_min_pressure(A, LAM, Es)
    sc, run = march(m, sine(32), v, 64, pressure=p, periods=200, tol=1e-5)
    assert run.steady_state_reached
    assert run.steady["contact_fraction"] == 1.0
    mu = vr.full_contact_mu(A, LAM, p, Es.imag)
    assert run.steady["mu_hysteresis"] == pytest.approx(mu, rel=5e-3)
    xi = (np.arange(32) * LAM / 32 - run.steps[-1].s) % LAM
    assert np.allclose(sc.pressure(), vr.full_contact_pressure(xi, A, LAM, p, Es), rtol=0, atol=5e-3 * p)


def test_second_order_in_time_step():
    # the exponential integrator with piecewise-linear strain is second order: the error of
    # the steady full-contact friction falls 4x per halving of dt (observed order 1.9 .. 2.1)
    m = standard_solid()
    v = speed_for(1.0)
    Es = complex(m.plane_strain(2 * np.pi * v / LAM, NU))
    p = 2 * vr.full_contact_min_pressure(A, LAM, Es)
    mu = vr.full_contact_mu(A, LAM, p, Es.imag)
    err = []
    for spp in (8, 16, 32):
        _, run = march(m, sine(16), v, spp, pressure=p, tol=1e-7, periods=60)
        err.append(abs(run.steady["mu_hysteresis"] / mu - 1))
    order = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    assert np.all((order > 1.9) & (order < 2.1)), order


@pytest.mark.parametrize("wtau,modulus", [(1e-4, "relaxed"), (1e4, "glassy")])
def test_slow_and_fast_sliding_recover_westergaard(wtau, modulus):
    # very slow / very fast sliding: the elastic partial-contact solution with E_inf / E0
    # (peak pressure, approach, contact width) to 0.5 %
    m = standard_solid()
    E = (m.E_inf if modulus == "relaxed" else m.E0) / (1 - NU ** 2)
    p = 0.3 * vr.westergaard_full_pressure(A, LAM, E)
    sc, run = march(m, sine(512), speed_for(wtau), 8, pressure=p, periods=6, tol=1e-3)
    w = vr.westergaard(p, A, LAM, E)
    pr = sc.pressure()
    assert pr.max() == pytest.approx(w["p_max"], rel=5e-3)
    assert run.steady["penetration"] == pytest.approx(w["penetration"], rel=5e-3)
    assert refined_contact_fraction(pr) == pytest.approx(w["contact_fraction"], rel=5e-3)
    assert abs(run.steady["mu_hysteresis"]) < 1e-3


def test_partial_contact_marching_vs_steady_state_and_energy():
    # partial contact at w tau = 1: time-marcher -> steady-state solver within 0.5 % (dt error
    # ~0.3 % at 64 steps per period); dissipated power (from the internal variables) equals
    # friction force x speed within 0.5 %; grid points in contact identical
    m = standard_solid()
    v = speed_for(1.0)
    p = 0.5 * vr.westergaard_full_pressure(A, LAM, m.E_inf / (1 - NU ** 2))
    h = sine(128)
    st = steady_state(m, h, LAM, v, poisson=NU, pressure=p)
    sc, run = march(m, h, v, 64, pressure=p, tol=1e-4)
    s = run.steady
    assert run.steady_state_reached
    assert s["mu_hysteresis"] == pytest.approx(st.mu_hysteresis, rel=5e-3)
    assert s["power_dissipated"] == pytest.approx(s["power_friction"], rel=5e-3)
    assert s["power_friction"] == pytest.approx(s["mu_hysteresis"] * p * v, rel=1e-9)
    assert s["contact_fraction"] == pytest.approx(st.contact_fraction, abs=1.5 / 128)
    assert s["penetration"] == pytest.approx(st.penetration, rel=5e-3)


def test_penetration_control_and_interface_friction():
    # penetration prescribed: mean pressure and friction match the steady-state solver (1 %);
    # interface Coulomb friction adds on the inclined surface: (mu_h + mu_i)/(1 - mu_i mu_h)
    m = standard_solid()
    v = speed_for(1.0)
    h = sine(128)
    st = steady_state(m, h, LAM, v, poisson=NU, penetration=0.3 * A)
    _, run = march(m, h, v, 64, penetration=0.3 * A, mu_i=0.1, tol=1e-4)
    s = run.steady
    assert s["p_mean"] == pytest.approx(st.p_mean, rel=1e-2)
    assert s["mu_hysteresis"] == pytest.approx(st.mu_hysteresis, rel=1e-2)
    last = run.steps[-1]
    assert last.mu_total == pytest.approx((last.mu_hysteresis + 0.1) / (1 - 0.1 * last.mu_hysteresis), rel=1e-12)


def test_hard_cases_vanishing_load_and_no_contact():
    m = standard_solid()
    v = speed_for(1.0)
    p_star = vr.westergaard_full_pressure(A, LAM, m.E_inf / (1 - NU ** 2))
    # vanishing load: a handful of points carry it, friction tiny but finite
    _, run = march(m, sine(256), v, 16, pressure=1e-6 * p_star, periods=4, tol=1e-2)
    s = run.steady
    assert 0 < s["contact_fraction"] <= 4 / 256
    assert abs(s["mu_hysteresis"]) < 1e-3
    # penetration below the crest: no contact at all, zero pressure and friction
    _, run = march(m, sine(64), v, 8, penetration=-0.1 * A, periods=2)
    assert run.steady["p_mean"] == 0.0 and run.steady["mu_hysteresis"] == 0.0


def test_reciprocating_motion_reverses_friction():
    # sliding back: the hysteresis friction keeps opposing the motion (mu >= 0 on both strokes)
    m = standard_solid()
    v = speed_for(1.0)
    p = 2 * vr.westergaard_full_pressure(A, LAM, m.E0)
    T = 2 * np.pi * LAM / v
    sc = SlidingContact(m, sine(32), LAM, dt=T / 256, motion=Motion("reciprocating", v, amplitude=LAM),
                        poisson=NU, pressure=p)
    sc.start()
    rows = [sc.step() for _ in range(256)]
    mus = np.array([r.mu_hysteresis for r in rows if abs(r.v) > 0.5 * v])
    vs = np.array([r.v for r in rows if abs(r.v) > 0.5 * v])
    assert (vs > 0).any() and (vs < 0).any()
    assert mus.min() > 0


def test_bad_input_and_no_convergence():
    m = standard_solid()
    with pytest.raises(InputError, match="^material"):
        SlidingContact(PronyModel(0.0, [1e6], [1.0]), sine(16), LAM, dt=1e-3, pressure=1e5, start="relaxed")
    with pytest.raises(InputError, match="^heights"):
        SlidingContact(m, sine(15), LAM, dt=1e-3, pressure=1e5)
    with pytest.raises(InputError, match="^pressure"):
        SlidingContact(m, sine(16), LAM, dt=1e-3)
    with pytest.raises(InputError, match="^dt"):
        SlidingContact(m, sine(16), LAM, dt=-1.0, pressure=1e5)
    with pytest.raises(InputError, match="^poisson"):
        SlidingContact(m, sine(16), LAM, dt=1e-3, pressure=1e5, poisson=0.7)
    with pytest.raises(InputError, match="^tol"):
        SolverOptions(tol=0.0)
    sc = SlidingContact(m, sine(256), LAM, dt=1e-3, pressure=1e3, options=SolverOptions(max_iter=2))
    with pytest.raises(SimulationError, match="did not converge"):
        sc.start()


def test_contact_patches_and_their_load_weighted_width():
    """contact_patches: contiguous loaded runs of a periodic array (one wrapping the cell's end
    counts once), widths in grid points / n and load shares summing to 1; patch_fraction the
    load-weighted mean width (one patch: the contact fraction; none: 0; full contact: 1)."""
    from warptribo.sliding.marcher import contact_patches, patch_fraction

    p = np.array([1.0, 0, 0, 2, 2, 2, 0, 0])
    np.testing.assert_allclose(sorted(contact_patches(p)), [(1 / 8, 1 / 7), (3 / 8, 6 / 7)], rtol=1e-14)
    assert patch_fraction(p) == pytest.approx(19 / 56, rel=1e-14)
    wrap = np.array([1.0, 1, 0, 0, 2, 2, 2, 0, 1])                 # [8, 0, 1] is one patch
    pt = contact_patches(wrap)
    assert len(pt) == 2
    np.testing.assert_allclose(sorted(pt), [(3 / 9, 3 / 9), (3 / 9, 6 / 9)], rtol=1e-14)
    assert patch_fraction(np.array([0, 3.0, 4, 0])) == 0.5
    assert contact_patches(np.zeros(5)) == [] and patch_fraction(np.zeros(5)) == 0.0
    assert patch_fraction(np.ones(4)) == 1.0


def test_halfspace_cases_take_enough_steps_for_narrow_patches(monkeypatch):
    """Table 4.1 A+B at 25 C on the half-space (256 points): three contact patches of about 2.4 %
    of the cell, so 144 steps per period let a patch pass a point in under 4 steps; the energy
    balance is then 6 % off and mu 8 % low. steps_per_contact = 12 runs the case again on
    ceil(12 / patch fraction) steps: the passage takes >= 12 steps, the dissipated power matches
    the friction power within 1.5 % and mu rises by more than 5 %. The steady-state solver (whose
    answer does not depend on the marcher's steps) runs once per case, not again for the rerun.
    The FE block's steps of the case come from the load-weighted patch width (12 per passage),
    not from the total contact."""
    from warptribo.sliding.scenes import sine_cases as sc
    from warptribo.sliding import steady_state as ssmod

    calls = []
    real = ssmod.steady_state

    def counted(*a, **k):
        calls.append(1)
        return real(*a, **k)

    monkeypatch.setattr(ssmod, "steady_state", counted)
    out = {}
    for spc in (12, 0):
        p = sc.Params(case="table41", fits=["storage"], temperatures_C=[25.0], only=["storage_T25C_A+B"],
                      points_per_min_wavelength=16, steps_per_contact=spc, steady_state_check=True)
        label, kw, pub = sc.selected_cases(p)[0]
        out[spc], _ = sc.halfspace_case(p, kw, pub, "cpu")
    on, off = out[12], out[0]
    assert off["steps_per_period"] == 144 and off["steps_per_period_raised_from"] is None
    assert off["contact_patches"] == 3 and off["steps_per_patch_passage"] < 4
    assert abs(off["power_ratio"] - 1) > 0.04
    assert on["steps_per_period_raised_from"] == 144 and on["steps_per_patch_passage"] >= 12
    assert abs(on["power_ratio"] - 1) < 0.015
    assert on["mu_total"] > 1.05 * off["mu_total"]
    assert len(calls) == 2 and on["mu_steady_state_solver"] == off["mu_steady_state_solver"] > 0
    # the FE steps of the case follow the patch, not the total contact (2.2x wider here)
    from warptribo.sliding.scenes.fe_cases import steps_per_period

    pf = sc.passage_fraction(on)
    assert pf == on["patch_fraction"] and on["contact_fraction"] > 2 * pf
    fe_steps = steps_per_period(sc.Params(model="fe"), 100e-6, 100e-6 / 9, pf)
    assert fe_steps == math.ceil(12 / pf) and fe_steps * pf >= 12
    single = {"contact_fraction": 0.1, "patch_fraction": 0.0977, "contact_patches": 1}
    assert sc.passage_fraction(single) == 0.1          # one patch: the period-mean contact
