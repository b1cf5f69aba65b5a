"""Operators on fixed particles: sparse matrices over real and ghost points, the ghost rule composed once.

On fixed particles every SPH sum is a fixed linear map. An operator ``D`` is a
sparse ``(n_real, n_points)`` matrix over the real particles and the ghosts
of a field (:class:`~sph1d.fixed.stencil.Stencil`); the field's boundary
treatments give the ghost values as ``v_g = G v + sum_k e_k value_k(t)``
(:mod:`sph1d.fixed.boundaries`). :class:`FieldOperators` composes the two
once, so that a physics writes its right-hand side from operators on the
real values only:

    D v_ext = (D_r + D_g G) v + sum_k (D_g e_k) value_k(t)    -> :class:`Affine`

An :class:`Affine` is ``M v + c(t)``: a constant sparse matrix and a
constant vector plus time-dependent terms (a wall that moves). Affine
operators add and scale, so a linear physics returns, for example,
``nu * ops.laplacian() - c * ops.gradient()`` and the model turns it into
``dv/dt = A v + b(t)``. A nonlinear physics applies operators inside its
right-hand side, on the extended values (:meth:`FieldOperators.extend`), and
builds its Jacobian from the same matrices (``D_r + D_g G``).

The first-derivative operators are components of the ``gradient`` registry
(``[gradient] name = ...`` in a case file). In 1D with ``V_j = m_j / rho_j``
and ``dW_ij/dx_i = W'(r_ij) sign(x_i - x_j)``:

===============  =====================================================  =================================
name             ``f'_i =``                                             exact for (uniform lattice order)
===============  =====================================================  =================================
``standard``     ``sum_j V_j f_j dW_ij/dx_i``                            nothing (a lattice bias)
``difference``   ``sum_j V_j (f_j - f_i) dW_ij/dx_i``                    constants (bias on linear f)
``symmetric``    ``sum_j V_j (f_j + f_i) dW_ij/dx_i``                    nothing; conserves sum_i V_i f'_i
``corrected``    ``sum_j V_j (f_j - f_i) dW_ij/dx_i / M_i``              linear fields (second order)
===============  =====================================================  =================================

with ``M_i = sum_j V_j (x_j - x_i) dW_ij/dx_i`` the Bonet-Lok normaliser
(Bonet & Lok, CMAME 180 (1999) 97; Randles & Libersky 1996). On a uniform
lattice ``M_i`` is the lattice moment (``1 + 29/1296`` for the cubic kernel
at ``h = 1.2 dx``), so the uncorrected difference form is that much too
steep; the corrected form is exact for linear fields on any particle set and
its truncation error is second order where the stencil is full.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np
import scipy.sparse as sp

from ..registry import Registry
from .boundaries import Ghosts
from .stencil import Stencil

#: A ghost layer's value: a number or a function of time.
Value = float | Callable[[float], float]


@attrs.frozen(eq=False)
class Affine:
    """``M @ v + const + sum_k vector_k * value_k(t)``: a linear operator with its boundary offsets.

    ``terms`` are ``(vector, value)`` pairs, ``value`` a number or a callable
    of time. Affine operators add, subtract and scale by numbers; the terms
    keep their order, so a sum evaluates its source in the order it was
    written (results are reproducible to the last bit).
    """

    M: sp.csr_matrix
    const: np.ndarray
    terms: tuple[tuple[np.ndarray, Value], ...] = ()

    @classmethod
    def constant(cls, vector: np.ndarray) -> Affine:
        """A source ``s`` (no operator): ``0 v + s``."""
        v = np.asarray(vector, dtype=float)
        return cls(sp.csr_matrix((v.size, v.size)), v)

    @property
    def n(self) -> int:
        return int(self.M.shape[0])

    @property
    def autonomous(self) -> bool:
        return not any(callable(value) for _, value in self.terms)

    def offset(self, t: float) -> np.ndarray:
        """``const + sum_k vector_k value_k(t)``."""
        out = self.const
        for vec, value in self.terms:
            out = out + vec * (value(t) if callable(value) else value)
        return out

    def __call__(self, v: np.ndarray, t: float = 0.0) -> np.ndarray:
        return self.M @ v + self.offset(t)

    def __add__(self, other: Affine) -> Affine:
        if not isinstance(other, Affine):
            return NotImplemented
        if self.M.shape != other.M.shape:
            raise ValueError(f"operators of shapes {self.M.shape} and {other.M.shape} do not add")
        if other.M.nnz == 0 or self.M.nnz == 0:  # a source added: no sparse sum of the whole operator
            M = (other.M if self.M.nnz == 0 else self.M).tocsr()
        else:
            M = (self.M + other.M).tocsr()
        return Affine(M, self.const + other.const, self.terms + other.terms)

    def __neg__(self) -> Affine:
        return -1.0 * self

    def __sub__(self, other: Affine) -> Affine:
        return self + (-other)

    def __mul__(self, k: float) -> Affine:
        k = float(k)
        return Affine(
            (k * self.M).tocsr(),
            k * self.const,
            tuple((k * vec, value) for vec, value in self.terms),
        )

    __rmul__ = __mul__

    def linear_form(
        self,
    ) -> tuple[sp.csr_matrix, np.ndarray, tuple[tuple[np.ndarray, Callable[[float], float]], ...]]:
        """``(A, b, forcing)`` for :class:`~sph1d.system.LinearSystem`: numbers folded into ``b``."""
        A = self.M.tocsr()
        A.sum_duplicates()
        A.sort_indices()
        b = self.const
        forcing = []
        for vec, value in self.terms:
            if callable(value):
                forcing.append((vec, value))
            else:
                b = b + vec * value
        return A, b, tuple(forcing)


def block(rows: Sequence[Sequence[Affine | None]]) -> Affine:
    """Several fields' operators as one: ``[[A_uu, A_uT], [A_Tu, A_TT]]`` (None for a zero block).

    The state of a multi-field system holds the fields one after another
    (:meth:`sph1d.system.System.pack`); row ``k`` of blocks gives the rate of field ``k``.
    """
    sizes = [next(a.n for a in row if a is not None) for row in rows]
    mats = [[None if a is None else a.M for a in row] for row in rows]
    const = np.concatenate(
        [
            sum((a.const for a in row if a is not None), np.zeros(n))
            for row, n in zip(rows, sizes, strict=True)
        ]
    )
    starts = np.concatenate([[0], np.cumsum(sizes)])
    terms = []
    for k, row in enumerate(rows):
        for a in row:
            if a is None:
                continue
            for vec, value in a.terms:
                full = np.zeros(starts[-1])
                full[starts[k] : starts[k + 1]] = vec
                terms.append((full, value))
    return Affine(sp.bmat(mats, format="csr"), const, tuple(terms))


# -- first-derivative operators ------------------------------------------------------------------

gradients: Registry[Gradient] = Registry("gradient", "sph1d.gradients", plural="gradient operators")
register = gradients.register


@attrs.frozen
class Gradient:
    """Base class of first-derivative operators: ``matrix(stencil) -> (n_real, n_points)`` CSR.

    ``exact_for`` says what the operator differentiates exactly on any
    particle set (``"linear"``, ``"constant"`` or ``"nothing"``); ``order`` is
    its order of accuracy on a full uniform stencil.
    """

    exact_for: ClassVar[str] = "nothing"
    order: ClassVar[int] = 0

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        raise NotImplementedError


gradients.base = Gradient


def _kernel_gradient(stencil: Stencil) -> tuple[Any, np.ndarray]:
    """The pairs ``i != j`` and ``V_j dW_ij/dx_i`` on them."""
    p = stencil.others
    return p, stencil.volume[p.j] * stencil.dW_others * np.sign(p.x)


@register("standard")
@attrs.frozen
class StandardGradient(Gradient):
    """``f'_i = sum_j V_j f_j dW_ij/dx_i``: the plain kernel sum (a lattice bias; not exact for constants)."""

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        p, w = _kernel_gradient(stencil)
        return sp.csr_matrix((w, (p.i, p.j)), shape=(stencil.n_real, stencil.n_points))


@register("difference")
@attrs.frozen
class DifferenceGradient(Gradient):
    """``f'_i = sum_j V_j (f_j - f_i) dW_ij/dx_i`` (antisymmetric form): exact for constants."""

    exact_for = "constant"

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        p, w = _kernel_gradient(stencil)
        return stencil.difference_matrix(p.i, p.j, w)


@register("symmetric")
@attrs.frozen
class SymmetricGradient(Gradient):
    """``f'_i = sum_j V_j (f_j + f_i) dW_ij/dx_i``: pairwise conservative, not consistent for constants."""

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        p, w = _kernel_gradient(stencil)
        n = stencil.n_real
        rows = np.concatenate((p.i, np.arange(n)))
        cols = np.concatenate((p.j, np.arange(n)))
        vals = np.concatenate((w, np.bincount(p.i, w, minlength=n)))
        return sp.csr_matrix((vals, (rows, cols)), shape=(n, stencil.n_points))


@register("corrected")
@attrs.frozen
class CorrectedGradient(Gradient):
    """Bonet-Lok corrected ``f'_i = sum_j V_j (f_j - f_i) dW_ij/dx_i / M_i``: exact for linear fields."""

    exact_for = "linear"
    order = 2

    def matrix(self, stencil: Stencil) -> sp.csr_matrix:
        return stencil.gradient_matrix


# -- one field's operators ------------------------------------------------------------------------


def _split_columns(D: sp.csr_matrix, n: int) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """``D[:, :n]`` and ``D[:, n:]``, the second built from its few entries only.

    Ghost columns hold a few entries per boundary row; scipy's column slices
    would each copy all of ``D``. The same entries, the same numbers.
    """
    ghost = D.indices >= n
    where = np.flatnonzero(ghost)
    rows = np.searchsorted(D.indptr, where, side="right") - 1
    G = sp.csr_matrix((D.data[where], (rows, D.indices[where] - n)), shape=(D.shape[0], D.shape[1] - n))
    if where.size == 0:
        return sp.csr_matrix((D.data, D.indices, D.indptr), shape=(D.shape[0], n)), G
    keep = ~ghost
    removed = np.concatenate(([0], np.cumsum(np.bincount(rows, minlength=D.shape[0]))))
    real = sp.csr_matrix((D.data[keep], D.indices[keep], D.indptr - removed), shape=(D.shape[0], n))
    return real, G


def _add_in_rows(A: sp.csr_matrix, T: sp.csr_matrix) -> sp.csr_matrix:
    """``A + T`` for a ``T`` whose entries sit in a few rows: only those rows are added.

    The ghost rule couples only the rows near a wall; a whole-matrix sum would
    copy every row. Each sum ``a_ij + t_ij`` is the one scipy forms.
    """
    touched = np.flatnonzero(np.diff(T.indptr))
    if touched.size == 0:
        return A
    if touched.size > A.shape[0] // 8:
        return sp.csr_matrix(A + T)
    S = sp.csr_matrix(A[touched] + T[touched])
    counts = np.diff(A.indptr)
    counts[touched] = np.diff(S.indptr)
    indptr = np.concatenate(([0], np.cumsum(counts))).astype(np.result_type(A.indptr, S.indptr))
    data_parts, index_parts = [], []
    previous = 0  # the first row not yet copied
    for k, row in enumerate(touched):  # a few rows: the ones next to a wall
        kept, added = slice(A.indptr[previous], A.indptr[row]), slice(S.indptr[k], S.indptr[k + 1])
        data_parts += [A.data[kept], S.data[added]]
        index_parts += [A.indices[kept], S.indices[added]]
        previous = int(row) + 1
    data_parts.append(A.data[A.indptr[previous] : A.indptr[-1]])
    index_parts.append(A.indices[A.indptr[previous] : A.indptr[-1]])
    return sp.csr_matrix(
        (np.concatenate(data_parts), np.concatenate(index_parts).astype(indptr.dtype), indptr), shape=A.shape
    )


@attrs.define(eq=False)
class FieldOperators:
    """A field's stencil (real then ghost points) and ghost rule; composes operators with the rule.

    ``layers`` are the field's ghost layers in the order their points follow
    the real particles in ``stencil``. ``laplacian_op``, ``correction`` and
    ``gradient_op`` are the case's choices (``[laplacian]``, its
    ``correction``, ``[gradient]``), used when a physics asks for "the"
    Laplacian or gradient.
    """

    stencil: Stencil
    layers: Sequence[Ghosts]
    laplacian_op: Any = None
    correction: Any = None
    gradient_op: Any = None
    _G: sp.csr_matrix | None = attrs.field(default=None, init=False)
    _laplacians: list[tuple[Any, Any, sp.csr_matrix]] = attrs.field(factory=list, init=False)

    @property
    def n(self) -> int:
        return self.stencil.n_real

    @property
    def G(self) -> sp.csr_matrix:
        """The ghost values' dependence on the real ones: ``v_g = G v + offsets``."""
        if self._G is None:
            layers = list(self.layers)
            self._G = sp.vstack([g.G for g in layers], format="csr") if layers else sp.csr_matrix((0, self.n))
        return self._G

    def compose(self, D: sp.spmatrix) -> Affine:
        """``D`` over real and ghost points as an :class:`Affine` of the real values."""
        D = sp.csr_matrix(D)
        n = self.n
        real, ghost = _split_columns(D, n)
        terms = []
        start = 0
        for g in self.layers:
            cols = slice(start, start + len(g))
            start += len(g)
            terms.append((ghost[:, cols] @ g.offset, g.value))
        return Affine(_add_in_rows(real, sp.csr_matrix(ghost @ self.G)), np.zeros(n), tuple(terms))

    def laplacian_matrix(self, laplacian: Any = None, correction: Any = None) -> sp.csr_matrix:
        """The corrected Laplacian over real and ghost points (the case's unless given)."""
        lap = self.laplacian_op if laplacian is None else laplacian
        corr = self.correction if correction is None else correction
        if lap is None or corr is None:
            raise ValueError("no Laplacian chosen for this field (the case's [laplacian] section)")
        for known_lap, known_corr, L in self._laplacians:  # assembled once per pair of components
            if known_lap is lap and known_corr is corr:
                return L
        L = corr.apply(self.stencil, lap.matrix(self.stencil)).tocsr()
        self._laplacians.append((lap, corr, L))
        return L

    def laplacian(self, laplacian: Any = None, correction: Any = None) -> Affine:
        """The Laplacian (the case's, unless given), corrected, composed with the ghost rule."""
        return self.compose(self.laplacian_matrix(laplacian, correction))

    def gradient_matrix(self, gradient: Gradient | str | None = None) -> sp.csr_matrix:
        """A first derivative over real and ghost points: a :data:`gradients` component, else the case's."""
        g = self.gradient_op if gradient is None else gradient
        if g is None:
            g = "corrected"
        g = gradients.create(g) if isinstance(g, str) else g
        return sp.csr_matrix(g.matrix(self.stencil))

    def gradient(self, gradient: Gradient | str | None = None) -> Affine:
        """A first derivative (the case's ``[gradient]`` unless given), composed with the ghost rule."""
        return self.compose(self.gradient_matrix(gradient))

    def interpolation(self, *, normalised: bool = True) -> Affine:
        """``f_i = sum_j V_j f_j W_ij`` (divided by the Shepard sum ``sum_j V_j W_ij`` if ``normalised``)."""
        st = self.stencil
        p = st.pairs
        w = st.volume[p.j] * st.W_pairs
        if normalised:
            w = w / st.shepard_sum[p.i]
        return self.compose(sp.csr_matrix((w, (p.i, p.j)), shape=(st.n_real, st.n_points)))

    def extend(self, v: np.ndarray, t: float = 0.0) -> np.ndarray:
        """Values on real and ghost points: ``[v, G v + offsets(t)]`` (for nonlinear terms)."""
        parts = [np.asarray(v, dtype=float)]
        start = 0
        Gv = self.G @ v
        for g in self.layers:
            value = g.value(t) if callable(g.value) else g.value
            parts.append(Gv[start : start + len(g)] + g.offset * value)
            start += len(g)
        return np.concatenate(parts)

    def extension_matrix(self) -> sp.csr_matrix:
        """``E`` with ``extend(v) = E v + offsets``: ``d v_ext / d v``, for Jacobians of nonlinear terms."""
        return sp.vstack([sp.identity(self.n, format="csr"), self.G], format="csr")
