"""Results: the CF Dataset, its provenance, and the netCDF round trip."""

from __future__ import annotations

import os

import numpy as np
import pytest
import xarray as xr

import sph1d
from sph1d import results
from sph1d.casefile import parse_case
from sph1d.errors import ResultError
from sph1d.runner import RunStoppedError


@pytest.fixture(scope="module")
def ds():
    return sph1d.run("channel_flow", ["output.t_star=[0.5, 1.0]"])


def test_dataset_layout(ds):
    assert dict(ds.sizes) == {"time": 2, "particle": 25}
    assert ds["velocity"].dims == ("time", "particle")
    assert ds["velocity"].attrs["units"] == "m s-1"
    assert ds["velocity_exact"].attrs["units"] == "m s-1"
    assert ds["time"].attrs["units"] == "s"
    assert ds["y"].attrs["units"] == "m"
    assert ds["particle"].attrs["cf_role"] == "trajectory_id"
    np.testing.assert_allclose(ds["t_star"], [0.5, 1.0])
    np.testing.assert_allclose(ds["time"], ds["t_star"] * np.sqrt(0.6 / 9.81))
    np.testing.assert_allclose(ds["y"], (np.arange(25) + 0.5) * 0.024)


def test_cf_and_provenance_attributes(ds):
    a = ds.attrs
    assert a["Conventions"].startswith("CF-")
    assert a["source"].startswith("sph1d ")
    assert a["featureType"] == "trajectory"
    assert "sph1d.run (bundled:channel_flow)" in a["history"]
    assert a["kernel_name"] == "cubic"
    assert a["kernel_origin"] == "sph1d"
    assert a["kernel_h"] == pytest.approx(0.0288)
    assert a["boundary_bottom_name"] == "shepard_ghost"
    assert a["integrator_dt_factor"] == 0.1
    assert a["physics_reynolds"] == pytest.approx(1.0)
    # the whole resolved case is there and re-runs to the same numbers
    again = sph1d.run(parse_case(a["sph1d_case"], "attr"))
    np.testing.assert_array_equal(again["velocity"], ds["velocity"])


def test_netcdf_round_trip(ds, tmp_path):
    path = results.write(ds, tmp_path / "r.nc")
    back = sph1d.open_result(path)
    xr.testing.assert_identical(back, ds)
    # plain xarray reads it too
    with xr.open_dataset(path) as plain:
        np.testing.assert_array_equal(plain["velocity"], ds["velocity"])
    assert [p.name for p in tmp_path.iterdir()] == ["r.nc"]  # no temporary file left behind


def test_failed_write_keeps_existing_file(ds, tmp_path, monkeypatch):
    path = tmp_path / "r.nc"
    path.write_bytes(b"previous result")

    def boom(*args, **kwargs):
        raise OSError("disk full")

    # both ways results.write writes (to_netcdf for dask arrays, a store for numpy ones)
    monkeypatch.setattr(xr.Dataset, "to_netcdf", boom)
    monkeypatch.setattr(xr.Dataset, "dump_to_store", boom)
    # a clear one-line error naming the file, not the library's exception
    with pytest.raises(ResultError, match=r"cannot write .*r\.nc.*disk full.*is unchanged"):
        results.write(ds, path)
    assert path.read_bytes() == b"previous result"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.nc"]


def test_interrupted_run_keeps_what_it_had_and_leaves_output(tmp_path):
    out = tmp_path / "r.nc"
    out.write_bytes(b"previous result")
    calls = []

    def interrupt(t):
        calls.append(t)
        if t > 0.3:
            raise KeyboardInterrupt

    with pytest.raises(RunStoppedError, match=r"interrupted \(2 of 7 output times computed") as exc:
        sph1d.run("channel_flow", output=out, progress=interrupt)
    assert out.read_bytes() == b"previous result"
    partial = sph1d.open_result(results.partial_path(out))
    assert partial.sizes["time"] == 2
    assert partial.attrs["sph1d_status"] == "interrupted"
    xr.testing.assert_identical(exc.value.partial, partial)


def test_open_result_rejects_other_files(tmp_path):
    with pytest.raises(ResultError, match="does not exist"):
        sph1d.open_result(tmp_path / "none.nc")
    with pytest.raises(ResultError, match="is a directory"):  # once: "does not exist"
        sph1d.open_result(tmp_path)
    junk = tmp_path / "junk.nc"
    junk.write_text("not netcdf")
    with pytest.raises(ResultError, match="not a netCDF file"):
        sph1d.open_result(junk)
    other = tmp_path / "other.nc"
    xr.Dataset({"a": ("x", np.arange(3.0))}).to_netcdf(other)
    with pytest.raises(ResultError, match="not an sph1d result"):
        sph1d.open_result(other)


def test_unwritable_output_fails_before_running(tmp_path):
    with pytest.raises(ResultError, match="does not exist"):
        results.check_writable(tmp_path / "no" / "dir" / "r.nc")
    with pytest.raises(ResultError, match="is a directory"):
        results.check_writable(tmp_path)
    if os.geteuid() != 0:  # root may write anywhere
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        with pytest.raises(ResultError, match="permission denied"):
            results.check_writable(ro / "r.nc")


def test_failed_run_is_marked_failed_not_interrupted(tmp_path):
    from sph1d.errors import SimulationError

    out = tmp_path / "r.nc"

    def fail(t):
        if t > 0.3:
            raise SimulationError("the solution became non-finite")

    with pytest.raises(RunStoppedError, match=r"failed: the solution became non-finite \(2 of 7") as exc:
        sph1d.run("channel_flow", output=out, progress=fail)
    assert exc.value.partial.attrs["sph1d_status"] == "failed"
    assert sph1d.open_result(results.partial_path(out)).attrs["sph1d_status"] == "failed"
    assert not out.exists()


@pytest.mark.parametrize("error", [OverflowError("(34, 'Numerical result out of range')"), MemoryError()])
def test_numerical_overflow_and_memory_errors_stop_the_run_cleanly(error):
    def fail(t):
        if t > 0.3:
            raise error

    with pytest.raises(RunStoppedError, match=rf"failed: {type(error).__name__}") as exc:
        sph1d.run("channel_flow", progress=fail)
    assert exc.value.partial.sizes["time"] == 2


def test_partial_that_cannot_be_saved_does_not_hide_the_failure(tmp_path, monkeypatch):
    def fail(t):
        if t > 0.3:
            raise KeyboardInterrupt

    def full(ds, path, **kwargs):  # kwargs: the saved state of a partial result
        raise OSError("disk full")

    monkeypatch.setattr(results, "write", full)
    with pytest.raises(
        RunStoppedError, match=r"interrupted \(2 of 7 .*could not be saved \(OSError: disk full"
    ):
        sph1d.run("channel_flow", output=tmp_path / "r.nc", progress=fail)


def test_written_file_gets_the_usual_permissions(ds, tmp_path):
    # mkstemp's private 0600 must not leak into the result: 0666 less the umask, or the old file's mode
    old = os.umask(0o022)
    try:
        new = results.write(ds, tmp_path / "new.nc")
        assert new.stat().st_mode & 0o777 == 0o644
        kept = tmp_path / "kept.nc"
        kept.write_bytes(b"old")
        kept.chmod(0o640)
        results.write(ds, kept)
        assert kept.stat().st_mode & 0o777 == 0o640
    finally:
        os.umask(old)


def test_history_records_the_command_and_a_rerun_extends_it(tmp_path, monkeypatch):
    from sph1d.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["run", "channel_flow", "--set", "output.t_star=[1.0]", "-o", "a.nc", "-q"]) == 0
    assert main(["run", "a.nc", "-o", "b.nc", "-q"]) == 0
    lines = sph1d.open_result("b.nc").attrs["history"].splitlines()
    assert len(lines) == 2
    assert lines[0].endswith(
        "sph1d run channel_flow --set 'output.t_star=[1.0]' -o a.nc (bundled:channel_flow)"
    )
    assert lines[1].endswith("sph1d run a.nc -o b.nc (a.nc)")


def test_accessor_exists_after_import_sph1d_then_xarray(tmp_path):
    """``import sph1d`` does not import xarray, yet ``ds.sph1d`` works on any Dataset opened later."""
    import subprocess
    import sys

    path = tmp_path / "r.nc"
    sph1d.run("channel_flow", {"domain.particles": 10}, output=path)
    script = (
        "import sys, sph1d\n"
        "assert 'xarray' not in sys.modules\n"
        "import xarray as xr\n"
        f"ds = xr.open_dataset({str(path)!r})\n"
        "print(float(ds.sph1d.norms()['linf'][0]))\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert float(out.stdout) == pytest.approx(float(sph1d.open_result(path).sph1d.norms()["linf"][0]))


def test_accessor_on_a_gas_result_gives_its_l1_norms():
    ds = sph1d.run("sod", {"domain.particles": 100, "output.time": [0.05]})
    norms = ds.sph1d.norms()
    assert "l1_density" in norms and float(norms["l1_density"][0]) > 0
    assert "L1" in ds.sph1d.error_table()


# -- references: each result cites its own physics ----------------------------------------------

CITES = {
    "channel_flow": ("Pinto W.T. & Vasco J.R.G.", "Brookshaw L. 1985"),
    "channel_flow_corrected": ("Pinto W.T.", "Bonet J. & Lok T.-S.L. 1999"),
    "burgers": ("Cole J.D. 1951", "Hopf E. 1950"),
    "heat_neumann": ("Fatehi R. & Manzari M.T. 2011",),
    "sod": ("Sod G.A. 1978", "Toro E.F. 2009", "Price D.J. 2012", "Monaghan J.J. 1997"),
    "sod_gsph": ("Sod G.A. 1978", "Inutsuka S. 2002", "Toro E.F. 2009"),
    "sod_switch": ("Cullen L. & Dehnen W. 2010",),
    "toro_3": ("Toro E.F. 2009",),
    "noh": ("Noh W.F. 1987",),
    "woodward_colella": ("Woodward P. & Colella P. 1984",),
    "shu_osher": ("Shu C.-W. & Osher S. 1989",),
    "dam_break_dry": ("Ritter A. 1892", "Rodriguez-Paz M. & Bonet J. 2005", "SWASHES"),
    "dam_break_wet": ("Stoker J.J. 1957", "SWASHES"),
    "thacker": ("Thacker W.C. 1981",),
    "dustybox": ("Laibe G. & Price D.J. 2011", "Monaghan J.J. & Kocharyan A. 1995"),
    "dustywave": ("Laibe G. & Price D.J. 2011", "Laibe G. & Price D.J. 2012, MNRAS 420:2345"),
    "dustyshock": ("Laibe G. & Price D.J. 2012, MNRAS 420:2345",),
    "dustywave_one_fluid": ("Laibe G. & Price D.J. 2014, MNRAS 440:2147", "Laibe G. & Price D.J. 2011"),
    "dustyshock_one_fluid": ("Laibe G. & Price D.J. 2014, MNRAS 440:2136",),
}
FILM = ("Pinto", "Brookshaw")


@pytest.mark.parametrize("name", sph1d.casefile.bundled_cases())
def test_every_bundled_case_cites_its_own_physics(name):
    refs = sph1d.load_case(name).references()
    assert refs and len(set(refs.split("; "))) == len(refs.split("; ")), refs  # each work once
    for work in CITES.get(name, ()):
        assert work in refs, (name, refs)
    model = type(sph1d.load_case(name)).registered_name
    if model != "fixed":  # before: every result cited the channel-flow paper
        assert not any(w in refs for w in FILM), (name, refs)
    if "Sod G.A." in refs:
        assert name.startswith("sod") or name == "toro_1", name  # only Sod's states cite Sod


def test_a_gas_result_cites_the_gas_references():
    ds = sph1d.run("sod", ["domain.particles=100", "output.time=[0.02]"])
    assert ds.attrs["references"] == sph1d.load_case("sod").references()
    assert "Sod G.A. 1978" in ds.attrs["references"] and "Pinto" not in ds.attrs["references"]
