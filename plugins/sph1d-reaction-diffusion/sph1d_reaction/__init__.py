"""An sph1d physics plugin: linear reaction-diffusion ``u_t = nu u_xx - k u`` with its exact solution.

The physics is registered by the entry point in this distribution's
``pyproject.toml`` (group ``sph1d.physics``, name ``reaction_diffusion``),
not by importing this package: sph1d imports
:mod:`sph1d_reaction.physics` only when a case (or ``sph1d list``) asks for a
physics it does not know.
"""

__version__ = "0.1.0"
