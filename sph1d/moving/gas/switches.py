"""Viscosity switches: a per-particle ``alpha`` for the signal-velocity viscosity (``[switch]``).

With a switch, the viscosity of pair ``ab`` is ``Pi_ab`` of
:class:`~sph1d.moving.gas.forces.SignalVelocityViscosity` with its ``alpha``
replaced by ``(alpha_a + alpha_b) / 2``; the viscosity's own ``alpha`` is the
ceiling ``alpha_max``. Each particle's ``alpha`` is an evolved field (it is
advanced with the internal energy by the kick-drift integrators), so the
viscosity is strong in shocks and decays away from them: the rarefaction and
the smooth flow are no longer damped as if they were shocks. ``Pi_ab`` stays
symmetric in ``a, b``, so momentum and total energy are conserved to rounding
exactly as with a constant ``alpha``.

Velocity divergence ``div v = dv/dx`` from the normalised gradient
(:func:`~sph1d.moving.gas.gradients.normalised`, exact for a linear velocity).

``morris_monaghan`` (Morris & Monaghan 1997, J. Comput. Phys. 136:41; with the
source bounded by ``alpha_max`` as in Rosswog et al. 2000, A&A 360:171)::

    d alpha_a / dt = -(alpha_a - alpha_min) / tau_a + max(-div v_a, 0) (alpha_max - alpha_a),
    tau_a = h_a / (decay c_a),

parameters ``alpha_min`` (0.1), ``decay`` (0.1: ``alpha`` relaxes over about ten
sound-crossing times of ``h``), ``start`` (the value at t = 0; ``alpha_max`` if
not given, so that the initial discontinuity is met with full viscosity).

``cullen_dehnen`` (Cullen & Dehnen 2010, MNRAS 408:669): the shock indicator
is the rate of change of the divergence, ``A_a = max(-d(div v)/dt, 0)`` where
the flow converges (``div v_a < 0``; in a rarefaction fan ``d(div v)/dt < 0``
too, and the indicator must not fire there), and

    alpha_loc = alpha_max H_a**2 A_a / (H_a**2 A_a + c_a**2),   H_a = 2 h_a (the support radius),

    alpha_a -> max(alpha_a, alpha_loc) at once, then decays towards alpha_loc with
    tau_a = H_a / (2 decay c_a).

In 1D there is no shear, so their limiter ``xi`` is 1. ``d(div v)/dt`` is the
Lagrangian derivative ``d(dv/dx)/dt = da/dx - (dv/dx)**2`` (their eq. 9 in 1D),
with ``a`` the pressure acceleration of the same evaluation (the viscous part
is left out: it depends on the ``alpha`` being decided). The rise "at once" is
taken in the force (the viscosity uses ``max(alpha_a, alpha_loc)`` at every
evaluation) and in the stored ``alpha``, which follows ``alpha_loc`` upwards
over one ``h / c`` (a rate the time step resolves); parameters ``alpha_min``
(0, the floor), ``decay`` (0.05, their ``l``), ``start`` (``alpha_max`` if not given).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import attrs
import numpy as np

from ...registry import Registry
from ...validators import optional_float as _optional_float
from ..physics import Forces, Interactions, Particles
from .forces import Conductivity, GasForces, SignalVelocityViscosity, gas_forces
from .gradients import normalised

#: rate of the stored alpha rising to alpha_loc, in units of c / h (a rise over half an h / c)
RISE = 2.0

registry: Registry[Switch] = Registry(
    "viscosity switch", "sph1d.viscosity_switches", key="switch", plural="viscosity switches (gas model)"
)


def _fraction(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not (value >= 0 and math.isfinite(value)):
        raise ValueError(f"{attribute.name} must be a non-negative finite number, got {value!r}")


def _decay(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not (0 < value <= 1):
        raise ValueError(f"{attribute.name} must be in (0, 1], got {value!r} (0.05 to 0.2 is usual)")


@attrs.frozen
class Switch:
    """Base class: the initial ``alpha`` and, per evaluation, the effective ``alpha`` and its rate."""

    active: ClassVar[bool] = True

    def initial(self, n: int, alpha_max: float) -> np.ndarray:
        """``alpha`` of ``n`` particles at t = 0."""
        return np.full(n, alpha_max)

    def check(self, alpha_max: float) -> str | None:
        """Why these parameters cannot go with a viscosity of strength ``alpha_max`` (None if they can)."""
        return None

    def evaluate(
        self, pairs: Interactions, particles: Particles, alpha_max: float, pressure_acc: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(alpha_effective, d alpha / dt)`` of the real particles."""
        raise NotImplementedError


registry.base = Switch


@registry.register("none")
@attrs.frozen
class NoSwitch(Switch):
    """No switch: every pair has the viscosity's own alpha."""

    active: ClassVar[bool] = False


@attrs.frozen
class _Relaxing(Switch):
    """A switch whose alpha relaxes towards a floor or a local target: alpha_min, decay, start."""

    alpha_min: float = attrs.field(default=0.0, converter=float, validator=_fraction)
    decay: float = attrs.field(default=0.1, converter=float, validator=_decay)
    start: float | None = attrs.field(default=None, converter=_optional_float)

    def initial(self, n, alpha_max):
        return np.full(n, alpha_max if self.start is None else self.start)

    def check(self, alpha_max):
        if self.alpha_min > alpha_max:
            return f"alpha_min = {self.alpha_min!r} exceeds [viscosity] alpha = {alpha_max!r}, the maximum"
        if self.start is not None and not (0 <= self.start <= alpha_max):
            return f"start = {self.start!r} must lie in [0, [viscosity] alpha = {alpha_max!r}]"
        return None


@registry.register("morris_monaghan")
@attrs.frozen
class MorrisMonaghan(_Relaxing):
    """Morris & Monaghan (1997): alpha relaxes to alpha_min over h / (decay c), rises with -div v.

    alpha_min: floor (0.1); decay: 1 / (tau c / h) (0.1); start: alpha at t = 0 (the viscosity's alpha).
    """

    references: ClassVar[str] = "Morris J.P. & Monaghan J.J. 1997, J. Comput. Phys. 136:41"

    alpha_min: float = attrs.field(default=0.1, converter=float, validator=_fraction)

    def evaluate(self, pairs, particles, alpha_max, pressure_acc):
        n = pairs.n
        a = particles.evolved["alpha"][:n]
        c, h = particles.derived["c"][:n], particles.h[:n]
        divv = normalised(pairs, particles, particles.v)
        rate = -(a - self.alpha_min) * (self.decay * c / h) + np.maximum(-divv, 0.0) * (alpha_max - a)
        return a, rate


@registry.register("cullen_dehnen")
@attrs.frozen
class CullenDehnen(_Relaxing):
    """Cullen & Dehnen (2010): alpha_loc from -d(div v)/dt in converging flow; rise at once, slow decay.

    alpha_min: floor (0); decay: their l, tau = 2 h / (2 l c) (0.05); start: alpha at t = 0.
    """

    references: ClassVar[str] = "Cullen L. & Dehnen W. 2010, Mon. Not. R. Astron. Soc. 408:669"

    decay: float = attrs.field(default=0.05, converter=float, validator=_decay)

    def evaluate(self, pairs, particles, alpha_max, pressure_acc):
        n = pairs.n
        a = particles.evolved["alpha"][:n]
        c, h = particles.derived["c"][:n], particles.h[:n]
        divv = normalised(pairs, particles, particles.v)
        da = normalised(pairs, particles, particles.extend(pressure_acc, odd=True))
        indicator = np.where(divv < 0.0, np.maximum(-(da - divv * divv), 0.0), 0.0)
        big_h2 = 4.0 * h * h
        loc = alpha_max * big_h2 * indicator / (big_h2 * indicator + c * c)
        loc = np.maximum(loc, self.alpha_min)
        effective = np.maximum(a, loc)
        rate = np.where(a < loc, (loc - a) * (RISE * c / h), (loc - a) * (self.decay * c / h))
        return effective, rate


@attrs.frozen(eq=False)
class SwitchedForces(Forces):
    """The gas forces with a switched viscosity, and the rate of ``alpha`` beside that of ``u``."""

    inner: GasForces
    dalpha: np.ndarray

    def rates(self, pairs, d, div, weight=1.0, v=None):
        out = self.inner.rates(pairs, d, div, weight)
        out["alpha"] = weight * self.dalpha  # independent of the kick's velocities
        return out


def switched_forces(
    pairs: Interactions,
    particles: Particles,
    viscosity: SignalVelocityViscosity,
    conductivity: Conductivity,
    switch: Switch,
) -> SwitchedForces:
    """:func:`~sph1d.moving.gas.forces.gas_forces` with ``Pi_ab`` scaled by ``alphabar_ab / alpha_max``."""
    n = pairs.n
    rho, omega, p = particles.rho, particles.omega, particles.derived["p"]
    pressure_acc = pairs.antisymmetric(pairs.mg * (p / (omega * rho * rho))[pairs.i])
    effective, rate = switch.evaluate(pairs, particles, viscosity.alpha, pressure_acc)
    alpha_all = particles.extend(effective)
    ghosts = n + particles.ghost_source.size
    alpha_all[ghosts:] = particles.evolved["alpha"][ghosts:]  # buffer particles keep their own
    scale = (0.5 / viscosity.alpha) * (alpha_all[pairs.i] + alpha_all[pairs.j])
    inner = gas_forces(pairs, particles, viscosity, conductivity, scale)
    return SwitchedForces(inner.acceleration, inner, rate)
