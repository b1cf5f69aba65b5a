"""Individual (block) time steps, ``leapfrog_individual`` (sph1d.moving.gas.individual).

With every particle in one bin it is ``leapfrog_kdk`` bit for bit; on the spherical Sedov blast
it evaluates about half the pairs at the global step's accuracy and conserves the energy to
rounding (every kick moves momentum and energy between the two members of a pair); no two
neighbours' steps differ by more than a factor 4 at any synchronisation (Saitoh & Makino 2009);
a run stopped and resumed ends bit for bit where one never stopped ends; what the active-subset
evaluation cannot do is refused before the run.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import sph1d
from sph1d.errors import SPH1DError
from sph1d.moving.gas import individual
from sph1d.moving.pairs import gather_pairs

pytestmark = pytest.mark.filterwarnings("ignore::sph1d.case.DroppedParameterWarning")

INDIVIDUAL = "integrator.name='leapfrog_individual'"
SEDOV = "sedov_spherical_individual"
#: sedov_spherical's global-step figures (tests/test_gas_noh.py, docs/gas_dynamics.md)
GLOBAL = {"pairs": 1243235, "steps": 1306, "l1_density": 0.01600}


def test_sedov_with_individual_steps_evaluates_half_the_pairs_at_the_global_steps_accuracy():
    ds = sph1d.run("sedov_spherical_individual")
    for k, t in enumerate(ds["time"].values):  # the goal: the peak within 2 % of the shock radius
        x, rho = ds["x"].values[k], ds["density"].values[k]
        assert abs(x[np.argmax(rho)] / (1.0328 * t**0.4) - 1.0) < 0.02  # measured -0.27 % at t = 1
    # every kick is pairwise: the energy is conserved to rounding (measured 7e-16; the goal: 1e-4)
    assert abs(ds.attrs["sph1d_energy_error"]) <= 1e-13
    l1 = float(ds.sph1d.norms()["l1_density"][-1])
    assert l1 <= 1.10 * GLOBAL["l1_density"], l1  # the goal: within 10 %; measured 0.01757 (+9.8 %)
    pairs = ds.attrs["sph1d_pair_evaluations"]
    # measured 564847, 2.20 times fewer: the shocked gas, 86 % of the particles at t = 1, has one
    # h / c within a factor 2 (self-similar), so only the cold gas ahead of the shock steps longer
    assert pairs <= GLOBAL["pairs"] / 2.1, pairs
    assert pairs <= 1.02 * 564847, pairs


@pytest.mark.parametrize(
    ("case", "fewer", "l1"),
    # measured: planar 149276 / 88775 = 1.68 times fewer pairs, L1 0.014558 / 0.014688 (+0.9 %);
    # spherical 275640 / 87473 = 3.15 times fewer, L1 0.62871 / 0.62184 (-1.1 %)
    [("noh_planar", 1.6, 1.02), ("noh_spherical", 3.0, 1.0)],
)
def test_noh_with_individual_steps_evaluates_fewer_pairs_at_the_same_accuracy(case, fewer, l1):
    """The cold inflow steps long; the receding gas at the free edge is held by the expansion limit
    (without it a cold particle there cooled below zero in one long step)."""
    ref = sph1d.run(case)
    ds = sph1d.run(case, [INDIVIDUAL])
    assert abs(ds.attrs["sph1d_energy_error"]) <= 1e-13
    assert ds.attrs["sph1d_pair_evaluations"] * fewer <= ref.attrs["sph1d_pair_evaluations"]
    norm = "l1_density"
    assert float(ds.sph1d.norms()[norm][-1]) <= l1 * float(ref.sph1d.norms()[norm][-1])


@pytest.mark.parametrize(
    "overrides",
    [
        ["integrator.bins=0"],  # one bin by definition
        # a gas at rest between walls: every particle has the same limit, so one bin of 16 is used
        ["integrator.bins=16", "problem.right_density=1.0", "problem.right_pressure=1.0"],
    ],
    ids=["bins = 0", "uniform gas"],
)
def test_every_particle_in_one_bin_is_the_global_leapfrog_bit_for_bit(overrides):
    base = ["domain.particles=200", "output.time=[0.03, 0.06]"]
    ref = sph1d.run("sod", base + overrides[1:])
    ds = sph1d.run("sod", [*base, INDIVIDUAL, *overrides])
    for name in ("x", "density", "velocity", "internal_energy", "smoothing_length"):
        assert np.array_equal(ds[name].values, ref[name].values), name
    assert ds.attrs["sph1d_steps"] == ref.attrs["sph1d_steps"]
    assert ds.attrs["sph1d_pair_evaluations"] == ref.attrs["sph1d_pair_evaluations"]


def test_no_two_neighbours_steps_differ_by_more_than_a_factor_4(monkeypatch):
    seen: list[int] = []
    woken: list[int] = []
    original = individual.IndividualLeapfrog._rebin

    def checked(self, system, bins, ev, active, tick, dt_max, x, h_pred):
        before = bins.k.copy()
        k = original(self, system, bins, ev, active, tick, dt_max, x, h_pred)
        k_all = np.where(active, k, bins.k)
        h = np.where(active, ev.h, h_pred)
        p = gather_pairs(x, x, system.table.support * h)
        assert np.abs(k_all[p.i] - k_all[p.j]).max() <= 2, tick
        seen.append(int(k_all.max() - k_all.min()))
        woken.append(int(((bins.k > before) & ~active).sum()))
        return k

    monkeypatch.setattr(individual.IndividualLeapfrog, "_rebin", checked)
    sph1d.run("sedov_spherical_individual", ["domain.particles=120", "output.time=[0.1]"])
    assert len(seen) > 100 and max(seen) >= 8  # steps 256 times apart across the tube
    assert sum(woken) > 0  # the limiter woke particles ahead of the shock


def test_a_run_stopped_and_resumed_ends_bit_for_bit(tmp_path, monkeypatch):
    import test_restart as tr

    from sph1d.moving.integrators import MovingIntegrator

    monkeypatch.setattr(MovingIntegrator, "progress_every", 1)
    overrides = ["domain.particles=120", "output.time=[0.05, 0.1, 0.15, 0.2]"]
    ref, done, written = tr.chain("sedov_spherical_individual", overrides, tmp_path)
    tr.assert_identical_values(done, ref)
    tr.assert_identical_values(written, ref)


@pytest.mark.parametrize(
    ("case", "overrides", "message"),
    [
        (SEDOV, ["integrator.bins=-1"], r"\[integrator\].*bins must be a whole number from 0 to 40.*got -1"),
        (SEDOV, ["integrator.bins=41"], r"bins must be a whole number from 0 to 40.*got 41"),
        (SEDOV, ["integrator.bins=2.5"], r"bins must be a whole number.*got 2.5"),
        (SEDOV, ["integrator.dt=1e-6"], r"\[integrator\] dt = 1e-06: leapfrog_individual chooses"),
        ("sod", [INDIVIDUAL, "density.name='continuity'"], r"\[density\] name = 'continuity'"),
        ("sod", [INDIVIDUAL, "switch.name='morris_monaghan'"], r"\[switch\] name = 'morris_monaghan'"),
        ("sod_gsph", [INDIVIDUAL], r"\[scheme\] name = 'gsph': leapfrog_individual"),
        ("sod", [INDIVIDUAL, "boundary.right.name='open'"], r"\[boundary.right\] name = 'open'"),
        ("sod", [INDIVIDUAL, "boundary.right.name='buffer'"], r"\[boundary.right\] name = 'buffer'"),
        ("acoustic_wave", [INDIVIDUAL], r"\[boundary.left\] name = 'periodic'"),
        ("dam_break_wet", [INDIVIDUAL], r"\[model\]: leapfrog_individual evaluates the gas only"),
        ("dustywave", [INDIVIDUAL], r"\[integrator\] name = 'leapfrog_individual': a species case steps"),
    ],
)  # fmt: skip
def test_what_it_cannot_advance_is_refused_before_the_run(case, overrides, message, monkeypatch):
    from sph1d.moving import integrators

    def never(*args, **kwargs):
        raise AssertionError("the run started")

    monkeypatch.setattr(integrators.MovingIntegrator, "_choose", never)
    monkeypatch.setattr(individual.IndividualLeapfrog, "_block", never)
    with pytest.raises(SPH1DError, match=message):
        sph1d.run(case, overrides)


def test_a_subclass_of_the_gas_physics_is_refused_as_itself_not_as_its_scheme(monkeypatch):
    import attrs

    from sph1d.moving.gas.physics import GasPhysics

    class Heated(GasPhysics):  # may change any formula; its scheme is still 'sph'
        pass

    case = sph1d.load_case("sod", [INDIVIDUAL, "domain.particles=60"])
    physics = Heated(**{f.name: getattr(case.physics, f.name) for f in attrs.fields(GasPhysics) if f.init})
    monkeypatch.setattr(individual.IndividualLeapfrog, "_block", lambda *a: pytest.fail("the run started"))
    with pytest.raises(SPH1DError, match=r"\[model\]: leapfrog_individual .* not its subclass Heated"):
        sph1d.run(attrs.evolve(case, physics=physics))


def test_the_cli_refuses_a_bad_number_of_bins_in_one_line_with_exit_2(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "sph1d", "run", "sedov_spherical_individual", "--set", "integrator.bins=99",
         "-o", str(tmp_path / "r.nc")],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "[integrator]" in lines[0] and "bins" in lines[0] and "99" in lines[0]
