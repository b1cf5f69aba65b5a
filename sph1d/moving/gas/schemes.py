"""Gas-dynamics schemes: how the particles' pressures become forces, and their registry (``[scheme]``).

A scheme turns the engine's pairs and the particles' pressures into
accelerations and energy rates (a :class:`~sph1d.moving.physics.Forces`). Three
are registered:

* ``sph`` (the default): the grad-h SPH equations of Price (2012) with an
  artificial viscosity, an optional viscosity switch and an artificial
  conductivity (:mod:`~sph1d.moving.gas.forces`, :mod:`~sph1d.moving.gas.switches`);
* ``gsph`` (:mod:`~sph1d.moving.gas.gsph`): Godunov SPH, where each pair's
  pressure is that of a Riemann problem between the two particles, and the
  dissipation is the Riemann solver's (no artificial viscosity or conductivity);
* ``crksph`` (:mod:`~sph1d.moving.gas.crksph`): conservative reproducing-kernel
  SPH with its own limited viscosity and the compatible energy update.

A scheme says which of the dissipation sections it accepts (:meth:`Scheme.refuse`),
so that a combination that would dissipate twice, or a Riemann solver on a gas
it was not written for, is refused when the case is read.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import attrs

from ...registry import Registry
from ..physics import Forces, Interactions, Particles
from . import forces as forces_mod

if TYPE_CHECKING:
    from .physics import GasPhysics

registry: Registry[Scheme] = Registry(
    "gas scheme", "sph1d.gas_schemes", key="scheme", plural="gas schemes (gas model)"
)


@attrs.frozen
class Scheme:
    """Base class: :meth:`forces` on the engine's pairs; :meth:`refuse` the components it cannot take."""

    #: the [viscosity] a case without that section gets
    default_viscosity: ClassVar[str] = "signal_velocity"
    #: why a scheme other than grad-h SPH runs in planar geometry only (``{geometry}``: the one refused)
    planar_reason: ClassVar[str] = "it has no curvilinear form"
    #: what an unstable run's message advises with this scheme (None: the gas's HINT)
    hint: ClassVar[str | None] = None
    #: why the scheme cannot take a buffer end's frozen particles (None: it can)
    frozen_reason: ClassVar[str | None] = None
    #: the smallest ``[density] eta`` (h in particle spacings) the scheme is stable at, and why (None: any)
    min_eta: ClassVar[tuple[float, str] | None] = None

    def refuse(self, eos: Any, viscosity: Any, conductivity: Any, switch: Any) -> tuple[str, str] | None:
        """``(section, reason)`` if this scheme cannot run with these components, else None."""
        return None

    def forces(self, pairs: Interactions, particles: Particles, gas: GasPhysics) -> Forces:
        raise NotImplementedError


registry.base = Scheme


@registry.register("sph")
@attrs.frozen
class StandardSPH(Scheme):
    """Grad-h SPH (Price 2012) with the case's artificial viscosity, switch and conductivity."""

    references: ClassVar[str] = "Price D.J. 2012, J. Comput. Phys. 231:759"

    def refuse(self, eos, viscosity, conductivity, switch):
        if switch.active and not isinstance(viscosity, forces_mod.SignalVelocityViscosity):
            return "[switch]", "a viscosity switch scales the signal_velocity viscosity; set [viscosity] name"
        if switch.active and not viscosity.alpha > 0:
            return "[switch]", "a switch lowers alpha from [viscosity] alpha, its maximum, which is 0 here"
        return None

    def forces(self, pairs, particles, gas):
        if gas.switch.active:
            from .switches import switched_forces

            return switched_forces(pairs, particles, gas.viscosity, gas.conductivity, gas.switch)
        return forces_mod.gas_forces(pairs, particles, gas.viscosity, gas.conductivity)
