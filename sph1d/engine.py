"""Engines as registered objects: each engine's name, the registries it owns, what its systems declare.

An engine puts physics on particles (``sph1d.fixed``: particles that do not
move; ``sph1d.moving``: particles that move with the flow). The core knows an
engine only as an :class:`Engine` that its bundle (entry-point group
``sph1d.bundles``) registers with :func:`register` when it is imported, so a
third engine is a plugin bundle that registers one more, with no core edit.

What an engine declares, and what the core asks of it:

* ``capabilities``: every capability its systems may declare
  (:data:`sph1d.system.CAPABILITIES`). An integrator serves the engine when its
  declared ``needs`` are among them: integrators are matched by their needs
  alone (:meth:`Engine.serves`).
* ``registries``: the registries it owns, by role (``"boundary"``,
  ``"physics"``). A component whose class declares an ``engine`` (a boundary
  treatment's base class does) serves the engine of that name; one that
  declares none serves the engines whose registries hold it, and every
  engine if none does (a kernel).
* ``label`` and ``particles``: how messages name it (``"fixed-particle"``,
  ``"fixed particles"``).

:func:`sph1d.case.for_engine` asks the engines which one a component serves,
and lists the components that fit the case's engine.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import attrs

from .registry import Registry, load_bundles

#: the registered engines, by name
_ENGINES: dict[str, Engine] = {}


def _names(capabilities: Iterable[str]) -> frozenset[str]:
    return frozenset(capabilities)


def _label(engine: Engine) -> str:
    return f"{engine.name}-particle"


def _particles(engine: Engine) -> str:
    return f"{engine.name} particles"


@attrs.frozen
class Engine:
    """An engine: its name, the capabilities its systems declare, the registries it owns.

    name: how the engine is named (``"fixed"``); capabilities: every capability its systems
    may declare; registries: the registries it owns, by role (``{"boundary": ..., "physics":
    ...}``); label, particles: its names in messages (default ``NAME-particle``, ``NAME
    particles``); described: descriptions of capabilities new to
    :data:`sph1d.system.CAPABILITIES`, added there when the engine registers.
    """

    name: str
    capabilities: frozenset[str] = attrs.field(converter=_names)
    registries: Mapping[str, Registry[Any]] = attrs.field(factory=dict)
    label: str = attrs.field(default=attrs.Factory(_label, takes_self=True))
    particles: str = attrs.field(default=attrs.Factory(_particles, takes_self=True))
    described: Mapping[str, str] = attrs.field(factory=dict)

    def registry(self, role: str) -> Registry[Any] | None:
        """The registry this engine owns for ``role`` (``"boundary"``), or None."""
        return self.registries.get(role)

    def holds(self, cls: type) -> bool:
        """Whether ``cls`` is registered in one of this engine's registries."""
        name = cls.__dict__.get("registered_name")
        return isinstance(name, str) and any(
            name in r and r.get(name) is cls for r in self.registries.values()
        )

    def serves(self, cls: type) -> bool:
        """Whether component class ``cls`` serves this engine.

        An integrator does when this engine's systems declare everything it
        ``needs``; a class that declares an ``engine`` (a boundary treatment)
        when it names this one. Any other serves the engines whose registries
        hold it (a physics, its engine's), and every engine when none does (a
        kernel).
        """
        from .boundaries import BoundaryTreatment
        from .integrators.base import Integrator, declared_needs

        if issubclass(cls, Integrator):
            return declared_needs(cls) <= self.capabilities
        if issubclass(cls, BoundaryTreatment) and cls.engine is not None:
            return cls.engine == self.name
        holders = [e for e in _ENGINES.values() if e.holds(cls)]
        return not holders or any(e is self for e in holders)


def register(engine: Engine, *, replace: bool = False) -> Engine:
    """Register ``engine`` (a bundle does, when it is imported); a taken name raises ValueError."""
    old = _ENGINES.get(engine.name)
    if old is not None and old is not engine and not replace:
        raise ValueError(f"engine name {engine.name!r} is taken (pass replace=True to override)")
    from .system import CAPABILITIES

    for capability, text in engine.described.items():
        CAPABILITIES.setdefault(capability, text)
    _ENGINES[engine.name] = engine
    return engine


def unregister(name: str) -> None:
    """Remove the engine ``name`` (for tests that register one of their own)."""
    _ENGINES.pop(name, None)


def engines() -> list[Engine]:
    """Every registered engine (the bundles imported first), sorted by name (messages do not depend on
    which bundle happened to be imported first)."""
    load_bundles()
    return [_ENGINES[name] for name in sorted(_ENGINES)]


def get(name: str) -> Engine:
    """The engine called ``name``; an unknown one raises KeyError naming those registered."""
    load_bundles()
    try:
        return _ENGINES[name]
    except KeyError:
        raise KeyError(
            f"unknown engine {name!r}; registered: {', '.join(sorted(_ENGINES)) or '(none)'}"
        ) from None


def serving(cls: type) -> list[Engine]:
    """The engines that component class ``cls`` serves."""
    return [e for e in engines() if e.serves(cls)]
