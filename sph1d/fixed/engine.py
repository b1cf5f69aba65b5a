"""The fixed-particle engine as the core sees it: its name, its registries, its systems' capabilities.

Registered with :func:`sph1d.engine.register` when the ``fixed`` bundle is
imported. Its boundary treatments are the registry of :mod:`sph1d.boundaries`
(entry-point group ``sph1d.boundaries``, kept there for the plugins that add
to it), its physics :data:`sph1d.fixed.physics.registry`; an integrator serves
it when its ``needs`` are among the capabilities a fixed-particle system may
declare (:mod:`sph1d.fixed.assembly`).
"""

from __future__ import annotations

from .. import boundaries
from ..engine import Engine, register
from . import physics

ENGINE = register(
    Engine(
        "fixed",
        frozenset({"rhs", "linear", "jacobian", "step_limit", "real_spectrum"}),
        {"boundary": boundaries.registry, "physics": physics.registry},
    )
)
