"""Convergence figures and tables label what a study is: its own resolutions, its fit, its spacing."""

from __future__ import annotations

import pytest

from sph1d.convergence import convergence
from sph1d.fixed import analysis
from sph1d.fixed import plotting as fixed_plotting

pytest.importorskip("matplotlib")


def _tick_labels(axis) -> list[str]:
    axis.figure.canvas.draw()
    lo, hi = sorted(axis.get_view_interval())
    formatter = axis.get_major_formatter()
    return [formatter(v, k) for k, v in enumerate(axis.get_major_locator()()) if lo <= v <= hi]


@pytest.fixture(scope="module")
def couette():
    return convergence("couette", [25, 50], {"output.t_star": [0.05, 0.2]})


def test_each_resolution_has_a_tick(couette):
    """N = 25 is dy/H = 0.04, which no 1-2-5 tick labels: the resolutions are the ticks."""
    ax = fixed_plotting.convergence_figure(couette).axes[0]
    assert _tick_labels(ax.xaxis) == ["0.02", "0.04"]


def test_the_fitted_line_has_a_legend_entry(couette):
    ax = fixed_plotting.convergence_figure(couette).axes[0]
    labels = ax.get_legend().get_texts()
    assert any(t.get_text().startswith("fitted power law, order") for t in labels)


def test_a_physics_on_x_is_measured_in_dx_over_l():
    study = convergence("advection_diffusion", [16, 32])
    assert analysis.spacing(study) == ("dx", "L")
    table = analysis.convergence_table(study)
    assert "dx [m]" in table and "dy [m]" not in table
    ax = fixed_plotting.convergence_figure(study).axes[0]
    assert ax.get_xlabel() == "$dx$ / $L$"


def test_a_film_is_measured_in_dy_over_h(couette):
    assert analysis.spacing(couette) == ("dy", "H")
    assert "dy [m]" in analysis.convergence_table(couette)
