"""An sph1d moving-particle physics plugin: a linear elastic solid, ``sigma = E (rho_0 / rho - 1)``.

The physics is registered by the entry point in this distribution's
``pyproject.toml`` (group ``sph1d.moving_physics``, name ``elastic``), not by
importing this package: sph1d imports :mod:`sph1d_elastic.physics` only when
a case (or ``sph1d list``) asks for a moving physics it does not know.
"""

__version__ = "0.1.0"
