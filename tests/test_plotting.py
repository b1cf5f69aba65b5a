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
from sph1d.fixed import analysis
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
    assert (
        ax.get_xlabel() == "$dy$ / $H$" and ax.get_ylabel() == "largest error / $V_0$ over the output times"
    )
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    fitted = float(labels[0].rsplit(" ", 1)[-1])
    largest = study["linf"].max("time").values
    assert fitted == pytest.approx(analysis.fitted_order(largest, study["dy"].values), abs=0.005)
    assert any("slope 2" in lab for lab in labels)
    plotting.plot(study, tmp_path / "c.png")
    assert _png_size(tmp_path / "c.png")[0] > 600
    # one output time on request, as before
    ax = fixed_plotting.convergence_figure(study, time=-1).axes[0]
    assert "$t^*$ = 0.2" in ax.get_ylabel()
    fitted = float(ax.get_legend().get_texts()[0].get_text().rsplit(" ", 1)[-1])
    assert fitted == pytest.approx(float(study.sph1d.fitted_order()), abs=0.005)


def _line(ax, label_start):
    """The line whose legend label starts with ``label_start``."""
    (line,) = [ln for ln in ax.get_lines() if ln.get_label().startswith(label_start)]
    return line


def test_convergence_figure_plots_the_largest_error_over_the_output_times(study):
    """Near a steady state the last output's error is a round-off leftover; the figure shows the
    start-up error the table's second block reports, per resolution the maximum over time."""
    ax = fixed_plotting.convergence_figure(study).axes[0]
    np.testing.assert_array_equal(_line(ax, "max |error|").get_ydata(), study["linf"].max("time").values)
    np.testing.assert_array_equal(_line(ax, "RMS error").get_ydata(), study["l2"].max("time").values)
    assert not np.array_equal(study["linf"].max("time").values, study["linf"].isel(time=-1).values)
    ax = fixed_plotting.convergence_figure(study, time=0).axes[0]
    np.testing.assert_array_equal(_line(ax, "max |error|").get_ydata(), study["linf"].isel(time=0).values)


def _inside(inner, outer, slack: float = 1.0) -> bool:
    return (
        inner.x0 >= outer.x0 - slack
        and inner.x1 <= outer.x1 + slack
        and inner.y0 >= outer.y0 - slack
        and inner.y1 <= outer.y1 + slack
    )


def _drawn(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def test_point_labels_stay_inside_the_axes(study):
    """N=8, the coarsest point, sits at the top right corner of the data: its label must not be cut."""
    fig = fixed_plotting.convergence_figure(study)
    ax = fig.axes[0]
    renderer = _drawn(fig)
    notes = [t for t in ax.texts if t.get_text().startswith("N=")]
    assert sorted(t.get_text() for t in notes) == ["N=16", "N=32", "N=8"]
    box = ax.get_window_extent(renderer)
    for note in notes:
        assert _inside(note.get_window_extent(renderer), box), note.get_text()


def _visible_tick_labels(axis) -> list[str]:
    lo, hi = sorted(axis.get_view_interval())
    locs = [v for v in axis.get_major_locator()() if lo <= v <= hi]
    formatter = axis.get_major_formatter()
    return [formatter(v, k) for k, v in enumerate(locs) if formatter(v, k)]


@pytest.mark.parametrize(
    "data",
    [
        ([7.1e-4, 1.08e-3], [5.3e-5, 1.6e-4]),  # less than a decade, one 1-2-5 tick inside
        ([0.05, 0.0625], [3.1e-3, 4.9e-3]),  # less than a decade, no 1-2-5 tick inside
        ([0.011, 0.0125], [1.02e-6, 1.05e-6]),  # a few per cent: not even a 1..9 tick
        ([1e-3, 1.0], [1e-12, 1.0]),  # many decades
    ],
)
def test_log_axes_show_at_least_two_tick_labels(data):
    fig = plotting._figure()
    ax = fig.add_subplot()
    ax.loglog(*data, "o-")
    plotting._log_ticks(ax)
    _drawn(fig)
    for axis in (ax.xaxis, ax.yaxis):
        labels = _visible_tick_labels(axis)
        assert len(labels) >= 2, labels
        assert len(set(labels)) == len(labels), labels


def test_study_figures_label_two_ticks_on_each_axis_for_close_resolutions():
    close = convergence("couette", [16, 20], {"output.t_star": [0.05, 0.2]})
    ax = fixed_plotting.convergence_figure(close).axes[0]
    _drawn(ax.figure)
    assert len(_visible_tick_labels(ax.xaxis)) >= 2 and len(_visible_tick_labels(ax.yaxis)) >= 2


def test_study_figure_titles_name_the_case_not_one_resolution(tmp_path):
    titled = convergence(
        "couette", [8, 16], {"title": "Couette flow, 40 particles", "output.t_star": [0.05, 0.2]}
    )
    fig = fixed_plotting.convergence_figure(titled)
    title = fig.axes[0].get_title()
    assert title.splitlines()[0] == "couette: convergence study, N = 8 to 16"
    assert "40 particles" not in title and "brookshaw + kernel_gradient" in title
    renderer = _drawn(fig)
    assert _inside(fig.axes[0].title.get_window_extent(renderer), fig.bbox)


def test_gas_study_title_shows_the_whole_time_and_fits():
    """The title of a gas study (the case's long title used to be cut at "t = 0")."""
    from sph1d.moving import plotting as moving_plotting

    gas = convergence("sod", [90, 180], ["output.time=[0.05]"])
    fig = moving_plotting.convergence_figure(gas)
    ax = fig.axes[0]
    assert ax.get_title() == "sod: convergence study, N = 90 to 180, t = 0.05 s"
    assert ax.get_ylabel().endswith("at $t$ = 0.05 s")
    renderer = _drawn(fig)
    assert _inside(ax.title.get_window_extent(renderer), fig.bbox)
    assert len(_visible_tick_labels(ax.xaxis)) >= 2 and len(_visible_tick_labels(ax.yaxis)) >= 2
    # a long title given by hand is wrapped onto more lines rather than cut
    long = "Sod shock tube (Lagrangian SPH, grad-h, signal-velocity viscosity and conductivity), t = 0.15 s"
    fig = moving_plotting.convergence_figure(gas, title=long)
    ax = fig.axes[0]
    assert " ".join(ax.get_title().split()) == long and "\n" in ax.get_title()
    renderer = _drawn(fig)
    assert _inside(ax.title.get_window_extent(renderer), fig.bbox)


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


def test_comparison_figure_merges_coincident_studies_and_styles_the_others_apart(study):
    """Operators whose errors agree to plotting precision are one line, its legend naming all of
    them; every other line has its own marker and line style."""
    other = convergence(
        "couette", [8, 16, 32], {"output.t_star": [0.05, 0.2], "laplacian": {"name": "brookshaw"}}
    )
    same = study.copy(deep=True)
    same["linf"] = study["linf"] * (1 + 1e-6)
    fig = fixed_plotting.comparison_figure([("A", study), ("B", other), ("C", same)])
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[0].startswith("A = C  (order ") and labels[1].startswith("B  (order ")
    data = [ln for ln in ax.get_lines() if not ln.get_label().startswith("slope")]
    assert len(data) == 2
    assert len({(ln.get_marker(), ln.get_linestyle()) for ln in data}) == 2
    np.testing.assert_array_equal(data[0].get_ydata(), study["linf"].max("time").values)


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
