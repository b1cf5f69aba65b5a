"""Gas schemes as components: array Riemann solvers, gradients, GSPH, viscosity switches, the FV reference.

What each must show (docs/gas_dynamics.md has the measured tables):

* the array exact solver is the scalar one of ``sph1d.moving.gas.riemann`` on arrays: the same
  star states to 1e-12 on Toro's five tests and on random states, p* = 0 for a vacuum;
* HLLC is exact for an isolated contact and agrees with the exact solver to second order in the
  wave strength (relative p* difference 5.3e-6 at a 1 % pressure jump, 5.4e-8 at 0.1 %: 100x per 10x);
* the normalised gradient is exact for a linear field on irregular particles;
* GSPH and the switches conserve momentum and total energy to rounding (the same kick-averaged
  work as the standard scheme), and Sod with them converges with the order of a discontinuous
  solution; a switch keeps alpha high at the shock and low in the rarefaction;
* components that cannot go together are refused when the case is read, in one line;
* the Godunov finite-volume solver converges to Sod's exact solution (measured L1 density 3.06e-3,
  1.74e-3, 9.96e-4 on 200, 400, 800 cells: order 0.81, 0.80).
"""

from __future__ import annotations

import attrs
import numpy as np
import pytest

import sph1d
from sph1d.errors import CaseError
from sph1d.moving.analysis import l1_norms, observed_order, totals
from sph1d.moving.gas import godunov, schemes, switches
from sph1d.moving.gas.gradients import minmod, normalised, van_leer
from sph1d.moving.gas.riemann import State, solve
from sph1d.moving.gas.solvers import ExactSolver, HLLCSolver, sample
from sph1d.moving.pairs import KernelTable
from sph1d.moving.physics import Interactions, Particles
from sph1d.neighbours import find_pairs

TORO = [  # Toro (2009) Table 4.1: (rho, u, p) left, right
    ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1)),
    ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4)),
    ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01)),
    ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0)),
    ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950)),
]


def arrays(problems):
    return [np.array([pr[side][k] for pr in problems]) for side in (0, 1) for k in range(3)]


# -- Riemann solvers ------------------------------------------------------------------------


def test_the_array_exact_solver_is_the_scalar_one():
    rng = np.random.default_rng(7)
    # pressures from 0.1 to 100: nearer a vacuum the scalar solver's 1e-14 tolerance is out of reach
    rand = [
        ((10 ** rng.uniform(-2, 1), rng.normal(0, 1), 10 ** rng.uniform(-1, 2)),
         (10 ** rng.uniform(-2, 1), rng.normal(0, 1), 10 ** rng.uniform(-1, 2)))
        for _ in range(200)
    ]  # fmt: skip
    problems = TORO + rand
    p, u = ExactSolver().star(*arrays(problems), 1.4)
    for k, (left, right) in enumerate(problems):
        ref = solve(State(*left), State(*right), 1.4)
        if ref.vacuum:
            assert p[k] == 0.0
            continue
        assert p[k] == pytest.approx(ref.p_star, rel=1e-12)
        assert u[k] == pytest.approx(ref.u_star, rel=1e-12, abs=1e-12)
        for xi in (-40.0, -1.0, 0.0, 0.5, 3.0, 30.0):
            got = sample(*[np.array([a]) for a in (*left, *right, p[k], u[k])][:8], 1.4, xi)
            want = ref.sample(np.array([xi]))
            for g, w in zip(got, want, strict=True):
                assert g[0] == pytest.approx(w[0], rel=1e-10, abs=1e-12), (k, xi)


def test_the_exact_solver_gives_toros_star_states_and_a_vacuum():
    p, u = ExactSolver().star(*arrays(TORO), 1.4)
    # Toro (2009) Table 4.3
    assert p == pytest.approx(
        [0.30313, 0.00189, 460.894, 46.0950, 1691.64], rel=2e-4, abs=5e-6
    )  # to its digits
    assert u == pytest.approx([0.92745, 0.0, 19.5975, -6.19633, 8.68975], rel=2e-4, abs=1e-5)
    pv, uv = ExactSolver().star(*[np.array([v]) for v in (1.0, -5.0, 0.4, 1.0, 5.0, 0.4)], 1.4)
    assert pv[0] == 0.0 and uv[0] == pytest.approx(0.0)


def test_hllc_is_exact_at_a_contact_and_second_order_in_the_wave_strength():
    p, u = HLLCSolver().star(*[np.array([v]) for v in (1.0, 0.3, 2.0, 0.1, 0.3, 2.0)], 1.4)
    assert p[0] == pytest.approx(2.0, rel=1e-14) and u[0] == pytest.approx(0.3, rel=1e-14)
    diffs = []
    for eps in (1e-2, 1e-3):
        states = [np.array([v]) for v in (1.0, 0.0, 1.0 + eps, 1.0, 0.0, 1.0)]
        ph, _ = HLLCSolver().star(*states, 1.4)
        pe, _ = ExactSolver().star(*states, 1.4)
        diffs.append(abs(ph[0] / pe[0] - 1))
    assert diffs[0] < 1e-5 and 80 < diffs[0] / diffs[1] < 120, diffs


# -- gradients and limiters --------------------------------------------------------------------


def test_the_normalised_gradient_is_exact_for_linear_fields_on_irregular_particles():
    rng = np.random.default_rng(3)
    x = np.sort(np.cumsum(rng.uniform(0.5, 1.5, 200)))
    kernel = sph1d.kernels.registry.create("cubic", h=1.0)
    table = KernelTable(kernel)
    h = np.full(x.size, 1.6)
    found = find_pairs(x, x, table.support * 1.6)
    keep = found.i != found.j
    i, j = found.i[keep], found.j[keep]
    _, dw = table(np.abs(x[i] - x[j]) / h[i])
    m = np.ones(x.size)
    pairs = Interactions.build(
        x.size, i, j, x[i] - x[j], dw, table.sigma, m, h, np.ones(x.size), np.zeros(x.size)
    )
    rho = np.full(x.size, 1.0) + 0.1 * rng.random(x.size)
    parts = Particles(x.size, m, h, rho, np.ones(x.size), np.zeros(x.size), {}, {})
    inner = slice(5, -5)  # full kernel support
    assert normalised(pairs, parts, 3.0 * x - 2.0)[inner] == pytest.approx(3.0, rel=1e-12)
    assert np.abs(normalised(pairs, parts, np.full(x.size, 7.0))).max() == 0.0


def test_limiters_keep_the_midpoint_value_between_the_two_particles():
    a = np.array([1.0, -1.0, 3.0, 0.5, -2.0])
    b = np.array([2.0, 1.0, 1.0, 0.5, -0.1])
    assert minmod(a, b).tolist() == [1.0, 0.0, 1.0, 0.5, -0.1]
    v = van_leer(a, b)
    assert v[1] == 0.0 and v[0] == pytest.approx(4 / 3)
    assert np.all(np.abs(v) <= 2 * np.minimum(np.abs(a), np.abs(b)) + 1e-15)


# -- the schemes on Sod -------------------------------------------------------------------------

FIELDS = ("density", "velocity", "pressure")

#: measured L1 errors at N = 180, t = 0.15 over [-0.4, 0.4], of the bundled cases
SOD_180 = {
    "sod_gsph": {"density": 8.250e-3, "velocity": 2.456e-2, "pressure": 9.681e-3},
    "sod_switch": {"density": 8.707e-3, "velocity": 2.499e-2, "pressure": 8.769e-3},
}


@pytest.fixture(scope="module", params=["sod_gsph", "sod_switch"])
def sod_scheme(request):
    name = request.param
    out = {}
    for n in (180, 360):
        ds = sph1d.run(name, [f"domain.particles={n}", "output.time=[0.15]"])
        norms = l1_norms(ds)
        out[n] = ({f: float(norms[f"l1_{f}"][-1]) for f in FIELDS}, ds)
    return name, out


def test_sod_with_each_scheme_converges_like_a_discontinuous_solution(sod_scheme):
    """Bound: the measured error at 180 plus 10 %, carried to 360 with order 0.7; orders in [0.7, 1.5].

    Measured orders 180 -> 360: sod_gsph 0.92, 1.32, 0.97; sod_switch 0.91, 1.21, 0.95 (density,
    velocity, pressure); the velocity's falls faster at this resolution as the start-up overshoot
    at the rarefaction head narrows.
    """
    name, runs = sod_scheme
    for f in FIELDS:
        e180, e360 = runs[180][0][f], runs[360][0][f]
        assert e180 <= 1.1 * SOD_180[name][f], (name, f, e180)
        assert e360 <= 1.1 * SOD_180[name][f] * 0.5**0.7, (name, f, e360)
        assert 0.7 <= observed_order([180, 360], [e180, e360]) <= 1.5, (name, f)


def test_each_scheme_conserves_energy_to_rounding_with_walls(sod_scheme):
    name, runs = sod_scheme
    ds = runs[360][1]
    e0 = ds.attrs["sph1d_initial_energy"]
    assert abs(float(totals(ds)["energy"][-1]) - e0) <= 1e-13 * abs(e0), name
    # the walls push: (p_left - p_right) t, less the lattice error, as for the standard scheme
    gained = float(totals(ds)["momentum"][-1]) - ds.attrs["sph1d_initial_momentum"]
    assert gained == pytest.approx(0.9 * 0.15, rel=3e-3), name


@pytest.mark.parametrize(
    "scheme",
    [
        {"scheme": {"name": "gsph", "riemann": "exact"}},
        {"scheme": {"name": "gsph", "riemann": "hllc", "limiter": "van_leer"}},
        {"switch": {"name": "morris_monaghan"}},
        {"switch": {"name": "cullen_dehnen"}},
    ],
    ids=["gsph_exact", "gsph_hllc", "morris_monaghan", "cullen_dehnen"],
)
def test_periodic_runs_conserve_momentum_and_energy_to_rounding(scheme):
    doc = sph1d.casefile.read_case("acoustic_wave")[0]
    doc.update(scheme)
    doc["problem"]["amplitude"] = 1e-2  # a wave the dissipation acts on
    if "switch" in doc and scheme.get("switch"):
        doc["viscosity"] = {"name": "signal_velocity", "alpha": 1.0, "beta": 2.0}
    ds = sph1d.run(doc, ["domain.particles=64", "output.time=[0.5]"])
    tot = totals(ds)
    e0, p0 = ds.attrs["sph1d_initial_energy"], ds.attrs["sph1d_initial_momentum"]
    assert abs(float(tot["energy"][-1]) - e0) < 1e-13 * abs(e0)
    assert abs(float(tot["momentum"][-1]) - p0) < 1e-13 * abs(e0)


def test_a_switch_keeps_alpha_high_at_the_shock_and_low_in_the_rarefaction():
    case = sph1d.load_case("sod_switch", ["domain.particles=360", "output.time=[0.15]"])
    system, state = case.setup()
    *_, (t, s) = case.integrator.solve(system, state, case.times)
    x, alpha = s.x, s.evolved["alpha"]
    shock = np.abs(x - 1.752156 * t) < 0.02
    fan = (x > -1.183 * t + 0.02) & (x < -0.0703 * t - 0.02)
    assert alpha[shock].max() > 0.3
    assert alpha[fan].max() < 0.15  # the floor alpha_min = 0.1 plus what decays from the start
    assert alpha.min() >= 0.1 - 1e-12


# -- refusals -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (['scheme.name="gsph"'], "[viscosity] with [scheme] name = 'gsph'"),
        (['scheme.name="gsph"', 'viscosity.name="none"'], "[conductivity] with [scheme] name = 'gsph'"),
        (['scheme.name="gsph"', 'scheme.riemann="roe"'], "riemann must name a Riemann solver"),
        (['scheme.name="gsph"', 'scheme.limiter="superbee"'], "limiter must be one of"),
        (
            ['switch.name="cullen_dehnen"', 'viscosity.name="none"'],
            "a viscosity switch scales the signal_velocity",
        ),
        (
            ['switch.name="cullen_dehnen"', "switch.alpha_min=2.0"],
            "alpha_min = 2.0 exceeds [viscosity] alpha",
        ),
        (['switch.name="morris_monaghan"', "switch.decay=0.0"], "decay must be in (0, 1]"),
    ],
)
def test_combinations_that_cannot_work_are_refused_when_the_case_is_read(overrides, message):
    with pytest.raises(CaseError) as err:
        sph1d.load_case("sod", overrides)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_gsph_refuses_a_gas_its_solvers_were_not_written_for():
    doc = sph1d.casefile.read_case("acoustic_wave")[0]
    doc.update(
        eos={"name": "tait", "rho0": 1.0, "c0": 1.0, "gamma": 7.0},
        problem={"name": "acoustic_wave", "density": 1.0},
        scheme={"name": "gsph"},
    )
    with pytest.raises(
        CaseError, match=r"\[eos\] with \[scheme\] name = 'gsph': GSPH's Riemann solvers are for an"
    ):
        sph1d.load_case(doc)


def test_the_new_components_are_listed():
    from sph1d.registry import REGISTRIES, load_bundles

    load_bundles()
    assert {"sph", "gsph"} <= set(REGISTRIES["scheme"].names())
    assert {"none", "morris_monaghan", "cullen_dehnen"} <= set(REGISTRIES["switch"].names())
    assert {"exact", "hllc"} <= set(REGISTRIES["riemann"].names())
    assert schemes.registry is REGISTRIES["scheme"] and switches.registry is REGISTRIES["switch"]


def test_a_result_of_a_switched_run_reruns_to_the_same_numbers(tmp_path):
    case = sph1d.load_case("sod_switch", ["domain.particles=90", "output.time=[0.05]"])
    ds = sph1d.run(case)
    again = sph1d.run(sph1d.casefile.parse_case(ds.attrs["sph1d_case"], "<result>"))
    assert np.array_equal(ds["density"].values, again["density"].values)
    assert attrs.asdict(case.physics.switch) == {"alpha_min": 0.1, "decay": 0.05, "start": None}


# -- the finite-volume reference solver -------------------------------------------------------

FV_SOD_200 = 3.06e-3  # measured L1 density on 200 cells


def test_the_godunov_solver_converges_to_sods_exact_solution():
    exact = solve(State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), 1.4)

    def init(x):
        return np.where(x < 0, 1.0, 0.125), np.zeros_like(x), np.where(x < 0, 1.0, 0.1)

    errs = []
    for cells in (200, 400):
        fv = godunov.solve(init, -0.5, 0.5, cells, 0.15, 1.4)
        inside = np.abs(fv.x) < 0.4
        errs.append(float(np.sum(np.abs(fv.density - exact.profile(fv.x, 0.15)["density"])[inside]) / cells))
    assert errs[0] <= 1.1 * FV_SOD_200
    assert 0.7 <= observed_order([200, 400], errs) <= 1.1
    # conservative: the walls keep the mass
    assert np.sum(fv.density) / cells == pytest.approx(0.5625, rel=1e-13)


@pytest.mark.parametrize("limiter", sorted(godunov.LIMITERS))
def test_the_compiled_godunov_loop_gives_the_numpy_solvers_numbers(limiter):
    """The references' compiled loop: Woodward-Colella (walls) and Shu-Osher (open ends), 128 cells."""
    from sph1d.moving.gas.suite import ShuOsher, WoodwardColella

    wc, so = WoodwardColella(), ShuOsher()
    for args in (
        (wc.state, 0.0, 1.0, 128, wc.TIMES[0], wc.GAMMA, ("wall", "wall")),
        (so.state, -5.0, 5.0, 128, so.TIMES[0], so.GAMMA, ("transmissive", "transmissive")),
    ):
        a = godunov.solve(*args, limiter=limiter)
        b = godunov.solve(*args, limiter=limiter, compiled=True)
        assert a.steps == b.steps and b.t == a.t
        for q in ("density", "velocity", "pressure"):
            np.testing.assert_allclose(getattr(b, q), getattr(a, q), rtol=1e-12, atol=1e-12)


def test_the_compiled_godunov_loop_refuses_a_vacuum():
    def init(x):  # two streams leaving each other faster than the gas can follow: a vacuum between
        return np.ones_like(x), np.where(x < 0, -20.0, 20.0), np.full_like(x, 0.4)

    with pytest.raises(sph1d.errors.SimulationError, match="has a vacuum or did not converge"):
        godunov.solve(init, -0.5, 0.5, 64, 0.05, 1.4, ("transmissive", "transmissive"), compiled=True)


def test_gsph_with_muscl_is_second_order_on_a_smooth_wave():
    """Acoustic wave, one period: L1(rho) / A = 5.77e-2, 1.53e-2, 3.92e-3 at N = 32, 64, 128 (HLLC, van Leer).

    The limited reconstruction leaves a jump of O(dx**2) at each pair's midpoint, so the Riemann
    solver's dissipation falls at second order; measured orders 1.92, 1.96.
    """
    errs = []
    for n in (32, 64, 128):
        ds = sph1d.run(
            "acoustic_wave",
            [f"domain.particles={n}", "output.time=[1.0]", 'scheme.name="gsph"', 'scheme.riemann="hllc"'],
        )
        errs.append(float(l1_norms(ds)["l1_density"][-1]) / 1e-6)
    assert errs[0] <= 1.1 * 5.77e-2
    orders = [observed_order([32 * 2**k, 64 * 2**k], errs[k : k + 2]) for k in range(2)]
    assert all(p > 1.85 for p in orders), orders
