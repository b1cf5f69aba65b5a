"""Review of the declarative case schema (sph1d.schema) as a user and a plugin author meet it.

Each test is a finding: the input, and what must happen instead of what did.
"""

from __future__ import annotations

import tomllib
import warnings
from pathlib import Path
from typing import Any, ClassVar

import attrs
import pytest
from test_moving_plugins import StandingSound, toy_case

import sph1d
from sph1d import kernels
from sph1d.case import DroppedParameterWarning
from sph1d.errors import CaseError
from sph1d.moving import physics as moving_physics
from sph1d.moving.gas import forces
from sph1d.moving.model import MovingModel
from sph1d.schema import Schema, Section, Table

CASES = Path(__file__).resolve().parents[1] / "cases"


def test_the_title_names_an_override_of_an_interaction_or_a_species_section():
    # "dustybox --set interaction.drag.coefficient=100" ran K = 100 under the title "..., K = 1":
    # the patterns a species case declares ("interaction.*", "species.*.density") were looked up
    # as literal keys, so no override inside them was ever named
    case = sph1d.load_case("dustybox", ["interaction.drag.coefficient=100"])
    assert case.title.endswith("[--set interaction.drag.coefficient=100]")
    case = sph1d.load_case("dustybox", ["species.gas.density.eta=1.3"])
    assert case.title.endswith("[--set species.gas.density.eta=1.3]")
    # the integrator is still left out of titles
    assert "--set" not in sph1d.load_case("dustybox", ["integrator.cfl=0.2"]).title


@attrs.frozen
class ViscousSound(StandingSound):
    """The test plugins' standing wave with a viscosity section, declared in a schema."""

    viscosity: Any = None

    SCHEMA: ClassVar[Schema] = Schema(
        (
            Table("physics", {"sound_speed": "sound_speed", "amplitude": "amplitude"}),
            Section("viscosity", forces.viscosities, default="none"),
        )
    )

    @classmethod
    def from_document(cls, rd, doc, left, right):
        params = rd.table(doc, "physics")
        params.pop("name", None)
        return cls(**params, viscosity=cls.SCHEMA.read(rd, doc, "viscosity"))


@pytest.fixture
def viscous(monkeypatch):
    reg = moving_physics.registry
    reg.names()
    monkeypatch.setattr(reg, "_entries", dict(reg._entries))
    reg.register("viscous_sound_toy", ViscousSound)
    doc = toy_case()
    doc["physics"] = {"name": "viscous_sound_toy", "sound_speed": 2.0}
    doc["viscosity"] = {"name": "signal_velocity", "alpha": 1.0, "beta": 2.0}
    return doc


def test_the_generic_model_drops_and_names_overrides_of_a_plugin_physics_own_sections(viscous):
    # the "moving" model consulted only the engine's COMPONENTS: a physics' own (derived from its
    # SCHEMA, documented as what --set SECTION.name=OTHER reads) were never seen, so this was
    # refused for the file's alpha and beta, and an override of them left the title as it was
    with pytest.warns(DroppedParameterWarning, match=r"viscosity.alpha = 1.0, viscosity.beta = 2.0"):
        case = sph1d.load_case(viscous, ["viscosity.name=none"])
    assert type(case.physics.viscosity).registered_name == "none"
    assert case.title.endswith("[--set viscosity.name=none]")
    with warnings.catch_warnings():
        warnings.simplefilter("error", DroppedParameterWarning)
        case = sph1d.load_case(viscous, ["viscosity.alpha=0.5"])
    assert case.title.endswith("[--set viscosity.alpha=0.5]")
    # a physics' parameters declared with Table("physics", ...) survive the document's round trip
    again = sph1d.load_case(case.document())
    assert again.physics == case.physics and again.physics.sound_speed == 2.0


def test_a_short_section_given_a_number_is_told_it_takes_a_name():
    with open(CASES / "channel_flow.toml", "rb") as f:
        doc = tomllib.load(f)
    doc["laplacian"]["correction"] = 3
    with pytest.raises(
        CaseError, match=r"\[laplacian\] correction: expected a name or a table with a 'name', got 3"
    ):
        sph1d.load_case(doc)


def test_a_moving_model_subclass_with_sections_of_its_own_gets_them_in_components_and_sections():
    # ENGINE_COMPONENTS was the base's SCHEMA.registries() for every subclass, and sections() a
    # fixed list, so a subclass's own section was neither dropped by --set nor allowed in a case
    class Extended(MovingModel):
        SCHEMA: ClassVar[Schema] = MovingModel.SCHEMA + Schema((Section("tracer", kernels.registry),))

    assert Extended.COMPONENTS["tracer"] == (kernels.registry, ())
    assert "tracer" in Extended.sections()
    assert MovingModel.sections() == (
        "title", "description", "model", "domain", "physics", "density", "kernel", "boundary",
        "integrator", "output",
    )  # fmt: skip


def test_a_species_override_of_its_problem_drops_by_that_species_own_model():
    # "species.*.problem" was the first moving model's registry (one-fluid dust problems, by
    # name order) for every species: a gas species' problem.name=uniform kept the sine wave's
    # amplitude and was refused for it, where a single gas case drops it
    with open(CASES / "dustywave.toml", "rb") as f:
        doc = tomllib.load(f)
    del doc["exact"]  # the dustywave solution needs the sine wave
    with pytest.warns(DroppedParameterWarning, match=r"species.gas.problem.amplitude = 0.0001"):
        case = sph1d.load_case(doc, ["species.gas.problem.name=uniform"])
    assert type(case.member("gas").physics.problem).registered_name == "uniform"
    assert case.title.endswith("[--set species.gas.problem.name=uniform]")


def test_a_model_subclass_with_an_analysis_of_its_own_keeps_its_parents_result_functions():
    # the result defaults read cls.analysis alone: a GasModel subclass whose namespace only adds a
    # function printed an empty error table and had no norms or study (the one-line forwarders it
    # replaced called sph1d.moving.analysis whatever the subclass named); PLOTTING falls back so
    import types

    import numpy as np

    from sph1d.moving import analysis as moving_analysis
    from sph1d.moving.gas.model import GasModel

    class Annotated(GasModel):
        analysis: ClassVar[Any] = types.SimpleNamespace(extra=lambda ds: 1.0)

    ds = sph1d.run("sod", ["domain.particles=64", "output.time=[0.02]"])
    assert Annotated.error_table(ds) == GasModel.error_table(ds) != ""
    assert np.array_equal(Annotated.norms(ds)["l1_density"], moving_analysis.norms(ds)["l1_density"])
    assert Annotated._analysis_function("extra") is Annotated.analysis.extra


def test_an_override_of_one_fields_boundary_drops_and_is_named(monkeypatch):
    # a fixed case of several fields has [boundary.FIELD.SIDE]; only [boundary.SIDE] was among the
    # model's sections, so --set boundary.temperature.left.name=... kept the file's other
    # parameters (refused for them) and left the title as it was
    from test_fixed_interface import TWO, TwoFields, _doc

    from sph1d.fixed import physics

    monkeypatch.setattr(physics.registry, "_entries", dict(physics.registry._entries))
    physics.registry.register("two_fields", TwoFields)
    with pytest.warns(DroppedParameterWarning, match=r"boundary.temperature.left.gradient = 0.0"):
        case = sph1d.load_case(
            _doc("two_fields", TWO), ["boundary.temperature.left.name=antisymmetric_ghost"]
        )
    assert type(case.boundaries_of("temperature")[0]).registered_name == "antisymmetric_ghost"
    assert case.title.endswith("[--set boundary.temperature.left.name=antisymmetric_ghost]")
