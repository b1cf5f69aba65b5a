"""Lagrangian (moving-particle) SPH gas dynamics in one dimension.

The particles move with the flow; density comes from the kernel sum (or the
continuity equation), pressure from an equation of state, and the momentum
and energy equations are the symmetric, grad-h corrected SPH forms of
Price (2012), with Monaghan's signal-velocity artificial viscosity and
Price's artificial conductivity. Shock tubes and acoustic waves are checked
against their exact solutions.

One module per concern:

* :mod:`~sph1d.moving.eos` -- equations of state (ideal gas, Tait);
* :mod:`~sph1d.moving.riemann` -- the exact Riemann solver (Toro ch. 4);
* :mod:`~sph1d.moving.exact` -- the linear acoustic wave;
* :mod:`~sph1d.moving.pairs` -- variable-h neighbour pairs and the tabulated kernel;
* :mod:`~sph1d.moving.density` -- summation density with h = eta m / rho, or continuity;
* :mod:`~sph1d.moving.forces` -- momentum and energy equations, viscosity, conductivity;
* :mod:`~sph1d.moving.boundaries` -- periodic images, reflecting walls, buffer particles;
* :mod:`~sph1d.moving.system` -- one evaluation of all rates, with ghosts;
* :mod:`~sph1d.moving.integrators` -- kick-drift-kick leapfrog and predictor-corrector;
* :mod:`~sph1d.moving.problems` -- initial conditions with exact solutions;
* :mod:`~sph1d.moving.model` -- the ``gas`` model of the case files;
* :mod:`~sph1d.moving.analysis` -- L1 norms, conservation totals, the error table.

Importing this package registers its components (it is the ``moving`` entry
of the ``sph1d.bundles`` entry-point group); it imports the core, never the
reverse, and nothing of the fixed-particle engine.
"""

from . import boundaries, density, integrators, model  # noqa: F401  (they register)
from .gas import eos, forces, problems  # noqa: F401
