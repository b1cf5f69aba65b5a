"""The boundary registry shared by every engine, and the base class of its components.

A boundary treatment acts at one end of the particle set. What it does
depends on the engine: on fixed particles it makes ghost particles whose
values are an affine map of the real ones (:mod:`sph1d.fixed.boundaries`);
on moving particles it makes images, walls or buffers
(:mod:`sph1d.moving.boundaries`). Each class declares the engine it serves in
``applies_to`` (``"fixed"`` or ``"moving"``), so a case refuses a treatment
of the other engine before anything runs, naming those that fit.
"""

from __future__ import annotations

from typing import ClassVar

from .registry import Registry


class BoundaryTreatment:
    """Base class of every boundary treatment; ``applies_to`` names its engine."""

    applies_to: ClassVar[str] = "fixed"
    #: set on each registered boundary class by :data:`registry`
    registered_name: ClassVar[str]


registry: Registry[BoundaryTreatment] = Registry(
    "boundary", "sph1d.boundaries", base=BoundaryTreatment, plural="boundaries"
)
register = registry.register
create = registry.create
names = registry.names
get = registry.get
