"""Linear reaction-diffusion ``u_t = nu u_xx - k u`` on ``0 < x < L``, ``u = 0`` at both ends.

A field that diffuses and is consumed at a rate proportional to itself
(first-order decay: a reactant, a radioactive tracer, heat lost through the
sides of a rod). With ``u(0, t) = u(L, t) = 0`` every sine mode
``sin(m pi x / L)`` is an eigenfunction of the right-hand side, so from

    u(x, 0) = A sin(pi x / L) + B sin(m pi x / L)

the exact solution is

    u(x, t) = A exp(-lambda_1 t) sin(pi x / L) + B exp(-lambda_m t) sin(m pi x / L),
    lambda_j = nu (j pi / L)**2 + k.

On sph1d's fixed particles the right-hand side is written from the operator
library only: ``nu * ops.laplacian() - k * identity``, the case's Laplacian
with the ghost rule of each end composed in, plus ``-k`` on the diagonal.
Odd-mirror ghosts (``antisymmetric_ghost`` with ``value = 0``) continue each
sine mode exactly through the wall, so the error is the Laplacian's interior
truncation error: second order in ``dx`` with a renormalised Laplacian
(``brookshaw`` with the ``kernel_gradient`` correction).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import attrs
import numpy as np
import scipy.sparse as sp

from sph1d.fixed.operators import Affine
from sph1d.fixed.physics import BoundarySpec, Discrete, Physics
from sph1d.validators import finite, positive


def _nonnegative(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{attribute.name} must be a finite non-negative number, got {value!r}")


def _higher_mode(instance: Any, attribute: attrs.Attribute, value: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 2:
        raise ValueError(f"{attribute.name} must be a whole number >= 2, got {value!r}")


# Registered by the entry point `reaction_diffusion = "sph1d_reaction.physics:ReactionDiffusion"`
# in pyproject.toml (group sph1d.physics), not by sph1d's @register decorator: importing
# this module changes nothing in sph1d.
@attrs.frozen
class ReactionDiffusion(Physics):
    """Linear reaction-diffusion ``u_t = nu u_xx - k u``, ``u = 0`` at both ends, from sine modes.

    ``u(x, 0) = amplitude sin(pi x / L) + second_amplitude sin(second_mode pi x / L)``;
    exact solution: each mode decays as ``exp(-(nu (j pi / L)**2 + k) t)``.
    Parameters: ``nu`` [m2 s-1] (> 0), ``k`` [s-1] (>= 0), ``amplitude``,
    ``second_amplitude`` (default 0: one mode), ``second_mode`` (>= 2).
    Time is made dimensionless with the first mode's e-folding time
    ``1 / (nu (pi / L)**2 + k)``; values with ``U_0 = |amplitude| + |second_amplitude|``.
    """

    # depth (the [domain] length) is the base class's first field; then the [physics] keys
    nu: float = attrs.field(default=0.1, converter=float, validator=positive)
    k: float = attrs.field(default=1.0, converter=float, validator=_nonnegative)
    amplitude: float = attrs.field(default=1.0, converter=float, validator=finite)
    second_amplitude: float = attrs.field(default=0.0, converter=float, validator=finite)
    second_mode: int = attrs.field(default=3, validator=_higher_mode)

    # what the field is called, and the geometry: a coordinate x on 0 < x < length, ends left/right
    variable: ClassVar[str] = "u"
    units: ClassVar[str] = "1"
    long_name: ClassVar[str] = "reacting quantity"
    has_exact: ClassVar[bool] = True
    value_scale_name: ClassVar[str] = "U_0"
    comment: ClassVar[str] = "Da = k L**2 / nu compares the reaction rate with the diffusion rate"
    coordinate: ClassVar[str] = "x"
    coordinate_long_name: ClassVar[str] = "position"
    extent: ClassVar[str] = "length"
    sides: ClassVar[tuple[str, str]] = ("left", "right")

    def __attrs_post_init__(self) -> None:
        if self.amplitude == 0 and self.second_amplitude == 0:
            raise ValueError("give a non-zero amplitude or second_amplitude: from u = 0 nothing happens")

    @property
    def length(self) -> float:
        return self.depth

    # -- the equation ------------------------------------------------------------------------
    def diffusivity(self) -> float:
        return self.nu

    def operator(self, d: Discrete) -> Affine:
        """``nu L - k I``: the case's Laplacian (ghost rule composed) and the reaction on the diagonal."""
        ops = d.ops[self.variable]
        identity = Affine(sp.identity(d.n, format="csr"), np.zeros(d.n))
        return self.nu * ops.laplacian() - self.k * identity

    # -- initial state and exact solution --------------------------------------------------------
    def modes(self) -> tuple[tuple[int, float], ...]:
        """``(wavenumber j, amplitude)`` of each sine mode of the initial state."""
        return ((1, self.amplitude), (self.second_mode, self.second_amplitude))

    def decay_rate(self, j: int) -> float:
        """``lambda_j = nu (j pi / L)**2 + k`` [s-1]: mode ``j`` decays as ``exp(-lambda_j t)``."""
        return self.nu * (j * math.pi / self.length) ** 2 + self.k

    def initial(self, y: np.ndarray) -> np.ndarray:
        return self.exact(y, 0.0)

    def exact(self, y: np.ndarray, t: float) -> np.ndarray:
        x = np.asarray(y, dtype=float)
        out = np.zeros_like(x)
        for j, a in self.modes():
            if a:
                out = out + a * math.exp(-self.decay_rate(j) * t) * np.sin(j * math.pi * x / self.length)
        return out

    def expected_boundary(self, side: str) -> BoundarySpec:
        """``u = 0`` at both ends (what every sine mode has there)."""
        if side not in self.sides:
            raise ValueError(f"side must be {self.sides[0]!r} or {self.sides[1]!r}, got {side!r}")
        return ("value", 0.0)

    # -- scales and derived numbers ------------------------------------------------------------------
    @property
    def time_scale(self) -> float:
        """The first mode's e-folding time ``1 / (nu (pi / L)**2 + k)`` [s]."""
        return 1.0 / self.decay_rate(1)

    @property
    def value_scale(self) -> float:
        """``|amplitude| + |second_amplitude|``, a bound on ``|u|``."""
        return abs(self.amplitude) + abs(self.second_amplitude)

    def derived(self) -> dict[str, float]:
        return {
            "diffusivity": self.nu,
            "damkohler": self.k * self.length**2 / self.nu,
            "decay_rate": self.decay_rate(1),
        }
