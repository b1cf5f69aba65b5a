"""The base class of every boundary treatment, and the registry of the fixed-particle ones.

A boundary treatment acts at one end of the particle set. What it does
depends on the engine: on fixed particles it makes ghost particles whose
values are an affine map of the real ones (:mod:`sph1d.fixed.boundaries`);
on moving particles it makes images, walls or buffers
(:mod:`sph1d.moving.boundaries`). Each engine owns the registry of its own
(:class:`sph1d.engine.Engine` ``registries["boundary"]``): :data:`registry`
here is the fixed-particle engine's (entry-point group ``sph1d.boundaries``),
the moving engine has its own. Each engine's base class declares the engine
it serves in ``engine`` (a registered engine's name), so a case refuses a
treatment of another engine before anything runs, naming those that fit
(:func:`sph1d.case.for_engine`).
"""

from __future__ import annotations

from typing import ClassVar

from .registry import Registry


class BoundaryTreatment:
    """Base class of every boundary treatment; ``engine`` names the engine it serves.

    None (the default): the engine whose boundary registry it is registered in.
    """

    engine: ClassVar[str | None] = None
    #: set on each registered boundary class by :data:`registry`
    registered_name: ClassVar[str]


registry: Registry[BoundaryTreatment] = Registry(
    "boundary", "sph1d.boundaries", base=BoundaryTreatment, plural="boundaries"
)
register = registry.register
create = registry.create
names = registry.names
get = registry.get
