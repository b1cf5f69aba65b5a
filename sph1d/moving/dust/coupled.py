"""The two-fluid dust tests' exact solutions as ``[exact]`` of a species case (:mod:`sph1d.moving.species`).

Each reads its parameters from the case itself, so a case whose species or
drag do not match the solution is refused before it runs rather than
compared with the wrong curve: one ``linear_drag`` coupling a gas with the
``isothermal`` equation of state (its ``cs``) to a ``pressureless`` dust (its
``coefficient`` K), and the two species' problems:

* ``dustybox``: both ``uniform``; :func:`sph1d.moving.dust.exact.dustybox`;
* ``dustywave``: both ``sine_wave`` with one amplitude, both velocity
  amplitudes equal to it and one wavelength on the tube;
  :func:`sph1d.moving.dust.exact.dustywave` (the linear 4x4 mode);
* ``dustyshock``: both ``jump`` at rest with one interface and the same
  dust-to-gas ratio on both sides; :func:`sph1d.moving.dust.exact.dustyshock`
  (the strong-drag limit: the mixture's isothermal Riemann problem).

The gas's pressure and internal energy follow from its density
(``p = cs**2 rho``, ``u = 0``); the dust has neither.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import attrs
import numpy as np

from ..gas import states
from ..gas.eos import Isothermal, Pressureless
from ..species.interactions import LinearDrag
from ..species.solutions import Solution, register
from . import exact as dust_exact


def _pair(model: Any) -> tuple[str, str, Any, Any, LinearDrag] | str:
    """``(gas name, dust name, gas case, dust case, drag)`` of the case's one drag, or why there is none."""
    drags = [c for c in model.couplings if isinstance(c.interaction, LinearDrag)]
    if len(model.species) != 2 or len(drags) != 1 or len(model.couplings) != 1:
        return (
            "it describes two species, a gas and a dust, coupled by one linear_drag interaction and"
            " nothing else"
        )
    c = drags[0]
    gas, dust = model.species[c.first].model, model.species[c.second].model
    if not isinstance(getattr(gas.physics, "eos", None), Isothermal):
        return "the gas (the first of the drag's between) must have [eos] name = 'isothermal'"
    if not isinstance(getattr(dust.physics, "eos", None), Pressureless):
        return "the dust (the second of the drag's between) must have [eos] name = 'pressureless'"
    return model.names[c.first], model.names[c.second], gas, dust, c.interaction


def _fields(model: Any, gas_name: str, name: str, rho: np.ndarray, v: np.ndarray) -> dict[str, np.ndarray]:
    """A species' exact fields: density and velocity, and the gas's pressure ``cs**2 rho``.

    Neither the isothermal gas's carried internal energy nor the dust's zero
    pressure is a field of the solution, so neither gets an exact one.
    """
    out = {"density": np.asarray(rho, dtype=float), "velocity": np.asarray(v, dtype=float)}
    if name == gas_name:
        eos = model.member(name).physics.eos
        out["pressure"] = np.asarray(eos.pressure(out["density"], 0.0), dtype=float)
    return out


@attrs.frozen
class _DustSolution(Solution):
    """Shared reading of the case: the gas, the dust and their drag."""

    PROBLEM: ClassVar[type] = states.Uniform

    def parts(self, model: Any) -> tuple[str, str, Any, Any, LinearDrag]:
        found = _pair(model)
        assert not isinstance(found, str), found
        return found

    def refusal(self, model: Any) -> str | None:
        found = _pair(model)
        if isinstance(found, str):
            return found
        _, _, gas, dust, _ = found
        for who, case in (("gas", gas), ("dust", dust)):
            problem = case.physics.problem
            if not isinstance(problem, self.PROBLEM):
                wanted = getattr(self.PROBLEM, "registered_name", self.PROBLEM.__name__)
                return f"the {who}'s [problem] must be {wanted!r} (it is {type(problem).registered_name!r})"
        return self.mismatch(gas.physics.problem, dust.physics.problem, model)

    def mismatch(self, gas: Any, dust: Any, model: Any) -> str | None:
        return None


@register("dustybox")
@attrs.frozen
class DustyBox(_DustSolution):
    """Uniform gas and dust at different velocities: the difference decays as ``exp(-t / t_s)``."""

    references: ClassVar[str] = "Laibe G. & Price D.J. 2011, MNRAS 418:1491"

    PROBLEM: ClassVar[type] = states.Uniform

    def exact(self, model, name, x, t):
        gas_name, _, gas, dust, drag = self.parts(model)
        g, d = gas.physics.problem, dust.physics.problem
        v_g, v_d = dust_exact.dustybox(
            t, rho_g=g.density, rho_d=d.density, K=drag.coefficient, v_g0=g.velocity, v_d0=d.velocity
        )
        rho, v = (g.density, v_g) if name == gas_name else (d.density, v_d)
        return _fields(model, gas_name, name, np.full(np.shape(x), rho), np.full(np.shape(x), v))


@register("dustywave")
@attrs.frozen
class DustyWave(_DustSolution):
    """A linear sound wave in gas and dust, damped and dispersed by the drag (Laibe & Price 2011)."""

    references: ClassVar[str] = "Laibe G. & Price D.J. 2011, MNRAS 418:1491"

    PROBLEM: ClassVar[type] = states.SineWave

    def mismatch(self, gas, dust, model):
        a = gas.amplitude
        if gas.waves != 1 or dust.waves != 1:
            return "both species must have one wavelength on the tube (waves = 1)"
        if not (dust.amplitude == a and gas.velocity == a and dust.velocity == a):
            return (
                "the dustywave starts both species with one amplitude A: amplitude = velocity = A for the"
                f" gas and the dust (the gas has {gas.amplitude!r}, {gas.velocity!r}; the dust"
                f" {dust.amplitude!r}, {dust.velocity!r})"
            )
        if gas.phase != 0.0 or dust.phase != 0.0:
            return "both species must start with phase = 0"
        if not abs(a) <= 1e-2:
            return f"amplitude = {a!r}: the solution is the linear one, which needs |A| <= 1e-2"
        return None

    def exact(self, model, name, x, t):
        gas_name, _, gas, dust, drag = self.parts(model)
        g, d = gas.physics.problem, dust.physics.problem
        sol = dust_exact.dustywave(
            x, t, rho_g0=g.density, rho_d0=d.density, cs=gas.physics.eos.cs, K=drag.coefficient,
            amplitude=g.amplitude, left=model.x_left, length=model.x_right - model.x_left,
        )  # fmt: skip
        which = "gas" if name == gas_name else "dust"
        return _fields(model, gas_name, name, sol[f"{which}_density"], sol[f"{which}_velocity"])


#: the dustyshock's largest stopping time, as a fraction of the first output time (by 10 t_s the
#: velocity difference has decayed to 5e-5 of its start)
STRONG = 0.1


@register("dustyshock")
@attrs.frozen
class DustyShock(_DustSolution):
    """A shock tube in gas and dust; the strong-drag limit: the mixture's isothermal Riemann problem."""

    references: ClassVar[str] = "Laibe G. & Price D.J. 2012, MNRAS 420:2345"

    PROBLEM: ClassVar[type] = states.Jump

    def mismatch(self, gas, dust, model):
        if gas.interface != dust.interface:
            return f"both species must jump at one interface (gas {gas.interface!r}, dust {dust.interface!r})"
        if any(
            v != 0.0 for v in (gas.left_velocity, gas.right_velocity, dust.left_velocity, dust.right_velocity)
        ):
            return "both species must start at rest (the solution is that of states at rest)"
        ratio_l = dust.left_density / gas.left_density
        ratio_r = dust.right_density / gas.right_density
        if not math.isclose(ratio_l, ratio_r, rel_tol=1e-12):
            return (
                f"the dust-to-gas ratio must be the same on both sides (left {ratio_l:g}, right {ratio_r:g})"
            )
        # the strong-drag limit: at a weak drag the two fluids cross and the mixture's Riemann problem
        # is not what they do, so an error against it would not be the scheme's error
        k = self.parts(model)[4].coefficient
        t_s = max(
            (g * d / (k * (g + d)) if k > 0 else math.inf)
            for g, d in ((gas.left_density, dust.left_density), (gas.right_density, dust.right_density))
        )
        positive = [float(t) for t in model.times if t > 0]
        first = min(positive) if positive else math.inf
        if not t_s <= STRONG * first:
            return (
                f"it is the strong-drag limit, and the stopping time t_s = rho_g rho_d / (K (rho_g + rho_d))"
                f" = {t_s:.3g} s at coefficient K = {k:g} is not below {STRONG:g} of the first output time"
                f" {first:g} s; raise the drag's coefficient, or drop [exact]"
            )
        return None

    def exact(self, model, name, x, t):
        gas_name, _, gas, dust, _ = self.parts(model)
        g, d = gas.physics.problem, dust.physics.problem
        sol = dust_exact.dustyshock(
            x, t, rho_left=g.left_density, rho_right=g.right_density,
            dust_to_gas=d.left_density / g.left_density, cs=gas.physics.eos.cs, x0=g.interface,
        )  # fmt: skip
        which = "gas" if name == gas_name else "dust"
        return _fields(model, gas_name, name, sol[f"{which}_density"], sol[f"{which}_velocity"])
