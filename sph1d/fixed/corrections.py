"""Corrections: row normalisations applied to a Laplacian operator.

A correction returns one factor per real particle; the corrected operator is
``diag(factor) @ L``.
"""

from __future__ import annotations

from typing import ClassVar

import attrs
import numpy as np
import scipy.sparse as sp

from ..registry import Registry
from .stencil import Stencil

registry: Registry[Correction] = Registry("correction", "sph1d.corrections")
register = registry.register
create = registry.create
names = registry.names
get = registry.get


@attrs.frozen
class Correction:
    """Base class: ``factors(stencil)`` gives the row scaling of the operator."""

    #: set on each registered correction class by :data:`registry`
    registered_name: ClassVar[str]

    def factors(self, stencil: Stencil) -> np.ndarray:
        raise NotImplementedError

    def apply(self, stencil: Stencil, L: sp.csr_matrix) -> sp.csr_matrix:
        """``diag(factors) @ L``, as a scaling of each row's entries (the same numbers, no product)."""
        out = sp.csr_matrix(L, copy=True)
        out.data *= np.repeat(np.asarray(self.factors(stencil), dtype=float), np.diff(out.indptr))
        return out


registry.base = Correction


@register("none")
@attrs.frozen
class NoCorrection(Correction):
    """No correction: the operator as it is."""

    def factors(self, stencil: Stencil) -> np.ndarray:
        return np.ones(stencil.n_real)

    def apply(self, stencil: Stencil, L: sp.csr_matrix) -> sp.csr_matrix:
        return L


@register("kernel_gradient")
@attrs.frozen
class KernelGradient(Correction):
    """Bonet-Lok (1999) / Randles-Libersky (1996) kernel-gradient normalisation, in 1D.

    Particle i's kernel gradient is divided by
    ``M_i = sum_j V_j (y_j - y_i) dW_ij/dy_i = -sum_j V_j r_ij W'(r_ij)``
    (real and ghost neighbours), which makes the corrected gradient exact for
    linear fields. On the Brookshaw operator it removes the lattice bias
    (M_i = 1 + 29/1296 for the cubic at h = 1.2 dy): the paper's second run.
    """

    references: ClassVar[str] = "Bonet J. & Lok T.-S.L. 1999, Comput. Methods Appl. Mech. Eng. 180:97"

    def factors(self, stencil: Stencil) -> np.ndarray:
        return 1.0 / stencil.grad_moment


@register("shepard")
@attrs.frozen
class Shepard(Correction):
    """Shepard (1968) normalisation: each row divided by ``S_i = sum_j V_j W_ij``.

    ``S_i`` (self term, real and ghost neighbours included) is the SPH
    interpolate of 1; dividing by it makes kernel interpolation exact for
    constants. On a Laplacian it only rescales the row: a uniform lattice has
    ``S = 1 + 7/3888`` for the cubic at h = 1.2 dy, so Brookshaw's ``y**2``
    bias ``1 + 29/1296`` becomes ``(1 + 29/1296) / (1 + 7/3888)`` (the same as
    :class:`~sph1d.laplacians.EspanolRevenga` there) rather than 1: this
    corrects the kernel's zeroth moment, not the operator's second moment
    (Source: Shepard 1968, Proc. 23rd ACM Nat. Conf.; the lattice values are in docs/components.md).
    """

    def factors(self, stencil: Stencil) -> np.ndarray:
        return 1.0 / stencil.shepard_sum
