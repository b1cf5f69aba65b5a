"""Explicit Runge-Kutta integrators: ``euler``, ``rk2``, ``ssprk3``, ``rk4``.

Each output interval is cut into equal steps no longer than ``dt``, so every
output time is reached exactly. The step is, in order of precedence, ``dt``,
``dt_factor * h**2 / kappa``, or (the default) ``safety`` times the stability
limit ``z_stab / |lambda_max(A)|`` measured on the operator itself
(:mod:`.spectrum`). A given step above the limit is refused with a
:class:`~sph1d.errors.ParameterError` that states the limit.

The fast path. On an autonomous system (constant ``b``) one step of any
Runge-Kutta method is ``v' - v_s = R(dt A) (v - v_s)``: ``v_s = -A^{-1} b`` is
a fixed point of every stage, and ``R`` is the method's stability polynomial
(Hairer & Wanner, *Solving ODEs II*, IV.2). For the built-in methods
``R(z) = sum_{k<=s} z^k / k!`` (s stages, order s <= 4). The integrators
therefore advance ``u = v - v_s`` by one sparse mat-vec per step with the
matrix ``P = R(dt A)``, built once per step size (:class:`_StepOperator`): in
1D its band is ``s`` times that of ``A``, so the product costs less than the
``s`` products with ``A`` of the stage formulas, and nothing else is done per
step (no vector updates, one Python call). On a small system the powers
``P^2, P^4, ...`` turn a block of steps into one product. ``v_s`` costs one
banded solve. The result is the same linear map as the stages, to round-off. A time-dependent
source, a singular ``A`` (no steady state) or a plugin method without a
declared ``stability_polynomial`` take the general path, which calls
``step(f, t, v, dt)`` with ``f = system.rhs``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError, SimulationError
from ..system import LinearSystem
from ..validators import optional_float
from ..validators import positive as positive_or_none
from .base import (
    Integrator,
    Progress,
    check_finite,
    check_step_count,
    initial_state,
    label,
    output_times,
    register,
    same_step,
    substeps,
)
from .linalg import steady_state
from .spectrum import norm_bound, polynomial_stability_limit, real_stability_limit, system_spectral_radius

_UNSTABLE_HINT = "the time step is probably above the stability limit"
_LIMITS: dict[type, float | None] = {}


def _fraction(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not 0 < value <= 1:
        raise ValueError(f"{attribute.name} must be in (0, 1], got {value!r}")


def _floor_sig(x: float, digits: int = 3) -> float:
    """``x`` rounded down to ``digits`` significant digits (a limit one may quote and use)."""
    if not (x > 0 and math.isfinite(x)):
        return x
    e = math.floor(math.log10(x)) - digits + 1
    return math.floor(x / 10.0**e) * 10.0**e


@attrs.frozen
class ExplicitIntegrator(Integrator):
    """Fixed-step explicit Runge-Kutta; subclasses give ``order`` and ``step``.

    Parameters: ``dt`` [s] or ``dt_factor`` (``dt = dt_factor h^2 / kappa``;
    ``dt`` wins if both are given), or neither for ``safety`` times the
    stability limit of the operator. A subclass may declare its
    ``stability_polynomial`` (coefficients of ``R(z)``, ascending) to get the
    fast path; without it the stability interval is measured by applying
    ``step`` to ``v' = z v``.
    """

    dt_factor: float | None = attrs.field(default=None, converter=optional_float, validator=positive_or_none)
    dt: float | None = attrs.field(default=None, converter=optional_float, validator=positive_or_none)
    safety: float = attrs.field(default=0.9, converter=float, validator=_fraction)

    order: ClassVar[int] = 1
    stability_polynomial: ClassVar[tuple[float, ...] | None] = None
    check_every: ClassVar[int] = 1024

    # -- the method -----------------------------------------------------------
    def step(
        self, f: Callable[[float, np.ndarray], np.ndarray], t: float, v: np.ndarray, dt: float
    ) -> np.ndarray:
        raise NotImplementedError

    def stability_function(self) -> Callable[[np.ndarray], np.ndarray]:
        """``R(z)`` on real arrays: the declared polynomial, or ``step`` applied to ``v' = z v``."""
        if self.stability_polynomial is not None:
            coeffs = np.asarray(self.stability_polynomial, dtype=float)
            return lambda z: np.polynomial.polynomial.polyval(z, coeffs)

        def probe(z: np.ndarray) -> np.ndarray:
            z = np.asarray(z, dtype=float)
            return np.asarray(self.step(lambda t, v: z * v, 0.0, np.ones_like(z), 1.0), dtype=float)

        return probe

    def stability_interval(self) -> float | None:
        """``z_stab``: ``|R(-x)| <= 1`` for ``0 <= x <= z_stab`` (None if it cannot be measured)."""
        cls = type(self)
        if cls not in _LIMITS:
            try:
                if self.stability_polynomial is not None:
                    _LIMITS[cls] = polynomial_stability_limit(self.stability_polynomial)
                else:
                    _LIMITS[cls] = real_stability_limit(self.stability_function())
            except Exception:  # a plugin step that does not take arrays
                _LIMITS[cls] = None
        return _LIMITS[cls]

    # -- the step size --------------------------------------------------------
    def stable_step(self, system: LinearSystem) -> float | None:
        """The stability limit ``z_stab / |lambda_max(A)|`` in seconds (``inf`` if ``A = 0``)."""
        z = self.stability_interval()
        if z is None:
            return None
        rho = system_spectral_radius(system)
        return z / rho if rho > 0 else math.inf

    def time_step(self, system: LinearSystem) -> float:
        """The largest step used: ``dt``, else ``dt_factor h^2 / kappa``, else ``safety`` x the limit."""
        scale = system.h**2 / system.diffusivity
        name = label(self)
        if self.dt is not None or self.dt_factor is not None:
            dt = self.dt if self.dt is not None else self.dt_factor * scale
            z = self.stability_interval()
            # the norm bound is cheap and certain: below it no spectrum estimate is needed
            if z is None or dt * norm_bound(system.A) <= z:
                return dt
            limit = self.stable_step(system)
            if dt > limit:
                rho = system_spectral_radius(system)
                raise ParameterError(
                    f"integrator {name!r}: dt = {dt:.4g} s (dt_factor = {dt / scale:.4g}) is above the"
                    f" stability limit of this operator, {_floor_sig(limit):.3g} s (dt_factor ="
                    f" {_floor_sig(limit / scale):.3g}): dt |lambda_max| must not exceed {z:.4f} ({name}'s"
                    f" stability interval on the negative real axis), and |lambda_max| = {rho:.4g} s-1"
                    f" (estimated from the spectrum of A); give dt <= {_floor_sig(limit):.3g} s or"
                    f" dt_factor <= {_floor_sig(limit / scale):.3g}, leave both unset for {self.safety:g} x"
                    " the limit, or use an implicit or exponential integrator"
                )
            return dt
        limit = self.stable_step(system)
        if limit is None:
            raise ParameterError(
                f"integrator {name!r}: its stability interval cannot be measured from its step;"
                " give dt or dt_factor"
            )
        return self.safety * limit

    # -- the run --------------------------------------------------------------
    def solve(
        self, system: LinearSystem, v0: np.ndarray, times: Sequence[float], progress: Progress | None = None
    ) -> Iterator[tuple[float, np.ndarray]]:
        times = output_times(times)
        v = initial_state(system, v0)
        dt_max = self.time_step(system)
        check_step_count(self, times, dt_max)
        coeffs = self.stability_polynomial
        if system.autonomous and coeffs is not None and len(coeffs) >= 2 and coeffs[0] == 1.0:
            try:
                vs = steady_state(system)
            except SimulationError:  # no steady state (singular A): the general path
                pass
            else:
                return self._run_linear(system, v, vs, times, dt_max, coeffs, progress)
        return self._run_general(system, v, times, dt_max, progress)

    def _run_linear(
        self,
        system: LinearSystem,
        v: np.ndarray,
        vs: np.ndarray,
        times: np.ndarray,
        dt_max: float,
        coeffs: tuple[float, ...],
        progress: Progress | None,
    ) -> Iterator[tuple[float, np.ndarray]]:
        u = v - vs
        t, count, every, built, op = 0.0, 0, self.check_every, None, None
        next_check = every
        for target in times.tolist():
            n = substeps(target - t, dt_max)
            if n:
                h = (target - t) / n
                if op is None or not same_step(built, h):
                    op, built = _StepOperator(system.A, coeffs, h), h
                done = 0
                for m in op.blocks(n):
                    u = op.advance(u, m)
                    done += m
                    if count + done >= next_check:
                        next_check = count + done + every
                        check_finite(u, t + done * h, count + done, _UNSTABLE_HINT)
                        if progress is not None:
                            progress(t + done * h)
                count += n
            t = target
            v = u + vs if count else v.copy()  # before the first step: v0 itself
            check_finite(v, t, count, _UNSTABLE_HINT)
            if progress is not None:
                progress(t)
            yield t, v

    def _run_general(
        self,
        system: LinearSystem,
        v: np.ndarray,
        times: np.ndarray,
        dt_max: float,
        progress: Progress | None,
    ) -> Iterator[tuple[float, np.ndarray]]:
        f = system.rhs
        t, count = 0.0, 0
        for target in times.tolist():
            span = target - t
            n = substeps(span, dt_max)
            for k in range(n):
                # t0 + k * step, not repeated addition, so the last step lands on target
                t_k = t + k * (span / n)
                v = self.step(f, t_k, v, span / n)
                count += 1
                if count % self.check_every == 0:
                    check_finite(v, t_k + span / n, count, _UNSTABLE_HINT)
                    if progress is not None:
                        progress(t_k + span / n)
            t = target
            check_finite(v, t, count, _UNSTABLE_HINT)
            if progress is not None:
                progress(t)
            yield t, v.copy()


#: Powers ``P^(2^k)`` of the step matrix are kept while they have at most this many
#: non-zeros (small systems, where the per-call overhead of a product dominates).
SMALL_POWER_NNZ = 4096
MAX_POWER = 10


class _StepOperator:
    """One explicit step on ``u = v - v_s`` as sparse mat-vecs, for one step size ``h``.

    ``P = R(h A)`` is assembled by Horner's rule on sparse matrices. In 1D its
    band is ``s`` times that of ``A`` (17 non-zeros per row for RK4 against
    4 x 5 for four products with ``A``), so one product with it beats the ``s``
    products of the stage formulas in memory traffic and in per-call
    overhead. For a small system (``P^(2^k)`` with at most
    :data:`SMALL_POWER_NNZ` non-zeros, e.g. the 25-particle reference case,
    whose ``P^2`` is already dense) the powers ``P^2, P^4, ...`` are formed by
    squaring and ``n`` steps are taken as ``n // 2^K`` products with
    ``P^(2^K)`` plus the binary digits of the rest: the same linear map,
    ``P^n``, at a fraction of the calls. If ``P`` fills in more than ``s``
    products with ``A`` would cost (a general sparse ``A``), the Horner form
    with vector additions is used instead: ``w = (I + c_s h A) u``, then
    ``w = u + (c_k h A) w`` for k = s-1 ... 1, ``c_k = a_k / a_(k-1)``.
    """

    def __init__(self, A: sp.csr_matrix, coeffs: tuple[float, ...], h: float) -> None:
        n = A.shape[0]
        eye = sp.identity(n, format="csr")
        hA = sp.csr_matrix(A * h)
        P = eye * coeffs[-1]
        for a in coeffs[-2::-1]:
            P = sp.csr_matrix(hA @ P + eye * a)
        P.sum_duplicates()
        P.sort_indices()
        self.horner: tuple[sp.csr_matrix, list[sp.csr_matrix]] | None = None
        self.powers = [P]
        if P.nnz <= (len(coeffs) - 1) * A.nnz or any(a == 0 for a in coeffs):
            while len(self.powers) <= MAX_POWER and self.powers[-1].nnz <= SMALL_POWER_NNZ:
                square = sp.csr_matrix(self.powers[-1] @ self.powers[-1])
                if square.nnz > SMALL_POWER_NNZ:
                    break
                square.sort_indices()
                self.powers.append(square)
        else:
            ratios = [coeffs[k] / coeffs[k - 1] for k in range(1, len(coeffs))]
            first = sp.csr_matrix(A * (ratios[-1] * h) + eye)
            first.sum_duplicates()
            first.sort_indices()
            # the scaled copies share A's index arrays
            rest = [
                sp.csr_matrix((A.data * (c * h), A.indices, A.indptr), shape=A.shape) for c in ratios[-2::-1]
            ]
            self.horner = (first, rest)
        self.by_steps = {2**k: M for k, M in enumerate(self.powers)}

    def blocks(self, n: int) -> Iterator[int]:
        """Step counts, powers of two, adding up to ``n``: the largest power first."""
        big = 2 ** (len(self.powers) - 1) if self.horner is None else 1
        q, r = divmod(n, big)
        for _ in range(q):
            yield big
        for k in range(len(self.powers) - 2, -1, -1):
            if r >> k & 1:
                yield 2**k

    def advance(self, u: np.ndarray, m: int) -> np.ndarray:
        """``m`` steps (``m`` one of :meth:`blocks`)."""
        if self.horner is None:
            return self.by_steps[m] @ u
        first, rest = self.horner
        w = first @ u
        for B in rest:
            w = B @ w
            np.add(w, u, out=w)
        return w


@register("euler")
@attrs.frozen
class Euler(ExplicitIntegrator):
    """Forward Euler, first order: ``v += dt f(t, v)``; stable for ``dt |lambda| <= 2``."""

    order = 1
    stability_polynomial = (1.0, 1.0)

    def step(self, f, t, v, dt):
        return v + dt * f(t, v)


@register("rk2")
@attrs.frozen
class RK2(ExplicitIntegrator):
    """Heun's second-order Runge-Kutta method; stable for ``dt |lambda| <= 2``."""

    order = 2
    stability_polynomial = (1.0, 1.0, 0.5)

    def step(self, f, t, v, dt):
        k1 = f(t, v)
        k2 = f(t + dt, v + dt * k1)
        return v + 0.5 * dt * (k1 + k2)


@register("ssprk3")
@attrs.frozen
class SSPRK3(ExplicitIntegrator):
    """Shu & Osher (1988) third-order strong-stability-preserving Runge-Kutta; ``dt |lambda| <= 2.5127``.

    ``v1 = v + dt f(t, v)``, ``v2 = 3/4 v + 1/4 (v1 + dt f(t + dt, v1))``,
    ``v' = 1/3 v + 2/3 (v2 + dt f(t + dt/2, v2))`` (Shu & Osher, J. Comput.
    Phys. 77 (1988) 439, eq. 2.18): a convex combination of Euler steps, so it
    keeps every convex bound (e.g. a maximum principle) Euler keeps.
    """

    order = 3
    stability_polynomial = (1.0, 1.0, 0.5, 1.0 / 6.0)

    def step(self, f, t, v, dt):
        v1 = v + dt * f(t, v)
        v2 = 0.75 * v + 0.25 * (v1 + dt * f(t + dt, v1))
        return v / 3.0 + 2.0 / 3.0 * (v2 + dt * f(t + 0.5 * dt, v2))


@register("rk4")
@attrs.frozen
class RK4(ExplicitIntegrator):
    """The classical fourth-order Runge-Kutta method; stable for ``dt |lambda| <= 2.7853``."""

    order = 4
    stability_polynomial = (1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0)

    def step(self, f, t, v, dt):
        k1 = f(t, v)
        k2 = f(t + 0.5 * dt, v + 0.5 * dt * k1)
        k3 = f(t + 0.5 * dt, v + 0.5 * dt * k2)
        k4 = f(t + dt, v + dt * k3)
        return v + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
