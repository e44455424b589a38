"""Patir-Cheng flow factors and shear-stress factors (isotropic), expected gap."""

import numpy as np
import pytest
from scipy.integrate import quad

from warptribo.errors import SimulationError
from warptribo.lubrication import flow_factors as ff

# Published isotropic (gamma = 1) coefficients, Patir & Cheng 1978 (phi_x) and 1979
# (Phi_s, phi_fp, Phi_fs), typed here independently of the implementation.
PC = {"C": 0.90, "r": 0.56, "A1": 1.899, "a1": 0.98, "a2": 0.92, "a3": 0.05, "A2": 1.126,
      "D": 1.40, "s": 0.66, "A3": 11.1, "a4": 2.31, "a5": 2.38, "a6": 0.11}
H = np.array([0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0])


def test_flow_factors_match_published_fits():
    # tolerance 1e-12 relative: the implementation must carry the published constants
    phx = 1 - PC["C"] * np.exp(-PC["r"] * H)
    assert np.allclose(ff.pressure_flow_factor(H), phx, rtol=1e-12)
    phs = np.where(H <= 5, PC["A1"] * H ** PC["a1"] * np.exp(-PC["a2"] * H + PC["a3"] * H ** 2), PC["A2"] * np.exp(-0.25 * H))
    assert np.allclose(ff.shear_flow_factor(H), phs, rtol=1e-12)
    # (the fit dips just below 0 at H = 0.5; the implementation floors it at 0)
    assert np.allclose(ff.shear_stress_factor_fp(H), np.maximum(1 - PC["D"] * np.exp(-PC["s"] * H), 0), rtol=1e-12)
    fs = np.where(H < 7, PC["A3"] * H ** PC["a4"] * np.exp(-PC["a5"] * H + PC["a6"] * H ** 2), 0.0)
    assert np.allclose(ff.shear_stress_factor_fs(H), fs, rtol=1e-12)
    # a few values read off the published curves (PC 1978 fig. / 1979 fig.), 2 % tolerance
    assert ff.pressure_flow_factor(1.0) == pytest.approx(0.486, rel=0.02)
    assert ff.pressure_flow_factor(3.0) == pytest.approx(0.833, rel=0.02)
    assert ff.shear_flow_factor(1.0) == pytest.approx(0.80, rel=0.02)


def test_shear_flow_factor_branches_meet():
    # the two published branches of Phi_s must meet at H = 5 (checks the constants): 0.1 %
    lo = ff.shear_flow_factor(5.0 - 1e-9)
    hi = ff.shear_flow_factor(5.0 + 1e-9)
    assert abs(lo / hi - 1) < 1e-3


def test_flow_factor_limits():
    # far from contact the rough surface behaves like a smooth one: 1e-6
    assert ff.pressure_flow_factor(40.0) == pytest.approx(1.0, abs=1e-6)
    assert abs(ff.shear_flow_factor(80.0)) < 1e-8
    assert ff.signed_shear_flow_factor(2.0, "stationary") == pytest.approx(-ff.shear_flow_factor(2.0))


def test_expected_gap_against_quadrature():
    # H_T = E[max(H + d, 0)], d ~ N(0,1): adaptive quadrature, 1e-9
    for h in (-1.5, 0.0, 0.7, 2.0, 4.0):
        ref = quad(lambda d: (h + d) * np.exp(-d * d / 2) / np.sqrt(2 * np.pi), -h, np.inf, epsabs=1e-13)[0]
        assert ff.expected_gap(h) == pytest.approx(ref, rel=1e-9, abs=1e-12)
        poly = quad(lambda d: (h + d) * 35 / 96 * (1 - d * d / 9) ** 3, max(-h, -3.0), 3.0, epsabs=1e-13)[0] if h > -3 else 0.0
        assert ff.expected_gap_polynomial(h) == pytest.approx(poly, rel=1e-9, abs=1e-12)
    assert ff.expected_gap(6.0) == pytest.approx(6.0, rel=1e-9)
    # derivative is the probability of no contact: central difference, 1e-6
    d = 1e-5
    assert ff.expected_gap_dH(0.3) == pytest.approx((ff.expected_gap(0.3 + d) - ff.expected_gap(0.3 - d)) / (2 * d), rel=1e-6)


def test_phi_f_against_defining_integral():
    # phi_f = E[H/H_T] with the polynomial density and the gap cut-off at 3 sigma/300.
    # For H > 3 (no contact) the closed form is exact: 1e-6. For H <= 3 Patir & Cheng's
    # closed form drops terms of order of the cut-off (1/300): 0.3 %.
    Hs = np.array([3.5, 5.0, 10.0, 40.0])
    assert np.allclose(ff.shear_stress_factor_f(Hs), ff.shear_stress_factor_f_integral(Hs), rtol=1e-6)
    Hc = np.array([0.5, 1.0, 2.0, 2.9])
    assert np.allclose(ff.shear_stress_factor_f(Hc), ff.shear_stress_factor_f_integral(Hc), rtol=3e-3)
    # at H = 3 the closed form gives 7/6 exactly (z = 1)
    assert ff.shear_stress_factor_f(3.0) == pytest.approx(7 / 6, rel=1e-12)


def test_below_fit_range_policy():
    H = np.array([0.2, 1.0])
    assert np.allclose(ff.film_parameter(H, "clamp"), [ff.H_MIN, 1.0])
    with pytest.raises(SimulationError, match="h/sigma"):
        ff.film_parameter(H, "error")
