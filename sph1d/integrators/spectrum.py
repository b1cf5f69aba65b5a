"""The operator's spectral radius and a method's real- and imaginary-axis stability limits.

An explicit Runge-Kutta step on ``dv/dt = A v + b`` multiplies each
eigencomponent of ``v - v_s`` by ``R(dt lambda)``, with ``R`` the method's
stability polynomial. The eigenvalues of the fixed-particle SPH operators are
real and negative (NUMERICS_REFERENCE 2.4: for every operator, kernel and
ghost rule in that sweep), so the step is stable when
``dt |lambda_max| <= z_stab`` with ``z_stab`` the length of the stability
interval on the negative real axis: 2 for Euler and every two-stage
second-order method, 2.5127 for three-stage third-order methods, 2.7853 for
four-stage fourth-order ones (NUMERICS_REFERENCE 4.2).

``|lambda_max|`` is estimated with a short Arnoldi run (Saad, *Numerical
Methods for Large Eigenvalue Problems*, 2nd ed., SIAM 2011, ch. 6): its largest
Ritz value approaches the extreme eigenvalue from inside the spectrum, within
about 0.2 % after 20 steps for the SPH operators here, whose top eigenvalues
cluster (the symbol is flat at ``k dy = pi``). The estimate is raised by a 1 %
margin and capped by ``min(||A||_inf, ||A||_1)``, a guaranteed upper bound
(Gershgorin's row and column discs), which is itself within about 5 % of
``|lambda_max|`` for these operators. Cost: 20 mat-vecs and ``20 x N`` doubles,
once per system. Up to N = 64 the run spans the whole space and the Ritz
values are the eigenvalues (no margin).

Advection. A central first-derivative operator has imaginary eigenvalues
(``i c k`` for a Fourier mode, up to ``|c| / dx`` in magnitude), so a method
also needs ``z_i``, the length of its stability interval on the imaginary
axis: ``|R(iy)| <= 1`` for ``0 <= y <= z_i``. From
``|R(iy)|**2 - 1 = E(y)``, an even polynomial: ``z_i = 0`` for forward Euler
(``E = y**2``) and every two-stage second-order method (``E = y**4 / 4``),
``sqrt(3)`` for three-stage third-order methods (``E = -y**4/12 + y**6/36``)
and ``2 sqrt(2)`` for four-stage fourth-order ones
(``E = -y**6/72 + y**8/576``) (Hairer & Wanner, *Solving ODEs II*, IV.2,
Fig. 2.1). A method with ``z_i = 0`` amplifies every advected mode at any
step. With diffusive and advective rates ``d`` and ``a`` (spectral radii of
the two parts), the step is taken from ``dt (d / z_r + a / z_i) <= 1``: an
eigenvalue ``-d_k + i a_k`` with ``d_k <= d`` and ``|a_k| <= a`` (a central
advection-diffusion mode) then has ``dt lambda`` in the triangle with
vertices ``0``, ``-z_r`` and ``+-i z_i``, which lies inside the stability
regions of ssprk3 and rk4 (``max |R| = 1`` over it, to round-off: tested).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..spectrum import ARNOLDI_STEPS, FULL_KRYLOV, MARGIN, arnoldi_radius, norm_bound, spectral_radius
from ..system import LinearSystem
from .shared import cached

__all__ = [
    "ARNOLDI_STEPS",
    "FULL_KRYLOV",
    "MARGIN",
    "arnoldi_radius",
    "fitted_polynomial",
    "norm_bound",
    "polynomial_imaginary_limit",
    "polynomial_stability_limit",
    "real_stability_limit",
    "spectral_radius",
    "step_limit",
    "system_spectral_radius",
]


def system_spectral_radius(system: LinearSystem) -> float:
    """:func:`spectral_radius` of ``system.A``, computed once per system."""
    return cached(system, "spectral_radius", lambda: spectral_radius(system.A))


def polynomial_stability_limit(coeffs: tuple[float, ...]) -> float:
    """``z_stab`` of a stability polynomial (ascending coefficients), from the roots of ``R(z) = +-1``.

    ``|R(-x)| <= 1`` holds from ``x = 0`` up to the first negative real root of
    ``R(z) - 1`` or ``R(z) + 1``; if there is none, the interval is unbounded
    only for ``R`` of degree 0 or 1 with non-positive slope.
    """
    c = np.asarray(coeffs, dtype=float)
    crossings = []
    for sign in (1.0, -1.0):
        d = c.copy()
        d[0] -= sign
        roots = np.roots(d[::-1]) if np.any(d[1:]) else np.array([])
        real = roots[np.abs(roots.imag) <= 1e-9 * np.maximum(1.0, np.abs(roots))].real
        crossings.extend((-real[real < -1e-12]).tolist())
    return min(crossings) if crossings else math.inf


def real_stability_limit(R: Callable[[np.ndarray], np.ndarray], x_max: float = 100.0) -> float:
    """Largest ``X`` with ``|R(-x)| <= 1`` for every ``0 <= x <= X`` (``inf`` if beyond ``x_max``).

    ``R`` is a stability function evaluated on an array of real arguments.
    Scanned on a grid of step 1e-3, then bisected to round-off.
    """
    tol = 1e-12
    x = np.linspace(0.0, x_max, 100_001)
    bad = ~(np.abs(R(-x)) <= 1.0 + tol)
    if not bad.any():
        return math.inf
    k = int(np.argmax(bad))
    if k == 0:
        return 0.0
    lo, hi = float(x[k - 1]), float(x[k])
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if abs(R(np.array([-mid]))[0]) <= 1.0 + tol:
            lo = mid
        else:
            hi = mid
    return lo


def _exact_zeros(c: np.ndarray) -> np.ndarray:
    """``c`` with coefficients below round-off of its largest set to 0."""
    c = np.array(c, dtype=float)
    c[np.abs(c) <= 1e-12 * max(np.abs(c).max(initial=0.0), np.finfo(float).tiny)] = 0.0
    return c


def polynomial_imaginary_limit(coeffs: tuple[float, ...] | np.ndarray) -> float:
    """``z_i`` of a stability polynomial: the largest ``Y`` with ``|R(iy)| <= 1`` for ``0 <= y <= Y``.

    ``E(y) = |R(iy)|**2 - 1`` is a real even polynomial (module notes); ``z_i``
    is 0 when its lowest non-zero coefficient is positive (``|R| > 1`` just off
    0), else its first positive root after which it turns positive, and
    ``inf`` if it never does.
    """
    c = np.asarray(coeffs, dtype=float)
    k = np.arange(c.size)
    re = c * np.array([1.0, 0.0, -1.0, 0.0])[k % 4]  # Re(i^k) c_k
    im = c * np.array([0.0, 1.0, 0.0, -1.0])[k % 4]  # Im(i^k) c_k
    poly = np.polynomial.polynomial
    E = poly.polyadd(poly.polymul(re, re), poly.polymul(im, im))
    E[0] -= 1.0
    E = _exact_zeros(E)
    nonzero = np.flatnonzero(E)
    if nonzero.size == 0:
        return math.inf
    if E[nonzero[0]] > 0:
        return 0.0
    roots = poly.polyroots(E[: nonzero[-1] + 1])
    real = np.sort(roots[np.abs(roots.imag) <= 1e-9 * np.maximum(1.0, np.abs(roots))].real)
    real = real[real > 1e-12]
    for j, r in enumerate(real):
        after = 0.5 * (r + real[j + 1]) if j + 1 < real.size else 2.0 * r
        if poly.polyval(after, E) > 0:
            return float(r)
    return math.inf


def fitted_polynomial(R: Callable[[np.ndarray], np.ndarray], degree: int = 31) -> np.ndarray | None:
    """The coefficients of ``R`` if it is a polynomial of degree ``<= degree`` (explicit RK), else None.

    ``R`` is sampled at the ``degree + 1`` roots of unity, whose discrete
    Fourier transform gives the coefficients exactly (to round-off) for a
    polynomial of that degree; the fit is accepted when it reproduces ``R`` at
    points off the circle (``-2.5``, ``2.5i``, ``-1 + 1.5i``) to ``1e-10``.
    """
    m = degree + 1
    w = np.exp(2j * np.pi * np.arange(m) / m)
    try:
        values = np.asarray(R(w), dtype=complex)
        c = np.fft.fft(values) / m
        probe = np.array([-2.5, 2.5j, -1.0 + 1.5j])
        ref = np.asarray(R(probe), dtype=complex)
    except Exception:  # a step that does not take complex arrays
        return None
    if not np.abs(c.imag).max() <= 1e-12 * np.abs(c).max():
        return None  # a real method has real coefficients
    real = _exact_zeros(c.real)
    fit = np.polynomial.polynomial.polyval(probe, real)
    if not np.all(np.abs(fit - ref) <= 1e-10 * np.maximum(1.0, np.abs(ref))):
        return None
    return np.trim_zeros(real, "b")


def step_limit(diffusive: float, advective: float, z_r: float, z_i: float) -> float:
    """The largest stable step ``1 / (diffusive / z_r + advective / z_i)`` (module notes).

    ``inf`` for a zero rate; 0 for an advective rate with ``z_i = 0`` (no step is stable).
    """
    total = 0.0
    if diffusive > 0:
        total += diffusive / z_r if z_r > 0 else math.inf
    if advective > 0:
        total += advective / z_i if z_i > 0 else math.inf
    return 1.0 / total if total > 0 else math.inf
