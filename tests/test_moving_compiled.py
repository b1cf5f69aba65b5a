"""The moving engine's compiled loops (numba) against its numpy loops, and numba imported only when they run.

The two backends do the same arithmetic: the density of each particle comes out of the same
operations on the same pairs (bitwise), and the force sums onto the sources may be taken in
another pair order, which changes results by rounding only. Whole runs are compared at a
relative tolerance of 1e-10 and single evaluations at 1e-13. Measured: sod, acoustic_wave and
the runs below are bitwise equal; strong_shock (pressure ratio 1e5) first differs at step 5 by
1e-16, a different rounding of a sum onto sources, which its shock amplifies to 4e-10 by
step 278 and to 1e-3 (L1 density: 1e-5 relative) by t = 0.012 at 800 particles, so it is
compared over its first half at 400 particles, where rounding has not grown yet.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import sph1d
from sph1d import kernels
from sph1d.errors import CaseError
from sph1d.moving import backend
from sph1d.moving.boundaries import ReflectingWall
from sph1d.moving.density import ContinuityDensity, SummationDensity
from sph1d.moving.gas import eos as eos_mod
from sph1d.moving.gas import forces
from sph1d.moving.gas.physics import GasPhysics
from sph1d.moving.system import MovingSystem

RUN_TOLERANCE = 1e-10
EVALUATION_TOLERANCE = 1e-13


def final_state(name: str, sets: list[str], which: str, monkeypatch) -> tuple:
    monkeypatch.setenv(backend.ENVIRONMENT, which)
    case = sph1d.load_case(name, sets)
    system, state = case.setup()
    assert system.backend == which
    *_, (_t, last) = case.integrator.solve(system, state, case.times)
    return last


def relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(a)))


@pytest.mark.parametrize(
    ("name", "sets"),
    [
        ("sod", ["domain.particles=360", "output.time=[0.1]"]),
        ("strong_shock", ["domain.particles=400", "output.time=[0.006]"]),
        ("acoustic_wave", []),
        # frozen buffer particles at both ends instead of wall images
        (
            "sod",
            [
                "domain.particles=360",
                "output.time=[0.05]",
                "boundary.left.name=buffer",
                "boundary.right.name=buffer",
            ],
        ),
        # the other integrator and the other density estimate (and Tait's barotropic liquid)
        ("acoustic_wave", ["integrator.name=predictor_corrector", "density.name=continuity"]),
        ("sod", ["domain.particles=360", "output.time=[0.05]", "conductivity.name=none"]),
        ("sod", ["domain.particles=360", "output.time=[0.05]", "domain.masses=nominal"]),
        # GSPH (exact and HLLC solvers, both limiters, first order) and the switches
        ("sod_gsph", ["domain.particles=360", "output.time=[0.1]"]),
        (
            "sod_gsph",
            ["domain.particles=360", "output.time=[0.1]", "scheme.riemann=hllc", "scheme.limiter=van_leer"],
        ),
        (
            "sod_gsph",
            [
                "domain.particles=360", "output.time=[0.05]", "scheme.reconstruction=constant",
                "boundary.left.name=buffer", "boundary.right.name=buffer", "domain.masses=nominal",
            ],
        ),
        ("sod_switch", ["domain.particles=360", "output.time=[0.1]"]),
        ("sod_switch", ["domain.particles=360", "output.time=[0.1]", "switch.name=morris_monaghan"]),
    ],
    ids=[
        "sod", "strong_shock", "acoustic_wave", "buffers", "pc_continuity", "no_conduction", "nominal",
        "gsph_exact", "gsph_hllc", "gsph_constant_buffers", "cullen_dehnen", "morris_monaghan",
    ],
)  # fmt: skip
def test_compiled_and_numpy_runs_agree_to_rounding(name, sets, monkeypatch):
    a = final_state(name, sets, "numpy", monkeypatch)
    b = final_state(name, sets, "compiled", monkeypatch)
    assert a.step == b.step
    for field in ("x", "v", "rho", "h"):
        assert relative(getattr(a, field), getattr(b, field)) <= RUN_TOLERANCE, field
    for k in a.evolved:
        assert relative(a.evolved[k], b.evolved[k]) <= RUN_TOLERANCE, k


@pytest.mark.parametrize(
    ("name", "sets", "kind"),
    [
        ("sod_gsph", [], "CompiledGodunovForces"),
        ("sod_gsph", ["scheme.riemann=hllc"], "CompiledGodunovForces"),
        ("sod_switch", [], "CompiledSwitchedForces"),
        ("sod", [], "CompiledGasForces"),
    ],
)
def test_gsph_and_the_switches_have_compiled_loops(name, sets, kind, monkeypatch):
    monkeypatch.setenv(backend.ENVIRONMENT, "compiled")
    case = sph1d.load_case(name, ["domain.particles=200", *sets])
    system, state = case.setup()
    ev = system.evaluate(state.x, state.v, state.evolved, state.h)
    assert type(ev.forces).__name__ == kind


@pytest.mark.parametrize("riemann", ["exact", "hllc"])
def test_one_gsph_evaluation_next_to_walls_agrees(riemann, monkeypatch):
    """The blast waves' first steps (pressure 1000 against a wall): every pair sum of both backends.

    Whole runs of this case are not compared: its pressure ratio of 1e5 amplifies a rounding
    difference of a sum onto sources (as strong_shock's, above) beyond any tolerance of rounding.
    """
    sets = ["domain.particles=300", "scheme.name=gsph", "viscosity.name=none", "conductivity.name=none"]
    out = {}
    for which in ("numpy", "compiled"):
        monkeypatch.setenv(backend.ENVIRONMENT, which)
        with pytest.warns(Warning):  # the case's viscosity and conductivity parameters are dropped
            case = sph1d.load_case("woodward_colella", [*sets, f"scheme.riemann={riemann}"])
        system, state = case.setup()
        v = np.sin(7.0 * state.x) * (state.x * (1.0 - state.x))  # moving, and zero at both walls
        ev = system.evaluate(state.x, v, state.evolved, state.h)
        inc, drho = ev.rates(v)
        out[which] = (ev.acceleration, inc["u"], drho)
    for a, b in zip(out["numpy"], out["compiled"], strict=True):
        assert relative(a, b) <= EVALUATION_TOLERANCE


def tube(n: int, masses: np.ndarray, which: str, density=None) -> MovingSystem:
    gas = GasPhysics(
        eos_mod.IdealGas(gamma=1.4),
        forces.viscosities.create("signal_velocity"),
        forces.conductivities.create("price"),
    )
    return MovingSystem(
        gas, kernels.create("cubic", h=1.2 / n), density or SummationDensity(eta=1.2, tolerance=1e-10),
        ReflectingWall(), ReflectingWall(), 0.0, 1.0, masses, backend=which,
    )  # fmt: skip


@pytest.mark.parametrize("density", [SummationDensity(eta=1.2, tolerance=1e-10), ContinuityDensity(eta=1.3)])
@pytest.mark.parametrize("start", [1.0, 0.55, 1.7], ids=["converged", "h_too_small", "h_too_large"])
def test_one_evaluation_with_unequal_masses_walls_and_widened_searches_agrees(density, start):
    """Unequal masses (mass ratios in every pair term), wall ghosts, and h guesses far off (widening)."""
    n = 120
    rng = np.random.default_rng(3)
    x = np.sort((np.arange(n) + 0.5 + 0.3 * rng.uniform(-1, 1, n)) / n)
    m = (1.0 + 0.5 * np.sin(7 * x)) / n
    v = 0.3 * np.sin(5 * x) - 0.2 * (x > 0.5)
    u = {"u": 2.0 + np.cos(3 * x)}
    h0 = 1.2 * m / (1.0 + 0.5 * np.sin(7 * x)) * n / n * start
    rho = 1.0 + 0.5 * np.sin(7 * x) if density.evolves else None
    e = {w: tube(n, m, w, density).evaluate(x, v, u, h0, rho) for w in ("numpy", "compiled")}
    a, b = e["numpy"], e["compiled"]
    assert a.pairs == b.pairs and a.iterations == b.iterations
    for field in ("rho", "h", "omega", "acceleration"):
        assert relative(getattr(a, field), getattr(b, field)) <= EVALUATION_TOLERANCE, field
    assert a.dt_cfl == b.dt_cfl and a.dt_force == b.dt_force
    assert a.cfl_particle == b.cfl_particle and a.force_particle == b.force_particle
    for weight in (1.0, 0.25):
        (ia, da), (ib, db) = a.rates(v * weight, weight), b.rates(v * weight, weight)
        assert relative(ia["u"], ib["u"]) <= EVALUATION_TOLERANCE
        assert relative(da, db) <= EVALUATION_TOLERANCE
    # the generic Forces.rates interface of the compiled gas forces gives the same energy rate
    p = b.interactions
    d = p.mg * (b.expand(v)[p.i] - b.expand(v)[p.j])
    div = np.bincount(p.i, weights=d, minlength=p.n_all)[: p.n]
    assert relative(b.forces.rates(p, d, div)["u"], b.rates(v)[0]["u"]) <= EVALUATION_TOLERANCE


@pytest.mark.parametrize("order", ["ascending", "shuffled"])
@pytest.mark.parametrize("guess", [0, 10, 10**6, -1], ids=["none", "too_few", "plenty", "count_first"])
@pytest.mark.parametrize("cap", [3.0, 1.1], ids=["converged", "stuck_at_cap"])
def test_the_fused_gather_and_density_match_the_separate_passes_bitwise(order, guess, cap):
    """The one-pass gather and Newton iteration, whatever its guess of the pair count and order.

    A guess too small sends it back to count the windows first; targets out of order take the
    windows-first walk; a cap on h too close to the guess sticks particles at it (the separate
    iteration then decides what is reported). Every case gives the pairs, densities and h of
    gathering the pairs and solving separately, bitwise.
    """
    from sph1d.moving.pairs import KernelTable, gather_pairs_compiled

    n = 150
    rng = np.random.default_rng(5)
    x = np.sort((np.arange(n) + 0.5 + 0.3 * rng.uniform(-1, 1, n)) / n)
    perm = np.arange(n) if order == "ascending" else rng.permutation(n)
    x = x[perm]
    m = (1.0 + 0.5 * np.sin(7 * x)) / n
    ghosts = np.concatenate([-x[x < 0.03], 2.0 - x[x > 0.97]])
    x_all = np.concatenate([x, ghosts, [-0.2, 1.2]])  # and two far "buffer" particles
    m_all = np.concatenate([m, np.full(x_all.size - n, 1.0 / n)])
    table = KernelTable(kernels.create("cubic", h=1.0))
    dens = SummationDensity(eta=1.2, tolerance=1e-10)
    h0 = 1.2 * m / (1.0 + 0.5 * np.sin(7 * x)) * 0.8
    radius = cap * table.support * h0
    fused = dens.gather_solve_compiled(x_all, n, radius, m_all, False, h0, table, cap * h0, 4, guess)
    assert fused is not None
    got, d1 = fused
    pairs = gather_pairs_compiled(x, x_all, radius, skip_self=True)
    d2 = dens.solve_compiled(pairs.i, pairs.r, m_all[pairs.j], m, h0, table, None, cap * h0)
    c = got.count
    assert c == len(pairs) and got.i.size >= c + 4  # room left for the ghost targets' pairs
    for a, b in ((got.i[:c], pairs.i), (got.j[:c], pairs.j), (got.x[:c], pairs.x), (got.dw[:c], d2.dw)):
        assert np.array_equal(a, b)
    assert np.array_equal(d1.rho, d2.rho) and np.array_equal(d1.h, d2.h) and d1.iterations == d2.iterations
    assert np.array_equal(d1.omega, d2.omega)
    assert (d1.outgrown is None) == (d2.outgrown is None) == (cap == 3.0)
    if d1.outgrown is not None:
        assert np.array_equal(d1.outgrown, d2.outgrown)


def test_a_physics_without_compiled_loops_runs_its_numpy_forces_on_the_compiled_engine(monkeypatch):
    """Components with no compiled loops (a subclass of the viscosity) take the gas's numpy forces."""
    from sph1d.moving.gas import compiled

    class Stronger(forces.SignalVelocityViscosity):
        pass

    assert not compiled.supported(Stronger(), forces.NoConductivity())
    n = 100
    x = (np.arange(n) + 0.5) / n
    m = np.full(n, 1.0 / n)
    v = 0.1 * np.sin(2 * np.pi * x)
    u = {"u": np.full(n, 2.5)}
    systems = {w: tube(n, m, w) for w in ("numpy", "compiled")}
    for s in systems.values():
        s.physics = GasPhysics(s.physics.eos, Stronger(), forces.NoConductivity())
    a, b = (systems[w].evaluate(x, v, u, np.full(n, 1.2 / n)) for w in ("numpy", "compiled"))
    assert type(b.forces) is forces.GasForces
    assert relative(a.acceleration, b.acceleration) <= EVALUATION_TOLERANCE


def test_the_backend_is_chosen_by_the_environment_and_a_bad_value_is_refused(monkeypatch):
    monkeypatch.delenv(backend.ENVIRONMENT, raising=False)
    assert backend.selected() == "compiled"
    monkeypatch.setenv(backend.ENVIRONMENT, " NumPy ")
    assert backend.selected() == "numpy"
    monkeypatch.setenv(backend.ENVIRONMENT, "fortran")
    with pytest.raises(CaseError, match="SPH1D_MOVING_BACKEND = 'fortran': expected one of 'compiled'"):
        backend.selected()


def test_a_bad_backend_is_one_error_line_from_the_command_line(tmp_path):
    env = {**os.environ, backend.ENVIRONMENT: "fortran"}
    out = subprocess.run(
        [sys.executable, "-m", "sph1d", "run", "sod", "--set", "domain.particles=64"],
        env=env, capture_output=True, text=True, cwd=tmp_path,
    )  # fmt: skip
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "SPH1D_MOVING_BACKEND" in lines[0] and "Traceback" not in out.stderr


def test_without_numba_the_engine_runs_its_numpy_loops_and_says_so(monkeypatch):
    monkeypatch.delenv(backend.ENVIRONMENT, raising=False)
    monkeypatch.setattr(backend.importlib.util, "find_spec", lambda name: None)
    monkeypatch.setattr(backend, "_warned", [])
    with pytest.warns(RuntimeWarning, match="numba is not installed"):
        assert backend.resolve() == "numpy"


NO_NUMBA = """
import sys
import sph1d
from sph1d import registry
{body}
assert 'numba' not in sys.modules, 'numba imported'
print('ok')
"""


@pytest.mark.parametrize(
    "body",
    [
        "",
        "registry.load_bundles(); [r.names() for r in registry.REGISTRIES.values()]",
        "sph1d.run(sph1d.load_case('channel_flow', ['output.t_star=[0.5]']))",
        "sph1d.load_case('sod')",  # reading a moving-particle case does not evaluate it
        "import sph1d.cli, contextlib, io\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n        sph1d.cli.main(['list'])\n    except SystemExit:\n        pass",
    ],
    ids=["import", "bundles", "fixed_run", "read_gas_case", "list"],
)
def test_numba_is_imported_only_when_a_moving_run_evaluates(body, tmp_path):
    code = NO_NUMBA.format(body=body)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().endswith("ok")


def test_a_moving_run_does_import_numba(tmp_path):
    code = (
        "import sys, sph1d\n"
        "sph1d.run(sph1d.load_case('sod', ['domain.particles=64', 'output.time=[0.001]']))\n"
        "print('numba' in sys.modules)"
    )
    env = {k: v for k, v in os.environ.items() if k != backend.ENVIRONMENT}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "True"


def test_the_numba_cache_goes_to_the_user_cache_folder_even_where_the_package_is_writable(
    monkeypatch, tmp_path
):
    import numba

    from sph1d.moving import compiled

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    reloaded = []  # numba is imported here already: its settings are read again
    monkeypatch.setattr(numba.core.config, "reload_config", lambda: reloaded.append(True))
    assert compiled._cache_folder()
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "sph1d" / "numba")
    assert reloaded == [True]
    # a NUMBA_CACHE_DIR of the user's own is left as it is
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    assert compiled._cache_folder() and os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "mine")
    # and a function that cannot be cached is compiled without the cache instead of failing
    assert compiled.jit(lambda a: a + 1)(1) == 2


def test_the_compiled_ideal_gas_and_wall_search_give_numpys_numbers_bitwise():
    """The engine's small compiled helpers: the ideal gas's p and c, and the particles near an end."""
    from sph1d.moving.boundaries import near_numpy
    from sph1d.moving.compiled import finite, near
    from sph1d.moving.gas.compiled import ideal_gas

    rng = np.random.default_rng(11)
    rho, u = rng.uniform(0.1, 2.0, 500), rng.uniform(-0.1, 3.0, 500)  # some u < 0: c is nan there
    gas = eos_mod.IdealGas(gamma=1.4)
    p, c = ideal_gas(rho, u, gas.gamma)
    assert np.array_equal(p, gas.pressure(rho, u))
    with np.errstate(invalid="ignore"):
        assert np.array_equal(c, gas.sound_speed(rho, u), equal_nan=True)
    assert np.isnan(c[u < 0]).all() and not np.isnan(c[u >= 0]).any()
    x = np.sort(rng.uniform(0.0, 1.0, 300))
    for position, reach in ((0.0, 0.05), (1.0, 0.2), (0.5, 0.0), (0.3, 2.0)):
        assert np.array_equal(near(x, position, reach), near_numpy(x, position, reach))
    assert finite(x) and not finite(np.append(x, np.inf)) and not finite(np.append(x, np.nan))


def test_the_sources_are_sorted_as_a_stable_argsort_sorts_them():
    """Real particles ascending with the others beyond them: the linear sort; anything else: refused."""
    from sph1d.moving.compiled import sorted_sources

    rng = np.random.default_rng(12)
    taken = 0
    for _ in range(2000):
        n, extra = int(rng.integers(0, 30)), int(rng.integers(0, 6))
        x = rng.integers(0, 15, n).astype(float)  # ties included
        if rng.random() < 0.8:
            x = np.sort(x)
        x_all = np.concatenate([x, rng.integers(-4, 19, extra).astype(float)])
        order, s, done = sorted_sources(x_all, n)
        ascending = bool(np.all(np.diff(x) >= 0)) and n > 0
        beyond = n > 0 and bool(np.all((x_all[n:] < x.min()) | (x_all[n:] > x.max())))
        assert done == (ascending and beyond)
        if done:
            taken += 1
            assert np.array_equal(order, np.argsort(x_all, kind="stable"))
            assert np.array_equal(s, x_all[order])
    assert taken > 200


def test_the_loops_for_the_usual_gas_components_are_the_general_ones_bitwise(monkeypatch):
    """Equal masses, viscosity and conduction: the specialised force and rate loops, against the general."""
    from sph1d.moving.gas import compiled as gas_compiled

    pairs = {"_forces_standard": gas_compiled._forces, "_rates_standard": gas_compiled._rates}
    special = {name: getattr(gas_compiled, name) for name in pairs}
    calls: dict[str, tuple] = {}
    for name, loop in special.items():

        def record(*args, _loop=loop, _name=name):
            calls[_name] = args
            return _loop(*args)

        monkeypatch.setattr(gas_compiled, name, record)
    n = 200
    x = np.sort((np.arange(n) + 0.5 + 0.3 * np.random.default_rng(4).uniform(-1, 1, n)) / n)
    m = np.full(n, 1.0 / n)
    v, u = 0.3 * np.sin(5 * x) - 0.2 * (x > 0.5), {"u": 2.0 + np.cos(3 * x)}
    ev = tube(n, m, "compiled").evaluate(x, v, u, 1.2 * m * np.ones(n))
    ev.rates(0.7 * v, 0.35)
    assert set(calls) == set(pairs)  # the usual components took the specialised loops
    for name, general in pairs.items():
        for a, b in zip(general(*calls[name]), special[name](*calls[name]), strict=True):
            assert np.array_equal(a, b)


def test_a_summation_density_with_its_own_compiled_loop_keeps_it():
    """A subclass's solve_compiled is not bypassed by the fused pass (the engine gathers, then calls it)."""

    class Floored(SummationDensity):
        def solve(self, i, r, m_j, m, h_guess, table, rho=None, h_max=None):
            d = super().solve(i, r, m_j, m, h_guess, table, rho, h_max)
            return type(d)(d.rho, np.maximum(d.h, 0.02), d.omega, d.w, d.dw, d.iterations, d.outgrown)

        def solve_compiled(self, i, r, m_j, m, h_guess, table, rho=None, h_max=None):
            d = super().solve_compiled(i, r, m_j, m, h_guess, table, rho, h_max)
            return type(d)(d.rho, np.maximum(d.h, 0.02), d.omega, d.w, d.dw, d.iterations, d.outgrown)

    n = 100
    x = (np.arange(n) + 0.5) / n
    m = np.full(n, 1.0 / n)
    v, u = np.zeros(n), {"u": np.full(n, 2.0)}
    h = {w: tube(n, m, w, Floored(eta=1.2)).evaluate(x, v, u, 1.2 * m).h for w in ("numpy", "compiled")}
    assert h["numpy"].min() == h["compiled"].min() == 0.02


def test_a_nan_position_is_not_taken_for_ascending_order():
    from sph1d.moving.compiled import sorted_sources

    x_all = np.array([0.1, 0.2, np.nan, 0.4, 0.5, -0.1, 0.7])
    assert not sorted_sources(x_all, 5)[2]
