"""The generic registry: registration, creation by name, and its error messages."""

from __future__ import annotations

import attrs
import pytest

from sph1d import registry
from sph1d.errors import ParameterError, UnknownComponentError
from sph1d.registry import Registry, parameter_names, parameters


@pytest.fixture(autouse=True)
def _own_registries(monkeypatch):
    """The registries made here stay out of sph1d's own list (sph1d list would show them)."""
    monkeypatch.setattr(registry, "REGISTRIES", dict(registry.REGISTRIES))


@pytest.fixture
def reg():
    r = Registry("widget", "sph1d.test_widgets_no_such_group")

    @r.register("round_widget")
    @attrs.frozen
    class Round:
        """A round widget."""

        radius: float = 1.0

    @r.register("square_widget")
    @attrs.frozen
    class Square:
        side: float = attrs.field(default=1.0, converter=float)

        def __attrs_post_init__(self):
            if self.side <= 0:
                raise ValueError(f"side must be positive, got {self.side}")

    return r


def test_create_by_name_with_parameters(reg):
    w = reg.create("round_widget", radius=2.0)
    assert w.radius == 2.0
    assert type(w).registered_name == "round_widget"
    assert reg.names() == ["round_widget", "square_widget"]
    assert reg.entries()[0].origin == __name__


def test_create_accepts_class_and_instance(reg):
    cls = reg.get("round_widget")
    assert reg.create(cls, radius=3.0).radius == 3.0
    inst = cls(radius=4.0)
    assert reg.create(inst) is inst
    assert reg.create(inst, radius=5.0).radius == 5.0
    with pytest.raises(ParameterError, match="has no parameter 'bad'"):
        reg.create(inst, bad=1)


def test_unknown_name_lists_registered_and_suggests(reg):
    with pytest.raises(UnknownComponentError) as exc:
        reg.create("round_widgt")
    msg = str(exc.value)
    assert "unknown widget 'round_widgt'" in msg
    assert "registered: round_widget, square_widget" in msg
    assert "did you mean 'round_widget'?" in msg


def test_unknown_name_without_close_match(reg):
    with pytest.raises(UnknownComponentError, match=r"registered: round_widget, square_widget$"):
        reg.get("zzz")


def test_unknown_parameter_is_named(reg):
    with pytest.raises(ParameterError, match=r"has no parameter 'diameter'; its parameters are: radius"):
        reg.create("round_widget", diameter=1.0)


def test_bad_parameter_value_is_a_parameter_error(reg):
    with pytest.raises(ParameterError, match="side must be positive"):
        reg.create("square_widget", side=-1)
    with pytest.raises(ParameterError, match="square_widget"):
        reg.create("square_widget", side="wide")


def test_taken_name_needs_replace(reg):
    @attrs.frozen
    class Other:
        pass

    with pytest.raises(ValueError, match="taken"):
        reg.register("round_widget", Other)
    reg.register("round_widget", Other, replace=True)
    assert reg.get("round_widget") is Other


def test_names_must_be_identifiers(reg):
    with pytest.raises(ValueError, match="identifier"):
        reg.register("not a name", type("X", (), {}))


def test_parameters_round_trip(reg):
    w = reg.create("square_widget", side=2)
    assert parameter_names(type(w)) == ["side"]
    assert parameters(w) == {"side": 2.0}


def test_registry_refuses_a_class_of_the_wrong_kind():
    from sph1d.kernels import Kernel

    typed = Registry("typed widget", "sph1d.test_typed_widgets", base=Kernel)

    @attrs.frozen
    class NotAKernel:
        pass

    with pytest.raises(TypeError, match=r"is not a subclass of sph1d\.kernels\.Kernel"):
        typed.register("wrong", NotAKernel)
    assert "wrong" not in typed._entries


def test_alias_resolves_to_the_registered_name(reg):
    @attrs.frozen
    class Thing:
        pass

    reg.register("thing", Thing)
    reg.alias("old_thing", "thing")
    assert reg.get("old_thing") is Thing and "old_thing" in reg
    assert "thing" in reg.names() and "old_thing" not in reg.names()


def test_two_plugins_with_one_name_warn_and_the_first_is_kept(reg, monkeypatch):
    import importlib.metadata as md
    import sys
    import types

    from sph1d.registry import PluginWarning

    mod = types.ModuleType("fake_widget_plugins")

    @attrs.frozen
    class A:
        pass

    @attrs.frozen
    class B:
        pass

    mod.A, mod.B = A, B
    monkeypatch.setitem(sys.modules, "fake_widget_plugins", mod)
    eps = [
        md.EntryPoint("twin", "fake_widget_plugins:A", reg.group),
        md.EntryPoint("twin", "fake_widget_plugins:B", reg.group),
    ]
    monkeypatch.setattr(md, "entry_points", lambda group: eps if group == reg.group else [])
    with pytest.warns(PluginWarning, match="both register widget 'twin'"):
        assert reg.get("twin") is A
    reg.names()  # entry points are read once: no second warning
