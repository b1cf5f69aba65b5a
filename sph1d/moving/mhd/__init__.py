"""Magnetohydrodynamics on moving particles (SPMHD, 1.5D and 1.75D): a physics of the moving engine.

Lagrangian SPMHD for the 1D ideal MHD equations (Price & Monaghan 2004a,b,
2005; Price 2012, J. Comput. Phys. 231:759): ``B_x`` constant, ``B_y``,
``B_z`` evolved as ``B / rho``, the conservative Maxwell-stress force with
Borve et al.'s (2001) tensile correction, the total energy conserved, the
gas's equation of state, viscosity and conductivity with the fast speed as
signal speed, and an artificial resistivity. One module per concern:

* :mod:`~sph1d.moving.mhd.dissipation` -- artificial resistivity (its registry);
* :mod:`~sph1d.moving.mhd.problems` -- the Alfven wave, Brio-Wu, their exact or reference solutions;
* :mod:`~sph1d.moving.mhd.physics` -- the physics the engine evaluates;
* :mod:`~sph1d.moving.mhd.model` -- the ``mhd`` model of the case files;
* :mod:`~sph1d.moving.mhd.hlld` and :mod:`~sph1d.moving.mhd.references` -- the finite-volume
  solver and the script that make the shipped reference solutions.

Imports point one way: this package imports the engine, the gas package's
components and the core; none of them imports it.
"""

from . import dissipation, model, physics, problems  # noqa: F401  (they register)
