"""Spheral's Noh problems against their exact solutions, in Spheral's grid L1 norm, and the energy error.

Spheral (LLNL) keeps reference L1 errors of its schemes on its planar Noh problem
(``tests/functional/Hydro/Noh/Noh-planar-1d.py``, ``LnormRef``: 100 particles, t = 0.6, the mean
error over [0.05, 0.35]); ``noh_planar`` is that set-up. The errors below were measured here
(docs/gas_dynamics.md, "Spheral's Noh problems"). A run is deterministic up to the order of the
pair sums (numpy and compiled loops; rounding differences that a shock amplifies move these
errors by 1e-5 relative), so a run must come within 2 % of its measured error: a change of the
scheme that costs accuracy fails, one of rounding does not. Every scheme conserves the total
energy to rounding between walls (|dE/E| <= 1e-13, Spheral's own acceptance bound).
"""

from __future__ import annotations

import numpy as np
import pytest

import sph1d
from sph1d.moving.analysis import grid_l1_norms, grid_weights, totals

pytestmark = pytest.mark.filterwarnings("ignore::sph1d.case.DroppedParameterWarning")

#: Spheral's reference L1 errors on its planar Noh problem (density, velocity, specific internal energy)
SPHERAL = {
    "SPH": (0.0538, 0.0245, 0.0106),
    "GSPH": (0.0484, 0.0226, 0.0125),
    "CRKSPH": (0.0506, 0.00775, 0.00505),
}

GSPH = ["scheme.name='gsph'", "scheme.riemann='hllc'", "viscosity.name='none'", "conductivity.name='none'"]
#: scheme: (overrides, measured grid L1 of density, velocity, internal energy at t = 0.6)
MEASURED = {
    "sph": ([], (0.05465, 0.02334, 0.01086)),
    "sph + cullen_dehnen": (
        ["switch.name='cullen_dehnen'", "switch.alpha_min=0.1"],
        (0.05440, 0.02329, 0.01083),
    ),
    "gsph (hllc, van leer)": (GSPH, (0.05350, 0.02252, 0.00913)),
}
FIELDS = ("density", "velocity", "internal_energy")


def test_every_gas_result_records_its_energy_error_steps_and_pairs():
    ds = sph1d.run("sod", ["domain.particles=180"])
    assert ds.attrs["sph1d_steps"] > 50 and ds.attrs["sph1d_pair_evaluations"] > 50 * 180
    e = totals(ds)["energy"].values
    assert ds.attrs["sph1d_energy_error"] == pytest.approx((e[-1] - ds.attrs["sph1d_initial_energy"]) / e[0])
    assert abs(ds.attrs["sph1d_energy_error"]) <= 1e-13  # measured 3.2e-16: the scheme conserves energy


def test_grid_weights_are_the_particles_cells_clipped_to_the_window():
    x = np.array([0.3, 0.0, 0.1, np.nan, 0.2])
    w = grid_weights(x, (0.05, 0.25))
    np.testing.assert_allclose(w, [0.0, 0.0, 0.1, 0.0, 0.1])
    assert grid_weights(np.array([0.0, 1.0]), (0.0, 1.0)).sum() == pytest.approx(1.0)


@pytest.mark.parametrize("scheme", list(MEASURED))
def test_planar_noh_in_spherals_norm(scheme):
    overrides, measured = MEASURED[scheme]
    ds = sph1d.run("noh_planar", overrides)
    g = grid_l1_norms(ds)
    got = [float(g[f"l1_{f}"][-1]) for f in FIELDS]
    assert all(e <= 1.02 * m for e, m in zip(got, measured, strict=True)), (got, measured)
    assert abs(ds.attrs["sph1d_energy_error"]) <= 1e-13
    # below Spheral's SPH reference in velocity (every scheme here) and, for GSPH, in all three
    assert got[1] < SPHERAL["SPH"][1]
    if scheme.startswith("gsph"):
        assert all(e < r for e, r in zip(got, SPHERAL["SPH"], strict=True)), got
    # the shocked plateau: density 4 to 1 % between the wall heating and the shock's smeared front
    x, rho = ds["x"].values[-1], ds["density"].values[-1]
    plateau = (x > 0.05) & (x < 0.15)
    assert np.abs(rho[plateau] - 4.0).max() < 0.04
