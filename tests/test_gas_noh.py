"""Spheral's Noh problems against their exact solutions, in Spheral's grid L1 norm, and the energy error.

Spheral (LLNL) keeps reference L1 errors of its schemes on its planar Noh problem
(``tests/functional/Hydro/Noh/Noh-planar-1d.py``, ``LnormRef``: 100 particles, t = 0.6, the mean
error over [0.05, 0.35]); ``noh_planar`` is that set-up. The errors below were measured here
(docs/gas_dynamics.md, "Spheral's Noh problems"). A run is deterministic up to the order of the
pair sums (the numpy and compiled loops give these errors to 15 digits; elsewhere rounding that a
shock amplifies moved L1 errors by 1e-5 relative), so a run must come within 2 % of its measured
error: a change of the scheme that costs accuracy fails, one of rounding does not. Every scheme
conserves the total energy to rounding between walls (|dE/E| <= 1e-13, Spheral's own acceptance
bound).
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
    "sph": ([], (0.04853, 0.02140, 0.00981)),
    "sph, no conductivity": (["conductivity.name='none'"], (0.04761, 0.02006, 0.00711)),
    "sph + cullen_dehnen": (
        ["switch.name='cullen_dehnen'", "switch.alpha_min=0.1"],
        (0.04844, 0.02126, 0.00977),
    ),
    # GSPH with the van Leer limiter turns an internal energy negative at h = dx; minmod runs
    "gsph (hllc, minmod)": ([*GSPH, "scheme.limiter='minmod'"], (0.04976, 0.02248, 0.00903)),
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
    # every scheme here is below Spheral's SPH reference in all three; without conductivity the
    # density is below Spheral's best (GSPH's)
    assert all(e < r for e, r in zip(got, SPHERAL["SPH"], strict=True)), got
    if scheme == "sph, no conductivity":
        assert got[0] < SPHERAL["GSPH"][0]
    # the shocked plateau: density 4 to 1 % between the wall heating and the shock's smeared front
    x, rho = ds["x"].values[-1], ds["density"].values[-1]
    plateau = (x > 0.05) & (x < 0.15)
    assert np.abs(rho[plateau] - 4.0).max() < 0.04


# -- cylindrical and spherical Noh --------------------------------------------------------------

#: case: (grid L1 of density, velocity, internal energy measured at t = 0.6, the bundled set-up)
CURVILINEAR = {
    "noh_cylindrical": (0.3184, 0.02267, 0.01367),
    "noh_spherical": (2.097, 0.02367, 0.01682),
}
#: Spheral's SPH reference on its spherical Noh (Noh-spherical-1d.py): L1 density, velocity
SPHERAL_SPHERICAL = (2.69, 0.0243)


def test_the_curvilinear_noh_exact_solution_conserves_mass_and_has_the_known_jumps():
    from sph1d.moving.gas.eos import IdealGas
    from sph1d.moving.gas.suite import Noh

    noh, gas = Noh(pressure=1e-12), IdealGas(5.0 / 3.0)
    for geometry, k in (("cylindrical", 1), ("spherical", 2)):
        r = np.linspace(5e-6, 0.4, 80001)  # by t = 0.6 the gas from r <= 1 lies inside r <= 0.4
        ex = noh.exact_in(geometry, r, 0.6, gas, 0.0, 1.0)
        assert ex["density"][r < 0.199].min() == pytest.approx(4.0 ** (k + 1))
        np.testing.assert_allclose(ex["density"][r > 0.201], (1.0 + 0.6 / r[r > 0.201]) ** k)
        assert ex["internal_energy"][0] == 0.5 and ex["velocity"][-1] == -1.0
        mass = np.trapezoid(ex["density"] * r**k, r)  # the mass initially inside r = 1: 1 / (k + 1)
        assert mass == pytest.approx(1.0 / (k + 1), rel=2e-4)


@pytest.mark.parametrize("case", list(CURVILINEAR))
def test_curvilinear_noh_in_spherals_norm(case):
    ds = sph1d.run(case)
    assert ds.attrs["sph1d_geometry"] == case.removeprefix("noh_")
    g = grid_l1_norms(ds)
    got = [float(g[f"l1_{f}"][-1]) for f in FIELDS]
    assert all(e <= 1.02 * m for e, m in zip(got, CURVILINEAR[case], strict=True)), got
    assert abs(ds.attrs["sph1d_energy_error"]) <= 1e-13  # measured 2e-16, 3e-16: the hoop work cancels
    x = ds["x"].values
    assert x.min() > 0.0 and np.all(np.diff(x, axis=1) > 0)  # nobody crossed the centre or a neighbour
    assert "radial dP" in ds.sph1d.error_table()  # no wall impulse: the hoop terms change P too
    if case == "noh_spherical":  # below Spheral's SPH reference in density and velocity
        assert got[0] < SPHERAL_SPHERICAL[0] and got[1] < SPHERAL_SPHERICAL[1]


@pytest.mark.parametrize("geometry", ["cylindrical", "spherical"])
def test_a_uniform_gas_at_rest_stays_at_rest_to_the_resolution_error(geometry):
    """The hoop term balances the gradient of ``r**k p``: the motions left fall with resolution."""
    speeds = []
    for n in (100, 200):
        overrides = [
            f"domain.geometry='{geometry}'", f"domain.particles={n}", "problem.speed=1e-12",
            "problem.pressure=0.6", "output.time=[0.1]", "output.window=[0.0, 0.5]",
        ]  # fmt: skip
        ds = sph1d.run("noh_spherical", overrides)  # c = 1; by t = 0.1 sound has crossed 0.1
        x, v = ds["x"].values[-1], ds["velocity"].values[-1]
        speeds.append(float(np.abs(v[x > 0.1]).max()))
        assert abs(ds.attrs["sph1d_energy_error"]) <= 1e-13
    # measured: cylinder 3.7e-3, 1.9e-3; sphere 2.7e-3, 8.3e-4 (of c = 1)
    assert speeds[0] < 5e-3 and speeds[1] < 0.6 * speeds[0], speeds


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["domain.geometry='conical'"], "expected one of 'planar', 'cylindrical', 'spherical'"),
        ([*GSPH, "domain.geometry='spherical'"], "[scheme] name = 'gsph' is planar"),
        (["switch.name='cullen_dehnen'", "domain.geometry='spherical'"], "'morris_monaghan' or 'none'"),
        (["domain.geometry='spherical'", "problem.centre=0.5"], "off the plane the centre is r = 0"),
        (["domain.geometry='spherical'", "domain.left=-1.0"], "starts at the centre: left = 0"),
        (["domain.geometry='spherical'", "boundary.left.name='open'"], "the centre of a spherical geometry"),
        (["domain.geometry='spherical'", "boundary.right.name='buffer'"], "buffer particles have no radius"),
    ],
)
def test_what_a_curvilinear_gas_cannot_do_is_refused_before_the_run(overrides, message):
    from sph1d.errors import CaseError

    with pytest.raises(CaseError, match=r"geometry|left|centre|boundary") as err:
        sph1d.load_case("noh_planar", overrides)
    assert message in str(err.value)
    assert "noh_planar" in str(err.value)


def test_a_riemann_problem_has_no_spherical_exact_solution_and_is_refused():
    from sph1d.errors import CaseError

    with pytest.raises(CaseError, match="exact solution in planar geometry only, not spherical"):
        sph1d.load_case("sod", ["domain.geometry='spherical'", "domain.left=0.0", "problem.interface=0.25"])


def test_the_spherical_gas_on_numpy_loops_and_with_a_switch(monkeypatch):
    """The hoop terms wrap the compiled and the numpy forces alike; a Morris-Monaghan switch runs too."""
    compiled = grid_l1_norms(sph1d.run("noh_spherical"))
    monkeypatch.setenv("SPH1D_MOVING_BACKEND", "numpy")
    numpy_loops = grid_l1_norms(sph1d.run("noh_spherical"))
    for f in FIELDS:  # the same numbers up to the order of the pair sums, which the shock amplifies
        assert float(numpy_loops[f"l1_{f}"][-1]) == pytest.approx(float(compiled[f"l1_{f}"][-1]), rel=1e-3)
    monkeypatch.delenv("SPH1D_MOVING_BACKEND")
    ds = sph1d.run("noh_spherical", ["switch.name='morris_monaghan'"])
    assert abs(ds.attrs["sph1d_energy_error"]) <= 1e-13


# -- the Sedov-Taylor blast ----------------------------------------------------------------------


def test_the_sedov_taylor_similarity_solution_has_its_known_constant_mass_and_energy():
    from sph1d.moving.gas.sedov import similarity

    # Kamm & Timmes 2007: xi_0 = 1.0328 (gamma = 1.4) and 1.1517 (gamma = 5/3) in a sphere
    assert similarity(1.4).xi0 == pytest.approx(1.0328, abs=1e-4)
    assert similarity(5.0 / 3.0).xi0 == pytest.approx(1.1517, abs=1e-4)
    s = similarity(1.4)
    big_r = s.radius(1.0, 1.0, 1.0)
    r = np.linspace(1e-6, big_r, 200001)
    ex = s.profile(r, 1.0, 1.0, 1.0, 0.0)
    shell = 4.0 * np.pi * r**2
    # the shocked gas is the gas the shock swept up, and holds the energy released
    assert np.trapezoid(ex["density"] * shell, r) == pytest.approx(4.0 / 3.0 * np.pi * big_r**3, rel=1e-4)
    energy = (0.5 * ex["density"] * ex["velocity"] ** 2 + ex["pressure"] / 0.4) * shell
    assert np.trapezoid(energy, r) == pytest.approx(1.0, rel=1e-4)
    assert ex["density"][-1] == pytest.approx(6.0)  # the strong shock's compression


def test_the_spherical_sedov_blast_peaks_at_the_exact_shock_radius_and_conserves_energy():
    ds = sph1d.run("sedov_spherical")
    for k, t in enumerate(ds["time"].values):  # measured -0.50 % at t = 0.25, -0.27 % at 1; the goal: 2 %
        x, rho = ds["x"].values[k], ds["density"].values[k]
        assert abs(x[np.argmax(rho)] / (1.0328 * t**0.4) - 1.0) < 0.02
    assert rho.max() > 5.3  # measured 5.54 of the exact 6, which the kernel smooths
    assert abs(ds.attrs["sph1d_energy_error"]) <= 1e-13  # measured 0.0
    g = ds.sph1d.norms()
    measured = {"density": 0.01600, "velocity": 0.00305, "pressure": 0.00058}  # over [0.5, 1.2]
    for f, m in measured.items():
        assert float(g[f"l1_{f}"][-1]) <= 1.05 * m, (f, float(g[f"l1_{f}"][-1]))


def test_a_planar_or_cylindrical_sedov_is_refused_before_the_run():
    from sph1d.errors import CaseError

    for geometry in ("planar", "cylindrical"):
        with pytest.raises(CaseError, match=f"exact solution in spherical geometry only, not {geometry}"):
            sph1d.load_case("sedov_spherical", [f"domain.geometry='{geometry}'"])
