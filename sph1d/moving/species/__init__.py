"""Several species in one case: their own moving-particle systems, coupled by interactions.

* :mod:`~sph1d.moving.species.model` -- the ``species`` model of the case files
  (``[species.NAME]``, ``[interaction.NAME]``, ``[exact]``) and its result layout;
* :mod:`~sph1d.moving.species.interactions` -- what one species does to another
  (``linear_drag``), and their registry;
* :mod:`~sph1d.moving.species.loop` -- one time loop for all species, the
  interactions split around each step;
* :mod:`~sph1d.moving.species.solutions` -- exact solutions of coupled cases;
* :mod:`~sph1d.moving.species.analysis`, :mod:`~sph1d.moving.species.plotting` --
  each species' part of a result, read by its own model.
"""

from . import interactions, model, solutions  # noqa: F401  (they register)
