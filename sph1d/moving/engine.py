"""The moving-particle engine as the core sees it: its name, its registries, its systems' capability.

Registered with :func:`sph1d.engine.register` when the ``moving`` bundle is
imported. It owns its ends (:data:`sph1d.moving.boundaries.registry`,
entry-point group ``sph1d.moving_boundaries``) and its physics
(:data:`sph1d.moving.physics.registry`, ``sph1d.moving_physics``). Its systems
declare ``moving`` (:class:`~sph1d.moving.system.MovingSystem`), the one
capability its kick-drift integrators need, so a fixed-particle integrator
(which needs ``rhs``) does not serve it, and its integrators serve no
fixed-particle case.
"""

from __future__ import annotations

from ..engine import Engine, register
from . import boundaries, physics

ENGINE = register(
    Engine(
        "moving",
        frozenset({"moving"}),
        {"boundary": boundaries.registry, "physics": physics.registry},
        described={"moving": "moving particles (positions, velocities and thermodynamic fields)"},
    )
)
