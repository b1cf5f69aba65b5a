"""The moving-particle (Lagrangian) engine, and the physics bundled with it (gas dynamics).

The particles move with the flow. The engine owns what every physics on
moving particles shares, one module per concern:

* :mod:`~sph1d.moving.pairs` -- variable-h neighbour pairs and the tabulated kernel;
* :mod:`~sph1d.moving.density` -- summation density with h = eta m / rho (Newton), or continuity;
* :mod:`~sph1d.moving.boundaries` -- periodic images, reflecting walls, buffer particles;
* :mod:`~sph1d.moving.physics` -- the :class:`~sph1d.moving.physics.MovingPhysics` interface
  (what a physics provides) and what the engine hands it;
* :mod:`~sph1d.moving.state` -- the state the integrators advance;
* :mod:`~sph1d.moving.system` -- one evaluation: ghosts, pairs, density, the physics' rates;
* :mod:`~sph1d.moving.integrators` -- kick-drift-kick leapfrog and predictor-corrector;
* :mod:`~sph1d.moving.model` -- :class:`~sph1d.moving.model.MovingModel`, the model
  interface for any moving physics;
* :mod:`~sph1d.moving.engine` -- the engine as the core sees it (:class:`sph1d.engine.Engine`):
  its boundary and physics registries, the capability ``moving`` its systems declare;
* :mod:`~sph1d.moving.analysis`, :mod:`~sph1d.moving.plotting` -- L1 norms,
  conservation totals, error tables, studies and figures over the physics' fields.

The physics: :mod:`sph1d.moving.gas` (the ``gas`` model: Sod, Toro's tests,
acoustic waves). Shallow water comes next, as another package beside it
(the :mod:`~sph1d.moving.physics` docstring says how it plugs in).

Importing this package registers the engine's components and the bundled
physics (it is the ``moving`` entry of the ``sph1d.bundles`` entry-point
group). Imports point one way: ``sph1d.moving.gas`` -> the engine modules ->
the core; no engine module imports a physics (only this ``__init__``
registers the bundled one), the core never imports this package, and
nothing here imports the fixed-particle engine.
"""

# the engine's components register, then the bundled physics registers the 'gas' model
from . import boundaries, density, dust, engine, gas, integrators, mhd, model, shallow_water, species  # noqa: F401
