"""The thesis' sliding scenes on the large-strain FE block (``--set model=fe``,
warptribo.sliding.scenes.fe_cases): the FE answer against the half-space answer of the same
case, the prescribed load, the energy balance, ``only``, the results layout the viewer's FE
panel reads, and the input errors (CPU).

Main run: ``sine_pressures`` ci restricted to its 5 MPa case (sine 1 x 200 um, 1 mm/s, the
synthetic EPDM, full contact: A/lambda = 0.005, strains ~1e-3, so large-strain FE and the
small-strain half-space describe the same physics). The FE cell is one wavelength wide and the
thesis' 2 mm high (9-node elements, 8 per wavelength, 16 steps per period); the mesh check reruns
it on 4 elements and 8 steps, the time check on 8 elements and 32 steps. The half-space runs on 64 points, 64 steps per period (-0.14 %
from the full-contact closed form on this case).
"""

from __future__ import annotations

import json
import math

import h5py
import numpy as np
import pytest

from warptribo.cli import main
from warptribo.runner import run_scene

# one worker under pytest -n (--dist loadgroup) runs the module: the FE run below is made once
pytestmark = pytest.mark.xdist_group("sliding_fe_cases")

CASE = "1x200_p5MPa"
P_MPA = 5.0
FULL = {"model": "fe", "only": [CASE], "fe_elements_per_wavelength": 8, "fe_steps_per_wavelength": 16,
        "fe_mesh_check": True, "fe_time_check": True, "steps_per_period_min": 64}


@pytest.fixture(scope="module")
def full_contact(tmp_path_factory):
    out = tmp_path_factory.mktemp("fe-cases") / "sine_pressures-fe"
    summary = run_scene("sine_pressures", "ci", "cpu", out, FULL, quiet=True)
    return out, summary


def test_full_contact_fe_agrees_with_the_halfspace(full_contact):
    """Full contact: FE mu within 1 % of the half-space mu of the same case. Budget, measured on
    this case: FE time step 16 -> 32 steps per period: mu -0.57 %; FE mesh 8 -> 16 elements per
    wavelength: +0.08 % (4 -> 8: +1.7 %); half-space at 64 steps: -0.14 % from the closed form
    pi^2 A^2 E*''/(lambda^2 p) = 0.000642; together 0.8 %, large strain adds less than
    (k A)^2 = 1e-3. Measured: +0.73 % (FE at 32 steps: +0.02 % from the closed form). The mesh
    check (4 elements, 8 steps) moves mu by less than 2 % (measured -0.9 %)."""
    _, s = full_contact
    r = s[CASE]
    assert r["contact_fraction"] == 1.0 and r["halfspace"]["contact_fraction"] == 1.0
    assert r["steady_state_reached"] and r["halfspace"]["steady_state_reached"]
    assert abs(r["mu_fe_over_halfspace"] - 1) <= 0.01, (r["mu"], r["mu_halfspace"])
    assert r["mu_fe_over_halfspace"] == pytest.approx(r["mu"] / r["mu_halfspace"], rel=1e-12)
    assert abs(r["mesh_check"]["mu_rel_change"]) <= 0.02
    assert r["mesh"]["nx"] == 8 and r["mesh"]["height_um"] == pytest.approx(2000.0)
    assert r["mesh_check"]["coarse_mesh"]["nx"] == 4


def test_time_check_doubles_the_steps_and_the_error_shrinks(full_contact):
    """``fe_time_check``: the same mesh on 32 steps per period. The time-step error of the FE at 16
    steps (budget above: -0.57 %) is what the check reports: mu changes by less than 1.5 % and
    in the direction that brings the FE to within 0.5 % of the half-space (16 steps: +0.73 %;
    the half-space itself lies 0.14 % below the closed form), and the energy balance of the
    refined run lies closer to 1 (second-order dissipation, docs/fem.md)."""
    _, s = full_contact
    r = s[CASE]
    tc = r["time_check"]
    assert tc["steps_per_period_2x"] == 2 * r["steps_per_period"]
    assert tc["mu_rel_change"] == pytest.approx(tc["mu_2x_steps"] / r["mu"] - 1, rel=1e-12)
    assert abs(tc["mu_rel_change"]) <= 0.015, tc
    fine_vs_hs = tc["mu_2x_steps"] / r["mu_halfspace"] - 1
    assert abs(fine_vs_hs) <= 0.005 and abs(fine_vs_hs) < abs(r["mu_fe_over_halfspace"] - 1), (fine_vs_hs, r)
    assert abs(tc["energy_balance_2x_steps"] - 1) < abs(r["energy_balance"] - 1), tc
    assert tc["contact_fraction_2x_steps"] == 1.0


def test_load_is_the_prescribed_mean_pressure(full_contact):
    """Load control: the mean contact pressure of the last period is the prescribed 5 MPa to
    round-off (the penetration is the unknown that carries it), in the FE and the half-space."""
    _, s = full_contact
    r = s[CASE]
    assert abs(r["mean_pressure_MPa"] / P_MPA - 1) <= 1e-9
    assert abs(r["halfspace"]["mean_pressure_MPa"] / P_MPA - 1) <= 1e-9
    assert r["normal_force_N_per_m"] == pytest.approx(P_MPA * 1e6 * 200e-6, rel=1e-9)
    # full contact on a sine of amplitude A = 1 um: the block keeps its volume up to its
    # compression under the mean pressure, so the mean of the rigid surface lies p H / M below
    # the undeformed top (uniaxial strain of the periodic cell, constrained modulus
    # M = K + 4 G / 3 between the relaxed and glassy G: 3e-4 apart, K >> G) and its crest A
    # deeper: penetration = A + p H / M. Measured: the compression part 0.19 % below (0.0026973
    # vs 0.0027025 um); the 1 % tolerance on it is 3e-5 um, 3e-5 of the penetration.
    from warptribo.fitting.catalogue import resolve_material
    from warptribo.sliding.scenes.fe_cases import FEOptions, fe_material

    mat = fe_material(resolve_material("epdm_like", None), FEOptions())   # the scene's rubber
    compression_um = P_MPA * 1e6 * r["mesh"]["height_um"] / (mat.K + 4 * mat.G0 * mat.e_inf / 3)
    assert r["penetration_um"] - 1.0 == pytest.approx(compression_um, rel=0.01), (r["penetration_um"], compression_um)


def test_energy_balance_converges_in_the_time_step(full_contact):
    """Dashpot dissipation over friction power F_x v in the last period: within 1.5 % of 1 at 16
    steps per period (measured 1.0075; 1.0014 at 32 steps: the residual is the time-step error of
    the dissipation, docs/fem.md) and closer to 1 than on the mesh check's 8 steps (1.048), whose
    miss over 2 % the case's warnings name."""
    _, s = full_contact
    r = s[CASE]
    eb, eb_coarse = r["energy_balance"], r["mesh_check"]["energy_balance_coarse"]
    assert abs(eb - 1) <= 0.015, eb
    assert abs(eb - 1) < abs(eb_coarse - 1), (eb, eb_coarse)
    # a miss over 2 % is flagged in the case's warnings (the coarse run), a smaller one is not
    assert not any("energy balance" in w for w in r["warnings"])
    assert sum("energy balance" in w for w in r["mesh_check"]["coarse_warnings"]) == 1
    # the periodic cell of a nearly incompressible bonded block cannot sink: no work of the
    # normal load on creep goes into the balance (measured 5e-8 of the friction power)
    assert abs(r["normal_power_ratio"]) <= 1e-3
    assert r["dissipation_W_m"] == pytest.approx(eb * r["friction_power_W_m"], rel=1e-12)
    # friction power = F_x v with F_x = mu N
    assert r["friction_power_W_m"] == pytest.approx(r["mu"] * r["normal_force_N_per_m"] * 1e-3, rel=1e-6)


def test_only_restricts_the_run_and_results_are_stored(full_contact):
    """``only``: one case in summary, series and snapshots; results.h5 holds the per-case row,
    every FE step (press + sliding) and the parameters, summary.json the status."""
    out, s = full_contact
    assert s["case_labels"] == [CASE] and s["model"] == "fe" and s["status"] == "ok"
    assert not any(k.startswith("1x200_p0") for k in s)
    disk = json.loads((out / "summary.json").read_text())
    assert disk["status"] == "ok" and disk[CASE]["mu"] == s[CASE]["mu"]
    r = s[CASE]
    with h5py.File(out / "results.h5") as f:
        cases = f["series/fe_cases"][...]
        steps = f["series/fe_steps"][...]
        assert cases.shape[0] == 1 and cases[0, 1] == pytest.approx(r["mu"])
        assert steps.shape[0] == r["steps"] == 2 + r["periods"] * r["steps_per_period"]
        assert list(f["arrays/fe"].keys()) == [CASE]
        assert json.loads(f["parameters"].attrs["only"]) == [CASE]


def test_fe_panel_finds_the_fields_of_a_real_run(full_contact):
    """The viewer's FE reader on the run: one mesh in the fem_mesh layout, its fields, a bounded
    number of snapshots from the pressed state to the final one. The stored fields are the
    physical state: in full contact every top node lies on the rigid surface
    y = H - d + A (1 - cos(2 pi (x - s) / lambda)) at the snapshot's s and d (measured 5e-8 A,
    float32 storage), and the contact pressure averages to the prescribed load over the top
    (trapezoid over the 9-node elements' corners; measured -0.35 % .. +0.02 %); the recorder
    writes one Mesh3D per snapshot."""
    from warptribo.viewer.fields_app import detect
    from warptribo.viewer.panels_fem import DISPLACEMENT_MAGNITUDE, find_meshes

    out, s = full_contact
    r = s[CASE]
    amp, lam = 1e-6, 200e-6
    with h5py.File(out / "results.h5") as f:
        assert any(lab.startswith("finite elements (1 mesh)") for lab, _ in detect(f))
        (m,) = find_meshes(f)
        assert m.label.startswith(CASE)
        assert set(m.field_names()) == {"contact_pressure", "gap", "von_mises", "hydrostatic_pressure",
                                        "dissipation_density", DISPLACEMENT_MAGNITUDE}
        nx, ny = r["mesh"]["nx"], r["mesh"]["ny"]
        assert len(m.quads) == nx * ny and len(m.nodes) == (nx + 1) * (ny + 1)
        assert 3 <= m.n <= 48
        assert "pressed" in m.frame_text(0) and "final" in m.frame_text(m.n - 1)
        times = [m.time(k) for k in range(m.n)]
        assert all(b > a for a, b in zip(times, times[1:]))
        assert m.field("contact_pressure", m.n - 1)[1:] == ("node", "Pa")
        assert m.field("von_mises", m.n - 1)[1:] == ("element", "Pa")
        H = m.nodes[:, 1].max()
        top = np.flatnonzero(np.isclose(m.nodes[:, 1], H))
        order = top[np.argsort(m.nodes[top, 0])]
        x = m.nodes[order, 0]
        for k in (0, m.n // 2, m.n - 1):
            at = m.snapshot_group(k).attrs
            u = m.displacement(k)[order]
            ys = H - at["penetration_m"] + amp * (1 - np.cos(2 * np.pi * (x + u[:, 0] - at["s_m"]) / lam))
            assert np.abs(H + u[:, 1] - ys).max() <= 1e-5 * amp, k
            p = m.field("contact_pressure", k)[0][order]
            assert abs(np.trapezoid(p, x) / (x[-1] - x[0]) / (P_MPA * 1e6) - 1) <= 0.01, k
        assert m.field("dissipation_density", m.n - 1)[0].max() > 0
    pytest.importorskip("rerun", reason="rerun-sdk not installed (pip install warptribo[viewer])")
    from warptribo.viewer.record import record

    counts = record(out, out.parent / "fe.rrd")
    assert counts["fem_meshes"] == 1 and counts["fem_snapshots"] == m.n


CYLINDER_FE = {"model": "fe", "speed_min_mm_s": 0.1, "speed_max_mm_s": 0.1, "steady_state_check": False,
               "fe_elements_per_halfwidth": 2, "fe_steps_per_halfwidth": 2}


def test_cylinder_on_the_fe_plate_penetration_control(tmp_path):
    """cylinder_rigid on the thesis' 2 mm plate at one speed with model=fe (2 elements and 2
    steps per contact half-width, a smoke-scale plate; the layer on a short cell, steady-state
    solver): the plate takes the prescribed 42 um penetration exactly (displacement control),
    the friction from the contact forces equals the one from the bonded base's reactions (global
    equilibrium of the FE solution, 1e-9), and the speed's row, its steps and its mesh snapshots
    are stored."""
    out = tmp_path / "cyl"
    s = run_scene("cylinder_rigid", "ci", "cpu", out,
                  {**CYLINDER_FE, "layer_thickness_um": 2000.0, "penetration_um": 42.0, "cell_length_um": 4000.0,
                   "n_points": 1024, "solver": "steady_state"}, quiet=True)
    (label,) = s["speed_labels"]
    fe = s[label]["fe"]
    assert s["fe_control"] == "penetration" and s["fe_penetration_um"] == 42.0 and s["fe_plate_um"] == 2000.0
    assert fe["penetration_um"] == pytest.approx(42.0, rel=1e-12)
    assert fe["mu"] > 0 and abs(fe["mu_reaction"] / fe["mu"] - 1) <= 1e-9
    assert fe["geometric_halfwidth_um"] == pytest.approx(math.sqrt(2 * 250 * 42 - 42 ** 2))
    assert 0 < fe["contact_halfwidth_um"] < fe["geometric_halfwidth_um"] * 1.5
    with h5py.File(out / "results.h5") as f:
        assert f["series/fe_speeds"].shape[0] == 1 and f["series/fe_speeds"][0, 2] == pytest.approx(fe["mu"])
        assert f["series/fe_steps"].shape[0] == fe["steps"]
        assert f"arrays/fe/{label}/snapshots" in f


def test_cylinder_on_the_fe_plate_load_control(tmp_path):
    """The half-space preset (load control) with model=fe: the FE plate carries the half-space's
    load per unit length (1e-9; the penetration is the unknown), its mesh is sized from the
    half-space's contact half-width at that speed, and at 2 elements per half-width its contact
    half-width lies within 25 % of the half-space's and mu within 30 % (same load and material;
    the 2 mm plate is 30 half-widths deep)."""
    s = run_scene("cylinder_rigid", "ci", "cpu", tmp_path / "cyl", CYLINDER_FE, quiet=True)
    (label,) = s["speed_labels"]
    row = s[label]
    fe = row["fe"]
    assert s["fe_control"] == "load" and "fe_penetration_um" not in s
    assert fe["control"] == "load" and fe["normal_force_N_per_m"] == pytest.approx(row["load_N_per_m"], rel=1e-9)
    assert fe["mesh_halfwidth_um"] == pytest.approx(row["contact_halfwidth_um"], rel=1e-12)
    assert fe["penetration_um"] > 0 and s["fe_penetration_um_by_speed"] == [fe["penetration_um"]]
    assert abs(fe["contact_halfwidth_um"] / row["contact_halfwidth_um"] - 1) < 0.25
    assert abs(fe["mu"] / row["mu_hysteresis"] - 1) < 0.3 and abs(fe["mu_reaction"] / fe["mu"] - 1) <= 1e-9


ERRORS = [
    (["surfaces_abc", "--set", "model=fe"], "model: "),
    (["sine_pressures", "--set", 'only=["1x200_p7MPa"]'], "only: "),
    (["table41_fits", "--set", "model=fe", "--set", "fe_geometry=block"], "fe_geometry: "),
    (["sine_pressures", "--set", "model=fe", "--set", "fe_min_periods=9"], "fe_min_periods: "),
    (["sine_pressures", "--set", "model=finite"], "model: "),
    (["cylinder_rigid", "--set", "model=fe", "--set", "fe_block_width_um=500"], "fe_block_width_um: "),
]


@pytest.mark.parametrize("args,field", ERRORS, ids=[e[1].rstrip(": ") + "-" + e[0][0] for e in ERRORS])
def test_bad_combinations_exit_2_naming_the_field(capsys, tmp_path, args, field):
    out = tmp_path / "never"
    rc = main(["run", args[0], "-p", "ci", *args[1:], "--out", str(out), "-q"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2, err
    assert len(err) == 1 and err[0].startswith("warptribo: error: " + field), err
    assert not out.exists() and not list(tmp_path.iterdir())


def test_steps_per_period_keep_a_narrow_contact_resolved_in_time():
    """The sine cases' steps per period: fe_steps_per_wavelength per shortest wavelength over the
    cell, raised so that a contact of fraction cf passes a rubber point in >= fe_steps_per_contact
    steps (ceil(12 / cf)); unchanged at full contact, without a hint and with the rule off."""
    from warptribo.sliding.scenes.fe_cases import steps_per_period
    from warptribo.sliding.scenes.table41_fits import Params

    p = Params(model="fe")
    lam = 100e-6 / 9
    assert p.fe_steps_per_contact == 12 and p.fe_steps_per_wavelength == 32
    assert steps_per_period(p, lam, lam, 0.0976) == 123        # Table 4.1 B: 32 -> 123
    assert steps_per_period(p, lam, lam, 0.5) == 32            # wide contact: 12 / 0.5 < 32
    assert steps_per_period(p, 9 * lam, lam, 0.0976) == 288    # A+B cell: 9 wavelengths x 32
    for cf in (1.0, None, 0.0):
        assert steps_per_period(p, lam, lam, cf) == 32
    off = Params(model="fe", fe_steps_per_contact=0)
    assert steps_per_period(off, lam, lam, 0.0976) == 32


def test_time_check_options_double_every_step_count():
    """``fe_time_check`` reruns on twice the steps: the sine options double the steps per
    wavelength and the least steps per contact passage (so the Table 4.1 B rule gives 2 x 123 =
    246 and a full contact 64), the cylinder's the steps per half-width; nothing else changes."""
    import dataclasses

    from warptribo.sliding.scenes.cylinder_rigid import Params as CylParams
    from warptribo.sliding.scenes.fe_cases import steps_per_period
    from warptribo.sliding.scenes.table41_fits import Params

    p = Params(model="fe")
    q = p.time_refined()
    lam = 100e-6 / 9
    assert steps_per_period(q, lam, lam, 0.0976) == 2 * steps_per_period(p, lam, lam, 0.0976) == 246
    assert steps_per_period(q, lam, lam, 1.0) == 64
    assert dataclasses.replace(q, fe_steps_per_wavelength=32, fe_steps_per_contact=12) == p
    c = CylParams(model="fe")
    assert c.time_refined().fe_steps_per_halfwidth == 2 * c.fe_steps_per_halfwidth
    assert dataclasses.replace(c.time_refined(), fe_steps_per_halfwidth=c.fe_steps_per_halfwidth) == c


def test_cylinder_plate_side_columns_are_bounded_for_a_narrow_contact():
    """The cylinder plate's x mesh (8 mm wide, fine zone 20 a at 12 elements per a): the side
    cells start at the fine width h and grow geometrically; a contact much narrower than the plate
    (a = 5 um, where the fixed grading 30 would need over 1000 columns a side) is held to
    fe_side_cells_max columns a side, the first still h (within 1e-9) and the plate still 8 mm;
    a = 56 um (86 columns a side) keeps the grading 30 (first side cell within 2 % of h: the whole
    number of cells nearest to it)."""
    from warptribo.fem.mesh import _x_coordinates
    from warptribo.sliding.scenes.fe_cases import CylinderFEOptions, cylinder_block, side_grading_for

    o = CylinderFEOptions()
    assert o.fe_side_cells_max == 96
    for a, graded in ((5e-6, False), (56e-6, True)):
        block, _ = cylinder_block(o, a, 2e-3)
        x = _x_coordinates(block)
        d = np.diff(x)
        h = 20 * a / 240
        n_f = 240
        n_s = (block.nx - n_f) // 2
        assert block.nx == n_f + 2 * n_s and n_s <= o.fe_side_cells_max
        assert x[-1] - x[0] == pytest.approx(8e-3, rel=1e-12)
        np.testing.assert_allclose(d[n_s:n_s + n_f], h, rtol=1e-9)             # the fine zone
        tol = 0.02 if graded else 1e-9       # graded: the best whole number of cells for ratio 30
        assert d[n_s - 1] == pytest.approx(h, rel=tol) and d[n_s + n_f] == pytest.approx(h, rel=tol)
        q = d[:n_s - 1] / d[1:n_s]                                              # growth outwards
        np.testing.assert_allclose(q, q[0], rtol=1e-9)
        assert q[0] > 1.0
        if graded:
            assert n_s == 86 and block.x_grading == 30.0
        else:
            assert n_s == o.fe_side_cells_max and block.x_grading > 30.0
            assert d[0] / h == pytest.approx(block.x_grading, rel=1e-9)
    # the ratio solves side = h (q^n - 1) / (q - 1); no grading when n h already fills the side
    g = side_grading_for(1.0, 0.01, 20)
    q = g ** (1 / 19)
    assert 0.01 * (q ** 20 - 1) / (q - 1) == pytest.approx(1.0, rel=1e-12)
    assert side_grading_for(1.0, 0.1, 10) == 1.0


def test_energy_warning_threshold():
    """energy_warning: None within 2 % of a balanced period (and for no friction power), a
    message naming the balance beyond it, either side."""
    from warptribo.sliding.scenes.fe_cases import energy_warning

    assert energy_warning(1.0) is None and energy_warning(1.019) is None and energy_warning(None) is None
    for eb in (0.972, 1.05):
        w = energy_warning(eb)
        assert w is not None and f"{eb:.3f}" in w and "2%" in w


def test_case_warnings_go_to_stderr_unless_quiet(capsys):
    """report_warnings: each warning of an FE case on stderr with the case label; nothing when
    the run is quiet."""
    from types import SimpleNamespace

    from warptribo.sliding.scenes.fe_cases import energy_warning, report_warnings

    res = {"warnings": [energy_warning(1.05)]}
    report_warnings(SimpleNamespace(quiet=False), "storage_T25C_B", res)
    err = capsys.readouterr().err
    assert err.count("warptribo: warning: storage_T25C_B (FE): energy balance 1.050") == 1
    report_warnings(SimpleNamespace(quiet=True), "storage_T25C_B", res)
    assert capsys.readouterr().err == ""


def test_period_means_are_reported_as_each_period_ends():
    """slide_to_steady calls on_period after every period with that period's means, up to the
    period whose mean mu is within fe_steady_tol of the one before; period_line states the
    mean mu, the energy balance (dissipation + interface power over friction power) and the
    Newton count (a stand-in model whose mu approaches 0.1 as 0.1 (1 + 0.5^k))."""
    from types import SimpleNamespace

    from warptribo.sliding.scenes.fe_cases import FEOptions, period_line, slide_to_steady

    class Fake:
        steps, k, n = [], 0, 0

        def slide(self, motion, dt, n):
            self.n += 1
            period = (self.n - 1) // 4 + 1
            mu = 0.1 * (1 + 0.5 ** period)
            row = SimpleNamespace(mu=mu, mu_h=mu, mu_reaction=mu, Fx=mu, N=1.0, p_mean=1.0, penetration=0.0,
                                  contact_fraction=0.5, dissipation=0.9 * mu, viscous_power=0.9 * mu,
                                  friction_power=mu, interface_power=0.1 * mu, newton=3, t=self.n * dt)
            return [row]

    got = []
    run = slide_to_steady(Fake(), None, 1.0, 4, FEOptions(fe_steady_tol=0.01),
                          on_period=lambda k, m, w: got.append((k, m["mu"])))
    # change from period k-1 to k, relative to period k: 0.5^k / (1 + 0.5^k) = 20, 11, 5.9, 3.0,
    # 1.5, 0.78 % for k = 2..7 -> steady after period 7
    assert [k for k, _ in got] == list(range(1, 8)) and run.steady and run.periods == 7
    assert [mu for _, mu in got] == pytest.approx([0.1 * (1 + 0.5 ** k) for k in range(1, 8)], rel=1e-12)
    line = period_line("joint_T25C_A+B", 3, run.means[2], 12.3)
    assert line == "joint_T25C_A+B (FE): period 3: mean mu 0.1125, energy balance 1.0000, 3.00 Newton iterations per step, 12 s"
