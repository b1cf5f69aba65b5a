"""The gas as a moving-particle physics: pressure, accelerations and energy rates on the engine's pairs.

:class:`GasPhysics` implements :class:`~sph1d.moving.physics.MovingPhysics`
for the 1D Euler equations: the particles carry a specific internal energy
``u`` (the one evolved field), the equation of state gives the pressure and
the sound speed (the signal speed of the time step) from the engine's summed
density and ``u``, and :func:`~sph1d.moving.gas.forces.gas_forces` gives the
momentum and energy equations with artificial viscosity and conductivity.
Its problem (:mod:`~sph1d.moving.gas.problems`) places the particles and
gives the exact solution. Everything else (pairs, density, ghosts, time
stepping, results) is the engine's.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from ...case import Reader
from ...errors import CaseError, ParameterError
from ...schema import Schema, Section
from ..physics import Field, Forces, Initial, Interactions, MovingPhysics, Particles, Placement
from . import crksph as crksph  # registers the scheme
from . import eos as eos_mod
from . import forces, gsph, problems, schemes, switches
from .geometry import CurvilinearForces, hoop, power, shell_mean


@attrs.frozen
class GasPhysics(MovingPhysics):
    """An ideal or barotropic gas: equation of state, a scheme, its dissipation, a problem.

    ``problem`` may be None for a physics that only evaluates rates (tests);
    a run needs one. ``scheme`` turns pressures into forces (grad-h SPH by
    default, or GSPH); ``switch`` makes the viscosity's alpha a per-particle
    evolved field (:class:`SwitchedGasPhysics`).
    """

    eos: eos_mod.Eos
    viscosity: forces.Viscosity
    conductivity: forces.Conductivity
    problem: problems.Problem | None = None
    scheme: schemes.Scheme = attrs.field(factory=schemes.StandardSPH)
    switch: switches.Switch = attrs.field(factory=switches.NoSwitch)
    #: ``[domain] geometry`` (set by the engine through :meth:`in_geometry`; x is the radius
    #: unless planar, and the density the engine sums is ``r**k rho``: :mod:`.geometry`)
    geometry: str = attrs.field(default="planar", kw_only=True)

    GEOMETRIES: ClassVar[tuple[str, ...]] = ("planar", "cylindrical", "spherical")

    FIELDS: ClassVar[Mapping[str, Field]] = {
        "density": Field("kg m-3", "density"),
        "velocity": Field("m s-1", "velocity"),
        "pressure": Field("Pa", "pressure"),
        "internal_energy": Field("J kg-1", "specific internal energy", "energy"),
    }
    DENSITY: ClassVar[str] = "density"
    EVOLVED: ClassVar[Mapping[str, str]] = {"u": "internal energy"}
    TOTALS: ClassVar[Mapping[str, tuple[str, str]]] = {"energy": ("E", "energy")}
    HINT: ClassVar[str] = (
        "reduce [integrator] cfl, or check [viscosity] alpha: too little lets particles cross at a"
        " shock, too much damps faster than the step can follow"
    )
    SCHEMA: ClassVar[Schema] = Schema(
        (
            Section("problem", problems.registry),
            Section("eos", eos_mod.registry),
            Section("scheme", schemes.registry, default="sph"),
            # no default of its own: the scheme's (from_document)
            Section("viscosity", forces.viscosities),
            Section("switch", switches.registry, default="none"),
            Section("conductivity", forces.conductivities, default="none"),
        )
    )

    #: whether the compiled loops compute this class's own formulas: a subclass that redefines
    #: derive (forces) without a derive_compiled (forces_compiled) of its own gets numpy's loops,
    #: never a wrong formula (set when the class is defined)
    COMPILED_DERIVE: ClassVar[bool] = True
    COMPILED_FORCES: ClassVar[bool] = True

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "derive" in vars(cls) and "derive_compiled" not in vars(cls):
            cls.COMPILED_DERIVE = False
        if "forces" in vars(cls) and "forces_compiled" not in vars(cls):
            cls.COMPILED_FORCES = False

    # -- the case ----------------------------------------------------------------------------
    @classmethod
    def from_document(cls, rd: Reader, doc: Mapping[str, Any], left: float, right: float) -> GasPhysics:
        read = cls.SCHEMA.read
        eos = read(rd, doc, "eos")
        prob = read(rd, doc, "problem")
        try:
            prob.check(eos, left, right, "[problem]")
        except (CaseError, ParameterError) as exc:  # the file's name first, as other physics give it
            raise type(exc)(f"{rd.source}: {exc}") from None
        scheme = read(rd, doc, "scheme")
        visc = read(rd, doc, "viscosity", default=scheme.default_viscosity)
        switch = read(rd, doc, "switch")
        cond = read(rd, doc, "conductivity")
        refusal = scheme.refuse(eos, visc, cond, switch)
        if refusal is not None:
            section, reason = refusal
            name = type(scheme).registered_name
            raise rd.fail(f"{section} with [scheme] name = {name!r}", reason)
        if switch.active:
            why = switch.check(visc.alpha)
            if why is not None:
                raise rd.fail("[switch]", why)
            return SwitchedGasPhysics(eos, visc, cond, prob, scheme, switch)
        return cls(eos, visc, cond, prob, scheme, switch)

    def check_domain(self, rd: Reader, left: float, right: float, periodic: bool) -> None:
        name = getattr(type(self.posed), "registered_name", type(self.posed).__name__)
        if self.posed.needs_periodic and not periodic:
            raise rd.fail(f"[problem] name = {name!r}", "needs periodic boundaries at both ends")
        if self.posed.forbids_periodic and periodic:
            raise rd.fail(
                f"[problem] name = {name!r}",
                "cannot be periodic (its two states would meet again at the ends); use reflecting_wall or"
                " buffer",
            )

    @property
    def k(self) -> int:
        """The power of the radius in a shell's area: 0 planar, 1 cylindrical, 2 spherical."""
        return power(self.geometry)

    @property
    def hint(self) -> str:
        """The scheme's advice to an unstable run, if it has its own (CRKSPH has no ``[viscosity]``)."""
        return self.scheme.hint or self.HINT

    def density_refusal(self, density: Any) -> str | None:
        """A scheme with a :attr:`~.schemes.Scheme.min_eta` takes no smaller ``eta``."""
        least = self.scheme.min_eta
        eta = getattr(density, "eta", None)
        if least is None or eta is None or not eta < least[0]:
            return None
        name = getattr(type(self.scheme), "registered_name", type(self.scheme).__name__)
        return f"[scheme] name = {name!r} needs eta >= {least[0]:g}: {least[1]}"

    def boundary_refusal(self, boundary: Any) -> str | None:
        """A scheme with a :attr:`~.schemes.Scheme.frozen_reason` takes no end with frozen particles."""
        from ..boundaries import MovingBoundary

        reason = self.scheme.frozen_reason
        if reason is None or type(boundary).frozen is MovingBoundary.frozen:
            return None
        name = getattr(type(self.scheme), "registered_name", type(self.scheme).__name__)
        return f"[scheme] name = {name!r} {reason}; use reflecting_wall or open"

    def geometry_refusal(self, geometry: str) -> str | None:
        """The curvilinear form is grad-h SPH without a switch, for a problem solved in that geometry."""
        if geometry == "planar":
            return self.posed.geometry_refusal(geometry)
        scheme = type(self.scheme)
        if scheme is not schemes.StandardSPH:
            return (
                f"[scheme] name = {getattr(scheme, 'registered_name', scheme.__name__)!r} is planar"
                f" ({scheme.planar_reason.format(geometry=geometry)}); use [scheme] name = 'sph'"
            )
        if isinstance(self.switch, switches.CullenDehnen):
            return (
                "[switch] name = 'cullen_dehnen' measures the rate of change of"
                f" div v from the planar pressure acceleration, without the {geometry} hoop term; use"
                " 'morris_monaghan' or 'none'"
            )
        return self.posed.geometry_refusal(geometry)

    def in_geometry(self, geometry: str) -> GasPhysics:
        return attrs.evolve(self, geometry=geometry)

    # -- initial state and exact solution ----------------------------------------------------
    @property
    def forces_use_velocity(self) -> bool:
        """Only an inviscid, non-conducting grad-h SPH gas has accelerations free of the velocities."""
        return not (
            isinstance(self.viscosity, forces.NoViscosity)
            and isinstance(self.conductivity, forces.NoConductivity)
            and type(self.scheme) is schemes.StandardSPH
        )

    @property
    def posed(self) -> problems.Problem:
        """The problem, which set-up and exact solutions need."""
        if self.problem is None:
            raise CaseError("the gas physics has no problem: set-up and exact solutions need one")
        return self.problem

    def place(self, left: float, right: float, n: int) -> Placement:
        """The problem's particles; off the plane each mass ``rho dr`` becomes its shell's ``rho r**k dr``."""
        placed = self.posed.place(left, right, n)
        if self.k == 0:
            return placed
        return Placement(placed.x, placed.m * shell_mean(placed.x, left, right, self.k))

    def initial(self, x: np.ndarray, left: float, right: float) -> Initial:
        v, u = self.posed.initial(x, self.eos, left, right)
        rho = self.posed.initial_density(x, self.eos, left, right)
        if self.k:
            rho = rho * x**self.k  # the engine sums r**k rho
        evolved = {"u": u}
        if "alpha" in self.EVOLVED:
            evolved["alpha"] = self.switch.initial(x.size, getattr(self.viscosity, "alpha", 1.0))
        return Initial(v, evolved, rho)

    def exact(self, x: np.ndarray, t: float, left: float, right: float) -> dict[str, np.ndarray] | None:
        return self.posed.exact_in(self.geometry, x, t, self.eos, left, right)

    def valid_until(self, left: float, right: float, reach: float) -> float:
        return self.posed.valid_until(left, right, self.eos, reach)

    def check_output(
        self,
        rd: Reader,
        times: np.ndarray,
        window: tuple[float, float],
        left: float,
        right: float,
        reach: float,
    ) -> None:
        why = self.posed.check_output(times, window, self.eos, left, right, reach)
        if why is not None:
            raise rd.fail(f"[output] time = {times.tolist()!r}, window = {list(window)!r}", why)

    def default_window(self, left: float, right: float) -> tuple[float, float]:
        return self.posed.default_window(left, right)

    # -- the rates -------------------------------------------------------------------------------
    def derive(self, rho: np.ndarray, evolved: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Pressure ``p`` and sound speed ``c`` (the signal speed) from the equation of state."""
        u = evolved["u"]
        return {"p": self.eos.pressure(rho, u), "c": self.eos.sound_speed(rho, u)}

    def derive_compiled(self, rho: np.ndarray, evolved: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """:meth:`derive` in one compiled loop for the ideal gas (the same operations); numpy otherwise."""
        # another equation of state, or a subclass with formulas of its own: numpy's loops
        if type(self.eos) is not eos_mod.IdealGas or not self.COMPILED_DERIVE:
            return self.derive(rho, evolved)
        from .compiled import ideal_gas

        p, c = ideal_gas(np.asarray(rho, dtype=float), np.asarray(evolved["u"], dtype=float), self.eos.gamma)
        return {"p": p, "c": c}

    def derive_at(
        self, x: np.ndarray, rho: np.ndarray, evolved: Mapping[str, np.ndarray], compiled: bool = False
    ) -> dict[str, np.ndarray]:
        """:meth:`derive`; off the plane from ``rho = sigma / r**k``, with ``P = r**k p`` for ``p``."""
        if self.k == 0:
            return super().derive_at(x, rho, evolved, compiled)
        rk = x**self.k
        out = super().derive_at(x, rho / rk, evolved, compiled)
        return {**out, "p": out["p"] * rk}

    def curvilinear(self, planar: Forces, particles: Particles) -> Forces:
        """The planar forces, plus the hoop terms off the plane (:class:`.geometry.CurvilinearForces`)."""
        if self.k == 0:
            return planar
        g = hoop(particles, self.k)
        return CurvilinearForces(planar.acceleration + g, planar, g)

    def forces(self, pairs: Interactions, particles: Particles) -> Forces:
        return self.curvilinear(self.scheme.forces(pairs, particles, self), particles)

    def forces_compiled(self, pairs: Interactions, particles: Particles) -> Forces:
        """:meth:`forces` in compiled loops (:mod:`sph1d.moving.gas.compiled`) for the components
        that have them; the numpy loops for any other."""
        from . import compiled

        # each formula has its own loops; a component without them (another solver or limiter, a
        # subclass that may change the formula) takes the numpy loops, never a wrong formula
        if not self.COMPILED_FORCES:
            return self.forces(pairs, particles)
        if type(self.scheme) is gsph.GSPH:
            from . import gsph_compiled

            if gsph_compiled.supported(self.scheme):
                return gsph_compiled.gsph_forces(pairs, particles, self.scheme, self.eos.gamma)  # type: ignore[attr-defined]
        elif type(self.scheme) is schemes.StandardSPH and compiled.supported(
            self.viscosity, self.conductivity
        ):
            if not self.switch.active:
                planar = compiled.gas_forces(pairs, particles, self.viscosity, self.conductivity)
                return self.curvilinear(planar, particles)
            if isinstance(self.viscosity, forces.SignalVelocityViscosity):
                switched = compiled.switched_gas_forces(
                    pairs, particles, self.viscosity, self.conductivity, self.switch
                )
                return self.curvilinear(switched, particles)
        return self.forces(pairs, particles)

    def invalid(self, evolved: Mapping[str, np.ndarray]) -> list[tuple[str, np.ndarray]]:
        u = evolved["u"]
        if self.eos.positive_energy and u.size and not u.min() > 0:  # a nan fails it too
            return [("the internal energy became negative", np.flatnonzero(~(u > 0)))]
        return []

    # -- results ---------------------------------------------------------------------------------
    def output(
        self, rho: np.ndarray, v: np.ndarray, evolved: Mapping[str, np.ndarray]
    ) -> dict[str, np.ndarray]:
        u = evolved["u"]
        return {"density": rho, "velocity": v, "pressure": self.eos.pressure(rho, u), "internal_energy": u}

    def output_at(
        self, x: np.ndarray, rho: np.ndarray, v: np.ndarray, evolved: Mapping[str, np.ndarray]
    ) -> dict[str, np.ndarray]:
        """The result fields; off the plane the density is ``sigma / r**k`` (the engine sums sigma)."""
        return super().output_at(x, rho if self.k == 0 else rho / x**self.k, v, evolved)

    @classmethod
    def totals(cls, m: Any, fields: Mapping[str, Any]) -> dict[str, Any]:
        """The total energy ``sum m (v**2 / 2 + u)``, per particle."""
        v, u = fields["velocity"], fields["internal_energy"]
        return {"energy": m * (0.5 * v * v + u)}


@attrs.frozen
class SwitchedGasPhysics(GasPhysics):
    """The gas with a viscosity switch: each particle's ``alpha`` is evolved beside ``u``."""

    EVOLVED: ClassVar[Mapping[str, str]] = {"u": "internal energy", "alpha": "viscosity coefficient alpha"}
