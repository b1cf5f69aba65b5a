"""Physics components of the fixed-particle model: the PDE a case solves, its scales, its exact solution.

A physics is the right-hand side of ``dv/dt = f(t, v)`` for one or more
fields on ``0 < y < depth`` (``depth`` comes from the case's ``[domain]``
section, under the key the physics names in :attr:`Physics.extent`; the
other fields are the ``[physics]`` section). It writes that right-hand side
from the operators of :mod:`sph1d.fixed.operators`, with every ghost rule
already composed (a :class:`~sph1d.fixed.operators.FieldOperators` per field,
in a :class:`Discrete`):

* a **linear** physics (``linear = True``) returns the affine operator of its
  right-hand side from :meth:`Physics.operator` (default: diffusion,
  ``kappa * laplacian + source``); the model turns it into
  ``dv/dt = A v + b(t)``, which every integrator can advance (implicit and
  exponential ones exactly);
* a **nonlinear** physics (``linear = False``) gives :meth:`Physics.rhs`, and
  :meth:`Physics.jacobian` (sparse; implicit integrators need it) and
  :meth:`Physics.rates` (spectral radii of its diffusive and advective
  parts; a stable explicit step needs them).

It also gives the initial state, the scales used for dimensionless output,
and the exact solution where one is known. The diffusion problems
``dv/dt = kappa v_yy + s(y)`` of the bundled cases only define
``diffusivity`` and ``source``.

An exact solution assumes boundary values; :meth:`Physics.expected_boundary`
says which (``("value", v)`` or ``("gradient", g)``, ``v`` a number or an
expression of ``t`` such as ``"0.01*cos(2*pi*t)"``), and
:func:`boundary_mismatches` checks a case's boundary components against them,
so a case file whose ``[boundary.*] value`` disagrees with its physics is
caught instead of being compared with the wrong solution.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, ClassVar

import attrs
import numpy as np

from ..registry import Registry
from ..system import Rates
from ..validators import finite as _finite
from ..validators import optional_float as _optional_float
from ..validators import positive as _positive
from . import exact

registry: Registry[Physics] = Registry("physics", "sph1d.physics", plural="physics")
register = registry.register
create = registry.create
names = registry.names
get = registry.get


def _nonzero(instance: Any, attribute: attrs.Attribute[float], value: float) -> None:
    if not (math.isfinite(value) and value != 0):
        raise ValueError(f"{attribute.name} must be a finite non-zero number, got {value!r}")


#: What an exact solution assumes at one end: ("value", v) or ("gradient", g),
#: v and g numbers or expression strings of t (see sph1d.expressions).
BoundarySpec = tuple[str, float | str]


@attrs.frozen(eq=False)
class Discrete:
    """What a physics sees of the discretisation: positions, volumes and each field's operators.

    ``ops[field]`` is that field's :class:`~sph1d.fixed.operators.FieldOperators`
    (its ghost rule composed into every operator); ``x`` the particle
    positions (``y`` for the film cases) and ``volume`` their volumes.
    """

    x: np.ndarray
    volume: np.ndarray
    ops: dict[str, Any]
    #: what a physics derives from the operators once per discretisation (composed matrices, spectra)
    cache: dict[str, Any] = attrs.field(factory=dict)

    @property
    def n(self) -> int:
        return int(self.x.size)


#: the optional methods of a physics, each declared in :attr:`Physics.PROVIDES` when defined
OPTIONAL_HOOKS = ("jacobian", "rates")


@attrs.frozen
class Physics:
    """Base class of physics components; by default a 1D diffusion problem with a source.

    Class attributes say what the physics is: ``fields`` (empty: the one field
    ``variable``), ``linear``, the coordinate's name and long name, the
    ``[domain]`` key of the extent (``extent``), the names of the two ends
    (``sides``, low end first) and, for a linear physics, whether its operator
    has an advective part (``advective``, which makes its spectrum complex).
    """

    depth: float = attrs.field(converter=float, validator=_positive)

    #: set on each registered physics class by :data:`registry`
    registered_name: ClassVar[str]

    variable: ClassVar[str] = "value"
    units: ClassVar[str] = "1"
    long_name: ClassVar[str] = "diffused quantity"
    has_exact: ClassVar[bool] = False
    value_scale_name: ClassVar[str] = "scale"
    comment: ClassVar[str] = ""
    fields: ClassVar[tuple[str, ...]] = ()
    linear: ClassVar[bool] = True
    coordinate: ClassVar[str] = "y"
    coordinate_long_name: ClassVar[str] = "distance from the bed"
    extent: ClassVar[str] = "depth"
    sides: ClassVar[tuple[str, str]] = ("bottom", "top")
    #: what a nonlinear physics provides beyond ``rhs``: ``"jacobian"`` (its :meth:`jacobian`, for
    #: implicit integrators) and ``"rates"`` (its :meth:`rates`, for a stable explicit step). The
    #: declaration and the methods must agree; that is checked when the class is defined
    PROVIDES: ClassVar[frozenset[str]] = frozenset()
    #: whether a nonlinear right-hand side has an advective part (eigenvalues off the real axis:
    #: an explicit method needs part of the imaginary axis); a linear physics says it with
    #: :meth:`advective_speed`
    advects: ClassVar[bool] = False

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        for hook in OPTIONAL_HOOKS:
            defined = getattr(cls, hook) is not getattr(Physics, hook)
            declared = hook in cls.PROVIDES
            if defined != declared:
                name = f"{cls.__module__}.{cls.__qualname__}"
                if defined:
                    why = f"defines {hook}() but does not declare it: add {hook!r} to PROVIDES"
                else:
                    why = f"declares {hook!r} in PROVIDES but defines no {hook}()"
                raise TypeError(f"physics {name} {why} (PROVIDES = {sorted(cls.PROVIDES)!r})")
        unknown = set(cls.PROVIDES) - set(OPTIONAL_HOOKS)
        if unknown:
            raise TypeError(
                f"physics {cls.__module__}.{cls.__qualname__}: PROVIDES {sorted(unknown)!r} is not a hook;"
                f" the optional hooks are {', '.join(OPTIONAL_HOOKS)}"
            )

    # -- the equations --------------------------------------------------------------
    def field_names(self) -> tuple[str, ...]:
        """The evolved fields, in the order the state vector holds them."""
        return self.fields or (self.variable,)

    def diffusivity(self) -> float:
        raise NotImplementedError

    def advective_speed(self) -> float:
        """Largest advection speed of a linear physics' operator (0: pure diffusion, a real spectrum)."""
        return 0.0

    def operator(self, d: Discrete) -> Any:
        """The right-hand side of a linear physics as an :class:`~sph1d.fixed.operators.Affine`.

        Diffusion with a source: ``kappa * L + s`` on the one field.
        """
        from .operators import Affine

        kappa = self.diffusivity()
        return kappa * d.ops[self.variable].laplacian() + Affine.constant(self.source(d.x).astype(float))

    def rhs(self, t: float, v: np.ndarray, d: Discrete) -> np.ndarray:
        """The right-hand side of a nonlinear physics (the state vector, fields one after another)."""
        raise NotImplementedError(f"{type(self).__name__} is linear: it gives operator(), not rhs()")

    def jacobian(self, t: float, v: np.ndarray, d: Discrete) -> Any:
        """The sparse Jacobian ``d rhs / d v`` of a nonlinear physics (None: it has none)."""
        return None

    def rates(self, t: float, v: np.ndarray, d: Discrete) -> Rates | None:
        """Spectral radii of the diffusive and advective parts at state ``v`` (None: not known)."""
        return None

    def source(self, y: np.ndarray) -> np.ndarray:
        return np.zeros_like(y)

    def initial(self, y: np.ndarray) -> np.ndarray:
        return np.zeros_like(y)

    def exact(self, y: np.ndarray, t: float) -> np.ndarray:
        raise NotImplementedError(f"{type(self).__name__} has no exact solution")

    @property
    def time_scale(self) -> float:
        """Seconds per unit of dimensionless time ``t_star``."""
        return self.depth**2 / self.diffusivity()

    @property
    def value_scale(self) -> float:
        """Scale of the solution used to normalise errors and profiles."""
        return 1.0

    @property
    def value_reference(self) -> float:
        """Value subtracted before scaling in normalised profiles: ``(v - reference) / scale``."""
        return 0.0

    def derived(self) -> dict[str, float]:
        """Derived quantities worth recording in a result (name -> value)."""
        return {"diffusivity": self.diffusivity()}

    def expected_boundary(self, side: str) -> BoundarySpec | None:
        """The condition the exact solution assumes at ``side`` (one of :attr:`sides`), or None if none."""
        _check_side(side, self.sides)
        return None

    def boundary_mismatch(self, side: str, boundary: Any) -> str | None:
        """Why ``boundary`` does not impose what the exact solution assumes at ``side`` (None if it does).

        Compares the component's ``condition`` ("value"/"gradient") and its
        ``value``/``gradient`` parameter, evaluated at a few times over the
        case's time scale, with :meth:`expected_boundary`. Uses only the
        public fields every value- or gradient-type boundary has.
        """
        expected = self.expected_boundary(side)
        if expected is None:
            return None
        kind, want = expected
        name = getattr(type(boundary), "registered_name", type(boundary).__name__)
        me = getattr(type(self), "registered_name", type(self).__name__)
        condition = getattr(boundary, "condition", None)
        if kind == "periodic":
            if condition != "periodic":
                return f"[boundary.{side}] {name!r} is not periodic, but the {me!r} exact solution is"
            return None
        if condition != kind:
            return (
                f"[boundary.{side}] {name!r} imposes {'no' if condition is None else f'a {condition!r}'}"
                f" condition, but the {me!r} exact solution assumes {kind} = {want!r} there"
            )
        given = getattr(boundary, kind, None)
        if given is None:
            return f"[boundary.{side}] {name!r} has no {kind!r} parameter to compare with {want!r}"
        from .. import expressions

        g, w = _as_function(expressions.evaluate(given)), _as_function(expressions.evaluate(want))
        scale = self.value_scale if kind == "value" else self.value_scale / self.depth
        for t in np.array([0.0, 0.0937, 0.25, 0.6180, 1.0, 2.718, 10.0]) * self.time_scale:
            a, b = float(g(t)), float(w(t))
            if not abs(a - b) <= 1e-12 * (abs(b) + scale):
                return (
                    f"[boundary.{side}] {kind} = {given!r} gives {a!r} at t = {t:.6g} s, but the {me!r}"
                    f" exact solution assumes {kind} = {want!r} ({b!r} there)"
                )
        return None


registry.base = Physics


def _check_side(side: str, sides: tuple[str, str] = ("bottom", "top")) -> None:
    if side not in sides:
        raise ValueError(f"side must be {sides[0]!r} or {sides[1]!r}, got {side!r}")


def _as_function(value: float | Callable[[float], float]) -> Callable[[float], float]:
    return value if callable(value) else (lambda t: value)


def boundary_mismatches(physics: Physics, bottom: Any, top: Any) -> list[str]:
    """Every disagreement between a case's boundary components and its physics' exact solution."""
    out = []
    for side, bc in zip(physics.sides, (bottom, top), strict=True):
        msg = physics.boundary_mismatch(side, bc)
        if msg:
            out.append(msg)
    return out


@register("film_flow")
@attrs.frozen
class FilmFlow(Physics):
    """Start-up of a free-surface film down an incline (the paper's reference case).

    ``dV/dt = nu d2V/dy2 + g sin(theta)``; ``V(0) = 0`` at the bed, ``dV/dy = 0``
    at the free surface y = H. Give ``reynolds`` (Re = V_m H / nu with the
    mean velocity V_m = g sin(theta) H^2 / (3 nu)) or ``viscosity``, not both.
    Dimensionless time is the paper's ``t* = t sqrt(g / H)``.
    """

    references: ClassVar[str] = (
        "Pinto W.T. & Vasco J.R.G., Simulation of a free surface laminar flow using the SPH method"
    )

    gravity: float = attrs.field(default=9.81, converter=float, validator=_positive)
    slope: float = attrs.field(default=0.1745, converter=float)
    reynolds: float | None = attrs.field(default=None, converter=_optional_float, validator=_positive)
    viscosity: float | None = attrs.field(default=None, converter=_optional_float, validator=_positive)

    variable = "velocity"
    units = "m s-1"
    long_name = "along-slope velocity"
    has_exact = True
    value_scale_name = "V_m"
    comment = "Re = V_m H / nu with V_m the steady film's mean velocity"

    def __attrs_post_init__(self) -> None:
        if (self.reynolds is None) == (self.viscosity is None):
            raise ValueError("give exactly one of reynolds (Re = V_m H / nu) and viscosity")
        if not 0 < self.slope < math.pi / 2:
            raise ValueError(f"slope must be between 0 and pi/2 rad, got {self.slope!r}")

    @property
    def G(self) -> float:
        """Along-slope gravity g sin(theta)."""
        return self.gravity * math.sin(self.slope)

    def diffusivity(self) -> float:
        if self.viscosity is not None:
            return self.viscosity
        assert self.reynolds is not None  # exactly one of the two is given (checked on construction)
        return math.sqrt(self.G * self.depth**3 / (3.0 * self.reynolds))

    def source(self, y: np.ndarray) -> np.ndarray:
        return np.full_like(y, self.G, dtype=float)

    def exact(self, y: np.ndarray, t: float) -> np.ndarray:
        return exact.film_flow(y, t, self.depth, self.diffusivity(), self.G)

    def expected_boundary(self, side: str) -> BoundarySpec:
        """No slip at the bed (value 0), no shear at the free surface (gradient 0)."""
        _check_side(side)
        return ("value", 0.0) if side == "bottom" else ("gradient", 0.0)

    @property
    def time_scale(self) -> float:
        return math.sqrt(self.depth / self.gravity)

    @property
    def value_scale(self) -> float:
        """The steady film's mean velocity V_m = g sin(theta) H^2 / (3 nu)."""
        return self.G * self.depth**2 / (3.0 * self.diffusivity())

    def derived(self) -> dict[str, float]:
        nu = self.diffusivity()
        return {
            "viscosity": nu,
            "mean_velocity": self.value_scale,
            "reynolds": self.value_scale * self.depth / nu,
        }


@attrs.frozen
class _PlateFlow(Physics):
    """Shared part of the flows between plates: a velocity parallel to them, diffused by ``viscosity``."""

    viscosity: float = attrs.field(converter=float, validator=_positive)

    variable = "velocity"
    units = "m s-1"
    long_name = "velocity parallel to the plates"
    has_exact = True

    def diffusivity(self) -> float:
        return self.viscosity


@register("couette")
@attrs.frozen
class Couette(_PlateFlow):
    """Start-up Couette flow: plate y = 0 at rest, plate y = depth moving at ``plate_velocity`` from t = 0.

    ``dv/dt = nu d2v/dy2``; ``v(0) = 0``, ``v(L) = V0``, fluid at rest at t = 0
    (Morris, Fox & Zhu 1997, J. Comput. Phys. 136:214; the series is in
    :func:`sph1d.fixed.exact.couette`). The case file must give
    ``[boundary.bottom] value = 0`` and ``[boundary.top] value = V0``. Time in
    units of ``L**2 / nu``, velocity in units of ``V0``.
    """

    plate_velocity: float = attrs.field(converter=float, validator=_nonzero)

    value_scale_name = "V_0"

    def exact(self, y: np.ndarray, t: float) -> np.ndarray:
        return exact.couette(y, t, self.depth, self.viscosity, self.plate_velocity)

    @property
    def value_scale(self) -> float:
        """The moving plate's speed |V0|."""
        return abs(self.plate_velocity)

    def expected_boundary(self, side: str) -> BoundarySpec:
        _check_side(side)
        return ("value", 0.0) if side == "bottom" else ("value", self.plate_velocity)

    def derived(self) -> dict[str, float]:
        return {"reynolds": abs(self.plate_velocity) * self.depth / self.viscosity}


@register("poiseuille")
@attrs.frozen
class Poiseuille(_PlateFlow):
    """Start-up Poiseuille flow between plates at rest (y = 0 and y = depth), driven by a body force.

    ``dv/dt = nu d2v/dy2 + F``; ``v(0) = v(L) = 0``, fluid at rest at t = 0
    (Morris, Fox & Zhu 1997, with the sign of the commonly quoted series
    corrected: :func:`sph1d.fixed.exact.poiseuille`). ``force`` F is per unit mass [m s-2]. Both walls take
    ``value = 0``. Velocity in units of ``v_max = F L**2 / (8 nu)``, time in
    units of ``L**2 / nu``.
    """

    force: float = attrs.field(converter=float, validator=_nonzero)

    value_scale_name = "v_max"

    def source(self, y: np.ndarray) -> np.ndarray:
        return np.full_like(y, self.force, dtype=float)

    def exact(self, y: np.ndarray, t: float) -> np.ndarray:
        return exact.poiseuille(y, t, self.depth, self.viscosity, self.force)

    @property
    def value_scale(self) -> float:
        """The steady centre-line speed ``|F| L**2 / (8 nu)``."""
        return abs(self.force) * self.depth**2 / (8.0 * self.viscosity)

    def expected_boundary(self, side: str) -> BoundarySpec:
        _check_side(side)
        return ("value", 0.0)

    def derived(self) -> dict[str, float]:
        return {
            "max_velocity": self.value_scale,
            "mean_velocity": self.force * self.depth**2 / (12.0 * self.viscosity),
            "reynolds": self.value_scale * self.depth / self.viscosity,
        }


@register("stokes_film")
@attrs.frozen
class StokesFilm(Physics):
    """Stokes' second problem in a film: bed oscillating as ``U0 cos(2 pi t / period)``, free surface.

    ``du/dt = nu d2u/dy2``; ``u(0, t) = U0 cos(omega t)``, ``du/dy(H) = 0``,
    fluid at rest at t = 0 (the periodic state is Stokes' 1851 solution on a film of
    depth H, :func:`sph1d.fixed.exact.stokes_film`; the start-up transient is derived in
    :func:`sph1d.fixed.exact.stokes_film_transient`).
    The bed ghosts need ``value = "U0*cos(2*pi*t/period)"`` (an expression of t,
    any equivalent form), the surface ``gradient = 0``. Time in periods,
    velocity in units of ``U0``; ``delta = sqrt(2 nu / omega)`` is the
    penetration depth of the oscillation.
    """

    viscosity: float = attrs.field(converter=float, validator=_positive)
    amplitude: float = attrs.field(converter=float, validator=_nonzero)
    period: float = attrs.field(converter=float, validator=_positive)

    variable = "velocity"
    units = "m s-1"
    long_name = "velocity parallel to the bed"
    has_exact = True
    value_scale_name = "U_0"

    @property
    def omega(self) -> float:
        """Angular frequency ``2 pi / period`` [rad s-1]."""
        return 2.0 * math.pi / self.period

    def diffusivity(self) -> float:
        return self.viscosity

    def exact(self, y: np.ndarray, t: float) -> np.ndarray:
        return exact.stokes_film(y, t, self.depth, self.viscosity, self.amplitude, self.omega)

    @property
    def time_scale(self) -> float:
        """One period: ``t_star`` counts oscillations."""
        return self.period

    @property
    def value_scale(self) -> float:
        return abs(self.amplitude)

    def expected_boundary(self, side: str) -> BoundarySpec:
        _check_side(side)
        if side == "top":
            return ("gradient", 0.0)
        return ("value", f"{self.amplitude!r}*cos(2*pi*t/{self.period!r})")

    def derived(self) -> dict[str, float]:
        delta = math.sqrt(2.0 * self.viscosity / self.omega)
        return {"omega": self.omega, "penetration_depth": delta, "depth_over_delta": self.depth / delta}


def _temperature_range(*values: float) -> tuple[float, float]:
    lo, hi = min(values), max(values)
    return lo, (hi - lo if hi > lo else 1.0)


@attrs.frozen
class _HeatConduction(Physics):
    """Shared part of the heat-conduction cases: ``dT/dt = alpha d2T/dy2`` from a uniform ``Ti``.

    Profiles show ``(T - min) / (max - min)`` over the case's temperatures.
    """

    thermal_diffusivity: float = attrs.field(converter=float, validator=_positive)
    bottom_temperature: float = attrs.field(converter=float, validator=_finite)
    initial_temperature: float = attrs.field(converter=float, validator=_finite)

    variable = "temperature"
    units = "K"
    long_name = "temperature"
    has_exact = True
    value_scale_name = "dT"

    def temperatures(self) -> tuple[float, ...]:
        """The temperatures the solution takes (its range sets the scale)."""
        return (self.bottom_temperature, self.initial_temperature)

    def diffusivity(self) -> float:
        return self.thermal_diffusivity

    def initial(self, y: np.ndarray) -> np.ndarray:
        return np.full_like(y, self.initial_temperature, dtype=float)

    @property
    def value_scale(self) -> float:
        """The temperature range ``max - min``."""
        return _temperature_range(*self.temperatures())[1]

    @property
    def value_reference(self) -> float:
        return _temperature_range(*self.temperatures())[0]


@register("heat_dirichlet")
@attrs.frozen
class HeatDirichlet(_HeatConduction):
    """1D heat conduction between two faces held at fixed temperatures (Dirichlet-Dirichlet).

    ``dT/dt = alpha d2T/dy2``; ``T(0) = T0`` (``bottom_temperature``),
    ``T(L) = T1`` (``top_temperature``), ``T(y, 0) = Ti`` (``initial_temperature``)
    (Carslaw & Jaeger 1959; :func:`sph1d.fixed.exact.heat_dirichlet`). The case
    file gives ``[boundary.bottom] value = T0`` and ``[boundary.top] value = T1``. Time in
    units of ``L**2 / alpha``.
    """

    top_temperature: float = attrs.field(converter=float, validator=_finite)

    def temperatures(self) -> tuple[float, ...]:
        return (self.bottom_temperature, self.top_temperature, self.initial_temperature)

    def exact(self, y: np.ndarray, t: float) -> np.ndarray:
        return exact.heat_dirichlet(
            y, t, self.depth, self.thermal_diffusivity,
            self.bottom_temperature, self.top_temperature, self.initial_temperature,
        )  # fmt: skip

    def expected_boundary(self, side: str) -> BoundarySpec:
        _check_side(side)
        return ("value", self.bottom_temperature if side == "bottom" else self.top_temperature)


@register("heat_neumann")
@attrs.frozen
class HeatNeumann(_HeatConduction):
    """1D heat conduction: face y = 0 held at T0, face y = depth insulated (Dirichlet-Neumann).

    ``dT/dt = alpha d2T/dy2``; ``T(0) = T0`` (``bottom_temperature``),
    ``dT/dy(L) = 0``, ``T(y, 0) = Ti`` (``initial_temperature``)
    (Carslaw & Jaeger 1959; :func:`sph1d.fixed.exact.heat_neumann`, the eigenbasis of the film
    flow). The case file
    gives ``[boundary.bottom] value = T0`` and ``[boundary.top] gradient = 0``.
    """

    def exact(self, y: np.ndarray, t: float) -> np.ndarray:
        return exact.heat_neumann(
            y, t, self.depth, self.thermal_diffusivity, self.bottom_temperature, self.initial_temperature
        )

    def expected_boundary(self, side: str) -> BoundarySpec:
        _check_side(side)
        return ("value", self.bottom_temperature) if side == "bottom" else ("gradient", 0.0)
