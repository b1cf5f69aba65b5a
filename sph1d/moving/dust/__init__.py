"""Dust and gas on moving particles (Laibe & Price 2011, 2012, 2014; Price & Laibe 2015).

* :mod:`~sph1d.moving.dust.exact` -- the exact solutions of the dust tests: the
  stopping time, dustybox, dustywave (the linear 4x4 mode), the strong-drag dustyshock;
* :mod:`~sph1d.moving.dust.coupled` -- those solutions as the ``[exact]`` of a two-fluid species
  case (a gas species and a dust species coupled by ``linear_drag``, :mod:`sph1d.moving.species`);
* :mod:`~sph1d.moving.dust.one_fluid` -- the one-fluid physics (full, and the terminal-velocity
  approximation), its problems, drag and viscosity;
* :mod:`~sph1d.moving.dust.one_fluid_model` -- the ``dust_one_fluid`` model.

Imports point one way: this package imports the engine and the core, and
neither imports it (the engine's package ``__init__`` registers it).
"""

from . import coupled, one_fluid, one_fluid_model  # noqa: F401  (they register)
