"""The discretisation context shared by operators and corrections.

A :class:`Stencil` holds every point an SPH sum runs over (the real particles
first, then the ghosts), their volumes ``m/rho``, the kernel, and the
neighbour pairs with targets on the real particles. The pairs, and the
kernel values and derivatives on them, are computed once, on first use, and
shared by every operator and correction.
"""

from __future__ import annotations

from functools import cached_property

import attrs
import numpy as np
import scipy.sparse as sp

from ..kernels import Kernel
from ..neighbours import Pairs, find_pairs


@attrs.define(slots=False, eq=False)
class Stencil:
    """Points ``y`` (real then ghost), ``volume``, ``n_real``, ``kernel`` and their pairs."""

    y: np.ndarray
    volume: np.ndarray
    n_real: int
    kernel: Kernel

    @cached_property
    def pairs(self) -> Pairs:
        """Pairs (i real target, j any source) within the kernel support, self pairs included."""
        return find_pairs(self.y[: self.n_real], self.y, self.kernel.radius)

    @cached_property
    def others(self) -> Pairs:
        """The pairs without the self pairs (i != j)."""
        p = self.pairs
        return p.select(p.i != p.j)

    @property
    def n_points(self) -> int:
        return int(self.y.size)

    @cached_property
    def W_pairs(self) -> np.ndarray:
        """``W(r_ij)`` on :attr:`pairs`, evaluated once."""
        return self.kernel.W(self.pairs.r)

    @cached_property
    def dW_others(self) -> np.ndarray:
        """``W'(r_ij) = dW/dr`` on :attr:`others`, evaluated once for every operator that needs it."""
        return self.kernel.dW(self.others.r)

    @cached_property
    def grad_moment(self) -> np.ndarray:
        """``sum_j V_j (y_j - y_i) dW_ij/dy_i = -sum_j V_j r_ij W'_ij`` per real particle.

        The Bonet-Lok normaliser (its reciprocal) and, in 1D, exactly the
        discrete Brookshaw moment (docs/components.md, "Corrections").
        """
        p = self.others
        return np.bincount(p.i, -self.volume[p.j] * p.r * self.dW_others, minlength=self.n_real)

    @cached_property
    def shepard_sum(self) -> np.ndarray:
        """``sum_j V_j W_ij`` per real particle, self term included."""
        p = self.pairs
        return np.bincount(p.i, self.volume[p.j] * self.W_pairs, minlength=self.n_real)

    # -- additive helpers for the renormalised operators ----------------------
    @cached_property
    def all_pairs(self) -> Pairs:
        """Pairs with targets on *every* point (real and ghost), self pairs included.

        For sums a source point itself needs, such as the number density of a
        ghost (Espanol & Revenga's volumes), which runs over real and ghost
        neighbours alike.
        """
        return find_pairs(self.y, self.y, self.kernel.radius)

    @cached_property
    def number_density(self) -> np.ndarray:
        """``d_j = sum_k W_jk`` at every point (real and ghost), self term included."""
        p = self.all_pairs
        return np.bincount(p.i, self.kernel.W(p.r), minlength=self.n_points)

    @cached_property
    def _difference_layout(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Where :attr:`others` and the diagonal go in a difference matrix's CSR arrays.

        Row ``i`` holds its pairs in the order of :attr:`others`, then its diagonal: the layout
        scipy's coordinate conversion gives (so the sums come out the same to the last bit),
        computed once per stencil instead of sorting coordinates for every operator.
        """
        p = self.others
        n = self.n_real
        off = np.arange(len(p)) + p.i  # each earlier row holds one diagonal entry more
        ends = np.cumsum(np.bincount(p.i, minlength=n))
        diagonal = ends + np.arange(n)
        indptr = np.concatenate(([0], diagonal + 1))
        indices = np.empty(len(p) + n, dtype=np.result_type(p.j.dtype, np.int32))
        indices[off] = p.j
        indices[diagonal] = np.arange(n)
        return off, diagonal, indices, indptr

    def difference_matrix(self, i: np.ndarray, j: np.ndarray, w: np.ndarray) -> sp.csr_matrix:
        """Sparse ``(n_real, n_points)`` matrix of ``sum_j w_ij (f_j - f_i)`` over pairs ``(i, j)``."""
        n = self.n_real
        if i is self.others.i and j is self.others.j:  # the stencil's own pairs: a layout known
            off, diagonal, indices, indptr = self._difference_layout
            data = np.empty(indices.size)
            data[off] = w
            data[diagonal] = -np.bincount(i, w, minlength=n)
            return sp.csr_matrix((data, indices, indptr), shape=(n, self.n_points))
        rows = np.concatenate((i, np.arange(n)))
        cols = np.concatenate((j, np.arange(n)))
        vals = np.concatenate((w, -np.bincount(i, w, minlength=n)))
        return sp.csr_matrix((vals, (rows, cols)), shape=(n, self.n_points))

    @cached_property
    def gradient_matrix(self) -> sp.csr_matrix:
        """Bonet-Lok corrected gradient ``f'_i = sum_j V_j (f_j - f_i) dW_ij/dy_i / M_i``.

        ``dW_ij/dy_i = W'(r_ij) sign(y_i - y_j)`` and ``M_i`` is
        :attr:`grad_moment`, so the gradient is exact for linear fields on any
        particle set (Bonet & Lok 1999, Comput. Methods Appl. Mech. Eng. 180:97).
        """
        p = self.others
        w = self.volume[p.j] * self.dW_others * np.sign(p.x) / self.grad_moment[p.i]
        return self.difference_matrix(p.i, p.j, w)
