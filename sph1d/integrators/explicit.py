"""Explicit Runge-Kutta integrators: ``euler``, ``rk2``, ``ssprk3``, ``rk4``.

Each output interval is cut into equal steps no longer than ``dt``, so every
output time is reached exactly (:mod:`.loop` drives the steps and checks the
states). The step is, in order of precedence, ``dt``,
``dt_factor * h**2 / kappa``, or (the default) ``safety`` times the stability
limit ``1 / (d / z_r + a / z_i)`` from the system's rates (``rates(t, y)``:
``d`` the diffusive, ``a`` the advective spectral radius) and the method's
stability intervals on the negative real axis (``z_r``) and on the
imaginary axis (``z_i``) (:mod:`.spectrum`). For a linear diffusion operator
``d = |lambda_max(A)|``, measured on the operator itself, and ``a = 0``:
``z_r / |lambda_max|``. A given step above the limit is refused with a
:class:`~sph1d.errors.ParameterError` that states the limit, and so is a
method with ``z_i = 0`` (Euler, Heun's RK2) on a system with an advective
rate: it amplifies every advected mode at any step. For a nonlinear system
the rates follow the state: they are measured again before every step, and
the default step never exceeds the current limit (a given ``dt`` that comes
to exceed it stops the run).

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
from collections.abc import Callable, Iterator, Mapping
from typing import Any, ClassVar

import attrs
import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError, SimulationError
from ..restart import Restart
from ..system import Rates
from ..validators import optional_float
from ..validators import positive as positive_or_none
from . import loop
from .base import (
    Integrator,
    Progress,
    Times,
    advective_rate,
    check_inputs,
    check_step_count,
    label,
    output_times,
    refusal,
    register,
    same_step,
    substeps,
)
from .linalg import steady_state
from .spectrum import (
    fitted_polynomial,
    norm_bound,
    polynomial_imaginary_limit,
    polynomial_stability_limit,
    real_stability_limit,
    step_limit,
)

_LINEAR_HINT = (
    "the operator may have a growing mode too weak for the check before the run (Re lambda <= 1e-6"
    " ||A||), or the source may make the solution grow"
)
_NONLINEAR_HINT = "the solution of these equations may blow up, or the step may be too large for the state"
_LIMITS: dict[type, float | None] = {}
_IMAGINARY: dict[type, float | None] = {}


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
    stability limit from the system's rates (which needs the capability
    ``step_limit``). A subclass may declare its ``stability_polynomial``
    (coefficients of ``R(z)``, ascending) to get the fast path; without it
    the stability intervals are measured by applying ``step`` to ``v' = z v``.
    """

    dt_factor: float | None = attrs.field(default=None, converter=optional_float, validator=positive_or_none)
    dt: float | None = attrs.field(default=None, converter=optional_float, validator=positive_or_none)
    safety: float = attrs.field(default=0.9, converter=float, validator=_fraction)

    order: ClassVar[int] = 1
    needs: ClassVar[frozenset[str]] = frozenset({"rhs"})
    restartable: ClassVar[bool] = True
    stability_polynomial: ClassVar[tuple[float, ...] | None] = None
    check_every: ClassVar[int] = loop.CHUNK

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
        """``z_r``: ``|R(-x)| <= 1`` for ``0 <= x <= z_r`` (None if it cannot be measured)."""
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

    def imaginary_interval(self) -> float | None:
        """``z_i``: ``|R(iy)| <= 1`` for ``0 <= y <= z_i`` (None if it cannot be measured).

        From the declared polynomial, else from the polynomial fitted to
        ``step`` applied to ``v' = z v`` on complex arrays
        (:func:`.spectrum.fitted_polynomial`).
        """
        cls = type(self)
        if cls not in _IMAGINARY:
            coeffs: Any = self.stability_polynomial
            if coeffs is None:

                def probe(z: np.ndarray) -> np.ndarray:
                    return np.asarray(self.step(lambda t, v: z * v, 0.0, np.ones_like(z), 1.0))

                coeffs = fitted_polynomial(probe)
            _IMAGINARY[cls] = None if coeffs is None else polynomial_imaginary_limit(coeffs)
        return _IMAGINARY[cls]

    # -- the step size --------------------------------------------------------
    def rates(self, system: Any, t: float = 0.0, y: np.ndarray | None = None) -> Rates | None:
        """The system's rates at ``(t, y)`` (None without the capability ``step_limit``)."""
        if not system.has("step_limit"):
            return None
        return system.rates(t, y)

    def stable_step(self, system: Any, t: float = 0.0, y: np.ndarray | None = None) -> float | None:
        """The stability limit ``1 / (d / z_r + a / z_i)`` in seconds at ``(t, y)`` (``inf`` for zero rates).

        None when it cannot be known: no rates, or an interval that cannot be measured.
        """
        rates = self.rates(system, t, y)
        if rates is None:
            return None
        z_r = self.stability_interval() if rates.diffusive > 0 else math.inf
        z_i = self.imaginary_interval() if rates.advective > 0 else math.inf
        if z_r is None or z_i is None:
            return None
        return step_limit(rates.diffusive, rates.advective, z_r, z_i)

    def unmet(self, system: Any, y0: np.ndarray | None = None) -> str | None:
        """The needs, and a stability region that reaches the imaginary axis when the system advects."""
        reason = super().unmet(system, y0)
        if reason is not None:
            return reason
        try:
            advective = advective_rate(system, y0)  # 0 for a nonlinear system without a state
        except Exception:  # a system whose rates fail is judged when it runs
            return None
        if advective > 0 and self.imaginary_interval() == 0.0:
            return (
                f"it advects (advective rate {advective:.4g} s-1: eigenvalues on the imaginary axis, as"
                f" a central advection operator has), and {label(self)}'s stability region holds no part of"
                " the imaginary axis (|R(iy)| > 1 for every y > 0), so every step would amplify the advected"
                " modes, whatever dt"
            )
        return None

    def time_step(self, system: Any, y0: np.ndarray | None = None) -> float:
        """The largest step used: ``dt``, else ``dt_factor h^2 / kappa``, else ``safety`` x the limit.

        A given step above the limit at ``(0, y0)`` is refused (:class:`ParameterError`).
        """
        name = label(self)
        kappa = float(system.diffusivity)
        scale = system.h**2 / kappa if kappa > 0 else None
        if self.dt is not None or self.dt_factor is not None:
            if self.dt is not None:
                dt = self.dt
            elif scale is None:
                raise ParameterError(
                    f"integrator {name!r}: dt_factor = {self.dt_factor:g} means dt = dt_factor h^2 /"
                    " diffusivity, but this system has no diffusivity (diffusivity = 0); give dt in seconds,"
                    f" or leave both unset for {self.safety:g} x the stability limit"
                )
            else:
                dt = self.dt_factor * scale
            z = self.stability_interval()
            # the norm bound is cheap and certain for a real spectrum: below it no estimate is needed
            if system.has("real_spectrum") and z is not None and dt * norm_bound(system.A) <= z:
                return dt
            limit = self.stable_step(system, 0.0, y0)
            if limit is not None and dt > limit:
                raise self._above_limit(system, y0, dt, limit, scale)
            return dt
        limit = self.stable_step(system, 0.0, y0)
        if limit is None:
            if not system.has("step_limit"):
                raise ParameterError(
                    f"integrator {name!r}: its default step is {self.safety:g} x the stability limit,"
                    " from the system's rates (capability 'step_limit'), which this system does not"
                    " declare; give dt (or dt_factor)"
                )
            raise ParameterError(
                f"integrator {name!r}: its stability interval cannot be measured from its step;"
                " give dt or dt_factor"
            )
        if limit == 0.0:
            raise refusal(self, system, str(self.unmet(system, y0)), y0)
        return self.safety * limit

    def _above_limit(
        self, system: Any, y0: np.ndarray | None, dt: float, limit: float, scale: float | None
    ) -> ParameterError:
        name = label(self)
        rates = self.rates(system, 0.0, y0)
        assert rates is not None
        z_r, z_i = self.stability_interval(), self.imaginary_interval()
        given = f" (dt_factor = {dt / scale:.4g})" if scale else ""
        quoted = f" (dt_factor = {_floor_sig(limit / scale):.3g})" if scale else ""
        allowed = f"give dt <= {_floor_sig(limit):.3g} s" + (
            f" or dt_factor <= {_floor_sig(limit / scale):.3g}" if scale else ""
        )
        if rates.advective > 0:
            why = (
                "dt (d / z_r + a / z_i) must not exceed 1, with the diffusive rate"
                f" d = {rates.diffusive:.4g} s-1,"
                f" the advective rate a = {rates.advective:.4g} s-1 and {name}'s stability intervals z_r ="
                f" {z_r:.4f} (negative real axis) and z_i = {z_i:.4f} (imaginary axis)"
            )
        else:
            why = (
                f"dt |lambda_max| must not exceed {z_r:.4f} ({name}'s stability interval on the negative real"
                f" axis), and |lambda_max| = {rates.diffusive:.4g} s-1"
                f" ({'estimated from the spectrum of A' if system.has('linear') else 'the system rates'})"
            )
        return ParameterError(
            f"integrator {name!r}: dt = {dt:.4g} s{given} is above the stability limit of this operator,"
            f" {_floor_sig(limit):.3g} s{quoted}: {why}; {allowed}, leave both unset for {self.safety:g} x"
            " the limit, or use an implicit or exponential integrator"
        )

    # -- the run --------------------------------------------------------------
    def _prepare(self, system: Any, y0: np.ndarray, times: Times) -> tuple[np.ndarray, np.ndarray, float]:
        self.require(system, y0)
        times, y = check_inputs(system, y0, times)
        dt_max = self.time_step(system, y)
        check_step_count(self, times, dt_max)
        return times, y, dt_max

    def check(self, system: Any, y0: np.ndarray, times: Times) -> None:
        """Needs, inputs, the step against the stability limit, and the step count."""
        self._prepare(system, y0, times)

    def solve(
        self,
        system: Any,
        v0: np.ndarray,
        times: Times,
        progress: Progress | None = None,
        *,
        restart: Restart | None = None,
    ) -> Iterator[tuple[float, np.ndarray]]:
        times, v, dt_max = self._prepare(system, v0, times)
        coeffs = self.stability_polynomial
        if (
            system.has("linear")
            and system.autonomous
            and coeffs is not None
            and len(coeffs) >= 2
            and coeffs[0] == 1.0
        ):
            try:
                vs = steady_state(system)
            except SimulationError:  # no steady state (singular A): the general path
                pass
            else:
                fast = _FastSteps(system.A, v, vs, dt_max, coeffs)
                return loop.run(
                    self, system, v, times, fast, progress, chunk=self.check_every, restart=restart
                )
        stepper = self._stepper(system, v, dt_max)
        return loop.run(self, system, v, times, stepper, progress, chunk=self.check_every, restart=restart)

    def _stepper(self, system: Any, v: np.ndarray, dt_max: float) -> loop.Stepper:
        """The general path: the stage formulas on ``system.rhs``; per-step rates for a nonlinear system."""
        if system.has("linear") or not system.has("step_limit"):
            return _RKSteps(self, system, v, dt_max)
        if self.dt is None and self.dt_factor is None:
            return _AdaptiveRKSteps(self, system, v)
        return _RKSteps(self, system, v, dt_max, verify=True)

    def _run_general(
        self, system: Any, v: np.ndarray, times: Times, dt_max: float, progress: Progress | None
    ) -> Iterator[tuple[float, np.ndarray]]:
        """The stage formulas with steps of at most ``dt_max``, unchecked (benchmarks time this path)."""
        stepper = _RKSteps(self, system, np.array(v, dtype=float), dt_max)
        return loop.run(self, system, v, output_times(times), stepper, progress, chunk=self.check_every)


class _FastSteps(loop.FixedSteps):
    """The fast path: ``u = v - v_s`` advanced by products with ``P = R(h A)`` (module notes)."""

    hint = _LINEAR_HINT

    def __init__(
        self, A: sp.csr_matrix, v0: np.ndarray, vs: np.ndarray, dt_max: float, coeffs: tuple[float, ...]
    ) -> None:
        super().__init__(dt_max)
        self.A, self.vs, self.coeffs, self.v0 = A, vs, coeffs, v0
        self.u = v0 - vs
        self.op: _StepOperator | None = None
        self.built: float | None = None
        self._state: tuple[np.ndarray, np.ndarray] | None = None

    def begin(self, h: float) -> None:
        if self.op is None or not same_step(self.built, h):
            self.op, self.built = _StepOperator(self.A, self.coeffs, h), h

    def take(self, m: int) -> None:
        op, u = self.op, self.u
        assert op is not None
        for block in op.blocks(m):
            u = op.advance(u, block)
        self.u = u

    def state(self) -> np.ndarray:
        if self.steps == 0:
            return self.v0  # before the first step: v0 itself
        if self._state is None or self._state[0] is not self.u:
            self._state = (self.u, self.u + self.vs)
        return self._state[1]

    def get(self) -> np.ndarray:
        return self.u

    def put(self, y: np.ndarray) -> None:
        self.u = y

    def checkpoint(self) -> dict[str, Any]:
        # the step size P was built for: begin() reuses it for a step within a few ulps of it, so
        # a resumed run must rebuild it for that size, not for the next interval's
        return {**super().checkpoint(), "built": self.built}

    def resume(self, state: Mapping[str, Any]) -> None:
        super().resume(state)
        self.built = state["built"]
        self.op = None if self.built is None else _StepOperator(self.A, self.coeffs, self.built)


class _RKSteps(loop.VectorState, loop.FixedSteps):
    """The general path: ``integrator.step(f, t, v, h)`` with ``f = system.rhs``, equal steps.

    ``verify``: measure the stability limit at every step and stop the run if
    the given step has come to exceed it (a nonlinear system's rates follow
    its state).
    """

    def __init__(
        self, integrator: ExplicitIntegrator, system: Any, v: np.ndarray, dt_max: float, verify: bool = False
    ) -> None:
        super().__init__(dt_max)
        self.integrator, self.system, self.v, self.verify = integrator, system, v, verify
        self.hint = _LINEAR_HINT if system.has("linear") else _NONLINEAR_HINT

    def take(self, m: int) -> None:
        f, step, v = self.system.rhs, self.integrator.step, self.v
        t0, h, k = self.t0, self.h, self.k
        for j in range(m):
            t_k = t0 + (k + j) * h  # t0 + k h, not repeated addition
            if self.verify:
                self._verify(t_k, v, h, self.steps + j + 1)
            v = step(f, t_k, v, h)
        self.v = v

    def _verify(self, t: float, v: np.ndarray, h: float, step: int) -> None:
        limit = self.integrator.stable_step(self.system, t, v)
        if limit is not None and h > limit * (1.0 + 1e-12):
            name = label(self.integrator)
            raise SimulationError(
                f"integrator {name!r}: dt = {h:.4g} s is above the stability limit {limit:.4g} s at step"
                f" {step} (from t = {t:.6g} s): the system's rates have grown with its state; leave dt and"
                f" dt_factor unset for {self.integrator.safety:g} x the current limit at every step"
            )


class _AdaptiveRKSteps(loop.Stepper):
    """A nonlinear system at its default step: ``safety`` x the limit measured before every step.

    The rest of the interval to the output time is cut into equal steps no
    longer than the current limit and the first of them is taken, so the
    step never exceeds the limit and the last one lands on the output time.
    """

    replayable = True
    hint = _NONLINEAR_HINT

    def __init__(self, integrator: ExplicitIntegrator, system: Any, v: np.ndarray) -> None:
        super().__init__()
        self.integrator, self.system, self.v = integrator, system, v

    def advance(self, target: float, limit: int) -> bool:
        it, f = self.integrator, self.system.rhs
        taken = 0
        while self.t < target and taken < limit:
            stable = it.stable_step(self.system, self.t, self.v)
            if stable is None or not stable > 0:
                raise SimulationError(
                    f"integrator {label(it)!r}: no stable step at step {self.steps} (t = {self.t:.6g} s):"
                    f" the stability limit is {stable}"
                )
            n = substeps(target - self.t, it.safety * stable)
            h = (target - self.t) / n
            self.v = it.step(f, self.t, self.v, h)
            self.t = target if n == 1 else self.t + h
            self.steps += 1
            taken += 1
        return self.t >= target

    def state(self) -> np.ndarray:
        return self.v

    def snapshot(self) -> Any:
        return (self.t, self.steps, self.v.copy())

    def restore(self, snap: Any) -> None:
        self.t, self.steps, v = snap
        self.v = v.copy()

    def checkpoint(self) -> dict[str, Any]:
        return {**self.clock(), "v": self.v}  # the step is measured again from the state

    def resume(self, state: Mapping[str, Any]) -> None:
        self.set_clock(state)
        self.v = np.array(state["v"], dtype=float)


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
