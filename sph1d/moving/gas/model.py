"""The ``gas`` model of the case files: the gas physics on the moving-particle engine.

Registered as ``[model] name = "gas"`` in :data:`sph1d.model.registry`, so
``sph1d run sod`` goes through the same :func:`sph1d.run`, results and
command line as every other case. The engine's sections are those of
:class:`~sph1d.moving.model.MovingModel` (domain, density, kernel,
boundaries, integrator, output); the physics adds

``[problem]``     initial conditions with an exact solution (riemann, acoustic_wave)
``[eos]``         equation of state (ideal_gas, tait)
``[viscosity]``   signal_velocity (alpha, beta) or none
``[conductivity]`` price (alpha_u) or none
"""

from __future__ import annotations

from typing import Any, ClassVar, cast

import attrs
import numpy as np

from ...model import register
from ..model import MovingModel
from . import eos as eos_mod
from . import forces, problems
from .physics import GasPhysics


@register("gas")
@attrs.frozen
class GasModel(MovingModel):
    """A Lagrangian gas-dynamics case: moving particles, an equation of state, an exact solution."""

    PHYSICS: ClassVar[type[GasPhysics]] = GasPhysics
    ORDER: ClassVar[tuple[str, ...]] = (
        "title", "description", "model", "domain", "problem", "eos", "density", "kernel", "scheme",
        "viscosity", "switch", "conductivity", "boundary", "integrator", "output",
    )  # fmt: skip

    # the physics' components, as the gas cases name them
    @property
    def gas(self) -> GasPhysics:
        """The physics, as the gas physics it is."""
        return cast(GasPhysics, self.physics)

    @property
    def problem(self) -> problems.Problem:
        return self.gas.posed

    @property
    def eos(self) -> eos_mod.Eos:
        return self.gas.eos

    @property
    def viscosity(self) -> forces.Viscosity:
        return self.gas.viscosity

    @property
    def conductivity(self) -> forces.Conductivity:
        return self.gas.conductivity

    def to_dataset(self, times: np.ndarray, states: list[dict[str, np.ndarray]]) -> Any:
        """The engine's result, with ``sph1d_energy_error``: ``(E(t_last) - E(0)) / |E(0)|``.

        ``E = sum m (v**2 / 2 + u)``, kinetic plus thermal, over the particles still in the tube
        (with an open end the energy that left with the outflow counts as a change); ``E(0)`` is
        the engine's ``sph1d_initial_energy``. A scheme that conserves energy (every bundled one
        between walls or on a periodic tube) keeps it at rounding level.
        """
        ds = super().to_dataset(times, states)
        e0 = float(ds.attrs["sph1d_initial_energy"])
        if times.size:
            m = ds["mass"].values
            v = ds["velocity"].values[-1]
            u = ds["internal_energy"].values[-1]
            e = float(np.nansum(m * (0.5 * v * v + u)))
            ds.attrs["sph1d_energy_error"] = (e - e0) / abs(e0) if e0 != 0 else e - e0
        return ds
