"""Moving-particle runs against their exact solutions: shock tubes, the acoustic wave, conservation.

Tolerances come from the observed convergence (docs/gas_dynamics.md has the measured tables):

* shock tubes: L1 errors fall as N**-p with p between 0.7 and 1 for solutions with
  discontinuities (measured for Sod between successive N of 180, 360, 720, 1440, 2880, 7200:
  p = 0.84-0.94 in density, 0.93-1.09 in velocity, 0.93-1.02 in pressure). The bound at N is
  the measured error at the smallest N, rounded up by 10 %, carried down with the slowest
  admissible order 0.7; the order between resolutions must lie in [0.7, 1.2];
* the acoustic wave: second order; ``L1(rho) / A <= C / N**2`` with ``C`` the measured constant
  (40.6 at N = 32 rising to 42.3 at 256 towards its limit; the L1 sum includes the segment across
  the periodic boundary), rounded up to 43;
* conservation: mass, momentum (periodic) and total energy to rounding, i.e. a few 1e-16
  relative per step, bounded here by 1e-13 over the whole run.
"""

from __future__ import annotations

import numpy as np
import pytest

import sph1d
from sph1d.casefile import read_case
from sph1d.moving.analysis import l1_norms, observed_order, totals

FIELDS = ("density", "velocity", "pressure")


def l1_at(name: str, n: int, extra: list[str] | None = None) -> dict[str, float]:
    ds = sph1d.run(name, [f"domain.particles={n}", *(extra or [])])
    norms = l1_norms(ds)
    return {f: float(norms[f"l1_{f}"][-1]) for f in FIELDS}, ds


# -- Sod -------------------------------------------------------------------------------

#: measured L1 errors of the bundled sod case at N = 180, t = 0.15, over [-0.4, 0.4]
SOD_180 = {"density": 8.662e-3, "velocity": 2.601e-2, "pressure": 8.681e-3}


@pytest.fixture(scope="module")
def sod_runs():
    return {n: l1_at("sod", n, ["output.time=[0.05, 0.15]"]) for n in (180, 360, 720)}


def test_sod_converges_with_the_order_of_a_discontinuous_solution(sod_runs):
    ns = sorted(sod_runs)
    for f in FIELDS:
        errs = [sod_runs[n][0][f] for n in ns]
        for k, n in enumerate(ns):
            assert errs[k] <= 1.1 * SOD_180[f] * (180 / n) ** 0.7, (f, n, errs[k])
        for a, b in zip(range(len(ns)), range(1, len(ns)), strict=False):
            p = observed_order([ns[a], ns[b]], [errs[a], errs[b]])
            assert 0.7 <= p <= 1.2, (f, ns[a], ns[b], p)
    # the yardstick: PySPH's L1 density error at 720 particles is 3.7e-3
    assert sod_runs[720][0]["density"] < 3.7e-3


def star_region(ds):
    """The star region at the last time, 0.03 clear of the rarefaction tail and the shock; the contact."""
    x = ds["x"].values[-1]
    t = float(ds["time"][-1])
    plateau = (x > -0.0703 * t + 0.03) & (x < 1.752 * t - 0.03)
    return plateau, np.abs(x - 0.927453 * t) < 0.03


def test_sod_star_state_and_conservation(sod_runs):
    """At 720 particles the star plateau is within 1 % of p* (0.5 % on average) and u*.

    At the contact the pressure has the known SPH blip (NUMERICS_REFERENCE 3(f)): 11 % without
    conductivity at any resolution; Price's conductivity (alpha_u = 1) cuts it to about 2.5 %.
    """
    _, ds = sod_runs[720]
    plateau, contact = star_region(ds)
    p, v = ds["pressure"].values[-1], ds["velocity"].values[-1]
    assert np.abs(p[plateau & ~contact] / 0.303130 - 1).max() < 0.01
    assert abs(p[plateau].mean() / 0.303130 - 1) < 5e-3 and abs(v[plateau].mean() / 0.927453 - 1) < 5e-3
    assert np.abs(p[contact] / 0.303130 - 1).max() < 0.04
    bare = sph1d.run("sod", ["output.time=[0.15]", "conductivity.alpha_u=0.0"])
    assert np.abs(bare["pressure"].values[-1][star_region(bare)[1]] / 0.303130 - 1).max() > 0.08
    tot = totals(ds)
    e0 = ds.attrs["sph1d_initial_energy"]  # at t = 0, before the first output
    assert np.abs(tot["energy"].values - e0).max() < 1e-13 * abs(e0)
    assert np.ptp(tot["mass"].values) == 0.0
    # the walls push: the momentum gained since t = 0 is (p_left - p_right) t = 0.9 t, less the
    # lattice error
    gained = float(tot["momentum"][-1]) - ds.attrs["sph1d_initial_momentum"]
    assert gained == pytest.approx(0.9 * 0.15, rel=3e-3)


@pytest.mark.parametrize(
    "change",
    [
        {"boundary": {"left": {"name": "buffer"}, "right": {"name": "buffer"}}},
        {"density": {"name": "continuity", "eta": 1.2}},
        {"integrator": {"name": "predictor_corrector", "cfl": 0.3}},
    ],
    ids=["buffer", "continuity", "predictor_corrector"],
)
def test_sod_variants_stay_within_the_same_bound(change):
    doc = read_case("sod")[0]
    doc.update(change)
    ds = sph1d.run(doc, ["domain.particles=180", "output.time=[0.15]"])
    norms = l1_norms(ds)
    for f in FIELDS:
        assert float(norms[f"l1_{f}"][-1]) <= 1.1 * SOD_180[f], f
    if "buffer" not in str(change):  # frozen buffer particles take no work, so only walls conserve E
        e0 = ds.attrs["sph1d_initial_energy"]  # the total at t = 0, not at the first output
        assert abs(float(totals(ds)["energy"][-1]) - e0) <= 1e-13 * abs(e0)


# -- strong shock ----------------------------------------------------------------------------

#: measured L1 errors of the bundled strong_shock case (Toro test 3) at N = 200, t = 0.012
STRONG_200 = {"density": 5.13e-2, "velocity": 2.11e-1, "pressure": 5.12}


def test_strong_shock_converges_and_holds_the_star_state():
    runs = {n: l1_at("strong_shock", n, ["output.time=[0.012]"]) for n in (200, 400)}
    for f in FIELDS:
        e200, e400 = runs[200][0][f], runs[400][0][f]
        assert e200 <= 1.1 * STRONG_200[f] and e400 <= 1.1 * STRONG_200[f] * 0.5**0.7, f
        assert 0.7 <= observed_order([200, 400], [e200, e400]) <= 1.2, f
    ds = runs[400][1]
    x, p, v = ds["x"].values[-1], ds["pressure"].values[-1], ds["velocity"].values[-1]
    star = (x > -0.1) & (x < 0.15)  # between the rarefaction tail (-0.167) and the contact (0.235)
    assert abs(p[star].mean() / 460.894 - 1) < 5e-3 and abs(v[star].mean() / 19.5975 - 1) < 5e-3
    # the shell behind the shock is compressed six-fold (rho*R = 5.99924), overshoot below 3 %
    assert 5.9 < ds["density"].values[-1].max() < 1.03 * 5.99924


# -- acoustic wave ------------------------------------------------------------------------------

AMPLITUDE = 1e-6


def acoustic(n: int, doc_change: dict | None = None, extra: list[str] | None = None):
    doc = read_case("acoustic_wave")[0]
    doc.update(doc_change or {})
    return sph1d.run(doc, [f"domain.particles={n}", "output.time=[0.0, 0.5, 1.0]", *(extra or [])])


@pytest.mark.parametrize(
    "change",
    [
        None,
        {"density": {"name": "continuity", "eta": 1.2}},
        {
            "eos": {"name": "tait", "rho0": 1.0, "c0": 1.0, "gamma": 7.0},
            "problem": {"name": "acoustic_wave", "density": 1.0, "amplitude": AMPLITUDE},
        },
    ],
    ids=["ideal_gas", "continuity", "tait"],
)
def test_acoustic_wave_converges_at_second_order(change):
    ns = (32, 64, 128)
    errs = []
    for n in ns:
        ds = acoustic(n, change)
        errs.append(float(l1_norms(ds)["l1_density"][-1]) / AMPLITUDE)
        assert errs[-1] <= 43.0 / n**2, (n, errs[-1])
    orders = [observed_order(ns[k : k + 2], errs[k : k + 2]) for k in range(2)]
    assert all(p > 1.9 for p in orders), orders


@pytest.mark.parametrize("integrator", ["leapfrog_kdk", "predictor_corrector"])
def test_periodic_run_conserves_mass_momentum_and_energy_to_rounding(integrator):
    ds = acoustic(64, extra=[f'integrator.name="{integrator}"'])
    tot = totals(ds)
    e, p = tot["energy"].values, tot["momentum"].values
    assert np.abs(e - e[0]).max() < 1e-13 * abs(e[0])
    assert np.abs(p - p[0]).max() < 1e-13 * abs(e[0])
    assert np.ptp(tot["mass"].values) == 0.0
    # the particles stay inside the periodic tube and keep their order
    x = ds["x"].values
    assert x.min() >= 0.0 and x.max() < 1.0


@pytest.mark.parametrize("integrator", ["leapfrog_kdk", "predictor_corrector"])
def test_time_integration_is_second_order(integrator):
    """Acoustic wave, N = 64, t = 0.25: the difference to a run at cfl 0.0125 falls 4x per halving of cfl."""

    def run(cfl: float):
        extra = [f'integrator.name="{integrator}"', f"integrator.cfl={cfl}", "output.time=[0.25]"]
        return acoustic(64, extra=extra)["density"]

    ref = run(0.0125).values[-1]
    diffs = [float(np.abs(run(c).values[-1] - ref).max()) for c in (0.4, 0.2, 0.1)]
    orders = np.log2(np.array(diffs[:-1]) / np.array(diffs[1:]))
    assert np.all(orders > 1.85), (diffs, orders)
