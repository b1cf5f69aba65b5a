"""The declarative case schema (sph1d.schema): sections declared once, read and written from it."""

from __future__ import annotations

from typing import Any, ClassVar

import attrs
import pytest

import sph1d
from sph1d import kernels
from sph1d.case import Reader
from sph1d.casefile import bundled_cases
from sph1d.errors import CaseError
from sph1d.fixed import corrections
from sph1d.fixed.model import FixedModel
from sph1d.model import registry as models
from sph1d.moving import density as density_mod
from sph1d.moving.gas.physics import GasPhysics
from sph1d.moving.model import MovingModel
from sph1d.moving.physics import MovingPhysics
from sph1d.moving.shallow_water.physics import ShallowWaterPhysics
from sph1d.schema import Derived, Schema, Section, Table, plain


@pytest.mark.parametrize("name", sorted(bundled_cases()))
def test_every_bundled_case_writes_a_document_that_reads_back_to_itself(name):
    """The document derived from the schema re-runs as the same case: same sections, same components."""
    case = sph1d.load_case(name)
    doc = case.document()
    again = sph1d.load_case(doc, source=name)
    assert again.document() == doc
    assert list(again.components()) == list(case.components())
    assert [type(c) for c in again.components().values()] == [type(c) for c in case.components().values()]


def test_the_models_components_for_set_are_derived_from_their_schemas():
    for cls in (FixedModel, MovingModel, models.get("gas"), models.get("shallow_water")):
        for section in cls.SCHEMA.sections:
            assert cls.COMPONENTS[section.key][0] is section.registry
    for physics in (GasPhysics, ShallowWaterPhysics):
        keys = [s.key for s in physics.SCHEMA.sections]
        assert list(physics.SECTIONS) == keys
        assert list(physics.COMPONENTS) == keys
        assert models.get("gas" if physics is GasPhysics else "shallow_water").COMPONENTS.keys() >= set(keys)


RD = Reader("case.toml")


def test_a_section_with_a_default_is_read_when_absent_and_a_required_one_is_refused():
    dens = Section("density", density_mod.registry, default="summation")
    assert type(dens.read(RD, {})).registered_name == "summation"
    assert type(dens.read(RD, {"density": {}})).registered_name == "summation"
    assert dens.read(RD, {"density": {"name": "summation", "eta": 1.5}}).eta == 1.5
    kern = Section("kernel", kernels.registry, skip=("h",))
    with pytest.raises(CaseError, match=r"case.toml: missing section \[kernel\]"):
        kern.read(RD, {}, h=0.1)
    with pytest.raises(CaseError, match=r"\[kernel\]: missing key 'name'; registered: .*cubic"):
        kern.read(RD, {"kernel": {}}, h=0.1)
    with pytest.raises(CaseError, match=r"\[kernel\]: expected a table with a 'name', got 3"):
        kern.read(RD, {"kernel": 3}, h=0.1)
    left = Section("boundary.left", density_mod.registry)
    with pytest.raises(CaseError, match=r"\[boundary.left\]: missing section"):
        left.read(RD, {"boundary": {}})


def test_a_short_section_is_a_bare_name_both_ways():
    corr = Section("laplacian.correction", corrections.registry, "correction", default="none", short=True)
    assert corr.where == "[laplacian] correction"
    got = corr.read(RD, {"laplacian": {"name": "brookshaw", "correction": "kernel_gradient"}})
    assert type(got).registered_name == "kernel_gradient"

    @attrs.frozen
    class Holder:
        correction: Any

    assert corr.write(Holder(got)) == "kernel_gradient"
    with pytest.raises(CaseError, match=r"\[laplacian\] correction: unknown correction 'nope'"):
        corr.read(RD, {"laplacian": {"correction": "nope"}})


def test_a_schema_writes_nested_sections_tables_and_derived_ones_in_order():
    @attrs.frozen
    class Holder:
        left: Any
        right: Any
        kernel: Any
        times: Any = (0.0, 0.5)
        extra: Any = None

        def _note(self) -> Any:
            return None  # left out of the document

    schema = Schema(
        (
            Table("output", {"time": "times", "maybe": "extra"}, optional=("maybe",)),
            Section("kernel", kernels.registry, skip=("h",)),
            Section("boundary.left", density_mod.registry, "left"),
            Section("boundary.right", density_mod.registry, "right", include=lambda h: False),
            Derived("note", "_note"),
        )
    )
    cubic = kernels.registry.create("cubic", h=0.1)
    dens = density_mod.registry.create("summation")
    doc = schema.document(Holder(dens, dens, cubic))
    assert list(doc) == ["output", "kernel", "boundary"]
    assert doc["output"] == {"time": [0.0, 0.5]}
    assert doc["kernel"] == {"name": "cubic"}
    assert list(doc["boundary"]) == ["left"]
    # provenance keeps every component, written or not
    assert list(schema.components(Holder(dens, dens, cubic))) == ["kernel", "boundary_left", "boundary_right"]


def test_plain_values_are_what_toml_holds():
    import numpy as np

    assert plain(np.array([1.0, 2.0])) == [1.0, 2.0]
    assert plain((np.float64(1.5), 2)) == [1.5, 2]
    assert type(plain(np.int64(3))) is int


def test_a_physics_that_declares_a_schema_gets_its_sections_document_and_components():
    @attrs.frozen
    class Mixed(MovingPhysics):
        kernel_shape: Any
        SCHEMA: ClassVar[Schema] = Schema(
            (Section("shape", kernels.registry, "kernel_shape", default="quintic", skip=("h",)),)
        )

    assert Mixed.SECTIONS == ("shape",)
    assert {"shape": (kernels.registry, ())} == Mixed.COMPONENTS
    shape = Mixed.SCHEMA.read(RD, {}, "shape", h=1.0)
    ph = Mixed(shape)
    assert ph.document() == {"shape": {"name": "quintic"}}
    assert ph.components() == {"shape": shape}
