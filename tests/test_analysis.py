"""Error analysis: errors, norms, normalised profiles, observed orders and the ``ds.sph1d`` accessor."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

import sph1d
from sph1d.errors import ResultError
from sph1d.fixed import analysis as an

SHORT = ["domain.particles=12", "output.t_star=[0.5, 2.0]"]


@pytest.fixture(scope="module")
def run_ds():
    return sph1d.run("channel_flow", SHORT)


@pytest.fixture(scope="module")
def heat_ds():
    return sph1d.run("heat_dirichlet", ["domain.particles=10", "output.t_star=[0.01, 0.1]"])


def test_errors_and_norms_follow_their_definitions(run_ds):
    v, ve = run_ds["velocity"].values, run_ds["velocity_exact"].values
    scale = run_ds.attrs["sph1d_value_scale"]
    np.testing.assert_array_equal(an.error(run_ds).values, v - ve)
    np.testing.assert_array_equal(an.absolute_error(run_ds).values, np.abs(v - ve))
    np.testing.assert_allclose(an.relative_error(run_ds).values, (v - ve) / scale, rtol=1e-15)
    n = an.norms(run_ds)
    np.testing.assert_allclose(n["linf"].values, np.abs(v - ve).max(axis=1) / scale, rtol=1e-15)
    np.testing.assert_allclose(n["l2"].values, np.sqrt(((v - ve) ** 2).mean(axis=1)) / scale, rtol=1e-15)
    np.testing.assert_allclose(n["linf_abs"].values, np.abs(v - ve).max(axis=1), rtol=1e-15)
    assert n["linf"].attrs["units"] == "1" and n["linf_abs"].attrs["units"] == "m s-1"
    # the uncorrected operator's largest error is at the free surface (the paper's Figure 3)
    assert float(n["argmax_y"][-1]) == pytest.approx(float(run_ds["y"][-1]))


def test_profiles_are_the_papers_axes(run_ds):
    p = an.profiles(run_ds)
    np.testing.assert_allclose(p["y_star"].values, run_ds["y"].values / 0.6, rtol=1e-15)
    vm = run_ds.attrs["sph1d_value_scale"]
    np.testing.assert_allclose(p["velocity"].values, run_ds["velocity"].values / vm, rtol=1e-15)
    np.testing.assert_allclose(p["velocity_exact"].values, run_ds["velocity_exact"].values / vm, rtol=1e-15)
    assert p.attrs["sph1d_value_scale_name"] == "V_m"


def test_profiles_subtract_the_reference(heat_ds):
    """Temperatures are shown as (T - min) / (max - min) over T0, T1, Ti: 0 to 1."""
    p = an.profiles(heat_ds)
    assert p.attrs["sph1d_value_reference"] == pytest.approx(273.15)
    np.testing.assert_allclose(
        p["temperature_exact"].values, (heat_ds["temperature_exact"].values - 273.15) / 100.0, rtol=1e-13
    )
    assert p["temperature_exact"].min() >= 0.0 and p["temperature_exact"].max() <= 1.0


def test_exact_profile_on_a_fine_grid(run_ds):
    ex = an.exact_profile(run_ds, 51)
    assert ex.sizes == {"time": 2, "y_star": 51}
    ph = sph1d.load_case("channel_flow").physics
    y = np.linspace(0.0, 0.6, 51)
    for k, t in enumerate(run_ds["time"].values):
        np.testing.assert_allclose(ex.isel(time=k).values, ph.exact(y, t) / ph.value_scale, rtol=1e-14)
    assert float(ex.isel(time=0, y_star=0)) == 0.0  # no slip at the bed
    raw = an.exact_profile(run_ds, 51, normalised=False)
    assert raw.attrs["units"] == "m s-1"


def test_observed_order_of_a_power_law_is_exact():
    dy = np.array([0.1, 0.05, 0.025, 0.0125])
    e = 3.0 * dy**2 + 0.0
    p = an.observed_order(e, dy)
    assert np.isnan(p[0])
    np.testing.assert_allclose(p[1:], 2.0, rtol=1e-13)
    assert an.fitted_order(e, dy) == pytest.approx(2.0, rel=1e-13)
    # per output time (resolution on the first axis), and with a round-off zero: NaN, not inf
    two = np.stack([e, 5.0 * dy], axis=1)
    np.testing.assert_allclose(an.observed_order(two, dy)[1:], [[2.0, 1.0]] * 3, rtol=1e-13)
    with_zero = an.observed_order(np.array([1e-3, 0.0, 0.0]), dy[:3])
    assert np.all(np.isnan(with_zero))
    da = xr.DataArray(np.stack([e, e]), dims=("time", "particles"))
    out = an.observed_order(da, xr.DataArray(dy, dims="particles"))
    assert out.dims == ("particles", "time") and np.allclose(out.values[1:], 2.0)
    with pytest.raises(ValueError, match="resolutions"):
        an.observed_order(e, dy[:3])


def test_accessor_mirrors_the_functions(run_ds, tmp_path):
    np.testing.assert_array_equal(run_ds.sph1d.error().values, an.error(run_ds).values)
    xr.testing.assert_identical(run_ds.sph1d.norms(), an.norms(run_ds))
    xr.testing.assert_identical(run_ds.sph1d.profiles(), an.profiles(run_ds))
    assert run_ds.sph1d.variable == "velocity" and not run_ds.sph1d.is_convergence
    assert run_ds.sph1d.case().physics.registered_name == "film_flow"
    assert "max|err|/V_m" in run_ds.sph1d.error_table()
    # and after a round trip through netCDF
    path = sph1d.results.write(run_ds, tmp_path / "r.nc")
    back = sph1d.open_result(path)
    np.testing.assert_allclose(back.sph1d.norms()["linf"].values, an.norms(run_ds)["linf"].values, rtol=1e-15)


def test_a_run_has_no_observed_order(run_ds):
    with pytest.raises(ResultError, match="convergence study"):
        run_ds.sph1d.observed_order()


def test_no_exact_solution_is_a_clear_error(run_ds):
    bare = run_ds.drop_vars("velocity_exact")
    for fn in (an.error, an.norms, an.relative_error, an.error_table):
        with pytest.raises(ResultError, match="no exact solution"):
            fn(bare)
    with pytest.raises(ResultError, match="no exact solution"):
        bare.sph1d.norms()


def test_not_an_sph1d_dataset_is_a_clear_error():
    other = xr.Dataset({"u": ("x", np.zeros(3))})
    with pytest.raises(ResultError, match="not an sph1d result"):
        an.error(other)
    with pytest.raises(ResultError, match="not an sph1d result"):
        other.sph1d.profiles()
    with pytest.raises(ResultError, match="sph1d_case"):
        an.case_of(other)


def test_fixed_analysis_of_another_models_result_names_that_model():
    from sph1d.casefile import dumps, read_case

    doc, _ = read_case("acoustic_wave")  # a moving-particle (gas) case
    gas = xr.Dataset(attrs={"sph1d_case": dumps(doc), "title": "sound"})
    with pytest.raises(
        ResultError, match=r"sound: written by the 'gas' model, not by the fixed-particle one"
    ):
        an.exact_profile(gas)
