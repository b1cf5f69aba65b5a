"""The ``exponential`` integrator: exact in time for a constant operator and source.

For ``dv/dt = A v + b`` with constant ``A`` and ``b``,

    v(t + tau) = v(t) + tau phi_1(tau A) (A v(t) + b),   phi_1(z) = (e^z - 1) / z,

which equals ``v_s + e^(tau A) (v - v_s)`` with ``v_s = -A^{-1} b`` but needs no
steady state (it holds for a singular ``A`` too). One such step goes from one
output time to the next, with no intermediate steps.

``e^z`` is replaced by its type (n, n) Caratheodory-Fejer (CF) rational
approximation on the negative real axis, ``r(z) = r_inf + sum_j c_j / (z - z_j)``,
whose error ``~ 2 x 9.28903^(-n)`` (Halphen's constant) reaches round-off at
n = 14 ... 16. The poles and residues are computed here, on first use, by the
CF method in the form of Trefethen, Weideman & Schmelzer, "Talbot quadratures
and rational approximations", BIT 46 (2006) 653-670, section 4 (the
Chebyshev coefficients of ``exp`` transplanted to ``[-1, 1]`` by
``x = 9 (t - 1) / (t + 1)``, the singular value decomposition of their Hankel
matrix, the Blaschke product and the residues). Then, following Schmelzer &
Trefethen, ETNA 29 (2007) 1-18,

    phi_1(z) ~ sum_j (c_j / z_j) / (z - z_j),

(exact partial fractions of ``(r(z) - r(0)) / z``), so that each step costs one
mat-vec and, for each conjugate pair of poles, one complex sparse solve with
``tau A - z_j I``: n/2 = 8 solves at the default degree 16, O(N) for the
banded operators of 1D SPH at any N and any tau. The real part of the sum
over one pole of each pair gives the other by symmetry.

The approximation is accurate when the eigenvalues of ``A`` are real and
non-positive (the SPH diffusion operators here, NUMERICS_REFERENCE 2.4) and
``A`` is not far from normal. Off the negative axis it is not: on an
eigenvalue with a positive real part it gives a bounded, converged-looking
and wrong answer, so the operator is checked first for a growing mode
(:mod:`.guard`), and a system that does not declare ``real_spectrum`` (an
advection operator, whose eigenvalues are complex) is advanced instead by
``scipy.sparse.linalg.expm_multiply`` (Al-Mohy & Higham, SIAM J. Sci.
Comput. 33 (2011) 488: a truncated Taylor series with scaling, to double
precision for any spectrum) applied to the augmented matrix
``[[A, b], [0, 0]]`` and the vector ``[v, 1]``, whose exponential carries the
constant source: ``exp(tau M) [v; 1] = [v(t + tau); 1]``. Its cost is about
``tau ||A||_1 / 5`` products with ``A`` per output interval (fine for an
advection-dominated operator; a stiff diffusive one with a complex spectrum
is better served by crank_nicolson or bdf), and a run that would need more
than ``MAX_STEPS`` products is refused. A time-dependent source is refused.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator, Mapping
from typing import Any, ClassVar

import attrs
import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError
from ..restart import Restart
from ..system import LinearSystem
from . import loop
from .base import (
    MAX_STEPS,
    Integrator,
    Progress,
    Times,
    autonomous_reason,
    check_inputs,
    label,
    linear_solver_name,
    register,
)
from .linalg import FactorCache, LinearSolver

#: products with A per unit of tau ||A||_1 that expm_multiply takes, about (m* = 55, theta_55 ~ 5)
EXPM_PRODUCTS_PER_NORM = 0.2


@functools.cache
def cf_poles(n: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Poles ``z_j``, residues ``c_j``, ``r_inf`` of the (n, n) CF approximant of ``exp`` on ``(-inf, 0]``.

    ``exp(x) ~ r_inf + sum_j c_j / (x - z_j)`` for ``x <= 0``. Trefethen,
    Weideman & Schmelzer (2006), section 4, with K = 75 Chebyshev
    coefficients, 1024 FFT points and the scale 9. ``r_inf`` (of the order of
    the error) is taken as the constant that centres the error curve.
    Checked on return: the error on ``(-1e5, 0]`` must be below ``5 x 9.28903^-n + 1e-13``.
    """
    K, nf, scl = 75, 1024, 9.0
    w = np.exp(2j * np.pi * np.arange(nf) / nf)  # roots of unity
    t = w.real  # Chebyshev points, twice over
    F = np.exp(scl * (t - 1.0) / (t + 1.0 + 1e-16))  # exp transplanted to [-1, 1]
    c = np.fft.fft(F).real / nf  # Chebyshev coefficients of F
    f = np.polynomial.polynomial.polyval(w, c[: K + 1])  # the analytic part of F
    ij = np.add.outer(np.arange(K), np.arange(K))
    hankel = np.where(ij < K, np.concatenate([c[1 : K + 1], [0.0]])[np.minimum(ij, K)], 0.0)
    U, S, Vh = np.linalg.svd(hankel)  # the Hankel matrix of c_1 ... c_K
    s = S[n]  # the CF singular value, ~ the best-approximation error
    u, v = U[::-1, n], Vh[n]
    pad = np.zeros(nf - K)
    blaschke = np.fft.fft(np.concatenate([u, pad])) / np.fft.fft(np.concatenate([v, pad]))
    rt = f - s * w**K * blaschke  # the extended function r-tilde
    roots = np.roots(v)
    qk = roots[np.abs(roots) > 1.0]  # its poles outside the unit disc
    if qk.size != n:
        raise RuntimeError(f"CF approximation of degree {n}: found {qk.size} poles outside the unit disc")
    numerator = rt * np.polyval(np.poly(qk), w)
    ptc = (np.fft.fft(numerator) / nf).real[n::-1]  # numerator coefficients, highest degree first
    ck = np.array([np.polyval(ptc, q) / np.polyval(np.poly(np.delete(qk, k)), q) for k, q in enumerate(qk)])
    zk = scl * (qk - 1.0) ** 2 / (qk + 1.0) ** 2  # poles in the z-plane
    ck = 4.0 * ck * zk / (qk**2 - 1.0)  # residues in the z-plane
    x = -np.concatenate([[0.0], np.logspace(-8, 5, 4000)])
    err = np.exp(x) - (ck / (x[:, None] - zk)).sum(axis=1).real
    r_inf = 0.5 * (err.max() + err.min())
    worst = np.abs(err - r_inf).max()
    if not worst < 5.0 * 9.28903 ** (-n) + 1e-13:
        raise RuntimeError(f"CF approximation of degree {n}: error {worst:.2e} on the negative real axis")
    return zk, ck, float(r_inf)


def _validate_degree(instance: Any, attribute: attrs.Attribute, value: int) -> None:
    if not 2 <= value <= 16:
        raise ValueError(f"{attribute.name} must be an integer from 2 to 16, got {value!r}")


@register("exponential")
@attrs.frozen
class Exponential(Integrator):
    """Exact in time for constant ``A`` and ``b``: one CF rational step per output interval.

    ``v(t + tau) = v + tau phi_1(tau A)(A v + b)`` with ``phi_1`` from the
    degree-``degree`` Caratheodory-Fejer approximation of ``exp`` (error about
    ``2 x 9.29^-degree``: 1e-13 at 14, round-off at 16); ``degree/2``
    complex sparse solves per output time. An operator without a real
    spectrum goes through ``expm_multiply`` instead (module notes). Refuses a
    time-dependent source and an operator with a growing mode.
    """

    degree: int = attrs.field(default=16, converter=int, validator=_validate_degree)
    linear_solver: str = attrs.field(default="auto", validator=linear_solver_name)

    order = float("inf")
    needs: ClassVar[frozenset[str]] = frozenset({"linear"})
    restartable: ClassVar[bool] = True

    def unmet(self, system: Any, y0: np.ndarray | None = None) -> str | None:
        return super().unmet(system, y0) or autonomous_reason(system)

    def _prepare(self, system: Any, y0: np.ndarray, times: Times) -> tuple[np.ndarray, np.ndarray]:
        self.require(system, y0)
        times, v = check_inputs(system, y0, times)
        if not system.has("real_spectrum") and times.size:
            norm1 = float(abs(system.A).sum(axis=0).max()) if system.A.nnz else 0.0
            products = EXPM_PRODUCTS_PER_NORM * float(times[-1]) * norm1
            if not products <= MAX_STEPS:
                raise ParameterError(
                    f"integrator {label(self)!r}: this operator has no real spectrum, so it is advanced by"
                    f" expm_multiply, which to t = {float(times[-1]):.4g} s with ||A||_1 = {norm1:.4g} s-1"
                    f" takes about {products:.3g} products, more than the {MAX_STEPS:.0e} a run may take;"
                    " use crank_nicolson or bdf"
                )
        return times, v

    def check(self, system: Any, y0: np.ndarray, times: Times) -> None:
        """Needs (a linear system, a constant source), inputs, the cost, and no growing mode."""
        self._prepare(system, y0, times)

    def solve(
        self,
        system: LinearSystem,
        v0: np.ndarray,
        times: Times,
        progress: Progress | None = None,
        *,
        restart: Restart | None = None,
    ) -> Iterator[tuple[float, np.ndarray]]:
        times, v = self._prepare(system, v0, times)
        if not system.has("real_spectrum"):
            return loop.run(self, system, v, times, _ExpmSteps(system, v), progress, restart=restart)
        zk, ck, _ = cf_poles(self.degree)
        # one pole of each conjugate pair (weight 2, real part taken) and the real poles (weight 1)
        upper = zk.imag > 1e-12 * np.abs(zk)
        real = np.abs(zk.imag) <= 1e-12 * np.abs(zk)
        poles = np.concatenate([zk[upper], zk[real].real.astype(complex)])
        weights = np.concatenate([2.0 * ck[upper] / zk[upper], (ck[real] / zk[real]).real.astype(complex)])
        stepper = _CFSteps(system, v, poles, weights, LinearSolver(system, self.linear_solver))
        return loop.run(self, system, v, times, stepper, progress, restart=restart)


class _CFSteps(loop.Stepper):
    """One CF step per output interval: ``v += tau sum_j w_j (tau A - z_j I)^-1 (A v + b)``."""

    hint = "the operator may have eigenvalues off the negative real axis"

    def __init__(
        self,
        system: LinearSystem,
        v: np.ndarray,
        poles: np.ndarray,
        weights: np.ndarray,
        solver: LinearSolver,
    ) -> None:
        super().__init__()
        self.system, self.v, self.poles, self.weights, self.solver = system, v, poles, weights, solver
        self.cache = FactorCache()
        self.nbytes = solver.factor_bytes(True) * poles.size

    def _factors(self, tau: float) -> Iterator[Any]:
        solver, poles = self.solver, self.poles
        if self.nbytes <= self.cache.budget:  # kept for later intervals of the same length
            yield from self.cache.get(tau, lambda: self._factor_all(tau))
        else:  # too large to keep: one factorisation alive at a time
            for z in poles:
                yield solver.factor(tau, -complex(z))

    def _factor_all(self, tau: float) -> tuple[list[Any], int]:
        return [self.solver.factor(tau, -complex(z)) for z in self.poles], self.nbytes

    def checkpoint(self) -> dict[str, Any]:
        # the interval lengths of the cached factors: one within a few ulps of them reuses them
        return {**self.clock(), "v": self.v, "factored": np.array(self.cache.keys(), dtype=float)}

    def resume(self, state: Mapping[str, Any]) -> None:
        self.set_clock(state)
        self.v = np.array(state["v"], dtype=float)
        self.cache.rebuild(np.asarray(state["factored"], dtype=float).tolist(), self._factor_all)

    def advance(self, target: float, limit: int) -> bool:
        tau = target - self.t
        if tau > 0:
            A, b, v = self.system.A, self.system.b, self.v
            r = (A @ v + b).astype(complex)
            acc = np.zeros(v.size, dtype=complex)
            for w, lu in zip(self.weights, self._factors(tau), strict=True):
                acc += w * lu.solve(r)
            self.v = v + tau * acc.real
            self.steps += 1
        self.t = target
        return True

    def state(self) -> np.ndarray:
        return self.v


class _ExpmSteps(loop.Stepper):
    """``[v; 1] <- exp(tau M) [v; 1]`` with ``M = [[A, b], [0, 0]]`` (``expm_multiply``), any spectrum."""

    hint = "the operator may have a growing mode"

    def __init__(self, system: LinearSystem, v: np.ndarray) -> None:
        super().__init__()
        n = v.size
        self.M = sp.bmat([[system.A, sp.csr_matrix(system.b.reshape(n, 1))], [None, sp.csr_matrix((1, 1))]],
                         format="csr")  # fmt: skip
        self.v = v

    def advance(self, target: float, limit: int) -> bool:
        tau = target - self.t
        if tau > 0:
            from scipy.sparse.linalg import expm_multiply

            self.v = expm_multiply(tau * self.M, np.append(self.v, 1.0))[:-1]
            self.steps += 1
        self.t = target
        return True

    def state(self) -> np.ndarray:
        return self.v

    def checkpoint(self) -> dict[str, Any]:
        return {**self.clock(), "v": self.v}

    def resume(self, state: Mapping[str, Any]) -> None:
        self.set_clock(state)
        self.v = np.array(state["v"], dtype=float)
