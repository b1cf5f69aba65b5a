"""Gas dynamics on moving particles: one physics of the moving-particle engine.

Lagrangian SPH for the 1D Euler equations: pressure from an equation of
state, the symmetric grad-h momentum and energy equations of Price (2012)
with Monaghan's signal-velocity viscosity and Price's conductivity, shock
tubes and acoustic waves with their exact solutions. It provides the
physics (:class:`~sph1d.moving.gas.physics.GasPhysics`, a
:class:`~sph1d.moving.physics.MovingPhysics`) and the ``gas`` model; the
pairs, density, ghosts, integrators and analysis are the engine's
(:mod:`sph1d.moving`). One module per concern:

* :mod:`~sph1d.moving.gas.eos` -- equations of state (ideal gas, Tait);
* :mod:`~sph1d.moving.gas.forces` -- momentum and energy equations, viscosity, conductivity;
* :mod:`~sph1d.moving.gas.problems` -- initial conditions with exact solutions;
* :mod:`~sph1d.moving.gas.states` -- initial states of species whose exact solution is the coupled case's;
* :mod:`~sph1d.moving.gas.riemann` -- the exact Riemann solver (Toro ch. 4);
* :mod:`~sph1d.moving.gas.exact` -- the linear acoustic wave;
* :mod:`~sph1d.moving.gas.physics` -- the physics the engine evaluates;
* :mod:`~sph1d.moving.gas.model` -- the ``gas`` model of the case files;
* :mod:`~sph1d.moving.gas.individual` -- ``leapfrog_individual``, individual time steps for the gas.

Imports point one way: this package imports the engine and the core, and
neither imports it (the engine's package ``__init__`` registers it as part
of the ``moving`` bundle).
"""

# they register (individual: the leapfrog_individual integrator)
from . import (  # noqa: F401
    eos,
    forces,
    gsph,
    individual,
    model,
    physics,
    problems,
    schemes,
    solvers,
    states,
    suite,
    switches,
)
