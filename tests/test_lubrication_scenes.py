"""The verification scenes' ci presets: contracts and the published qualitative results."""

import pytest

from warptribo.errors import InputError
from warptribo.lubrication import reference
from warptribo.runner import run_scene


def test_inclined_slider_contract(tmp_path):
    # the command-line contract: --set values, summary holds the three numbers (0.5 %)
    s = run_scene("inclined_slider", "ci", out_dir=tmp_path / "s", quiet=True,
                  overrides={"K": "2", "length_mm": "5", "outlet_film_um": "8", "speed_m_s": "3", "viscosity_Pa_s": "0.05"})
    ref = reference.inclined_slider(2.0, 5e-3, 8e-6, 3.0, 0.05)
    for k in ("load_per_width_N_m", "flow_per_width_m2_s", "friction_per_width_N_m"):
        assert s[k] == pytest.approx(ref[k], rel=5e-3)
    with pytest.raises(InputError, match="^K"):
        run_scene("inclined_slider", "ci", out_dir=tmp_path / "b", overrides={"K": "-1"}, quiet=True)


def test_sahlin_sine_qualitative(tmp_path):
    s = run_scene("sahlin_sine", "ci", out_dir=tmp_path / "s", quiet=True)
    # cavitation in every diverging part of the wavy half, none in converging parts, and
    # the whole flat half cavitated (every interior node)
    assert s["cavitation_in_each_diverging_part"] and s["cavitated_nodes_in_converging_parts"] == 0
    assert s["flat_half_cavitated_fraction"] == 1.0
    assert s["load_change_last_refinement"] < 0.02 and s["mass_conservation_finest"] < 1e-8


def test_sahlin_parabolic_qualitative(tmp_path):
    s = run_scene("sahlin_parabolic", "ci", out_dir=tmp_path / "p", quiet=True)
    assert s["full_film_converging_part"] and s["cavitated_fraction_diverging_part"] > 0.5
    # iso-viscous rupture against the semi-analytic JFO point: within 2 cells of the finest ci grid
    assert abs(s["x_rupture_isoviscous_mm"] - s["x_rupture_isoviscous_semi_analytic_mm"]) < 2 * 20.0 / 200


def test_kozma_qualitative(tmp_path):
    s = run_scene("kozma_sine", "ci", out_dir=tmp_path / "k", quiet=True)
    assert s["mean_pressure_grows_as_amplitude_falls"]
    assert s["mean_pressure_grows_with_wavelength"]
    assert s["cavitated_zones_narrow_as_amplitude_falls"]
