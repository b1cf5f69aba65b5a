"""Smoothing kernels in one dimension, and their registry.

A kernel is ``W(r, h) = sigma / h * w(q)`` with ``q = r / h``, zero for
``q >= support``. Its derivatives with respect to ``r`` are
``dW/dr = sigma / h**2 * w'(q)`` and ``d2W/dr2 = sigma / h**3 * w''(q)``.

Piecewise-polynomial kernels are written once, as exact :class:`Poly` pieces;
the numeric functions and the symbolic form used by
:mod:`sph1d.kernel_checks` are both derived from those pieces. Formulas and
constants: docs/kernels.md (B-splines: Monaghan & Lattanzio 1985, A&A 149:135;
Wendland 1995, Adv. Comput. Math. 4:389, in their 1D form, support 2h; Gaussian cut at 3h).

>>> import sph1d
>>> k = sph1d.kernels.create("cubic", h=0.1)
>>> float(k.W(0.0))   # 2/(3h)
6.666666666666666
"""

from __future__ import annotations

import math
from fractions import Fraction as Fr
from typing import Any, ClassVar

import attrs
import numpy as np

from .errors import ParameterError
from .polynomial import Poly
from .registry import Registry
from .validators import positive as _positive

registry: Registry[Kernel] = Registry("kernel", "sph1d.kernels")
register = registry.register
create = registry.create
names = registry.names
get = registry.get


class IncompleteKernelError(ParameterError):
    """A kernel class asked for a value it cannot give: it defines no ``sigma`` or no shape ``w``."""


@attrs.frozen
class Kernel:
    """Base class of kernels: subclasses give ``sigma``, ``support``, ``w``, ``dw``, ``d2w``.

    ``continuity`` is the declared smoothness class C^k of the even extension
    W(|x|); :mod:`sph1d.kernel_checks` verifies it.
    """

    h: float = attrs.field(converter=float, validator=_positive)

    support: ClassVar[float]
    sigma: ClassVar[float | Fr]  # exact (a Fraction) for the polynomial kernels
    continuity: ClassVar[int]

    #: set on each registered kernel class by :data:`registry`
    registered_name: ClassVar[str]

    # dimensionless shape and its q-derivatives, vectorised, zero beyond support
    def w(self, q: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def dw(self, q: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def d2w(self, q: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    @property
    def radius(self) -> float:
        """Support radius in metres, ``support * h``."""
        return self.support * self.h

    def _incomplete(self, what: str) -> IncompleteKernelError:
        return IncompleteKernelError(
            f"{type(self).__qualname__} is not a complete kernel class (it does not define {what});"
            f" create a registered one: {', '.join(names())}"
        )

    def _sigma(self) -> float:
        """``sigma`` as a float; a class without it (the base class) is a ParameterError."""
        sigma = getattr(type(self), "sigma", None)
        if sigma is None:
            raise self._incomplete("sigma, its normalisation")
        return float(sigma)

    def _shape(self, fn: Any, q: np.ndarray) -> np.ndarray:
        """``fn(q)`` (``w``, ``dw`` or ``d2w``); one the class does not define is a ParameterError."""
        try:
            return fn(q)
        except NotImplementedError:
            raise self._incomplete(f"{fn.__name__}(q), its shape") from None

    def _q(self, r: Any) -> np.ndarray:
        """``|r| / h`` for distances ``r``: a number or an array of numbers (else a ParameterError)."""
        try:
            if r is None or isinstance(r, str | bytes):
                raise TypeError
            a = np.asarray(r, dtype=float)
        except (TypeError, ValueError):
            name = getattr(type(self), "registered_name", type(self).__qualname__)
            raise ParameterError(
                f"kernel {name!r}: a distance r is a number or an array of numbers (in m), got {r!r:.60}"
            ) from None
        return np.abs(a) / self.h

    def W(self, r: Any) -> np.ndarray:
        """Kernel value at distance ``r`` (array or scalar)."""
        return self._sigma() / self.h * self._shape(self.w, self._q(r))

    def dW(self, r: Any) -> np.ndarray:
        """dW/dr at distance ``r >= 0`` (non-positive for a bell-shaped kernel)."""
        return self._sigma() / self.h**2 * self._shape(self.dw, self._q(r))

    def d2W(self, r: Any) -> np.ndarray:
        """d2W/dr2 at distance ``r >= 0``."""
        return self._sigma() / self.h**3 * self._shape(self.d2w, self._q(r))

    def symbolic(self) -> tuple[Any, Any, list[tuple[Any, Any, Any]]]:
        """``(q, sigma, [(lo, hi, w_expr), ...])`` as SymPy objects, for the checks.

        Imports SymPy, so it is only called by :mod:`sph1d.kernel_checks`.
        """
        raise NotImplementedError


registry.base = Kernel


@attrs.frozen
class PiecewisePolynomialKernel(Kernel):
    """A kernel whose shape ``w(q)`` is an exact polynomial on each piece.

    ``pieces`` is a tuple of ``(upper_breakpoint, Poly)``, the first piece
    starting at q = 0 and the last ending at ``support``.
    """

    pieces: ClassVar[tuple[tuple[Fr, Poly], ...]]

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        if "pieces" in cls.__dict__:
            cls.support = float(cls.pieces[-1][0])

    @classmethod
    def _tables(cls) -> tuple[np.ndarray, np.ndarray, tuple[tuple[Poly, ...], ...]]:
        """``(breaks, ends, taylor)`` derived from ``pieces``: made on first use, kept on the class.

        Each piece is split at its midpoint; each half is the Taylor polynomial about its
        own end of the piece, evaluated in t = q - end (``breaks``: upper bounds of the
        halves; ``taylor[order][half]``). Made when a kernel is first evaluated, not when
        its class is defined: exact rational arithmetic on every piece of every kernel
        took most of the time of importing this module.
        """
        owner: Any = next(c for c in cls.__mro__ if "pieces" in c.__dict__)
        tables = owner.__dict__.get("_derived")
        if tables is None:
            his = [Fr(b) for b, _ in owner.pieces]
            los = [Fr(0), *his[:-1]]
            w = tuple(p for _, p in owner.pieces)
            d1 = tuple(p.deriv() for p in w)
            d2 = tuple(p.deriv() for p in d1)
            ends = list(zip(los, his, strict=True))
            tables = (
                np.array([float(x) for a, b in ends for x in ((a + b) / 2, b)]),
                np.array([float(x) for a, b in ends for x in (a, b)]),
                tuple(
                    tuple(_shifted(p, x) for p, (a, b) in zip(polys, ends, strict=True) for x in (a, b))
                    for polys in (w, d1, d2)
                ),
            )
            owner._derived = tables
        return tables

    def _eval(self, q: np.ndarray, order: int) -> np.ndarray:
        """The ``order``-th derivative of w, each piece expanded about its nearer end.

        Near the support the kernel vanishes to high order and the monomial form
        loses it in cancellation (Wendland C6: 1.3e-13 of max|W''| near q = 2; the
        quintic: w < 0 at q = 3 - ulp); in powers of ``q - end`` it keeps its
        relative accuracy and its sign there.
        """
        breaks, ends, taylor = self._tables()
        q = np.asarray(q, dtype=float)
        out = np.zeros(q.shape)
        half = np.searchsorted(breaks, q, side="right")
        for k, p in enumerate(taylor[order]):
            sel = half == k
            if sel.any():
                out[sel] = p(q[sel] - ends[k])
        return out

    def w(self, q: np.ndarray) -> np.ndarray:
        return self._eval(q, 0)

    def dw(self, q: np.ndarray) -> np.ndarray:
        return self._eval(q, 1)

    def d2w(self, q: np.ndarray) -> np.ndarray:
        return self._eval(q, 2)

    def symbolic(self) -> tuple[Any, Any, list[tuple[Any, Any, Any]]]:
        import sympy as sp

        q = sp.Symbol("q", nonnegative=True)
        out, lo = [], sp.Integer(0)
        for hi, p in self.pieces:
            expr = sum(sp.Rational(c.numerator, c.denominator) * q**i for i, c in enumerate(p.coeffs))
            hi_s = sp.Rational(Fr(hi).numerator, Fr(hi).denominator)
            out.append((lo, hi_s, sp.expand(expr)))
            lo = hi_s
        sig = Fr(self.sigma)
        return q, sp.Rational(sig.numerator, sig.denominator), out


def _shifted(p: Poly, a: Fr) -> Poly:
    """The coefficients of ``p`` in powers of ``(q - a)``: ``p(q) = sum_k c_k (q - a)**k``."""
    out, t_plus_a = Poly(), Poly.q() + a
    for c in reversed(p.coeffs):
        out = out * t_plus_a + c
    return out


q = Poly.q()


@register("cubic")
@attrs.frozen
class CubicSpline(PiecewisePolynomialKernel):
    """Cubic B-spline M4, support 2h (Monaghan & Lattanzio 1985; the paper's eq. 6)."""

    references: ClassVar[str] = "Monaghan J.J. & Lattanzio J.C. 1985, Astron. Astrophys. 149:135"

    sigma = Fr(2, 3)
    continuity = 2
    pieces = ((Fr(1), 1 - Fr(3, 2) * q**2 + Fr(3, 4) * q**3), (Fr(2), (2 - q) ** 3 / 4))


@register("quartic")
@attrs.frozen
class QuarticSpline(PiecewisePolynomialKernel):
    """Quartic B-spline M5, support 2.5h."""

    sigma = Fr(1, 24)
    continuity = 3
    pieces = (
        (Fr(1, 2), (Fr(5, 2) - q) ** 4 - 5 * (Fr(3, 2) - q) ** 4 + 10 * (Fr(1, 2) - q) ** 4),
        (Fr(3, 2), (Fr(5, 2) - q) ** 4 - 5 * (Fr(3, 2) - q) ** 4),
        (Fr(5, 2), (Fr(5, 2) - q) ** 4),
    )


@register("quintic")
@attrs.frozen
class QuinticSpline(PiecewisePolynomialKernel):
    """Quintic B-spline M6, support 3h."""

    sigma = Fr(1, 120)
    continuity = 4
    pieces = (
        (Fr(1), (3 - q) ** 5 - 6 * (2 - q) ** 5 + 15 * (1 - q) ** 5),
        (Fr(2), (3 - q) ** 5 - 6 * (2 - q) ** 5),
        (Fr(3), (3 - q) ** 5),
    )


@register("wendland_c2")
@attrs.frozen
class WendlandC2(PiecewisePolynomialKernel):
    """Wendland C2 in its 1D form phi_{2,1}, support 2h (Wendland 1995)."""

    references: ClassVar[str] = "Wendland H. 1995, Adv. Comput. Math. 4:389"

    sigma = Fr(5, 8)
    continuity = 2
    pieces = ((Fr(2), (1 - q / 2) ** 3 * (1 + Fr(3, 2) * q)),)


@register("wendland_c4")
@attrs.frozen
class WendlandC4(PiecewisePolynomialKernel):
    """Wendland C4 in its 1D form phi_{3,2}, support 2h (Wendland 1995)."""

    references: ClassVar[str] = "Wendland H. 1995, Adv. Comput. Math. 4:389"

    sigma = Fr(3, 4)
    continuity = 4
    pieces = ((Fr(2), (1 - q / 2) ** 5 * (1 + Fr(5, 2) * q + 2 * q**2)),)


@register("wendland_c6")
@attrs.frozen
class WendlandC6(PiecewisePolynomialKernel):
    """Wendland C6 in its 1D form phi_{4,3}, support 2h (Wendland 1995)."""

    references: ClassVar[str] = "Wendland H. 1995, Adv. Comput. Math. 4:389"

    sigma = Fr(55, 64)
    continuity = 6
    pieces = ((Fr(2), (1 - q / 2) ** 7 * (1 + Fr(7, 2) * q + Fr(19, 4) * q**2 + Fr(21, 8) * q**3)),)


_E9 = math.exp(-9.0)


@register("gaussian")
@attrs.frozen
class Gaussian(Kernel):
    """Gaussian cut at 3h and shifted to vanish there: w = exp(-q^2) - exp(-9).

    The shift makes W continuous at the cut, so the identity
    -integral |q| w'(q) dq = 1 that normalises the Brookshaw Laplacian holds
    exactly (a plainly truncated Gaussian gives 0.99958; docs/kernels.md, "Why the
    Gaussian is shifted").
    sigma = 1 / (sqrt(pi) erf(3) - 6 exp(-9)).
    """

    support = 3.0
    sigma = 1.0 / (math.sqrt(math.pi) * math.erf(3.0) - 6.0 * _E9)
    continuity = 0

    def w(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        return np.where(q < 3.0, np.exp(-q * q) - _E9, 0.0)

    def dw(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        return np.where(q < 3.0, -2.0 * q * np.exp(-q * q), 0.0)

    def d2w(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        return np.where(q < 3.0, (4.0 * q * q - 2.0) * np.exp(-q * q), 0.0)

    def symbolic(self) -> tuple[Any, Any, list[tuple[Any, Any, Any]]]:
        import sympy as sp

        q = sp.Symbol("q", nonnegative=True)
        sigma = 1 / (sp.sqrt(sp.pi) * sp.erf(3) - 6 * sp.exp(-9))
        return q, sigma, [(sp.Integer(0), sp.Integer(3), sp.exp(-(q**2)) - sp.exp(-9))]
