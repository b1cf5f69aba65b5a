"""The gas model's case files: validation errors, the resolved document, the result Dataset.

Runs here are tiny (a few dozen particles, a few steps); the physics is checked in
test_lagrangian_runs.py.
"""

from __future__ import annotations

import numpy as np
import pytest

import sph1d
from sph1d import cli, results
from sph1d.case import DroppedParameterWarning
from sph1d.casefile import read_case
from sph1d.errors import CaseError, ParameterError, ResultError
from sph1d.moving import analysis
from sph1d.moving.gas.model import GasModel
from sph1d.moving.integrators import LeapfrogKDK
from sph1d.runner import RunStoppedError

SHORT = ["domain.particles=90", "output.time=[0.01, 0.02]"]


def doc_of(name: str) -> dict:
    return read_case(name)[0]


@pytest.mark.parametrize("name", ["sod", "strong_shock", "acoustic_wave"])
def test_bundled_gas_cases_load_and_their_document_round_trips(name):
    case = sph1d.load_case(name)
    assert isinstance(case, GasModel)
    again = sph1d.load_case(case.document())
    assert again.document() == case.document()
    assert again.components().keys() == case.components().keys()


def test_sod_is_the_issues_set_up():
    """640 + 80 equal-mass particles, h = 1.2 dx of each state, walls at -0.5 and 0.5, t = 0.15."""
    case = sph1d.load_case("sod")
    system, state = case.setup()
    left = state.x < 0
    assert left.sum() == 640 and (~left).sum() == 80
    assert np.ptp(system.m) == 0 and system.m[0] == pytest.approx(1 / 1280 * case.mass_factor())
    # the lattice calibration makes the uniform states' summation density exactly nominal
    np.testing.assert_allclose(state.rho[:600], 1.0, rtol=1e-12)
    np.testing.assert_allclose(state.rho[-60:], 0.125, rtol=1e-12)
    np.testing.assert_allclose(state.h[-60:], 1.2 * system.m[-1] / 0.125, rtol=1e-12)
    assert case.times[-1] == 0.15 and case.window == (-0.4, 0.4)


@pytest.mark.parametrize(
    ("change", "error", "words"),
    [
        ({"problem.left_density": -1.0}, CaseError, "left_density = -1.0: must be positive"),
        ({"problem.right_pressure": 0.0}, CaseError, "right_pressure = 0.0"),
        ({"problem.interface": 0.7}, CaseError, "interface = 0.7: must lie inside"),
        ({"domain.right": -0.6}, CaseError, "must exceed left"),
        ({"domain.particles": 3}, CaseError, "particles = 3"),
        ({"domain.masses": "equal"}, CaseError, "masses = 'equal'"),
        ({"output.window": [-0.4, 0.9]}, CaseError, "window"),
        ({"output.time": [0.15, 0.4]}, CaseError, "reaches an end of the tube"),
        ({"integrator": {"name": "rk4"}}, CaseError, "fixed-particle integrator.*leapfrog_kdk"),
        ({"boundary.left": {"name": "shepard_ghost"}}, CaseError, "fixed-particle boundary.*reflecting_wall"),
        ({"boundary.left": {"name": "periodic"}}, CaseError, "both ends or at neither"),
        (
            {"boundary": {"left": {"name": "periodic"}, "right": {"name": "periodic"}}},
            CaseError,
            "periodic",
        ),
        ({"eos": {"name": "tait"}}, CaseError, "ideal gas"),
        ({"viscosity.alpha": -1.0}, CaseError, "alpha must be a non-negative"),
        ({"integrator.cfl": 0.0}, CaseError, r"cfl must be in \(0, 1\], got 0.0"),
        ({"integrator.cfl": 50.0}, CaseError, r"cfl must be in \(0, 1\], got 50.0; the leapfrog is stable"),
        ({"density.eta": 0.4}, CaseError, "reaches no neighbour"),
        ({"density.eta": 1e15}, CaseError, r"eta = 1000000000000000.0: .* wider than the tube"),
        ({"kernel.name": "cubik"}, CaseError, "did you mean 'cubic'"),
    ],
)
def test_bad_case_input_is_refused_with_the_key_named(change, error, words):
    with pytest.raises(error, match=words):
        sph1d.load_case("sod", change)


def test_acoustic_wave_needs_periodic_ends_and_a_pressure():
    with pytest.raises(CaseError, match="needs periodic"):
        sph1d.load_case(
            "acoustic_wave",
            {"boundary": {"left": {"name": "reflecting_wall"}, "right": {"name": "reflecting_wall"}}},
        )
    doc = doc_of("acoustic_wave")
    del doc["problem"]["pressure"]
    with pytest.raises(CaseError, match="missing key 'pressure'"):
        sph1d.load_case(doc)
    with pytest.raises(CaseError, match="amplitude"):
        sph1d.load_case("acoustic_wave", {"problem.amplitude": 0.5})
    with pytest.raises(CaseError, match="barotropic"):
        sph1d.load_case("acoustic_wave", {"eos": {"name": "tait"}})


def test_a_fixed_dt_above_the_stable_limit_is_refused_before_the_run_starts(tmp_path):
    """The model's prepare() lets the integrator check it: an input error, no partial result."""
    out = tmp_path / "sod.nc"
    with pytest.raises(ParameterError) as info:
        sph1d.run("sod", [*SHORT, "integrator.dt=0.01"], output=out)
    message = str(info.value)
    assert "[integrator] dt = 0.01 is above the stable limit" in message and "particle" in message
    assert not out.exists() and not results.partial_path(out).exists()
    # solve() refuses it too, for a caller that skips prepare()
    case = sph1d.load_case("sod", [*SHORT, "integrator.dt=0.01"])
    system, state = case.setup()
    with pytest.raises(ParameterError, match="above the stable limit"):
        next(case.integrator.solve(system, state, case.times))


def test_an_unstable_run_stops_naming_step_time_and_particles_and_keeps_its_outputs(tmp_path):
    """cfl = 3 is far beyond the leapfrog's limit: particles overtake each other at the second step.

    Case files may not ask for that (cfl is validated to (0, 1]), so the test sets it on the
    loaded case, as a plugin integrator with a wrong step would, to exercise the detection.
    """
    out = tmp_path / "sod.nc"
    case = sph1d.load_case("sod", ["domain.particles=180", "output.time=[0.005, 0.1]"])
    object.__setattr__(case.integrator, "cfl", 3.0)
    object.__setattr__(case.integrator, "force", 100.0)
    with pytest.raises(RunStoppedError) as info:
        sph1d.run(case, output=out)
    msg = str(info.value)
    assert "unstable run at step 2 (t = 0.01" in msg and "particles crossed each other" in msg
    assert "reduce [integrator] cfl" in msg and "1 of 2 output times computed" in msg
    partial = info.value.partial
    assert partial.attrs["sph1d_status"] != "complete" and partial.time.values.tolist() == [0.005]
    assert results.partial_path(out).is_file() and not out.exists()


@pytest.mark.parametrize(
    "change", [{"integrator": {"name": "leapfrog_kdk"}}, {"boundary.top": {"name": "reflecting_wall"}}]
)
def test_the_fixed_particle_model_refuses_moving_components(change):
    """Refused when the case is loaded, or at the latest when the component is first used."""
    with pytest.raises((CaseError, RunStoppedError)) as info:
        sph1d.run("channel_flow", change)
    err = info.value.__cause__ if isinstance(info.value, RunStoppedError) else info.value
    assert isinstance(err, CaseError) and "for moving particles" in str(err)


def test_moving_integrators_refuse_a_fixed_particle_system():
    with pytest.raises(CaseError, match="for moving particles"):
        next(LeapfrogKDK().solve(object(), np.zeros(3), [1.0]))


def test_result_dataset_carries_fields_exact_solutions_and_provenance(tmp_path):
    ds = sph1d.run("sod", SHORT)
    for name in ("density", "velocity", "pressure", "internal_energy"):
        assert ds[name].dims == ("time", "particle") and f"{name}_exact" in ds
        assert ds[name].attrs["units"] and "SPH" in ds[name].attrs["long_name"]
    assert ds["x"].dims == ("time", "particle") and ds["x"].attrs["units"] == "m"
    assert ds["mass"].dims == ("particle",) and ds.attrs["sph1d_variable"] == "density"
    assert ds.attrs["sph1d_model"] == "gas" and ds.attrs["featureType"] == "trajectory"
    assert ds.attrs["integrator_name"] == "leapfrog_kdk" and ds.attrs["viscosity_alpha"] == 1.0
    # the exact solution is sampled at the particles' positions at each time
    case = sph1d.load_case("sod", SHORT)
    x = ds["x"].values[1]
    np.testing.assert_array_equal(
        ds["pressure_exact"].values[1], case.problem.exact(x, 0.02, case.eos, -0.5, 0.5)["pressure"]
    )
    path = results.write(ds, tmp_path / "sod.nc")
    back = results.open_result(path)
    np.testing.assert_array_equal(back["density"].values, ds["density"].values)
    assert analysis.error_table(back) == analysis.error_table(ds)
    again = sph1d.run(sph1d.load_case(back.attrs["sph1d_case"] and _parse(back.attrs["sph1d_case"])))
    np.testing.assert_array_equal(again["density"].values, ds["density"].values)


def _parse(text: str) -> dict:
    from sph1d.casefile import parse_case

    return parse_case(text, "sph1d_case")


def test_error_table_and_norms():
    ds = sph1d.run("sod", SHORT)
    table = sph1d.load_case("sod", SHORT).error_table(ds)
    lines = table.splitlines()
    assert "L1 errors over [-0.4, 0.4]" in lines[0] and len(lines) == 2 + 2
    n = analysis.l1_norms(ds)
    assert set(n.data_vars) == {"l1_density", "l1_velocity", "l1_pressure", "l1_internal_energy"}
    # the trapezoid rule on the particles inside the window, by hand
    x, q, qe = ds["x"].values[1], ds["density"].values[1], ds["density_exact"].values[1]
    inside = (x >= -0.4) & (x <= 0.4)
    by_hand = np.sum(0.5 * (np.abs(q - qe)[inside][1:] + np.abs(q - qe)[inside][:-1]) * np.diff(x[inside]))
    assert float(n["l1_density"][1]) == pytest.approx(by_hand, rel=1e-12)
    with pytest.raises(ResultError, match="moving-particle"):
        analysis.l1_norms(sph1d.run("channel_flow", ["output.t_star=[0.5]"]))


def test_the_table_calls_the_momentum_change_between_walls_a_wall_impulse():
    """Between walls the momentum changes by the walls' impulse, (p_L - p_R) t = 0.9 t for Sod (to
    2e-3 of it: the wall force of the mirrored lattice); periodic, it is a conservation check."""
    ds = sph1d.run("sod", SHORT)
    head, columns, *rows = analysis.error_table(ds).splitlines()
    assert columns.split()[-2:] == ["wall", "impulse"] and "dP/|E|" not in columns
    assert "impulse the ends give the fluid" in head and "not a conservation error" in head
    energy = float(ds.attrs["sph1d_initial_energy"])  # 1.375
    for t, row in zip((0.01, 0.02), rows, strict=True):
        assert float(row.split()[-1]) == pytest.approx(0.9 * t / energy, rel=0.05)
    wave = sph1d.run("acoustic_wave", ["domain.particles=32", "output.time=[0.25]"])
    head, columns, _ = analysis.error_table(wave).splitlines()
    assert columns.split()[-2:] == ["dE/|E|", "dP/|E|"] and "impulse" not in head + columns


def test_periodic_l1_includes_the_segment_across_the_boundary():
    """A uniform error c on the periodic [0, 1] integrates to c exactly: the trapezoid from the last
    particle to the first one across the boundary (about 1/N of the period) is counted."""
    ds = sph1d.run("acoustic_wave", ["domain.particles=32", "output.time=[0.25, 0.5]"])
    shifted = ds.copy()
    shifted["density"] = ds["density_exact"] + 1e-3
    n = analysis.l1_norms(shifted, fields=["density"])
    np.testing.assert_allclose(n["l1_density"].values, 1e-3, rtol=1e-12)
    # positions outside [left, right) (a particle on the boundary, or an image) are read modulo the period
    x = np.linspace(0.0, 1.0, 11)[:-1]
    err = 1.0 + np.sin(2 * np.pi * x) ** 2  # its exact mean over the period is 1.5 (10 points integrate it)
    assert analysis.l1(x + 3.0, err, 0.0 * err, [0.0, 1.0], period=1.0) == pytest.approx(1.5, rel=1e-12)
    # without the period (a walled tube) the sum stops at the outer particles, as before
    assert analysis.l1(x, err, 0.0 * err, [0.0, 1.0]) == pytest.approx(np.trapezoid(err, x), rel=1e-12)


def test_convergence_study_of_a_gas_case():
    study = analysis.convergence("acoustic_wave", [32, 64], ["output.time=[0.5, 1.0]"])
    assert study["l1_density"].dims == ("particles", "time") and study["particles"].values.tolist() == [
        32,
        64,
    ]
    assert np.isnan(study["order_density"].values[0]).all()
    assert float(study["order_density"][1, -1]) > 1.9  # the acoustic wave's second order
    table = analysis.convergence_table(study).splitlines()
    assert table[0].startswith("L1 errors at t = 1") and len(table) == 4 and table[3].split()[0] == "64"


def test_switching_a_component_with_set_drops_the_parameters_only_the_old_one_takes():
    """sod.toml gives summation's tolerance and price's alpha_u; continuity and none take neither."""
    with pytest.warns(DroppedParameterWarning, match=r"density.tolerance = 1e-06, conductivity.alpha_u"):
        case = sph1d.load_case("sod", ["density.name='continuity'", "conductivity.name='none'"])
    assert case.document()["density"] == {"name": "continuity", "eta": 1.2}
    assert case.document()["conductivity"] == {"name": "none"}
    assert case.document()["viscosity"] == {"name": "signal_velocity", "alpha": 1.0, "beta": 2.0}
    # a parameter given with --set is kept, and refused if the new component does not take it
    with pytest.raises(CaseError, match="'tolerance'"):
        sph1d.load_case("sod", ["density.name='continuity'", "density.tolerance=1e-6"])


@pytest.mark.parametrize(
    ("damage", "words"),
    [
        (lambda ds: ds.drop_vars("mass"), "no 'mass'"),
        (lambda ds: ds.drop_vars(["pressure", "pressure_exact"]), "no 'pressure'"),
        (lambda ds: ds.reset_coords("x", drop=True), "particle positions 'x'"),
    ],
    ids=["mass", "pressure", "x"],
)
def test_a_damaged_gas_result_is_refused_when_opened(tmp_path, damage, words):
    ds = sph1d.run("sod", SHORT)
    results.write(damage(ds), tmp_path / "bad.nc")
    with pytest.raises(ResultError, match=words):
        results.open_result(tmp_path / "bad.nc")
    results.write(ds, tmp_path / "good.nc")
    assert results.open_result(tmp_path / "good.nc").attrs["sph1d_model"] == "gas"


@pytest.mark.parametrize("case", ["sod", "dustybox"])
def test_a_particle_count_beyond_any_machine_is_refused_when_the_case_is_read(case):
    # it reached numpy's allocator when the particles were placed (a MemoryError, or a ValueError
    # for 2**63)
    key = "domain.particles" if case == "sod" else "species.gas.particles"
    for n in (10**7 + 1, 2**63):
        with pytest.raises(CaseError, match=r"particles = \d+: must be at most 10000000"):
            sph1d.load_case(case, [f"{key}={n}"])


def test_a_lattice_calibrated_result_records_the_mass_it_carries():
    # masses = "lattice" gives each particle xi / eta of its nominal mass (0.176 % less for the cubic
    # at eta = 1.2); the result says so, and the problem's mass is recovered from it
    ds = sph1d.run("sod", ["domain.particles=80", "output.time=[0.01]", "output.window=[-0.4, 0.4]"])
    factor = ds.attrs["sph1d_mass_factor"]
    assert factor == pytest.approx(1 - 1.76e-3, abs=1e-5)
    assert float(ds["mass"].sum()) / factor == pytest.approx(0.5 * 1.0 + 0.5 * 0.125, rel=1e-12)
    nominal = sph1d.run("sod", ["domain.particles=80", "output.time=[0.01]", "domain.masses='nominal'"])
    assert nominal.attrs["sph1d_mass_factor"] == 1.0


def test_a_gas_density_whose_square_overflows_is_refused_before_the_run(tmp_path):
    with pytest.raises(CaseError, match=r"initial density ranges over \[0.125, 1e\+200\]"):
        sph1d.run("sod", ["problem.left_density=1e200", "domain.particles=80"])
    assert cli.main(["run", "sod", "--set", "problem.left_density=1e200"]) == 2


@pytest.mark.parametrize(
    ("case", "change"),
    [
        ("mhd_fast_wave", "domain.left=-1e308"),  # ran, and printed a NaN energy change with exit 0
        ("dustyshock", "domain.left=-1e308"),  # an OverflowError placing the particles on [-1e308, 0.5]
        ("alfven_wave", "domain.right=1e-300"),  # a NaN first step
    ],
)
def test_a_tube_whose_lengths_a_float_cannot_sum_is_refused_when_the_case_is_read(case, change):
    with pytest.raises(CaseError, match=r"the ends must lie within \+-1e\+100 m and the mean spacing"):
        sph1d.load_case(case, [change])
    assert sph1d.load_case("mhd_fast_wave", ["domain.left=-1e100"]).x_left == -1e100


@pytest.mark.parametrize(
    ("case", "change"),
    [
        # 100 particles on [0, 1e20] put none in the window [0.05, 0.35]: every L1 error printed 0
        ("noh_cylindrical", ["domain.right=1e20"]),
        ("sedov_spherical", ["domain.right=1e20"]),
        ("dustyshock", ["domain.right=1e20"]),
        ("sod", ["output.window=[0.1, 0.1001]"]),
    ],
)
def test_a_window_too_narrow_to_hold_two_particles_is_refused(case, change):
    with pytest.raises(CaseError, match=r"\[output\] window = .*: narrower than two mean spacings"):
        sph1d.load_case(case, change)
    spacing = 1.0 / 720  # sod's: two of them are the narrowest window it takes
    assert sph1d.load_case("sod", [f"output.window=[0.1, {0.1 + 2.0 * spacing + 1e-12}]"]).window[0] == 0.1


@pytest.mark.parametrize(
    ("case", "change", "words"),
    [
        ("sod", "eos.name=isothermal", "the riemann problem's exact solution is for an ideal gas"),
        ("sedov_spherical", "domain.left=0.1", "the blast is at the centre r = 0"),
        ("acoustic_wave", "problem.pressure=-1", "an ideal gas needs a positive pressure"),
    ],
)
def test_a_gas_problem_refusal_names_the_case_file_first(capsys, case, change, words):
    # the gas problems' checks were printed without it ('sph1d: error: [problem]: ...'), unlike every
    # other physics' refusals
    assert cli.main(["run", case, "--set", change]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"sph1d: error: bundled:{case}: [problem]") and words in err, err


@pytest.mark.parametrize(
    ("case", "change", "cause"),
    [
        ("noh_spherical", "problem.density=1e308", "OverflowError"),
        # (sedov_spherical with eos.gamma=1e308 failed here with a ZeroDivisionError; the equation
        # of state now refuses a gamma above 100 first: tests/test_lagrangian_components.py)
        ("dustyshock_one_fluid", "problem.dust_to_gas=1e308", "Riemann solver did not converge"),
    ],
)
def test_an_exact_solution_float_arithmetic_cannot_compute_is_refused_for_the_problem(case, change, cause):
    # each was "the 'gas' model cannot read this case: OverflowError: ...", naming no section
    with pytest.raises(CaseError, match=r"\[problem\]: its exact solution cannot be computed .*" + cause):
        sph1d.load_case(case, [change])


def test_l1_norms_given_a_window_or_result_it_cannot_use_raise_a_result_error():
    from sph1d.errors import ResultError
    from sph1d.moving import analysis

    ds = sph1d.run("sod", ["domain.particles=80", "output.time=[0.01]"])
    for window in (0, "abc", [], [0.4, -0.4], [0.0, float("nan")]):  # TypeError, IndexError, ValueError
        with pytest.raises(ResultError, match=r"expected \[lo, hi\], two finite numbers with lo < hi"):
            analysis.l1_norms(ds, window=window)
    edited = ds.copy()
    edited.attrs["sph1d_window"] = "abc"
    with pytest.raises(ResultError, match="the result's sph1d_window = 'abc'"):
        analysis.l1_norms(edited)
    with pytest.raises(ResultError, match="density_exact but no 'density'"):  # xarray's KeyError
        ds.drop_vars("density").sph1d.error_table()
    assert analysis.l1_norms(ds, window=(-0.4, 0.4)).attrs["window"] == [-0.4, 0.4]
