"""Several species in one case: the species model, its result, restarts and sweeps, and the two-fluid
dust tests against their exact solutions (docs/dust.md has the measured tables).

Tolerances, from the numerics:

* dustybox: with h = dx (eta = 1) the cubic spline is the cubic B-spline of the lattice spacing,
  whose lattice sums of W and of q**2 W (the double-hump drag kernel) are the same wherever the dust
  lattice sits against the gas's; the drag rate is then uniform and exp(dt M) is exact in time, so
  the error is rounding: measured 1.6e-13 of the initial difference over 670 steps, at K = 1, 100 and
  1000 alike. The bound 1e-10 leaves three decades; the issue's goal is 1e-5 (Phantom's test 1e-4).
  With the quintic at eta = 1.2 the lattice sums ripple as the lattices slide (by about twice the
  kernel's Fourier transform at the lattice wavenumber, 2 sinc(1.2 pi)**6 = 2.8e-5), and the error
  is a real one: measured 6.9e-6, within the goal.
* dustywave: second order in space, the time error below it (cfl 0.15 changes it by 3 %): measured
  max |v - exact| / A at t = 2 of 7.17e-3, 1.87e-3, 5.83e-4 at N = 50, 100, 200 per species
  (orders 1.94, 1.68).
* dustyshock: against the strong-drag (mixture) solution; the issue's bound 1e-2 on the L1 gas
  density at t = 0.3, measured 6.6e-3.
"""

from __future__ import annotations

import numpy as np
import pytest

# the restart chains and their comparison, shared with the single-species cases
from test_restart import assert_identical_values, chain

import sph1d
from sph1d import cli
from sph1d.casefile import read_case
from sph1d.errors import CaseError
from sph1d.moving.dust import exact as dust_exact
from sph1d.moving.species.analysis import max_error, momentum, species_part

A = 1e-4  # the dustywave's amplitude


def box(k: float, extra: list[str] | None = None):
    return sph1d.run("dustybox", [f"interaction.drag.coefficient={k}", *(extra or [])])


# -- the result ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def dustybox():
    return box(1.0)


def test_each_species_has_its_own_prefixed_variables_dimension_and_positions(dustybox):
    ds = dustybox
    assert ds.attrs["sph1d_model"] == "species" and ds.attrs["sph1d_species"] == "gas,dust"
    for name in ("gas", "dust"):
        assert ds[f"{name}_x"].dims == ("time", f"{name}_particle")
        assert ds[f"{name}_density"].dims == ("time", f"{name}_particle")
        assert ds[f"{name}_velocity_exact"].dims == ("time", f"{name}_particle")
        assert ds.sizes[f"{name}_particle"] == 100
        assert ds[f"{name}_mass"].dims == (f"{name}_particle",)
    assert "gas_pressure_exact" in ds and "dust_pressure_exact" not in ds  # the dust has no pressure
    assert "particle" not in ds.dims and "x" not in ds.coords
    # the steps: t = 2 with the gas's CFL step 0.3 h / cs = 0.003 (and two even steps before outputs)
    assert 2.0 / 0.003 <= ds.attrs["sph1d_steps"] <= 2.0 / 0.003 + 2 * ds.sizes["time"]


def test_a_species_part_is_the_result_its_own_model_would_write(dustybox):
    part = species_part(dustybox, "gas")
    assert (
        part.attrs["sph1d_model"] == "gas" and "x" in part.coords and part["x"].dims == ("time", "particle")
    )
    np.testing.assert_array_equal(part["velocity"].values, dustybox["gas_velocity"].values)


def test_the_result_round_trips_through_netcdf_and_reads_with_its_tables(dustybox, tmp_path):
    path = tmp_path / "box.nc"
    sph1d.results.write(dustybox, path)
    ds = sph1d.open_result(path)
    assert_identical_values(ds, dustybox)
    table = ds.sph1d.error_table()
    assert "L1 gas velocity" in table and "L1 dust velocity" in table and "dP/|P|" in table
    norms = ds.sph1d.norms()
    assert {"gas_l1_velocity", "dust_l1_velocity", "gas_l1_density"} <= set(norms.data_vars)


def test_the_resolved_case_runs_again_to_the_same_numbers(dustybox):
    again = sph1d.run(sph1d.case.case_of(dustybox))
    np.testing.assert_array_equal(again["dust_velocity"].values, dustybox["dust_velocity"].values)


# -- linear drag: the dustybox ---------------------------------------------------------------------


@pytest.mark.parametrize("k", [1.0, 100.0, 1000.0])
def test_dustybox_is_exact_to_rounding_at_any_drag(k):
    ds = box(k)
    dv0 = 1.0
    err = max(max_error(ds, s, "velocity", t) for s in ("gas", "dust") for t in range(ds.sizes["time"]))
    assert err <= 1e-10 * dv0, err
    # the barycentre keeps its velocity: the drag exchanges momentum pair by pair, so only rounding
    # moves it: about one ulp times ||dt M / 2|| (<= 6 at K = 1000) per split step, 1340 of them
    mass = float(ds["gas_mass"].sum() + ds["dust_mass"].sum())
    assert np.abs(momentum(ds).values / mass - 0.5).max() <= 1340 * 6 * 1.1e-16


def test_stiff_drag_does_not_shorten_the_step():
    """The drag is applied as exp(dt M): K = 1000 (t_s = 5e-4 s, 7 times below the step) takes the
    steps of K = 1, which the gas's CFL condition sets."""
    assert box(1000.0).attrs["sph1d_steps"] <= 2 * box(1.0).attrs["sph1d_steps"]
    assert box(1000.0).attrs["sph1d_steps"] == box(1.0).attrs["sph1d_steps"]


def test_the_quintic_at_eta_1_2_has_a_lattice_ripple_within_the_goal():
    ds = box(1.0, ['kernel.name="quintic"', "density.eta=1.2"])
    err = max(max_error(ds, s, "velocity", t) for s in ("gas", "dust") for t in range(ds.sizes["time"]))
    assert 1e-7 < err <= 1e-5, err  # far above rounding: the lattices' ripple (module notes)


def test_the_drag_matrix_conserves_momentum_and_damps_only_relative_motion():
    from sph1d.moving.species.interactions import Member

    case = sph1d.load_case("dustybox")
    loop, states = case.setup()
    drag = loop.couplings[0].interaction
    first = Member("gas", loop.systems[0], states[0])
    second = Member("dust", loop.systems[1], states[1])
    m = drag.matrix(first, second)
    masses = np.concatenate([loop.systems[0].m, loop.systems[1].m])
    # m^T M = 0: no momentum is made; M 1 = 0: a common velocity feels no drag
    assert np.abs(masses @ m).max() <= 1e-12 * np.abs(m).max()
    assert np.abs(m @ np.ones(m.shape[0])).max() <= 1e-12 * np.abs(m).max()


# -- the dustywave ---------------------------------------------------------------------------------


def wave_error(n: int, k: float = 1.0) -> list[float]:
    ds = sph1d.run(
        "dustywave",
        [f"species.gas.particles={n}", f"species.dust.particles={n}", f"interaction.drag.coefficient={k}"],
    )
    return [
        max(max_error(ds, s, "velocity", t) for s in ("gas", "dust")) / A for t in range(ds.sizes["time"])
    ]


def test_dustywave_two_fluid_meets_the_goal_and_converges_at_second_order():
    e50, e100 = wave_error(50), wave_error(100)
    assert max(e100) <= 1e-2, e100  # every output time, t = 0.5, 1, 2
    order = np.log2(e50[-1] / e100[-1])
    assert order >= 1.8, (e50, e100, order)


def test_the_dustywave_exact_solution_is_the_linear_mode():
    """Against the matrix exponential of the 4x4 mode (sph1d.moving.dust.exact), sampled at the particles."""
    ds = sph1d.run("dustywave", ["output.time=[0.5]"])
    x = ds["gas_x"].values[0]
    ref = dust_exact.dustywave(x, 0.5, rho_g0=1.0, rho_d0=1.0, cs=1.0, K=1.0, amplitude=A)
    np.testing.assert_allclose(ds["gas_velocity_exact"].values[0], ref["gas_velocity"], rtol=0, atol=1e-18)


# -- the dustyshock --------------------------------------------------------------------------------


def test_dustyshock_two_fluid_within_the_goal_of_the_mixture_solution():
    ds = sph1d.run("dustyshock", ["output.time=[0.3]"])
    norms = ds.sph1d.norms()
    l1 = float(norms["gas_l1_density"][-1])
    assert norms.attrs["window"] == [-0.4, 0.4]
    assert l1 <= 1e-2, l1
    # gas and dust move together, as the strong-drag limit says
    v_g = ds["gas_velocity"].values[-1]
    v_d = np.interp(ds["gas_x"].values[-1], ds["dust_x"].values[-1], ds["dust_velocity"].values[-1])
    assert np.abs(v_g - v_d).max() <= 0.01  # measured 4.9e-3 (interpolation between the sets included)


# -- restarts and sweeps ---------------------------------------------------------------------------


@pytest.fixture
def progress_every_step(monkeypatch):
    from sph1d.moving.integrators import MovingIntegrator

    monkeypatch.setattr(MovingIntegrator, "progress_every", 1)


@pytest.mark.parametrize(
    "case, overrides",
    [
        ("dustybox", ["output.time=[0.05, 0.1, 0.2, 0.3]"]),
        (
            "dustyshock",
            ["species.gas.particles=200", "species.dust.particles=200", "output.time=[0.02, 0.04, 0.06]"],
        ),
    ],
    ids=["dustybox (periodic)", "dustyshock (walls)"],
)
def test_a_chain_of_resumes_of_a_species_case_ends_bit_for_bit(
    case, overrides, tmp_path, progress_every_step
):
    ref, done, written = chain(case, overrides, tmp_path)
    assert_identical_values(done, ref)
    assert_identical_values(written, ref)
    assert done.attrs["sph1d_steps"] == ref.attrs["sph1d_steps"]


def test_a_sweep_over_the_drag_coefficient(tmp_path, capsys):
    spec = tmp_path / "box.toml"
    spec.write_text(
        'case = "dustybox"\n[sweep]\n"interaction.drag.coefficient" = [1.0, 100.0]\n'
        '[set]\n"output.time" = [0.1, 0.5]\n',
        encoding="utf-8",
    )
    out = tmp_path / "box.nc"
    code = cli.main(["sweep", str(spec), "-o", str(out), "--workers", "0"])
    assert code == 0, capsys.readouterr().err
    ds = sph1d.open_result(out)
    one = box(100.0, ["output.time=[0.1, 0.5]"])
    np.testing.assert_array_equal(
        ds["dust_velocity"].sel(interaction_drag_coefficient=100.0).values, one["dust_velocity"].values
    )
    assert "gas_l1_velocity" in ds


# -- bad input -------------------------------------------------------------------------------------

BAD = {
    "a species with no particles": (
        ["species.dust.particles=0"],
        r"\[species.dust\] \[domain\] particles = 0",
    ),
    "an interaction naming an unknown species": (
        ['interaction.drag.between=["gas", "dirt"]'],
        r"no species 'dirt'; the case has 'gas', 'dust'",
    ),
    "drag between two gases, one declared dust": (
        ['species.dust.eos.name="isothermal"'],
        r"linear drag couples a gas to a pressureless dust",
    ),
    "a negative drag coefficient": (
        ["interaction.drag.coefficient=-1.0"],
        r"coefficient must be a finite number >= 0",
    ),
    "a drag between a species and itself": (
        ['interaction.drag.between=["gas", "gas"]'],
        "two different species",
    ),
    "an energy equation the drag would not heat": (
        ['species.gas.eos.name="ideal_gas"', "species.gas.problem.pressure=1.0"],
        "the heat the drag dissipates",
    ),
    "an exact solution that does not describe the case": (['exact.name="dustywave"'], "must be 'sine_wave'"),
    "a species that sets the output times": (["species.gas.output.time=[1.0]"], r"\[output\] is the case's"),
    "a species name that cannot prefix a variable": (
        ["species.Dust_1.particles=10"],
        "a species name is a lower-case letter",
    ),
    "a fixed-particle model as a species": (
        ['species.dust.model="fixed"'],
        "a species is a moving-particle model",
    ),
}


@pytest.mark.parametrize("label", list(BAD))
def test_bad_species_input_is_one_line_naming_where(label):
    overrides, message = BAD[label]
    with pytest.raises(CaseError, match=message) as info:
        sph1d.load_case("dustybox", overrides)
    assert "\n" not in str(info.value)


def test_set_name_in_a_species_drops_the_parameters_the_new_component_does_not_take():
    doc, _ = read_case("dustywave")
    del doc["exact"]  # whose solution is for an isothermal gas
    with pytest.warns(sph1d.case.DroppedParameterWarning, match=r"species.gas.eos.cs = 1.0"):
        case = sph1d.load_case(doc, ['species.gas.eos.name="tait"'])
    assert type(case.member("gas").physics.eos).registered_name == "tait"


def test_bad_species_input_exits_2_from_the_command_line(capsys):
    code = cli.main(["run", "dustybox", "--set", "interaction.drag.coefficient=-1.0"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1, err


def test_every_bundled_species_case_names_an_exact_solution():
    for name in ("dustybox", "dustywave", "dustyshock"):
        doc, _ = read_case(name)
        assert doc["model"]["name"] == "species" and "exact" in doc, name


def test_a_convergence_study_of_a_species_case_measures_each_species(capsys, tmp_path):
    out = tmp_path / "study.nc"
    code = cli.main(
        ["convergence", "dustywave", "--particles", "32,64", "--set", "output.time=[0.5]", "-o", str(out)]
    )
    text = capsys.readouterr().out
    assert code == 0 and "species gas:" in text and "species dust:" in text
    st = sph1d.open_result(out)
    assert st["particles"].values.tolist() == [32, 64]
    assert 1.7 <= float(st["gas_order_velocity"][-1, -1]) <= 2.3  # second order (module notes)
    png = tmp_path / "study.png"
    assert cli.main(["plot", str(out), "-o", str(png)]) == 0 and png.stat().st_size > 0


def test_a_study_of_a_species_case_without_an_exact_solution_is_refused_before_it_runs(capsys):
    doc, _ = read_case("dustybox")
    del doc["exact"]
    with pytest.raises(CaseError, match="names none"):
        sph1d.convergence.convergence(doc, [16, 32])
