"""The plugin's own tests, run against the *installed* plugin (its entry points).

Run them after ``pip install .`` (or ``pip install -e .``) in this folder:
``python -m pytest tests``. sph1d's test suite installs the plugin into a
temporary folder and runs this file too (tests/test_plugins.py).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from sph1d_example.boundaries import DummyWall
from sph1d_example.kernels import Lucy

import sph1d
from sph1d import kernels
from sph1d.fixed import boundaries
from sph1d.fixed.analysis import norms

CASE = Path(__file__).resolve().parents[1] / "cases" / "channel_flow_lucy.toml"


@pytest.fixture(autouse=True)
def _installed():
    if "lucy" not in kernels.names():
        pytest.fail("the plugin's entry points are not visible: install it first (pip install -e .)")


def test_entry_points_register_the_components():
    assert kernels.get("lucy") is Lucy
    assert boundaries.get("dummy_wall") is DummyWall
    origins = {e.name: e.origin for e in kernels.registry.entries()}
    assert origins["lucy"] == "plugin sph1d-example-plugin (sph1d_example.kernels:Lucy)"


def test_kernel_passes_the_symbolic_checks():
    from sph1d import kernel_checks

    report = kernel_checks.check_kernel("lucy")
    assert report.ok, report.format()


def test_kernel_is_normalised():
    # exact: 2 sigma * integral_0^1 w dq, from the Poly coefficients
    ((_, w),) = Lucy.pieces
    integral = sum(c / (k + 1) for k, c in enumerate(w.coeffs))
    assert 2 * Lucy.sigma * integral == 1


def test_dummy_wall_ghosts_hold_the_wall_value():
    y = (np.arange(10) + 0.5) * 0.1
    wall = boundaries.Wall("bottom", 0.0, y, np.full(10, 0.1), Lucy(h=0.24))
    g = DummyWall(value=0.5).ghosts(wall)
    assert g.G.nnz == 0 and g.G.shape == (len(g), 10)
    np.testing.assert_array_equal(g.offset, 1.0)
    assert g.value == 0.5
    np.testing.assert_allclose(g.y, -y[: len(g)], rtol=0, atol=1e-15)


def test_case_runs_with_both_components():
    ds = sph1d.run(CASE, ["output.t_star=[1.0, 32.0]"])
    assert ds.attrs["kernel_name"] == "lucy"
    assert ds.attrs["boundary_bottom_name"] == "dummy_wall"
    # first-order dummy wall at 25 particles: a few percent of V_m at steady state
    linf = float(norms(ds)["linf"][-1])
    assert 0.03 < linf < 0.1
