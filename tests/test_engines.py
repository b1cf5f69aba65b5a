"""Engines as registered objects (sph1d.engine): what each bundle registers, and a third engine.

The core names no engine: a case refuses a component of another engine by
asking the registered :class:`~sph1d.engine.Engine` objects which one it
serves (an integrator by its declared needs, a boundary by its declared
engine or the registry it came from). A third engine registered the way a
plugin bundle would is refused and listed with no core edit.
"""

from __future__ import annotations

from typing import ClassVar

import attrs
import pytest

import sph1d
from sph1d import engine as engines_mod
from sph1d import integrators, registry
from sph1d.boundaries import BoundaryTreatment
from sph1d.case import load_case
from sph1d.errors import CaseError
from sph1d.fixed import boundaries as fixed_boundaries
from sph1d.fixed import physics as fixed_physics
from sph1d.moving import boundaries as moving_boundaries
from sph1d.moving import physics as moving_physics
from sph1d.system import CAPABILITIES


def test_each_bundle_registers_its_engine_with_the_registries_it_owns():
    fixed, moving = engines_mod.get("fixed"), engines_mod.get("moving")
    assert [e.name for e in engines_mod.engines()] == ["fixed", "moving"]
    assert fixed.registry("boundary") is sph1d.boundaries.registry is fixed_boundaries.registry
    assert fixed.registry("physics") is fixed_physics.registry
    assert moving.registry("boundary") is moving_boundaries.registry
    assert moving.registry("physics") is moving_physics.registry
    assert (fixed.label, fixed.particles, moving.label) == (
        "fixed-particle",
        "fixed particles",
        "moving-particle",
    )
    assert "moving" in CAPABILITIES  # the moving engine describes its capability when it registers
    with pytest.raises(KeyError, match="unknown engine 'mesh'; registered: fixed, moving"):
        engines_mod.get("mesh")
    with pytest.raises(ValueError, match="engine name 'fixed' is taken"):
        engines_mod.register(engines_mod.Engine("fixed", {"rhs"}))


def test_every_integrator_serves_one_engine_by_its_declared_needs_alone():
    fixed, moving = engines_mod.get("fixed"), engines_mod.get("moving")
    for name in integrators.names():
        cls = integrators.get(name)
        served = [e.name for e in engines_mod.serving(cls)]
        assert served == (["moving"] if "moving" in cls.needs else ["fixed"]), name
    assert moving.serves(integrators.get("leapfrog_kdk")) and not fixed.serves(
        integrators.get("leapfrog_kdk")
    )
    assert fixed.serves(integrators.get("rk4")) and not moving.serves(integrators.get("rk4"))


def test_a_boundary_serves_its_declared_engine_or_the_one_whose_registry_holds_it(monkeypatch):
    fixed, moving = engines_mod.get("fixed"), engines_mod.get("moving")
    assert fixed.serves(sph1d.boundaries.get("periodic")) and not moving.serves(
        sph1d.boundaries.get("periodic")
    )
    assert moving.serves(moving_boundaries.registry.get("periodic"))

    @attrs.frozen
    class Undeclared(BoundaryTreatment):  # declares no engine: the registry it is in decides
        pass

    assert fixed.serves(Undeclared) and moving.serves(Undeclared)  # held by none: like a kernel
    monkeypatch.setitem(
        sph1d.boundaries.registry._entries, "undeclared", registry.Entry("undeclared", Undeclared, "test")
    )
    Undeclared.registered_name = "undeclared"
    assert fixed.serves(Undeclared) and not moving.serves(Undeclared)
    # a physics serves the engine whose physics registry holds it
    burgers = fixed_physics.registry.get("burgers")
    assert fixed.serves(burgers) and not moving.serves(burgers)
    assert fixed.serves(sph1d.kernels.get("cubic")) and moving.serves(sph1d.kernels.get("cubic"))


# -- a third engine, registered as a plugin bundle would ------------------------------------


@pytest.fixture
def toy_engine(monkeypatch):
    """An engine 'toy' with its own boundary registry, one end and one integrator needing 'toy'."""

    class ToyBoundary(BoundaryTreatment):
        engine: ClassVar[str | None] = "toy"

    ends: registry.Registry[ToyBoundary] = registry.Registry(
        "toy boundary", "sph1d.toy_boundaries", base=ToyBoundary, key="toy_boundary"
    )
    del registry.REGISTRIES["toy_boundary"]  # sph1d list stays as it was

    @ends.register("toy_wall")
    @attrs.frozen
    class ToyWall(ToyBoundary):
        """A toy end."""

    @attrs.frozen
    class ToyStep(integrators.Integrator):
        """A toy integrator."""

        needs: ClassVar[frozenset[str]] = frozenset({"toy"})

    ToyStep.registered_name = "toy_step"
    monkeypatch.setitem(
        integrators.registry._entries, "toy_step", registry.Entry("toy_step", ToyStep, "test")
    )
    engine = engines_mod.register(
        engines_mod.Engine(
            "toy", {"toy"}, {"boundary": ends}, described={"toy": "toy particles on a toy line"}
        )
    )
    yield engine
    engines_mod.unregister("toy")
    CAPABILITIES.pop("toy", None)


def test_a_third_engines_components_are_refused_by_the_others_naming_what_fits(toy_engine):
    with pytest.raises(CaseError) as exc:
        load_case("channel_flow", ["integrator.name=toy_step"])
    assert str(exc.value) == (
        "bundled:channel_flow: [integrator] name = 'toy_step': this is a toy-particle integrator (it is for"
        " toy particles); a fixed-particle case takes: backward_euler, bdf, crank_nicolson, euler,"
        " exponential, radau, rk2, rk4, ssprk3, steady"
    )
    bottom = (
        r"\[boundary.bottom\] name = 'toy_wall': this is a toy-particle boundary \(it is for toy particles\)"
    )
    with pytest.raises(CaseError, match=bottom + "; a fixed-particle case takes: antisymmetric_ghost, "):
        load_case("channel_flow", ["boundary.bottom.name=toy_wall"])
    moving = r"'toy_step': this is a toy-particle integrator .*; a moving-particle case takes: leapfrog_drag,"
    with pytest.raises(CaseError, match=moving + " leapfrog_individual, leapfrog_kdk, predictor_corrector$"):
        load_case("sod", ["integrator.name=toy_step"])
    with pytest.raises(
        CaseError, match=r"'toy_wall': this is a toy-particle boundary .* case takes: buffer,"
    ):
        load_case("sod", ["boundary.left.name=toy_wall"])
    # the third engine's own view: what serves it, and the fixed engine's integrators do not
    assert [n for n in integrators.names() if toy_engine.serves(integrators.get(n))] == ["toy_step"]
    assert CAPABILITIES["toy"] == "toy particles on a toy line"


def test_a_component_no_engine_serves_is_refused_as_such(monkeypatch):
    @attrs.frozen
    class Orphan(integrators.Integrator):
        """Needs what no engine's systems declare."""

        needs: ClassVar[frozenset[str]] = frozenset({"telepathy"})

    monkeypatch.setitem(integrators.registry._entries, "orphan", registry.Entry("orphan", Orphan, "test"))
    Orphan.registered_name = "orphan"
    with pytest.raises(
        CaseError, match="'orphan': this integrator serves no registered engine; a fixed-particle"
    ):
        load_case("channel_flow", ["integrator.name=orphan"])
