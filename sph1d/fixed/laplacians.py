"""Second-derivative (Laplacian) operators as sparse matrices over a stencil.

An operator returns ``L`` of shape ``(n_real, n_points)`` with
``f''_i ~ sum_j L_ij f_j`` over real and ghost values. Formulas, sources, what
each operator reproduces and its lattice bias: docs/components.md.

Notation (1D): ``x_ij = y_i - y_j``, ``r_ij = |x_ij|``, ``V_j = m_j / rho_j``,
``W'_ij = dW/dr(r_ij) <= 0``, ``F_ij = -W'_ij / r_ij >= 0`` and the
Brookshaw moment ``M_i = sum_j V_j F_ij x_ij**2 = -sum_j V_j r_ij W'_ij``
(:attr:`Stencil.grad_moment`, equal to 1 for the continuous kernel).

Which operator reproduces what (f'' of 1, y, y**2; measured in
``tests/test_laplacians.py``):

================  ===============  ===============  ====================
operator          uniform lattice  jittered ±0.2dx  truncated (no ghosts)
================  ===============  ===============  ====================
brookshaw         1, y             1                1
morris            1, y             1                1
espanol_revenga   1, y             1                1
direct_difference 1, y             1                1
direct            none             none             none
schwaiger         1, y, y**2       1, y             1, y
fatehi_manzari    1, y, y**2       1, y, y**2       1, y, y**2
================  ===============  ===============  ====================

``brookshaw`` with the ``kernel_gradient`` correction equals ``schwaiger`` on
a symmetric stencil (a lattice, or mirror ghosts).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import attrs
import numpy as np
import scipy.sparse as sp

from ..registry import Registry
from .stencil import Stencil

registry: Registry[Laplacian] = Registry("laplacian", "sph1d.laplacians")
register = registry.register
create = registry.create
names = registry.names
get = registry.get


@attrs.frozen
class Laplacian:
    """Base class: ``matrix(stencil) -> scipy.sparse.csr_matrix``."""

    #: set on each registered Laplacian class by :data:`registry`
    registered_name: ClassVar[str]

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        raise NotImplementedError


registry.base = Laplacian


def pair_matrix(
    stencil: Stencil, i: np.ndarray, j: np.ndarray, w: np.ndarray, *, difference: bool
) -> sp.csr_matrix:
    """Sparse matrix of ``sum_j w_ij f_j`` or, with ``difference``, ``sum_j w_ij (f_j - f_i)``."""
    if difference:
        return stencil.difference_matrix(i, j, w)
    return sp.csr_matrix((w, (i, j)), shape=(stencil.n_real, stencil.n_points))


def _brookshaw_weights(stencil: Stencil, volume: np.ndarray | None = None) -> np.ndarray:
    """``2 V_j F_ij`` on the stencil's pairs without self pairs."""
    p = stencil.others
    v = stencil.volume if volume is None else volume
    return -2.0 * v[p.j] * stencil.dW_others / p.r


@register("brookshaw")
@attrs.frozen
class Brookshaw(Laplacian):
    """Brookshaw (1985): ``f''_i = 2 sum_j V_j (f_i - f_j) W'(r_ij) / r_ij``.

    The paper's eq. 7 in its correct form (erratum 4 in docs/numerics.md), with
    ``W' = dW/dr <= 0`` so that the weights ``-2 V_j W'/r`` are positive.
    Exact for constants and, on a symmetric stencil, for linear fields; on a
    uniform lattice ``f''`` of a quadratic comes out multiplied by the moment
    ``M_i`` (``1 + 29/1296`` for the cubic at h = 1.2 dy), a bias that does
    not shrink with dy at fixed h/dy. The ``kernel_gradient`` correction
    divides it out (Source: Brookshaw 1985, Proc. ASA 6:207; the lattice
    values are tabulated in docs/components.md).
    """

    references: ClassVar[str] = "Brookshaw L. 1985, Proc. Astron. Soc. Aust. 6:207"

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        p = stencil.others
        return pair_matrix(stencil, p.i, p.j, _brookshaw_weights(stencil), difference=True)


def _nonnegative_finite(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not (value >= 0 and math.isfinite(value)):
        raise ValueError(f"{attribute.name} must be a non-negative finite number, got {value!r}")


@register("morris")
@attrs.frozen
class Morris(Laplacian):
    """Morris, Fox & Zhu (1997): ``f''_i = 2 sum_j V_j (f_i - f_j) r_ij W'_ij / (r_ij**2 + eta**2)``.

    The constant-coefficient 1D form of their viscous term
    ``sum_j m_j (mu_i + mu_j) / (rho_i rho_j) x_ij . grad_i W_ij / (r_ij**2 + eta**2) (v_i - v_j)``
    (Morris, Fox & Zhu 1997, J. Comput. Phys. 136:214), with
    ``eta**2 = eta2_factor * h**2`` (theirs: 0.01). ``eta`` only keeps the
    weight finite when two particles meet, which fixed particles never do;
    it removes about ``eta**2 / r**2`` of every pair weight, a bias of roughly
    -1 %, so ``eta2_factor = 0`` gives back Brookshaw. Lattice value for
    ``y**2`` with the cubic at h = 1.2 dy: ``2 x 1.0095004`` (docs/components.md, "What each
    one reproduces, and its bias").
    """

    references: ClassVar[str] = "Morris J.P., Fox P.J. & Zhu Y. 1997, J. Comput. Phys. 136:214"

    eta2_factor: float = attrs.field(default=0.01, converter=float, validator=_nonnegative_finite)

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        p = stencil.others
        eta2 = self.eta2_factor * stencil.kernel.h**2
        w = -2.0 * stencil.volume[p.j] * p.r * stencil.dW_others / (p.r**2 + eta2)
        return pair_matrix(stencil, p.i, p.j, w, difference=True)


@register("espanol_revenga")
@attrs.frozen
class EspanolRevenga(Laplacian):
    """Espanol & Revenga (2003) SDPD, scalar 1D form: ``f''_i = 2 sum_j F_ij (f_j - f_i) / d_j``.

    ``F_ij = -W'_ij / r_ij`` and the volume of particle j is the reciprocal of
    its number density ``d_j = sum_k W_jk`` (self term included), summed over
    real *and* ghost neighbours of j, for ghosts too; the particles' own
    volumes are not used. In 1D the tensor part of their viscous force
    vanishes for a transverse velocity (the pair separation is along y, the velocity along x, so
    ``e_ij . v_ij = 0``), which
    leaves this Brookshaw operator with volumes ``1/d_j``. On a uniform
    lattice its ``y**2`` value is ``2 M_i / (dy d)``:
    ``2 (1 + 29/1296) / (1 + 7/3888)`` for the cubic at h = 1.2 dy
    (Source: Espanol & Revenga 2003, Phys. Rev. E 67:026705, its scalar 1D part).
    """

    references: ClassVar[str] = "Espanol P. & Revenga M. 2003, Phys. Rev. E 67:026705"

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        p = stencil.others
        w = _brookshaw_weights(stencil, 1.0 / stencil.number_density)
        return pair_matrix(stencil, p.i, p.j, w, difference=True)


def _numerator(stencil: Stencil) -> tuple[sp.csr_matrix, np.ndarray]:
    """``N f = 2 sum_j V_j F_ij (f_j - f_i - f'_i (y_j - y_i))`` as a matrix, and its first moment.

    ``f'_i`` is the Bonet-Lok corrected gradient (:attr:`Stencil.gradient_matrix`),
    so ``N`` annihilates every linear field on any particle set. Returns
    ``(N, m1)`` with ``m1_i = 2 sum_j V_j F_ij (y_j - y_i)``, zero on a
    symmetric stencil.
    """
    p = stencil.others
    w = _brookshaw_weights(stencil)
    B = pair_matrix(stencil, p.i, p.j, w, difference=True)
    m1 = np.bincount(p.i, -w * p.x, minlength=stencil.n_real)
    N = (B - sp.diags_array(m1) @ stencil.gradient_matrix).tocsr()
    return N, m1


@register("schwaiger")
@attrs.frozen
class Schwaiger(Laplacian):
    """Schwaiger (2008)-type: ``f''_i = 2 sum_j V_j (f_j - f_i - f'_i x_ji) G_ij / sum_j V_j x_ji**2 G_ij``.

    ``G_ij = W'_ij / r_ij``, ``x_ji = y_j - y_i`` and ``f'_i`` the Bonet-Lok
    corrected gradient. In 1D the normaliser ``sum_j V_j x_ji**2 G_ij`` is
    ``-M_i``, so the trace and the moment normalisations coincide and
    ``f''_i = (B f - m1_i f'_i) / M_i`` with ``B`` the Brookshaw difference sum
    and ``m1_i = 2 sum_j V_j F_ij x_ji``. Subtracting ``f'_i x_ji`` makes it
    exact for linear fields on any particle set; it is exact for quadratics
    only where the corrected gradient of a quadratic is exact (a symmetric
    stencil), and off by O(1) at a ghost-free free surface (Source: Schwaiger
    2008, IJNME 75:647, reduced to 1D, where its trace normalisation is the moment ``M_i``).
    Use it with the correction ``none``: it is normalised already.
    """

    references: ClassVar[str] = "Schwaiger H.F. 2008, Int. J. Numer. Meth. Eng. 75:647"

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        N, _ = _numerator(stencil)
        return (sp.diags_array(1.0 / stencil.grad_moment) @ N).tocsr()


@register("fatehi_manzari")
@attrs.frozen
class FatehiManzari(Laplacian):
    """Fatehi & Manzari (2011)-type: the Schwaiger numerator over its own value for a parabola.

    With ``N`` the numerator of :class:`Schwaiger`,
    ``f''_i = N f / N q`` where ``q(y) = (y - y_i)**2 / 2`` (so ``q'' = 1``)
    *including* the error of the corrected gradient on ``q``:
    ``N q = sum_j 2 V_j F_ij (x_ji**2 / 2 - gamma_i x_ji) = M_i - gamma_i m1_i``,
    ``gamma_i = sum_k V_k (x_ki**2 / 2) dW_ik/dy_i / M_i``. ``N`` annihilates
    linear fields and is linear, so ``N f = f'' N q`` for every quadratic:
    the operator is exact for quadratics on every 1D particle set, truncated
    supports at a ghost-free wall included. (Source: Fatehi & Manzari 2011,
    Comput. Math. Appl. 61:482, whose modified renormalisation tensor is a
    scalar in 1D; this 1D reduction is sph1d's.) Use it with
    the correction ``none``.
    """

    references: ClassVar[str] = "Fatehi R. & Manzari M.T. 2011, Comput. Math. Appl. 61:482"

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        N, m1 = _numerator(stencil)
        p = stencil.others
        half_x2 = 0.5 * p.x**2
        gamma = (
            np.bincount(
                p.i,
                stencil.volume[p.j] * half_x2 * stencil.dW_others * np.sign(p.x),
                minlength=stencil.n_real,
            )
            / stencil.grad_moment
        )
        return (sp.diags_array(1.0 / (stencil.grad_moment - gamma * m1)) @ N).tocsr()


@register("direct")
@attrs.frozen
class DirectSecondDerivative(Laplacian):
    """Direct kernel second derivative: ``f''_i = sum_j V_j f_j W''(r_ij)``, self term included.

    Not invariant under ``f -> f + const`` (on a lattice ``sum_j V_j W''`` is
    not zero), so its error grows like ``|f| / dy**2``: kept as the textbook
    reference it is (the lattice sum ``sum_j V_j W''_ij`` is ``-125/648 / dy**2`` for the cubic at
    h = 1.2 dy; docs/components.md).
    """

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        p = stencil.pairs
        w = stencil.volume[p.j] * stencil.kernel.d2W(p.r)
        return pair_matrix(stencil, p.i, p.j, w, difference=False)


@register("direct_difference")
@attrs.frozen
class DirectDifference(Laplacian):
    """Difference form of the kernel second derivative: ``f''_i = sum_j V_j (f_j - f_i) W''(r_ij)``.

    Subtracting ``f_i sum_j V_j W''_ij`` makes :class:`DirectSecondDerivative`
    exact for constants (and, on a symmetric stencil, for linear fields), but
    the lattice bias stays: ``y**2`` gives ``2 (1 + 79/1296)`` for the cubic at
    h = 1.2 dy and ``2 (1 - 561/28561)`` at 1.3 dy (docs/components.md).
    """

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        p = stencil.others
        w = stencil.volume[p.j] * stencil.kernel.d2W(p.r)
        return pair_matrix(stencil, p.i, p.j, w, difference=True)
