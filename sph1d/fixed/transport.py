"""Transport physics on fixed particles: advection-diffusion (linear) and viscous Burgers (nonlinear).

Both are written from the operator library (:mod:`sph1d.fixed.operators`)
and nothing else: the case's Laplacian and first-derivative operator, with
the ghost rule of each end composed in. Which gradient gives which order
(``[gradient] name``; see :mod:`sph1d.fixed.operators`): the ``corrected``
(Bonet-Lok) gradient is exact for linear fields and converges at second
order with a renormalised Laplacian; on a uniform lattice the ``standard``,
``difference`` and ``symmetric`` forms all carry the lattice moment of the
kernel (``1 + 29/1296`` for the cubic spline at ``h = 1.2 dx``), so the
advection speed comes out that much too large and the error does not
vanish as the particles are refined at a fixed ``h / dx``.

Central SPH derivatives add no dissipation: the advective part of the
operator has an imaginary spectrum. The systems therefore declare their
advective rate (``|c| rho(G)``) beside the diffusive one, so an explicit
step respects ``dt <= C h / |c|`` as well as ``C h**2 / nu``
(:class:`~sph1d.system.Rates`), and an integrator that assumes a real
spectrum is not given one.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import attrs
import numpy as np
import scipy.sparse as sp

from ..system import Rates
from ..validators import finite as _finite
from ..validators import positive as _positive
from . import exact
from .physics import BoundarySpec, Discrete, Physics, _check_side, register


def _nonnegative(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{attribute.name} must be a finite non-negative number, got {value!r}")


def _wavenumber(instance: Any, attribute: attrs.Attribute, value: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{attribute.name} must be a whole number >= 1, got {value!r}")


@attrs.frozen
class _Transport(Physics):
    """A field ``u`` on ``0 < x < length``, with ends ``left`` and ``right``."""

    variable = "u"
    units = "1"
    long_name = "transported quantity"
    value_scale_name = "U_0"
    coordinate = "x"
    coordinate_long_name = "position"
    extent = "length"
    sides = ("left", "right")

    @property
    def length(self) -> float:
        return self.depth


@register("advection_diffusion")
@attrs.frozen
class AdvectionDiffusion(_Transport):
    """Linear advection-diffusion ``u_t + c u_x = nu u_xx`` of a sine wave on a periodic interval.

    ``u(x, 0) = amplitude sin(2 pi wavenumber x / L)``; exact solution
    ``amplitude exp(-nu q**2 t) sin(q (x - c t))``, ``q = 2 pi wavenumber / L``.
    Parameters: ``velocity`` c [m s-1], ``nu`` [m2 s-1] (>= 0), ``amplitude``,
    ``wavenumber``. Time is made dimensionless with ``L / |c|`` (or ``L**2 / nu``
    without advection).
    """

    velocity: float = attrs.field(default=1.0, converter=float, validator=_finite)
    nu: float = attrs.field(default=0.01, converter=float, validator=_nonnegative)
    amplitude: float = attrs.field(default=1.0, converter=float, validator=_positive)
    wavenumber: int = attrs.field(default=1, validator=_wavenumber)

    long_name = "advected quantity"
    has_exact = True

    def __attrs_post_init__(self) -> None:
        if self.velocity == 0 and self.nu == 0:
            raise ValueError("give a non-zero velocity or nu: with neither, nothing happens")

    def diffusivity(self) -> float:
        return self.nu

    def advective_speed(self) -> float:
        return abs(self.velocity)

    def operator(self, d: Discrete) -> Any:
        ops = d.ops["u"]
        out = -self.velocity * ops.gradient()
        return out + self.nu * ops.laplacian() if self.nu else out

    def initial(self, y: np.ndarray) -> np.ndarray:
        return self.exact(y, 0.0)

    def exact(self, y: np.ndarray, t: float) -> np.ndarray:
        return exact.advection_diffusion(
            y, t, self.length, self.velocity, self.nu, self.amplitude, self.wavenumber
        )

    @property
    def time_scale(self) -> float:
        return self.length / abs(self.velocity) if self.velocity else self.length**2 / self.nu

    @property
    def value_scale(self) -> float:
        return self.amplitude

    def expected_boundary(self, side: str) -> BoundarySpec:
        """Periodic at both ends."""
        _check_side(side, self.sides)
        return ("periodic", 0.0)

    def derived(self) -> dict[str, float]:
        peclet = abs(self.velocity) * self.length / self.nu if self.nu else math.inf
        return {"diffusivity": self.nu, "peclet": peclet}


_FORMS = ("advective", "conservative")


def _form(instance: Any, attribute: attrs.Attribute, value: str) -> None:
    if value not in _FORMS:
        raise ValueError(f"{attribute.name} must be one of {', '.join(map(repr, _FORMS))}, got {value!r}")


@register("burgers")
@attrs.frozen
class Burgers(_Transport):
    """Viscous Burgers ``u_t + u u_x = nu u_xx``, ``u = 0`` at both walls, from ``amplitude sin(pi x / L)``.

    Exact by the Cole-Hopf transformation (:func:`sph1d.fixed.exact.burgers_sine`).
    ``form``: ``"advective"`` writes the nonlinear term as ``u (G u)``,
    ``"conservative"`` as ``G (u**2 / 2)`` on the extended values (ghosts
    included). The right-hand side is nonlinear: it comes with its sparse
    Jacobian (for implicit integrators) and its rates (the advective one is
    ``max |u| rho(G)``, re-evaluated on the current state).
    """

    references: ClassVar[str] = (
        "Cole J.D. 1951, Q. Appl. Math. 9:225; Hopf E. 1950, Comm. Pure Appl. Math. 3:201"
    )

    nu: float = attrs.field(default=0.05, converter=float, validator=_positive)
    amplitude: float = attrs.field(default=1.0, converter=float, validator=_finite)
    form: str = attrs.field(default="advective", validator=_form)

    long_name = "velocity"
    units = "m s-1"
    has_exact = True
    linear: ClassVar[bool] = False
    #: the right-hand side has an advective part (``u u_x``): explicit methods need part of the
    #: imaginary axis in their stability region
    advects: ClassVar[bool] = True
    PROVIDES: ClassVar[frozenset[str]] = frozenset({"jacobian", "rates"})

    def diffusivity(self) -> float:
        return self.nu

    def initial(self, y: np.ndarray) -> np.ndarray:
        return self.amplitude * np.sin(np.pi * np.asarray(y, dtype=float) / self.length)

    def exact(self, y: np.ndarray, t: float) -> np.ndarray:
        return exact.burgers_sine(y, t, self.length, self.nu, self.amplitude)

    @property
    def time_scale(self) -> float:
        return self.length / abs(self.amplitude) if self.amplitude else self.length**2 / self.nu

    @property
    def value_scale(self) -> float:
        return abs(self.amplitude) or 1.0

    def expected_boundary(self, side: str) -> BoundarySpec:
        """``u = 0`` at both walls."""
        _check_side(side, self.sides)
        return ("value", 0.0)

    def derived(self) -> dict[str, float]:
        return {"diffusivity": self.nu, "reynolds": abs(self.amplitude) * self.length / self.nu}

    # -- the nonlinear right-hand side ---------------------------------------------------
    def _operators(self, d: Discrete) -> dict[str, Any]:
        """The composed Laplacian and gradient of ``u`` (built once per discretisation)."""
        cache = d.cache
        if "burgers" not in cache:
            from ..spectrum import spectral_radius

            ops = d.ops["u"]
            lap, grad = ops.laplacian(), ops.gradient()
            cache["burgers"] = {
                "ops": ops,
                "lap": lap,
                "grad": grad,
                "D": ops.gradient_matrix(),
                "E": ops.extension_matrix(),
                "rho_lap": spectral_radius(lap.M),
                "rho_grad": spectral_radius(grad.M),
            }
        return cache["burgers"]

    def rhs(self, t: float, v: np.ndarray, d: Discrete) -> np.ndarray:
        c = self._operators(d)
        diffusion = self.nu * c["lap"](v, t)
        if self.form == "advective":
            return diffusion - v * c["grad"](v, t)
        ext = c["ops"].extend(v, t)
        return diffusion - c["D"] @ (0.5 * ext * ext)

    def jacobian(self, t: float, v: np.ndarray, d: Discrete) -> sp.csr_matrix:
        c = self._operators(d)
        J = self.nu * c["lap"].M
        if self.form == "advective":
            J = J - sp.diags(c["grad"](v, t)) - sp.diags(v) @ c["grad"].M
        else:
            ext = c["ops"].extend(v, t)
            J = J - c["D"] @ sp.diags(ext) @ c["E"]
        return sp.csr_matrix(J)

    def rates(self, t: float, v: np.ndarray, d: Discrete) -> Rates:
        """Diffusive ``nu rho(L) + max |u_x|`` (``u_x``'s term is real); advective ``max |u| rho(G)``."""
        c = self._operators(d)
        ux = c["grad"](v, t)
        return Rates(
            diffusive=self.nu * c["rho_lap"] + float(np.abs(ux).max(initial=0.0)),
            advective=float(np.abs(v).max(initial=0.0)) * c["rho_grad"],
        )
