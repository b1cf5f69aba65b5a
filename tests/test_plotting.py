"""Figures: PNG files with labelled axes and legends, from runs and convergence studies."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import sph1d
from sph1d import cli, plotting
from sph1d.convergence import convergence
from sph1d.errors import ResultError
from sph1d.fixed import plotting as fixed_plotting

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def run_ds():
    return sph1d.run("channel_flow_corrected", {"domain.particles": 12, "output.t_star": [0.5, 2.0, 8.0]})


@pytest.fixture(scope="module")
def study():
    return convergence("couette", [8, 16, 32], {"output.t_star": [0.05, 0.2]})


def _png_size(path):
    data = path.read_bytes()
    assert data[:8] == PNG
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_profile_figure(run_ds, tmp_path):
    fig = fixed_plotting.profile_figure(run_ds)
    (ax,) = fig.axes
    assert ax.get_xlabel() == "$V$ / $V_m$" and ax.get_ylabel() == "$y$ / $H$"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[:3] == ["$t^*$ = 0.5", "$t^*$ = 2", "$t^*$ = 8"]
    assert "SPH particles" in labels and "exact solution" in labels
    # one marker series (12 particles) and one exact curve per output time
    markers = [ln for ln in ax.get_lines() if ln.get_marker() == "o" and len(ln.get_xdata()) == 12]
    curves = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-" and len(ln.get_xdata()) > 100]
    assert len(markers) == 3 and len(curves) == 3
    np.testing.assert_allclose(markers[-1].get_xdata(), run_ds.sph1d.profiles()["velocity"].values[-1])
    path = plotting.save(fig, tmp_path / "p.png")
    w, h = _png_size(path)
    assert w > 600 and h > 450


def test_temperature_profile_is_normalised(tmp_path):
    ds = sph1d.run("heat_dirichlet", {"domain.particles": 10, "output.t_star": [0.02, 0.2]})
    fig = fixed_plotting.profile_figure(ds)
    assert fig.axes[0].get_xlabel() == r"($T$ $-$ 273.15 K) / $\Delta T$"


def test_convergence_figure(study, tmp_path):
    fig = fixed_plotting.convergence_figure(study)
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert ax.get_xlabel() == "$dy$ / $H$" and "$t^*$ = 0.2" in ax.get_ylabel()
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    fitted = float(labels[0].rsplit(" ", 1)[-1])
    assert fitted == pytest.approx(float(study.sph1d.fitted_order()), abs=0.005)
    assert any("slope 2" in lab for lab in labels)
    plotting.plot(study, tmp_path / "c.png")
    assert _png_size(tmp_path / "c.png")[0] > 600


def test_plot_file_and_cli(run_ds, study, tmp_path, capsys):
    run_nc = sph1d.results.write(run_ds, tmp_path / "run.nc")
    study_nc = sph1d.results.write(study, tmp_path / "study.nc")
    assert cli.main(["plot", str(run_nc)]) == 0
    assert (tmp_path / "run.png").is_file() and "figure written" in capsys.readouterr().out
    assert cli.main(["plot", str(study_nc), "-o", str(tmp_path / "s.png")]) == 0
    _png_size(tmp_path / "s.png")


def test_plot_bad_input(run_ds, tmp_path, capsys):
    junk = tmp_path / "junk.nc"
    junk.write_text("not netCDF")
    assert cli.main(["plot", str(junk)]) == 2
    err = capsys.readouterr().err
    assert "not a netCDF file" in err and "Traceback" not in err
    # a netCDF file that is not an sph1d result
    other = tmp_path / "other.nc"
    run_ds[["velocity"]].drop_attrs().to_netcdf(other)
    assert cli.main(["plot", str(other)]) == 2
    assert "not an sph1d result" in capsys.readouterr().err
    assert cli.main(["plot", str(tmp_path / "missing.nc")]) == 2
    assert "does not exist" in capsys.readouterr().err
    good = sph1d.results.write(run_ds, tmp_path / "r.nc")
    with pytest.raises(ResultError, match="PNG"):
        cli.plot_file(good, tmp_path / "r.pdf")


def test_a_run_never_imports_matplotlib():
    code = (
        "import sys, sph1d, sph1d.fixed.analysis, sph1d.convergence;"
        "ds = sph1d.run('couette', {'domain.particles': 8}); ds.sph1d.norms();"
        "assert 'matplotlib' not in sys.modules, 'matplotlib imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_comparison_figure(study, tmp_path):
    other = convergence(
        "couette", [8, 16, 32], {"output.t_star": [0.05, 0.2], "laplacian": {"name": "brookshaw"}}
    )
    fig = fixed_plotting.comparison_figure([("corrected", study), ("uncorrected", other)], title="couette")
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[0].startswith("corrected  (order ") and labels[1].startswith("uncorrected  (order ")
    assert {"slope 1", "slope 2"} <= set(labels)
    assert ax.get_xscale() == "log" and ax.get_xlabel() == "$dy$ / $H$"
    plotting.save(fig, tmp_path / "cmp.png")
    assert _png_size(tmp_path / "cmp.png")[0] > 900
    with pytest.raises(ResultError, match="not a convergence study"):
        fixed_plotting.comparison_figure([("run", sph1d.run("couette", {"domain.particles": 8}))])


def test_profile_without_an_exact_solution(run_ds):
    """The exact curve comes from the case's physics; if that cannot be rebuilt (a physics from a
    plugin not installed here) the exact values stored at the particles are drawn; with neither,
    SPH markers only."""
    foreign = run_ds.copy()
    foreign.attrs["sph1d_case"] = foreign.attrs["sph1d_case"].replace("film_flow", "not_installed_here")
    fig = fixed_plotting.profile_figure(foreign)
    curves = [ln for ln in fig.axes[0].get_lines() if ln.get_linestyle() == "-" and len(ln.get_xdata()) == 12]
    assert len(curves) == 3
    fig = fixed_plotting.profile_figure(foreign.drop_vars("velocity_exact"))
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "exact solution" not in labels and labels == ["$t^*$ = 0.5", "$t^*$ = 2", "$t^*$ = 8"]
