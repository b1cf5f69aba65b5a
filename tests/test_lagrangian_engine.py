"""The moving-particle engine with physics other than the gas, defined here: a second physics copies nothing.

Two toy physics are written in this file against :class:`sph1d.moving.physics.MovingPhysics`
and nothing of :mod:`sph1d.moving.gas`:

* an isothermal gas, ``p = cs**2 rho`` (the one-line equation of state), whose linear sound
  wave ``rho = rho0 (1 + A sin(k (x - cs t)))``, ``v = cs A sin(k (x - cs t))`` is exact to
  O(A**2); it runs from a case document through the registry, the runner, the results, the
  norms and a convergence study like any bundled case;
* pressureless dust, which has no signal speed and no force: the particles drift, and a
  uniform drift is a rigid translation.

Their tolerances follow from the discretisation: second-order convergence of the wave (the
SPH pressure gradient on the engine's grad-h pairs), rounding for what is exact.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path
from typing import Any, ClassVar

import attrs
import numpy as np
import pytest

import sph1d
from sph1d import kernels
from sph1d import model as models
from sph1d.moving import analysis
from sph1d.moving.boundaries import MovingPeriodic
from sph1d.moving.density import SummationDensity
from sph1d.moving.integrators import LeapfrogKDK, PredictorCorrector
from sph1d.moving.model import MovingModel
from sph1d.moving.physics import Field, Forces, Initial, MovingPhysics, Placement
from sph1d.moving.state import MovingState
from sph1d.moving.system import MovingSystem

ROOT = Path(__file__).resolve().parent.parent


# -- a toy physics: the isothermal gas ----------------------------------------------------


@attrs.frozen
class Isothermal(MovingPhysics):
    """Isothermal gas ``p = cs**2 rho`` with a right-running linear sound wave on a periodic tube."""

    sound_speed: float = 1.0
    amplitude: float = 1e-6
    background: float = 1.0

    FIELDS: ClassVar[dict[str, Field]] = {
        "density": Field("kg m-3", "density"),
        "velocity": Field("m s-1", "velocity"),
    }
    SECTIONS: ClassVar[tuple[str, ...]] = ("physics",)

    @classmethod
    def from_document(cls, rd, doc, left, right):
        table = rd.table(doc, "physics")
        rd.only("[physics]", table, ["sound_speed", "amplitude"])
        return cls(rd.number("[physics]", table, "sound_speed"), rd.number("[physics]", table, "amplitude"))

    def document(self) -> dict[str, Any]:
        return {"physics": {"sound_speed": self.sound_speed, "amplitude": self.amplitude}}

    def check_domain(self, rd, left, right, periodic):
        if not periodic:
            raise rd.fail("[boundary]", "the toy sound wave needs periodic ends")

    def _wave(self, x: np.ndarray, t: float, left: float, right: float) -> np.ndarray:
        return self.amplitude * np.sin(2 * math.pi * (x - left - self.sound_speed * t) / (right - left))

    def place(self, left, right, n):
        """Equal masses where the cumulative mass of the perturbed density reaches (k + 1/2) m."""
        length, k = right - left, 2 * math.pi / (right - left)
        m = self.background * length / n
        target = (np.arange(n) + 0.5) * m
        x = left + target / self.background
        for _ in range(40):  # Newton on int_left^x rho = target
            mass = self.background * ((x - left) + self.amplitude / k * (1 - np.cos(k * (x - left))))
            x = x - (mass - target) / (self.background * (1 + self._wave(x, 0.0, left, right)))
        return Placement(x, np.full(n, m))

    def initial(self, x, left, right):
        s = self._wave(x, 0.0, left, right)
        return Initial(self.sound_speed * s, {}, self.background * (1 + s))

    def exact(self, x, t, left, right):
        s = self._wave(x, t, left, right)
        return {"density": self.background * (1 + s), "velocity": self.sound_speed * s}

    def derive(self, rho, evolved):
        return {"p": self.sound_speed**2 * rho, "c": np.full(rho.shape, self.sound_speed)}

    def forces(self, pairs, particles):
        # dv_a/dt = -sum_b m_b (p_a / (Omega_a rho_a^2) grad W(h_a) + p_b / (Omega_b rho_b^2) grad W(h_b))
        coef = particles.derived["p"] / (particles.omega * particles.rho**2)
        return Forces(pairs.antisymmetric(pairs.mg * coef[pairs.i]))

    def output(self, rho, v, evolved):
        return {"density": rho, "velocity": v}


@attrs.frozen
class IsothermalModel(MovingModel):
    PHYSICS: ClassVar[type[MovingPhysics]] = Isothermal


NAME = "isothermal_toy"


@pytest.fixture
def isothermal(monkeypatch):
    """The toy model registered for one test (the registry is restored afterwards)."""
    models.registry.names()  # the bundles first, so that the copy below holds them
    monkeypatch.setattr(models.registry, "_entries", dict(models.registry._entries))
    models.registry.register(NAME, IsothermalModel)
    return IsothermalModel


def wave_case(n: int = 64, times: tuple[float, ...] = (0.5, 1.0)) -> dict[str, Any]:
    return {
        "title": "isothermal sound wave (a physics defined in a test)",
        "model": {"name": NAME},
        "domain": {"left": 0.0, "right": 1.0, "particles": n},
        "physics": {"sound_speed": 1.0, "amplitude": 1e-6},
        "kernel": {"name": "cubic"},
        "boundary": {"left": {"name": "periodic"}, "right": {"name": "periodic"}},
        "integrator": {"name": "leapfrog_kdk", "cfl": 0.3},
        "output": {"time": list(times)},
    }


# -- the isothermal gas through the whole framework ---------------------------------------


def test_a_physics_defined_here_runs_as_a_case_with_exact_solution_norms_and_provenance(isothermal):
    case = sph1d.load_case(wave_case())
    assert isinstance(case, IsothermalModel) and case.components()["integrator"].registered_name == (
        "leapfrog_kdk"
    )
    again = sph1d.load_case(case.document())
    assert again.document() == case.document()
    assert list(case.document()) == [
        "title", "model", "domain", "physics", "density", "kernel", "boundary", "integrator", "output",
    ]  # fmt: skip
    ds = sph1d.run(case)
    assert ds.attrs["sph1d_model"] == NAME and ds.attrs["sph1d_variable"] == "density"
    assert set(ds.data_vars) == {
        "density", "density_exact", "velocity", "velocity_exact", "smoothing_length", "mass",
    }  # fmt: skip
    assert ds["density"].dims == ("time", "particle") and ds["x"].dims == ("time", "particle")
    # the exact solution is sampled at the particles' own positions
    x = ds["x"].values[-1]
    np.testing.assert_array_equal(ds["velocity_exact"].values[-1], 1e-6 * np.sin(2 * np.pi * (x - 1.0)))
    norms = isothermal.norms(ds)
    assert set(norms.data_vars) == {"l1_density", "l1_velocity"}
    table = isothermal.error_table(ds).splitlines()
    assert "changes of the total momentum P since t = 0, relative to |P|" in table[0]
    assert table[1].split() == ["time", "[s]", "L1", "density", "L1", "velocity", "dP/|P|"]
    assert len(table) == 2 + 2
    # momentum to rounding: the engine's pair sums are antisymmetric whatever the physics puts in them
    tot = analysis.totals(ds)
    assert np.abs(tot["momentum"].values - ds.attrs["sph1d_initial_momentum"]).max() < 1e-14
    assert np.ptp(tot["mass"].values) == 0.0


def test_the_toy_sound_wave_converges_at_second_order(isothermal):
    """L1(rho) / A at t = 1: 8.57e-2, 2.24e-2 at N = 32, 64 (measured), an order of 1.94."""
    study = analysis.convergence(wave_case(times=(1.0,)), [32, 64])
    assert study.attrs["sph1d_kind"] == f"{NAME}_convergence" and models.is_study(study)
    errors = study["l1_density"].values[:, -1] / 1e-6
    assert errors[0] < 0.09 and errors[1] < 0.024
    assert float(study["order_density"][1, -1]) > 1.85
    lines = analysis.convergence_table(study).splitlines()
    assert lines[1].split()[:5] == ["N", "L1", "density", "order", "L1"] and lines[-1].split()[0] == "64"


def test_the_toy_case_is_validated_by_the_engine_and_by_its_physics(isothermal):
    walls = {"left": {"name": "reflecting_wall"}, "right": {"name": "reflecting_wall"}}
    with pytest.raises(sph1d.SPH1DError, match="the toy sound wave needs periodic ends"):
        sph1d.load_case({**wave_case(), "boundary": walls})
    with pytest.raises(sph1d.SPH1DError, match="fixed-particle integrator"):
        sph1d.load_case({**wave_case(), "integrator": {"name": "rk4"}})
    with pytest.raises(sph1d.SPH1DError, match="unknown key 'gamma'"):
        sph1d.load_case({**wave_case(), "physics": {"sound_speed": 1.0, "amplitude": 1e-6, "gamma": 1.4}})


def test_the_moving_system_is_a_system_whose_rhs_is_its_evaluation(isothermal):
    case = sph1d.load_case(wave_case(32))
    system, state = case.setup()
    assert system.capabilities == frozenset({"moving"}) and system.has("moving")  # rhs: not for stepping
    assert system.fields == ("x", "v") and system.size == 64
    ev = system.evaluate(state.x, state.v, {}, state.h)
    rate = system.unpack(system.rhs(0.0, system.pack({"x": state.x, "v": state.v})))
    np.testing.assert_array_equal(rate["x"], state.v)
    np.testing.assert_array_equal(rate["v"], ev.acceleration)
    assert np.abs(ev.acceleration).max() > 1e-6  # the wave's pressure gradient, not zero


# -- pressureless dust: no signal speed, no force ------------------------------------------


@attrs.frozen
class Dust(MovingPhysics):
    """Particles that do not interact: ``dv/dt = 0``; the summed density only watches them."""

    FIELDS: ClassVar[dict[str, Field]] = {
        "density": Field("kg m-3", "density"),
        "velocity": Field("m s-1", "velocity"),
    }
    TOTALS: ClassVar[dict[str, tuple[str, str]]] = {"energy": ("E", "kinetic energy")}

    def derive(self, rho, evolved):
        return {"c": np.zeros(rho.shape)}

    def forces(self, pairs, particles):
        return Forces(np.zeros(pairs.n))

    def output(self, rho, v, evolved):
        return {"density": rho, "velocity": v}

    @classmethod
    def totals(cls, m, fields):
        v = fields["velocity"]
        return {"energy": 0.5 * m * v * v}


def dust(n: int, v: np.ndarray) -> tuple[MovingSystem, MovingState]:
    x = (np.arange(n) + 0.5) / n
    m = np.full(n, 1.0 / n)
    bc = MovingPeriodic()
    system = MovingSystem(Dust(), kernels.create("cubic", h=1.2 / n), SummationDensity(), bc, bc, 0.0, 1.0, m)
    ev = system.evaluate(x, v, {}, np.full(n, 1.2 / n))
    return system, MovingState(0.0, 0, x, v, {}, ev.rho, ev.h)


@pytest.mark.parametrize("integrator", [LeapfrogKDK(), PredictorCorrector()], ids=lambda i: i.registered_name)
def test_uniformly_drifting_dust_is_translated_exactly_one_step_per_output(integrator):
    """No signal speed and no force set no time-step limit: each output interval is one step."""
    n, speed = 40, 0.3
    system, state = dust(n, np.full(n, speed))
    times = [0.25, 1.0, 2.5]
    out = list(integrator.solve(system, state, times))
    assert [t for t, _ in out] == times and out[-1][1].step == len(times)
    for t, s in out:
        expected = np.mod((np.arange(n) + 0.5) / n + speed * t, 1.0)
        assert np.abs(np.sort(s.x) - np.sort(expected)).max() < 1e-14
        np.testing.assert_array_equal(s.v, speed)
        assert np.ptp(s.rho) < 1e-13 * s.rho.mean()  # a translated lattice has the lattice's density


def test_converging_dust_moves_ballistically_under_the_approach_speed_step_limit():
    """v = 0.2 sin(2 pi x): x(t) = x0 + v(x0) t exactly (no force), in steps of cfl h / |w_ab|."""
    n = 64
    x0 = (np.arange(n) + 0.5) / n
    v0 = 0.2 * np.sin(2 * np.pi * x0)
    system, state = dust(n, v0)
    integ = LeapfrogKDK(cfl=0.3)
    ((t, s),) = integ.solve(system, state, [0.5])
    # the step follows cfl h / |w_ab| ~ cfl / |dv/dx| (about 0.24 s at first, less as the particles
    # converge), where the uniform drift took one step per output
    assert s.step >= 3
    np.testing.assert_allclose(s.x, np.mod(x0 + v0 * t, 1.0), rtol=0, atol=1e-14)
    np.testing.assert_array_equal(s.v, v0)
    # the compressed region is denser: the summation density follows the particles
    k = np.argmin(np.abs(s.x - 0.5))
    assert s.rho[k] > 1.5 * s.rho.min()


# -- the layout: imports point one way ------------------------------------------------------


def imported_modules(path: Path) -> set[str]:
    """Absolute names of the modules a file imports (relative imports resolved)."""
    package = ".".join(path.relative_to(ROOT).with_suffix("").parts)
    if path.name != "__init__.py":
        package = package.rpartition(".")[0]
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")
            base = base[: len(base) - node.level + 1] if node.level else []
            module = ".".join([*base, node.module] if node.module else base)
            names.add(module)
            names.update(f"{module}.{a.name}" for a in node.names)
    return names


def test_imports_point_from_the_physics_to_the_engine_to_the_core():
    moving = ROOT / "sph1d" / "moving"
    engine = [p for p in moving.glob("*.py") if p.name != "__init__.py"]
    physics = list((moving / "gas").glob("*.py"))
    core = [*(ROOT / "sph1d").glob("*.py"), *(ROOT / "sph1d" / "integrators").glob("*.py")]
    assert len(engine) >= 10 and len(physics) >= 7

    def offending(paths: list[Path], prefixes: tuple[str, ...]) -> dict[str, list[str]]:
        bad = {}
        for p in paths:
            hits = sorted(m for m in imported_modules(p) if m.startswith(prefixes))
            if hits:
                bad[str(p.relative_to(ROOT))] = hits
        return bad

    assert offending(engine, ("sph1d.moving.gas", "sph1d.fixed")) == {}
    assert offending(physics, ("sph1d.fixed",)) == {}
    assert offending(core, ("sph1d.moving", "sph1d.fixed")) == {}
    # the check sees imports: the gas package does import the engine
    assert "sph1d.moving.physics" in imported_modules(moving / "gas" / "physics.py")
