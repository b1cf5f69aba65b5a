"""``sph1d plot`` draws a moving-particle case's exact solution on a fine grid, not at the particles.

A dry front, a shock or a contact sits between particles (Ritter's exact front is at 7.66 m at
t = 6 s, the last particle of the bundled run near 7.0 m): a line through the particles hides
where the exact solution is. The lines have :data:`~sph1d.moving.analysis.EXACT_POINTS` points
over the whole tube; the particles stay markers.
"""

from __future__ import annotations

import numpy as np
import pytest

import sph1d
from sph1d import plotting
from sph1d.moving.analysis import EXACT_POINTS, exact_on_grid

pytest.importorskip("matplotlib")


def _lines(fig):
    """(points, x data) of every solid line without markers in the figure (the exact solutions)."""
    return [
        np.asarray(line.get_xdata(), dtype=float)
        for ax in fig.axes
        for line in ax.get_lines()
        if line.get_linestyle() == "-" and line.get_marker() in ("None", None, "")
    ]


@pytest.fixture(scope="module")
def dam():
    return sph1d.run("dam_break_dry", ["domain.particles=120", "output.time=[2.0]"])


@pytest.fixture(scope="module")
def sod():
    return sph1d.run("sod", ["domain.particles=100"])


def test_the_dry_front_is_drawn_where_it_is(dam):
    n = dam.sizes["particle"]
    grid = exact_on_grid(dam)
    assert grid is not None
    x, fields = grid
    assert x.size == EXACT_POINTS > n
    assert x[0] == dam.attrs["sph1d_left"] and x[-1] == dam.attrs["sph1d_right"]
    # Ritter: the front at x0 + 2 sqrt(g h0) t; the exact depth on the grid reaches past the last particle
    last = float(np.nanmax(dam["x"].values[-1]))
    wet = x[fields["depth"] > 0]
    assert wet.max() > last + 0.1
    # and it is the solution stored at the particles, evaluated elsewhere
    xp = dam["x"].values[-1]
    assert np.allclose(np.interp(xp, x, fields["depth"]), dam["depth_exact"].values[-1], atol=2e-3 * 0.005)
    fig = plotting.plot(dam)
    lines = _lines(fig)
    assert lines and all(line.size == EXACT_POINTS for line in lines)
    markers = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_marker() == "o"]
    assert markers and all(len(ln.get_xdata()) == n for ln in markers)


def test_a_shock_tube_draws_each_field_on_the_grid(sod):
    fig = plotting.plot(sod)
    lines = _lines(fig)
    assert len(lines) == 4  # density, velocity, pressure, internal energy
    assert all(line.size == EXACT_POINTS > sod.sizes["particle"] for line in lines)


def test_a_lagrangian_exact_solution_stays_at_the_particles(sod, monkeypatch):
    """A physics whose exact solution needs the particles' identities cannot be drawn elsewhere."""
    from sph1d.moving.gas.physics import GasPhysics

    monkeypatch.setattr(GasPhysics, "EXACT_KEYWORDS", frozenset({"ids"}))
    assert exact_on_grid(sod) is None
    fig = plotting.plot(sod)
    assert all(line.size == sod.sizes["particle"] for line in _lines(fig))


def test_grid_points_are_checked(sod):
    with pytest.raises(sph1d.errors.ResultError, match="points = 1"):
        exact_on_grid(sod, points=1)


def test_species_draw_the_coupled_solution_on_the_grid():
    sizes = ["species.gas.particles=40", "species.dust.particles=40", "output.time=[0.5]"]
    ds = sph1d.run("dustywave", sizes)
    fig = plotting.plot(ds)
    lines = _lines(fig)
    assert len(lines) == 4  # density and velocity of the gas and of the dust
    assert all(line.size == EXACT_POINTS for line in lines)


def test_a_case_attribute_that_is_not_the_numbers_case_draws_the_stored_values(sod):
    """A result whose sph1d_case was edited (another right state) keeps to the numbers it holds."""
    edited = sod.copy()
    case = sod.attrs["sph1d_case"]
    edited.attrs["sph1d_case"] = case.replace("right_density = 0.125", "right_density = 0.25")
    assert edited.attrs["sph1d_case"] != sod.attrs["sph1d_case"]
    assert exact_on_grid(sod) is not None and exact_on_grid(edited) is None
    assert all(line.size == sod.sizes["particle"] for line in _lines(plotting.plot(edited)))
