"""Influence matrices: half-space against Hertz, bonded layer against its two limits, file I/O."""

import numpy as np
import pytest

from warptribo.errors import InputError
from warptribo.lubrication import elasticity as el


def test_halfspace_hertz_displacement():
    # Hertz pressure p0 sqrt(1 - x^2/a^2) on a half-space gives u(0) - u(x) = x^2/(2R)
    # inside the contact (a = 2 R p0 / E*): 0.5 % (strip discretisation, 801 nodes)
    E, nu, a, R = 10e6, 0.3, 1e-3, 5e-3
    p0 = a * E / (1 - nu ** 2) / (2 * R)
    x = np.linspace(-a, a, 801)
    u = el.halfspace_matrix(x, E, nu, 0.1) @ (p0 * np.sqrt(np.clip(1 - x ** 2 / a ** 2, 0, None)))
    k = np.array([100, 250, 550, 700])
    assert np.allclose(u[400] - u[k], x[k] ** 2 / (2 * R), rtol=5e-3)


def test_bonded_layer_thick_limit_is_halfspace():
    # a layer much thicker than the loaded span responds like a half-space (up to a
    # constant): relative displacement pattern to 1e-5
    x = np.linspace(0, 1e-3, 41)
    B = el.bonded_layer_matrix(x, 10e6, 0.3, 1.0)
    H = el.halfspace_matrix(x, 10e6, 0.3, 2.0)
    p = 1 + np.sin(x / 2e-4)
    uB, uH = B @ p, H @ p
    assert np.allclose(uB - uB[20], uH - uH[20], rtol=1e-5, atol=1e-5 * np.ptp(uH))


def test_bonded_layer_thin_limit_is_oedometric():
    # uniform pressure over a span of 100 thicknesses: the middle compresses like a
    # laterally confined column, t (1 + nu)(1 - 2 nu)/((1 - nu) E): 1e-4
    E, nu, t = 10e6, 0.3, 1e-5
    x = np.linspace(-5e-4, 5e-4, 201)
    u = el.bonded_layer_matrix(x, E, nu, t) @ np.ones(201)
    assert u[100] == pytest.approx(t * (1 + nu) * (1 - 2 * nu) / ((1 - nu) * E), rel=1e-4)


def test_layer_factor_limits():
    nu = 0.4
    assert el.layer_factor(30.0, nu) == pytest.approx(1.0, abs=1e-12)
    k = 1e-4
    assert el.layer_factor(k, nu) == pytest.approx(k * (1 - 2 * nu) / (2 * (1 - nu) ** 2), rel=1e-3)


@pytest.mark.parametrize("suffix", [".csv", ".h5"])
def test_influence_file_round_trip(tmp_path, suffix):
    x = np.linspace(0, 8e-4, 11)
    I = el.halfspace_matrix(x, 10e6, 0.48, 1.5e-3)
    path = tmp_path / f"I{suffix}"
    el.save_influence_matrix(path, x, I)
    x2, I2 = el.load_influence_matrix(path)
    assert np.allclose(x2, x, rtol=1e-12) and np.allclose(I2, I, rtol=1e-12)


def test_bad_inputs_name_the_field(tmp_path):
    with pytest.raises(InputError, match="^datum"):
        el.halfspace_matrix(np.linspace(0, 1e-3, 5), 10e6, 0.3, 1e-4)
    with pytest.raises(InputError, match="^nu"):
        el.bonded_layer_matrix(np.linspace(0, 1e-3, 5), 10e6, 0.5, 1e-3)
    with pytest.raises(InputError, match="^thickness"):
        el.bonded_layer_matrix(np.linspace(0, 1e-3, 5), 10e6, 0.3, -1.0)
    bad = tmp_path / "bad.csv"
    bad.write_text("0,1,2,3\n1,3,4,5\n")  # 2 nodes, 2 x 3 matrix
    with pytest.raises(InputError, match="^influence_file"):
        el.load_influence_matrix(bad)
    with pytest.raises(InputError, match="^influence_file"):
        el.load_influence_matrix(tmp_path / "missing.csv")
