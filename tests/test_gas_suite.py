"""The standard 1D shock suite against exact or reference solutions, tolerances from the measured order.

For each bundled case, at two coarse resolutions ``N1 < N2 = 2 N1`` (the bundled resolution is
4-8 times finer; docs/gas_dynamics.md has the tables), the L1 errors over the case's window at
its last output time were measured (``MEASURED``: the error at ``N1`` and the observed order
``p`` from ``N1`` to ``N2``). A run must show

* at ``N1`` an error at most 10 % above the measured one;
* at ``N2`` an error at most 10 % above the measured error at ``N1`` carried down with order
  ``p - 0.15``;
* an observed order between ``p - 0.15`` and ``p + 0.3``;

and its total energy conserved to rounding (reflecting walls). The orders are those of
solutions with discontinuities (0.6-1.1), except the velocity of Toro's test 2, whose
near-vacuum holds few particles of equal mass (order 0.34 from 300 to 600 particles; h grows
45-fold there; from 600 to 1200 it does not fall at all, docs/gas_dynamics.md). The reference
solutions of Woodward-Colella and Shu-Osher carry their own error (estimated from the
reference's self-convergence over three grids where it is stored, ``l1_own``, else the L1
difference of the shipped reference to one on half its cells), which must be below a third of
the SPH errors measured here.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import sph1d
from sph1d.errors import CaseError
from sph1d.moving.analysis import l1_norms, observed_order, totals
from sph1d.moving.gas import references
from sph1d.moving.gas.eos import IdealGas
from sph1d.moving.gas.references import CELLS
from sph1d.moving.gas.suite import Noh, ShuOsher, WoodwardColella, _load, reference

FIELDS = ("density", "velocity", "pressure")

#: case: (N1, N2, {field: (L1 at N1, observed order N1 -> N2)}), the bundled scheme (grad-h SPH,
#: alpha = 1, conductivity), last output time, the case's window
MEASURED = {
    "toro_1": (
        180,
        360,
        {"density": (9.082e-3, 0.89), "velocity": (2.609e-2, 1.09), "pressure": (8.882e-3, 0.97)},
    ),
    "toro_2": (
        300,
        600,
        {"density": (1.123e-2, 1.01), "velocity": (6.919e-3, 0.34), "pressure": (4.373e-3, 1.07)},
    ),
    "toro_3": (
        200,
        400,
        {"density": (5.300e-2, 0.86), "velocity": (2.609e-1, 0.95), "pressure": (7.503, 0.98)},
    ),
    "toro_4": (
        200,
        400,
        {"density": (5.078e-2, 0.82), "velocity": (8.624e-2, 0.96), "pressure": (7.558e-1, 0.98)},
    ),
    "toro_5": (
        825,
        1650,
        {"density": (1.257e-1, 0.78), "velocity": (5.829e-2, 0.68), "pressure": (5.711, 0.88)},
    ),
    "noh": (
        100,
        200,
        {"density": (4.345e-2, 0.81), "velocity": (1.206e-2, 0.60), "pressure": (1.140e-2, 0.72)},
    ),
    # against the shipped reference (16384 cells), whose own error from its self-convergence (L1
    # differences to 8192 and 8192 to 4096 cells: orders 0.73, 1.84, 1.28) is about 1.1e-2 in
    # density, 2.9e-3 in velocity, 0.11 in pressure: a sixth of the SPH density error at 400 and
    # below a third at 800 (a twentieth or less in velocity and pressure)
    "woodward_colella": (
        400,
        800,
        {"density": (6.965e-2, 0.83), "velocity": (1.369e-1, 0.79), "pressure": (2.690, 0.89)},
    ),
    # against the shipped reference (32768 cells, monotonized central limiter), whose own error from
    # its self-convergence (L1 differences to 16384 and 16384 to 8192 cells: orders 0.32, 0.74,
    # 0.48) is about 1.5e-2, 1.1e-3, 9.2e-3: a thirtieth of the SPH error at 1000 or less
    "shu_osher": (
        1000,
        2000,
        {"density": (4.788e-1, 1.11), "velocity": (1.750e-1, 0.85), "pressure": (9.786e-1, 0.92)},
    ),
}


def last_l1(ds) -> dict[str, float]:
    norms = l1_norms(ds)
    return {f: float(norms[f"l1_{f}"][-1]) for f in FIELDS}


@pytest.mark.parametrize("name", sorted(MEASURED))
def test_case_converges_to_its_exact_solution_at_the_measured_order(name):
    n1, n2, measured = MEASURED[name]
    runs = {}
    for n in (n1, n2):
        doc = sph1d.casefile.read_case(name)[0]
        last = doc["output"]["time"][-1]
        runs[n] = sph1d.run(doc, [f"domain.particles={n}", f"output.time=[{last}]"])
    for f, (e1_ref, p) in measured.items():
        e1, e2 = last_l1(runs[n1])[f], last_l1(runs[n2])[f]
        assert e1 <= 1.1 * e1_ref, (name, f, e1)
        assert e2 <= 1.1 * e1_ref * (n1 / n2) ** (p - 0.15), (name, f, e2)
        assert p - 0.15 <= observed_order([n1, n2], [e1, e2]) <= p + 0.3, (name, f)
    ds = runs[n2]
    e0 = ds.attrs["sph1d_initial_energy"]
    assert abs(float(totals(ds)["energy"][-1]) - e0) <= 1e-13 * abs(e0)


def test_the_toro_cases_are_toros_table():
    """Toro (2009) Table 4.1: the states, and the star pressures of Table 4.3."""
    star = {1: 0.30313, 2: 0.00189, 3: 460.894, 4: 46.0950, 5: 1691.64}
    for k, p_star in star.items():
        case = sph1d.load_case(f"toro_{k}")
        assert case.problem.solution(case.eos).p_star == pytest.approx(p_star, rel=2e-4, abs=5e-6)
    assert (
        sph1d.load_case("toro_3").problem.right_state == sph1d.load_case("strong_shock").problem.right_state
    )


def test_noh_exact_solution_is_density_four_behind_shocks_at_a_third():
    noh, gas = Noh(), IdealGas(5.0 / 3.0)
    assert noh.shock_speed(gas) == pytest.approx(1.0 / 3.0, rel=1e-5)
    behind = noh.exact(np.array([0.1, 0.3]), 1.0, gas, 0.0, 2.0)
    assert behind["density"] == pytest.approx(4.0, rel=1e-5)
    assert behind["pressure"] == pytest.approx(4.0 / 3.0, rel=1e-5)
    assert np.abs(behind["velocity"]).max() < 1e-12
    ahead = noh.exact(np.array([0.4, 0.7]), 1.0, gas, 0.0, 2.0)
    assert ahead["density"] == pytest.approx(1.0) and ahead["velocity"] == pytest.approx(-1.0)


def test_noh_shocked_plateau_and_wall_heating():
    """At 400 particles, t = 1: density within 2 % of 4 on [0.1, 0.3]; the known dip at the centre."""
    ds = sph1d.run("noh", ["output.time=[1.0]"])
    x, rho = ds["x"].values[-1], ds["density"].values[-1]
    plateau = (x > 0.1) & (x < 0.3)
    assert np.abs(rho[plateau] / 4.0 - 1).max() < 0.02
    assert rho[x < 0.02].min() < 3.8  # wall heating: the first particles are too hot and too thin


# -- refusals: where the exact or reference solution does not apply -----------------------------


@pytest.mark.parametrize(
    ("name", "overrides", "message"),
    [
        ("toro_2", ["domain.left=0.0", "domain.right=1.0"], "the left end sends a wave at speed 0.6142"),
        ("toro_5", ["domain.left=-0.5"], "the left end sends a wave at speed 29.97"),
        ("noh", ["output.window=[0.0, 1.5]"], "the free edges of the cold gas"),
        ("noh", ["output.time=[1.6]"], "the fastest wave reaches an end of the tube"),
    ],
)
def test_an_exact_solution_that_no_longer_applies_is_refused(name, overrides, message):
    with pytest.raises(CaseError) as err:
        sph1d.load_case(name, overrides)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_reference_problems_refuse_what_their_reference_does_not_cover():
    with pytest.raises(CaseError, match=re.escape("exists at t = [0.038] only")):
        sph1d.load_case("woodward_colella", ["output.time=[0.03]"])
    with pytest.raises(CaseError, match=re.escape("reference is for the tube [0, 1] between walls")):
        sph1d.load_case("woodward_colella", ["domain.right=2.0"])
    with pytest.raises(CaseError, match=re.escape("computed for gamma = 1.4")):
        sph1d.load_case("woodward_colella", ["eos.gamma=1.6"])
    with pytest.raises(CaseError, match=re.escape("start the tube at x <= -13.2")):
        sph1d.load_case("shu_osher", ["domain.left=-10.0"])


def test_shu_osher_places_equal_masses_on_its_density():
    so = ShuOsher()
    place = so.place(-14.0, 5.0, 2000)
    x = place.x
    assert np.all(np.diff(x) > 0) and np.ptp(place.m) == 0.0
    # the spacing is m / rho to second order in the spacing
    mid = 0.5 * (x[1:] + x[:-1])
    assert np.abs(np.diff(x) * so.state(mid)[0] / place.m[0] - 1)[np.abs(mid + 4.0) > 0.05].max() < 1e-3
    assert float(so.mass(-14.0)(5.0)) == pytest.approx(
        38.571430 + 9.0 - 0.04 * (math.cos(25.0) - math.cos(-20.0))
    )


def test_the_shipped_references_are_package_data_with_their_own_error_below_the_sph_errors():
    for problem in (WoodwardColella(), ShuOsher()):
        ref = reference(problem.NAME, problem.TIMES[0])
        assert (
            ref["x"].size == CELLS[problem.NAME]
            and np.all(ref["density"] > 0)
            and np.all(ref["pressure"] > 0)
        )
        assert ref["x"][0] > problem.EXTENT[0] and ref["x"][-1] < problem.EXTENT[1]
        data = _load(problem.NAME)
        # the own error from the self-convergence where the file has it (l1_own), else l1_half
        own = dict(zip(FIELDS, data.get("l1_own", data["l1_half"]), strict=True))
        if problem.NAME in MEASURED:
            for f, (e1, _) in MEASURED[problem.NAME][2].items():
                assert own[f] < e1 / 3, (problem.NAME, f, own[f], e1)


def test_the_reference_script_records_its_limiter_and_refuses_an_unknown_one(tmp_path, capsys):
    """A tiny Woodward-Colella reference (256 cells): the file names its limiter and cells and loads."""
    references.main(["woodward_colella", "--cells", "256", "--limiter", "minmod", "--out", str(tmp_path)])
    assert "256 cells, minmod" in capsys.readouterr().out
    with np.load(tmp_path / "woodward_colella.npz") as data:
        assert str(data["limiter"]) == "minmod" and int(data["cells"]) == 256
        assert data["x"].size == 256 and np.all(np.isfinite(data["l1_own"]))
    with pytest.raises(SystemExit) as exc:
        references.main(["woodward_colella", "--limiter", "superbee"])
    assert exc.value.code == 2 and "invalid choice: 'superbee'" in capsys.readouterr().err
    for name, limiter in references.LIMITER.items():
        assert str(_load(name)["limiter"]) == limiter
