"""The fixed-particle engine: particles that do not move, every SPH sum a sparse matrix built once.

Importing this package registers its components (it is the ``fixed`` entry of
the ``sph1d.bundles`` entry-point group):

* :mod:`~sph1d.fixed.stencil` -- real and ghost points, their pairs and kernel values;
* :mod:`~sph1d.fixed.laplacians`, :mod:`~sph1d.fixed.corrections` -- Laplacian operators and
  their corrections, as sparse matrices;
* :mod:`~sph1d.fixed.boundaries` -- ghost particles and the rules for their values;
* :mod:`~sph1d.fixed.operators` -- gradients, interpolation, the ghost rule composed into each operator;
* :mod:`~sph1d.fixed.physics`, :mod:`~sph1d.fixed.transport`, :mod:`~sph1d.fixed.exact` -- the PDEs
  (diffusion, advection-diffusion, Burgers) and their exact solutions;
* :mod:`~sph1d.fixed.assembly` -- ghosts, stencil and operator into the system ``A, b``;
* :mod:`~sph1d.fixed.model` -- the ``fixed`` model of the case files;
* :mod:`~sph1d.fixed.engine` -- the engine as the core sees it (:class:`sph1d.engine.Engine`): the
  boundary and physics registries it owns, the capabilities its systems declare;
* :mod:`~sph1d.fixed.analysis` -- errors, profiles, convergence orders of fixed-particle results.

Imports point one way: this package imports the core (``sph1d.*``), never the reverse.
"""

from . import boundaries, corrections, engine, laplacians, model, operators, physics, transport  # noqa: F401  (they register)
