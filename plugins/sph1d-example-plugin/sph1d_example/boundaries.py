"""A dummy-particle wall: fixed wall particles held at the wall value.

The oldest way to stop SPH particles "seeing" past a wall is to put fixed
particles there and give them the wall's value, whatever the fluid does
(the "dummy" particles of many SPH codes).
It is simpler and less accurate than the mirrored ghosts of sph1d's
``antisymmetric_ghost``; it is here as a worked example of a boundary plugin.
"""

from __future__ import annotations

import math
from typing import Any

import attrs
import numpy as np
import scipy.sparse as sp

from sph1d.fixed.boundaries import Boundary, Ghosts, Wall


def _finite(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not math.isfinite(value):
        raise ValueError(f"{attribute.name} must be a finite number, got {value!r}")


# Registered by the entry point `dummy_wall = "sph1d_example.boundaries:DummyWall"`
# in pyproject.toml, not by a decorator (see sph1d_example.kernels).
@attrs.frozen
class DummyWall(Boundary):
    """Fixed wall particles held at the wall value: ``v_g = value``, first-order accurate.

    For every real particle ``y_i`` within the kernel support of the wall
    ``y_w``, a wall particle sits at its mirror image ``y_g = 2 y_w - y_i``
    with volume ``V_g = V_i``, and its value is the wall value, independent of
    the fluid: in sph1d's ghost form ``v_g = G @ v + offset * value`` that is
    ``G = 0`` (no coupling to the real particles), ``offset = 1``.

    Accuracy: the field's own continuation through the wall is
    ``f(y_w - d) = 2 f(y_w) - f(y_w + d) + O(d^3)`` (the odd mirror of
    ``antisymmetric_ghost``); holding the particle at ``f(y_w)`` instead is
    wrong by ``f'(y_w) d + O(d^2)`` with ``d = O(dy)``. The wall particles
    therefore impose the wall value only to O(dy), and the solution converges
    at first order where the wall has a gradient (the steady film flow: order 1.01
    from N = 20 to 80, measured in sph1d's docs/plugins.md), against second order
    for the mirror.
    """

    condition = "value"
    value: float = attrs.field(default=0.0, converter=float, validator=_finite)

    def ghosts(self, wall: Wall) -> Ghosts:
        src = wall.near()  # real particles within the kernel support of the wall
        n_ghost, n_real = src.size, wall.y.size
        y_ghost = 2.0 * wall.position - wall.y[src]
        G = sp.csr_matrix((n_ghost, n_real))  # all zero: the wall ignores the fluid
        return Ghosts(y_ghost, wall.volume[src].copy(), G, np.ones(n_ghost), self.value)
