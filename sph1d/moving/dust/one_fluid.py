"""Dust and gas as one fluid on one set of moving particles (Laibe & Price 2014a,b; Price & Laibe 2015).

**The mixture.** A particle carries a mass ``m`` of mixture (gas and dust), the
engine's summation density is the mixture's ``rho = rho_g + rho_d``, its
velocity is the barycentric one ``v = (rho_g v_g + rho_d v_d) / rho``, and it
carries the dust fraction ``eps = rho_d / rho`` (its dust mass is ``m eps``)
and, in the full formulation, the differential velocity ``dv = v_d - v_g``.
The gas is isothermal (``P = cs**2 rho_g = cs**2 (1 - eps) rho``), the dust
pressureless, the drag linear, of coefficient ``K``, with the stopping time
``t_s = eps (1 - eps) rho / K``. The one-fluid equations in 1D (Laibe & Price
2014a, MNRAS 440:2136, with ``d/dt`` the barycentric Lagrangian
derivative; rederived here from the two-fluid equations of
:mod:`~sph1d.moving.dust.exact`):

    d eps/dt = -(1/rho) d(eps (1 - eps) rho dv)/dx,
    dv/dt    = -(1/rho) dP/dx - (1/rho) d(eps (1 - eps) rho dv**2)/dx,
    d dv/dt  = -dv / t_s + (1/rho_g) dP/dx - dv dv/dx + 1/2 d((2 eps - 1) dv**2)/dx,

(``dv/dx`` in the third line is the derivative of the barycentric velocity),
with the gas and dust recovered as ``v_g = v - eps dv``, ``v_d = v + (1 - eps) dv``,
``rho_g = (1 - eps) rho``, ``rho_d = eps rho``.

**SPH, full formulation** (:class:`DustOneFluidPhysics`; in the manner of Laibe &
Price 2014b, MNRAS 440:2147, on the engine's grad-h pairs): with
``grad_a W_ab(h)`` the kernel gradient and ``Omega`` the grad-h factor,

    dv_a/dt    = -sum_b m_b [ S_a / (Omega_a rho_a**2) grad_a W_ab(h_a) + S_b / (Omega_b rho_b**2)
                              grad_a W_ab(h_b) + Pi_ab grad_a Wbar_ab ],   S = P + eps (1 - eps) rho dv**2,
    d eps_a/dt = -sum_b m_b [ F_a / (Omega_a rho_a**2) grad_a W_ab(h_a) + F_b / (Omega_b rho_b**2)
                              grad_a W_ab(h_b) ],                          F = eps (1 - eps) rho dv,

both antisymmetric in ``a, b``, so momentum and the dust mass ``sum m eps`` are
conserved to rounding; in the ``dv`` equation the pressure gradient is the pressure
part of the momentum sum divided by ``1 - eps_a`` (the same pair terms),
``dv/dx = -(1 / (Omega_a rho_a)) sum_b m_b (v_a - v_b) grad_a W_ab(h_a)`` and the
gradient of ``f = (2 eps - 1) dv**2`` is
``(1 / (Omega_a rho_a)) sum_b m_b (f_b - f_a) grad_a W_ab(h_a)``.
With the generic integrators the drag term ``-dv / t_s`` is explicit: their kicks
are those of the ODE ``y' = -y / t_s``, stable for ``dt < 2 t_s`` and accurate for
``dt << t_s``, so the model refuses a run whose step is above ``DRAG_LIMIT t_s``
(:data:`sph1d.moving.dust.one_fluid_model.DRAG_LIMIT`) and names the alternatives: the
integrator ``leapfrog_drag``
(:class:`~sph1d.moving.dust.one_fluid_model.DragLeapfrog`), whose kicks of ``dv``
integrate the drag exactly with the other terms held at the evaluation (an
exponential kick, which tends to the terminal velocity as ``t_s / dt -> 0``), or the
terminal-velocity approximation.

**Terminal-velocity approximation** (:class:`TerminalVelocityPhysics`, ``[drag]
formulation = "terminal_velocity"``; Price & Laibe 2015, MNRAS 451:813): for
``t_s`` short against the times the flow changes on, ``dv`` relaxes to
``dv = t_s (1/rho_g) dP/dx``, the ``dv**2`` terms are second order in ``t_s`` and
are dropped, and the dust fraction obeys a diffusion equation,

    d eps/dt = -(1/rho) d(eps t_s dP/dx)/dx,     dv/dt = -(1/rho) dP/dx,

discretised with the second-derivative (Brookshaw 1985) operator of Price & Laibe
2015, ``F_ab = dW/dr <= 0``, ``D = eps t_s``:

    d eps_a/dt = -(1/rho_a) sum_b (m_b / rho_b) (D_a + D_b) (P_a - P_b) Fbar_ab / |x_a - x_b|,

antisymmetric (the dust mass is conserved to rounding), with ``Fbar`` the average
of the kernel derivatives at ``h_a`` and ``h_b``. No drag term is left to set the
step; the diffusion's explicit limit ``dt < C h**2 / (eps t_s cs**2)`` is checked by
the model. ``dv`` is reported (never evolved) as the terminal velocity
``t_s (1 - eps)**-1 (1/rho) dP/dx`` from the same pressure sum.

**Signal speed.** The gas sound speed ``cs`` in the full formulation (the
decoupled gas's waves travel at it), the mixture's ``cs sqrt(1 - eps)`` in the
terminal-velocity approximation (the waves of a well-coupled mixture).

**Viscosity** (``[viscosity] name = "signal_velocity"``, for shocks): Monaghan's
signal-velocity form on the barycentric velocity,
``Pi_ab = -alpha vsig w_ab / rhobar_ab``, ``vsig = (c_a + c_b - beta w_ab) / 2``,
for approaching pairs only (``w_ab = (v_a - v_b) sign(x_a - x_b) < 0``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from ...case import Reader
from ...errors import CaseError
from ...registry import Registry
from ...schema import Schema, Section
from ...validators import finite as _finite
from ...validators import positive as _positive
from ...validators import squarable as _squarable
from ..physics import Field, Forces, Initial, Interactions, MovingPhysics, Particles, Placement
from . import exact as exact_mod

problems: Registry[Problem] = Registry(
    "one-fluid dust problem", "sph1d.dust_one_fluid_problems", key="dust_one_fluid_problem",
    plural="problems (dust_one_fluid model)",
)  # fmt: skip
drags: Registry[Drag] = Registry(
    "one-fluid drag", "sph1d.dust_one_fluid_drags", key="dust_one_fluid_drag",
    plural="drag laws (dust_one_fluid model)",
)  # fmt: skip
viscosities: Registry[Viscosity] = Registry(
    "one-fluid viscosity", "sph1d.dust_one_fluid_viscosities", key="dust_one_fluid_viscosity",
    plural="artificial viscosities (dust_one_fluid model)",
)  # fmt: skip

FORMULATIONS = ("full", "terminal_velocity")


def _non_negative(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not (value >= 0 and math.isfinite(value)):
        raise ValueError(f"{attribute.name} must be a non-negative finite number, got {value!r}")


def _fraction(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not (0.0 <= value < 1.0):
        raise ValueError(f"{attribute.name} must be a dust fraction in [0, 1), got {value!r}")


def _formulation(instance: Any, attribute: attrs.Attribute, value: str) -> None:
    if value not in FORMULATIONS:
        raise ValueError(f"formulation must be one of {', '.join(map(repr, FORMULATIONS))}, got {value!r}")


# -- the drag --------------------------------------------------------------------------------


@attrs.frozen
class Drag:
    """Base class: the stopping time ``t_s`` of the mixture, and which one-fluid formulation is solved."""

    formulation: str = attrs.field(default="full", validator=_formulation)

    def stopping_time(self, rho: np.ndarray, eps: np.ndarray) -> np.ndarray:
        raise NotImplementedError


drags.base = Drag


@drags.register("linear")
@attrs.frozen
class LinearDrag(Drag):
    """Linear drag, force density K (v_d - v_g) on the gas: t_s = eps (1 - eps) rho / K.

    coefficient: K (> 0); formulation: "full" (evolves v_d - v_g) or "terminal_velocity".
    """

    coefficient: float = attrs.field(default=1.0, converter=float, validator=_positive)

    @property
    def references(self) -> str:
        """The terminal-velocity approximation's source when it is used."""
        return "Price D.J. & Laibe G. 2015, MNRAS 451:813" if self.formulation == "terminal_velocity" else ""

    def stopping_time(self, rho: np.ndarray, eps: np.ndarray) -> np.ndarray:
        """``t_s = eps (1 - eps) rho / K`` (:func:`sph1d.moving.dust.exact.stopping_time` per particle)."""
        return eps * (1.0 - eps) * rho / self.coefficient


# -- the viscosity ---------------------------------------------------------------------------


@attrs.frozen
class Viscosity:
    """Base class: ``Pi_ab`` per pair from the approach speed, the signal speeds and the densities."""

    active: ClassVar[bool] = True

    def pi(self, pairs: Interactions, particles: Particles) -> np.ndarray:
        raise NotImplementedError


viscosities.base = Viscosity


@viscosities.register("signal_velocity")
@attrs.frozen
class SignalVelocity(Viscosity):
    """Monaghan's signal-velocity viscosity on the barycentric velocity: Pi = -alpha vsig w / rhobar.

    alpha: strength (1); beta: weight of the approach speed in vsig = (c_a + c_b - beta w) / 2 (2).
    """

    alpha: float = attrs.field(default=1.0, converter=float, validator=_non_negative)
    beta: float = attrs.field(default=2.0, converter=float, validator=_non_negative)

    def pi(self, pairs: Interactions, particles: Particles) -> np.ndarray:
        w = pairs.w_app
        rho = particles.rho
        vsig = 0.5 * (pairs.c_sum - self.beta * w)
        return -self.alpha * vsig * w * (2.0 / (rho[pairs.i] + rho[pairs.j]))


@viscosities.register("none")
@attrs.frozen
class NoViscosity(Viscosity):
    """No artificial viscosity (smooth flows)."""

    active: ClassVar[bool] = False

    def pi(self, pairs: Interactions, particles: Particles) -> np.ndarray:
        return np.zeros(pairs.i.size)


# -- the problems ----------------------------------------------------------------------------


@attrs.frozen
class Problem:
    """Base class: the mixture at t = 0, its particles and the exact solution (gas and dust fields)."""

    sound_speed: float = attrs.field(default=1.0, converter=float, validator=[_positive, _squarable])

    needs_periodic: ClassVar[bool] = False
    forbids_periodic: ClassVar[bool] = False

    def check(self, left: float, right: float, where: str) -> None:
        """Raise :class:`CaseError` if the problem cannot be set up in this tube."""

    def place(self, left: float, right: float, n: int) -> Placement:
        raise NotImplementedError

    def exact(self, x: np.ndarray, t: float, drag: Drag, left: float, right: float) -> dict[str, np.ndarray]:
        """The gas and dust densities and velocities (keys of :mod:`~sph1d.moving.dust.exact`)."""
        raise NotImplementedError

    def valid_until(self, left: float, right: float, reach: float) -> float:
        return math.inf

    def default_window(self, left: float, right: float) -> tuple[float, float]:
        return left, right


problems.base = Problem


def mixture(species: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The one-fluid fields (density, velocity, dust fraction, dv) from the gas and dust ones, and those."""
    rg, rd = species["gas_density"], species["dust_density"]
    vg, vd = species["gas_velocity"], species["dust_velocity"]
    rho = rg + rd
    return {
        "density": rho,
        "velocity": (rg * vg + rd * vd) / rho,
        "dust_fraction": rd / rho,
        "differential_velocity": vd - vg,
        **species,
    }


@problems.register("dustywave")
@attrs.frozen
class DustyWave(Problem):
    """A linear sound wave in a dusty gas (Laibe & Price 2011), periodic, one wavelength.

    gas_density, dust_density: rho_g0, rho_d0 (1, 1); amplitude: A (1e-4), v = A sin, rho = rho0 (1 + A sin);
    sound_speed: the isothermal gas's cs (1).
    """

    references: ClassVar[str] = "Laibe G. & Price D.J. 2011, MNRAS 418:1491"

    gas_density: float = attrs.field(default=1.0, converter=float, validator=_positive)
    dust_density: float = attrs.field(default=1.0, converter=float, validator=_positive)
    amplitude: float = attrs.field(default=1e-4, converter=float, validator=_positive)

    needs_periodic: ClassVar[bool] = True

    def check(self, left, right, where):
        if self.amplitude >= 0.01:
            raise CaseError(
                f"{where} amplitude = {self.amplitude!r}: the exact solution is linear; use an amplitude"
                " below 0.01 (1e-4: the neglected terms are 1e-8)"
            )

    def place(self, left, right, n):
        """Equal masses at the ``(k + 1/2) / n`` quantiles of ``rho0 (1 + A sin(k (x - left)))`` (Newton)."""
        length = right - left
        k = 2.0 * math.pi / length
        rho0 = self.gas_density + self.dust_density
        a = self.amplitude
        target = (np.arange(n) + 0.5) * (length / n)
        x = left + target
        for _ in range(50):
            step = ((x - left) - a / k * (np.cos(k * (x - left)) - 1.0) - target) / (
                1.0 + a * np.sin(k * (x - left))
            )
            x = x - step
            if np.abs(step).max() < 1e-15 * length:
                break
        return Placement(x, np.full(n, rho0 * length / n))

    def exact(self, x, t, drag, left, right):
        return exact_mod.dustywave(
            x, t, rho_g0=self.gas_density, rho_d0=self.dust_density, cs=self.sound_speed,
            K=drag.coefficient, amplitude=self.amplitude, left=left, length=right - left,
        )  # fmt: skip


@problems.register("dustyshock")
@attrs.frozen
class DustyShock(Problem):
    """A shock tube in a dusty gas at rest, against the strong-drag limit (the mixture's Riemann problem).

    left_gas_density, right_gas_density: rho_g either side (1, 0.125); dust_to_gas: rho_d / rho_g (1);
    interface: the initial jump (0); sound_speed: cs (1).
    """

    references: ClassVar[str] = "Laibe G. & Price D.J. 2012, MNRAS 420:2345"

    left_gas_density: float = attrs.field(default=1.0, converter=float, validator=_positive)
    right_gas_density: float = attrs.field(default=0.125, converter=float, validator=_positive)
    dust_to_gas: float = attrs.field(default=1.0, converter=float, validator=_positive)
    interface: float = attrs.field(default=0.0, converter=float, validator=_finite)

    forbids_periodic: ClassVar[bool] = True

    def check(self, left, right, where):
        if not left < self.interface < right:
            raise CaseError(f"{where} interface = {self.interface!r}: must lie inside ({left:g}, {right:g})")

    def place(self, left, right, n):
        """Two lattices of (nearly) equal masses, the particles shared in proportion to the two masses."""
        mix = 1.0 + self.dust_to_gas
        ml = mix * self.left_gas_density * (self.interface - left)
        mr = mix * self.right_gas_density * (right - self.interface)
        n_left = min(max(round(n * ml / (ml + mr)), 1), n - 1)
        n_right = n - n_left
        dl, dr = (self.interface - left) / n_left, (right - self.interface) / n_right
        x = np.concatenate(
            [left + (np.arange(n_left) + 0.5) * dl, self.interface + (np.arange(n_right) + 0.5) * dr]
        )
        return Placement(x, np.concatenate([np.full(n_left, ml / n_left), np.full(n_right, mr / n_right)]))

    def exact(self, x, t, drag, left, right):
        return exact_mod.dustyshock(
            x, t, rho_left=self.left_gas_density, rho_right=self.right_gas_density,
            dust_to_gas=self.dust_to_gas, cs=self.sound_speed, x0=self.interface,
        )  # fmt: skip

    def speeds(self) -> tuple[float, float]:
        """The mixture's fastest left- and right-running wave speeds (a rarefaction head, a shock)."""
        mix = 1.0 + self.dust_to_gas
        c = self.sound_speed / math.sqrt(mix)
        rl, rr = mix * self.left_gas_density, mix * self.right_gas_density
        r_s, _ = exact_mod.isothermal_star(rl, 0.0, rr, 0.0, c)
        left_speed = -c * math.sqrt(r_s / rl) if r_s > rl else -c
        right_speed = c * math.sqrt(r_s / rr) if r_s > rr else c
        return left_speed, right_speed

    def valid_until(self, left, right, reach):
        back, ahead = self.speeds()
        return min((self.interface - left - reach) / -back, (right - reach - self.interface) / ahead)

    def default_window(self, left, right):
        return left + 0.1 * (right - left), right - 0.1 * (right - left)


@problems.register("dustybox")
@attrs.frozen
class DustyBox(Problem):
    """A uniform mixture whose phases move apart, relaxing by drag (Laibe & Price 2011), periodic.

    density: the mixture's rho (2); dust_fraction: eps in [0, 1) (0.5); velocity: the barycentric v (0.5);
    differential_velocity: v_d - v_g at t = 0 (-1); sound_speed: cs (1).
    """

    density: float = attrs.field(default=2.0, converter=float, validator=_positive)
    dust_fraction: float = attrs.field(default=0.5, converter=float, validator=_fraction)
    velocity: float = attrs.field(default=0.5, converter=float, validator=_finite)
    differential_velocity: float = attrs.field(default=-1.0, converter=float, validator=_finite)

    needs_periodic: ClassVar[bool] = True

    def check(self, left, right, where):
        if not self.dust_fraction > 0.0:
            raise CaseError(f"{where} dust_fraction = 0.0: a dustybox needs dust (0 < eps < 1)")

    def place(self, left, right, n):
        dx = (right - left) / n
        return Placement(left + (np.arange(n) + 0.5) * dx, np.full(n, self.density * dx))

    def exact(self, x, t, drag, left, right):
        rho_d = self.dust_fraction * self.density
        rho_g = self.density - rho_d
        v_g0 = self.velocity - self.dust_fraction * self.differential_velocity
        v_d0 = self.velocity + (1.0 - self.dust_fraction) * self.differential_velocity
        v_g, v_d = exact_mod.dustybox(t, rho_g=rho_g, rho_d=rho_d, K=drag.coefficient, v_g0=v_g0, v_d0=v_d0)
        one = np.ones_like(np.asarray(x, dtype=float))
        return {
            "gas_density": rho_g * one, "gas_velocity": v_g * one,
            "dust_density": rho_d * one, "dust_velocity": v_d * one,
        }  # fmt: skip


# -- the physics -----------------------------------------------------------------------------


@attrs.frozen(eq=False)
class OneFluidForces(Forces):
    """The accelerations, the velocity-free rates, the factor of ``div`` in the ``dv`` rate, and ``dv``."""

    fixed: dict[str, np.ndarray] = attrs.field(factory=dict)
    #: ``dv_a / (Omega_a rho_a)``: the rate of ``dv`` has ``-dv dv/dx = factor * div``
    div_factor: np.ndarray | None = None
    #: the differential velocity at the evaluation (evolved, or the terminal velocity)
    dv: np.ndarray = attrs.field(factory=lambda: np.empty(0))
    #: the stopping times of the real particles at the evaluation
    ts: np.ndarray = attrs.field(factory=lambda: np.empty(0))

    def rates(
        self,
        pairs: Interactions,
        d: np.ndarray,
        div: np.ndarray,
        weight: float = 1.0,
        v: np.ndarray | None = None,
    ) -> dict[str, np.ndarray]:
        out = {k: weight * r for k, r in self.fixed.items()}
        if self.div_factor is not None:
            out["dv"] = out["dv"] + self.div_factor * div
        return out


@attrs.frozen
class DustOneFluidPhysics(MovingPhysics):
    """Gas and dust as one fluid: mixture density and velocity, dust fraction, v_d - v_g (full)."""

    problem: Problem
    drag: Drag
    viscosity: Viscosity

    FIELDS: ClassVar[Mapping[str, Field]] = {
        "density": Field("kg m-3", "mixture density"),
        "velocity": Field("m s-1", "barycentric velocity"),
        "dust_fraction": Field("1", "dust fraction", "eps"),
        "differential_velocity": Field("m s-1", "dust minus gas velocity", "dv"),
        "gas_density": Field("kg m-3", "gas density", "rho_g"),
        "gas_velocity": Field("m s-1", "gas velocity", "v_g"),
        "dust_density": Field("kg m-3", "dust density", "rho_d"),
        "dust_velocity": Field("m s-1", "dust velocity", "v_d"),
    }
    DENSITY: ClassVar[str] = "density"
    EVOLVED: ClassVar[Mapping[str, str]] = {"epsilon": "dust fraction", "dv": "differential velocity"}
    TOTALS: ClassVar[Mapping[str, tuple[str, str]]] = {"dust_mass": ("M_d", "dust mass")}
    HINT: ClassVar[str] = (
        "reduce [integrator] cfl, or check [viscosity]: too little lets particles cross at a shock"
    )
    SCHEMA: ClassVar[Schema] = Schema(
        (
            Section("problem", problems),
            Section("drag", drags),
            Section("viscosity", viscosities, default="none"),
        )
    )

    @property
    def cs(self) -> float:
        return self.problem.sound_speed

    # -- the case ----------------------------------------------------------------------------
    @classmethod
    def from_document(
        cls, rd: Reader, doc: Mapping[str, Any], left: float, right: float
    ) -> DustOneFluidPhysics:
        read = cls.SCHEMA.read
        prob, drag, visc = read(rd, doc, "problem"), read(rd, doc, "drag"), read(rd, doc, "viscosity")
        try:
            prob.check(left, right, "[problem]")
        except CaseError as exc:
            raise CaseError(f"{rd.source}: {exc}") from None
        physics = TerminalVelocityPhysics if drag.formulation == "terminal_velocity" else DustOneFluidPhysics
        return physics(prob, drag, visc)

    def check_domain(self, rd: Reader, left: float, right: float, periodic: bool) -> None:
        name = type(self.problem).registered_name  # type: ignore[attr-defined]
        if self.problem.needs_periodic and not periodic:
            raise rd.fail(f"[problem] name = {name!r}", "needs periodic boundaries at both ends")
        if self.problem.forbids_periodic and periodic:
            raise rd.fail(f"[problem] name = {name!r}", "cannot be periodic; use reflecting_wall ends")

    # -- initial state and exact solution ----------------------------------------------------
    def place(self, left: float, right: float, n: int) -> Placement:
        return self.problem.place(left, right, n)

    def initial(self, x: np.ndarray, left: float, right: float) -> Initial:
        one = mixture(self.problem.exact(x, 0.0, self.drag, left, right))
        evolved = {"epsilon": one["dust_fraction"]}
        if "dv" in self.EVOLVED:
            evolved["dv"] = one["differential_velocity"]
        return Initial(one["velocity"], evolved, one["density"])

    def exact(self, x: np.ndarray, t: float, left: float, right: float) -> dict[str, np.ndarray]:
        return mixture(self.problem.exact(x, t, self.drag, left, right))

    def valid_until(self, left: float, right: float, reach: float) -> float:
        return self.problem.valid_until(left, right, reach)

    def default_window(self, left: float, right: float) -> tuple[float, float]:
        return self.problem.default_window(left, right)

    # -- the rates -------------------------------------------------------------------------------
    def derive(self, rho: np.ndarray, evolved: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The gas pressure ``cs**2 (1 - eps) rho``, the stopping time and the signal speed ``cs``."""
        eps = evolved["epsilon"]
        return {
            "p": self.cs**2 * (1.0 - eps) * rho,
            "ts": self.drag.stopping_time(rho, eps),
            "c": np.full(rho.shape, self.cs),
        }

    def _pressure_pairs(self, pairs: Interactions, particles: Particles, coef: np.ndarray) -> np.ndarray:
        """``m_b grad_a W_ab(h_a) coef_a`` plus the viscosity's half of ``Pi_ab grad_a Wbar_ab`` per pair."""
        a_pair = pairs.mg * coef[pairs.i]
        if self.viscosity.active:
            a_pair = a_pair + pairs.mg * (0.5 * self.viscosity.pi(pairs, particles))
        return a_pair

    def forces(self, pairs: Interactions, particles: Particles) -> Forces:
        """The accelerations and the rates of ``eps`` and ``dv`` of the module docstring."""
        n = pairs.n
        rho, omega = particles.rho, particles.omega
        eps, dv = particles.evolved["epsilon"], particles.evolved["dv"]
        # dv is a velocity: a wall's images take it reflected (the engine copies evolved fields as is)
        src = particles.ghost_source
        dv = np.concatenate([dv[:n], particles.ghost_sign * dv[src], dv[n + src.size :]])
        p = particles.derived["p"]
        inv = 1.0 / (omega * rho * rho)
        share = eps * (1.0 - eps) * rho
        acc = pairs.antisymmetric(self._pressure_pairs(pairs, particles, (p + share * dv * dv) * inv))
        grad_p = -pairs.antisymmetric(pairs.mg * (p * inv)[pairs.i])  # (1/rho) dP/dx
        deps = pairs.antisymmetric(pairs.mg * (share * dv * inv)[pairs.i])
        f = (2.0 * eps - 1.0) * dv * dv
        orho = (omega * rho)[:n]
        grad_f = pairs.onto_targets(pairs.mg * (f[pairs.j] - f[pairs.i])) / orho
        e, d = eps[:n], dv[:n]
        ts = particles.derived["ts"][:n]
        ddv = -d / ts + grad_p / (1.0 - e) + 0.5 * grad_f
        return OneFluidForces(acc, {"epsilon": deps, "dv": ddv}, d / orho, d.copy(), ts.copy())

    def invalid(self, evolved: Mapping[str, np.ndarray]) -> list[tuple[str, np.ndarray]]:
        eps = evolved["epsilon"]
        bad = ~((eps >= 0.0) & (eps < 1.0))  # nan too
        if bad.any():
            return [("the dust fraction left [0, 1)", np.flatnonzero(bad))]
        return []

    # -- results ---------------------------------------------------------------------------------
    def species(
        self, rho: np.ndarray, v: np.ndarray, eps: np.ndarray, dv: np.ndarray
    ) -> dict[str, np.ndarray]:
        """Gas and dust densities and velocities: ``rho_g = (1 - eps) rho``, ``v_g = v - eps dv``, ..."""
        return {
            "gas_density": (1.0 - eps) * rho,
            "gas_velocity": v - eps * dv,
            "dust_density": eps * rho,
            "dust_velocity": v + (1.0 - eps) * dv,
        }

    def output(
        self, rho: np.ndarray, v: np.ndarray, evolved: Mapping[str, np.ndarray]
    ) -> dict[str, np.ndarray]:
        """The mixture's fields; with ``dv`` evolved also the gas's and dust's (else the model adds them)."""
        eps = evolved["epsilon"]
        out = {"density": rho, "velocity": v, "dust_fraction": eps}
        if "dv" in evolved:
            out["differential_velocity"] = evolved["dv"]
            out.update(self.species(rho, v, eps, evolved["dv"]))
        return out

    @classmethod
    def totals(cls, m: Any, fields: Mapping[str, Any]) -> dict[str, Any]:
        """The dust mass ``sum m eps`` per particle."""
        return {"dust_mass": m * fields["dust_fraction"]}


@attrs.frozen
class TerminalVelocityPhysics(DustOneFluidPhysics):
    """Gas and dust as one fluid, terminal-velocity approximation: dv = t_s grad P / rho_g, not evolved."""

    EVOLVED: ClassVar[Mapping[str, str]] = {"epsilon": "dust fraction"}

    def derive(self, rho: np.ndarray, evolved: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The pressure, stopping time and the mixture's sound speed ``cs sqrt(1 - eps)``."""
        out = super().derive(rho, evolved)
        out["c"] = self.cs * np.sqrt(1.0 - evolved["epsilon"])
        return out

    def forces(self, pairs: Interactions, particles: Particles) -> Forces:
        """``dv/dt = -(1/rho) dP/dx`` and Price & Laibe's diffusion of ``eps`` (module docstring)."""
        n = pairs.n
        i, j = pairs.i, pairs.j
        rho, omega = particles.rho, particles.omega
        eps = particles.evolved["epsilon"]
        p, ts = particles.derived["p"], particles.derived["ts"]
        coef = p / (omega * rho * rho)
        acc = pairs.antisymmetric(self._pressure_pairs(pairs, particles, coef))
        grad_p = -pairs.antisymmetric(pairs.mg * coef[i])
        diff = eps * ts
        r = np.abs(pairs.x)
        with np.errstate(divide="ignore", invalid="ignore"):
            # gw = m_b dW/dr(h_a); the pair's half of the average of the kernels at h_a and h_b
            val = np.where(
                r > 0, 0.5 * (diff[i] + diff[j]) * (p[i] - p[j]) * pairs.gw / (r * rho[i] * rho[j]), 0.0
            )
        deps = pairs.antisymmetric(val)
        dv = ts[:n] * grad_p / (1.0 - eps[:n])
        return OneFluidForces(acc, {"epsilon": deps}, None, dv, ts[:n].copy())
