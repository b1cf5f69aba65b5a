"""Implicit integrators (``backward_euler``, ``crank_nicolson``) and the ``steady`` solver.

The theta-method: ``y' = y + h [theta f(t + h, y') + (1 - theta) f(t, y)]``,
``theta = 1`` backward Euler, ``1/2`` Crank-Nicolson. Both are
unconditionally stable (A-stable; backward Euler also L-stable, so it damps
the stiffest modes in one step where Crank-Nicolson lets them oscillate with
factor close to -1). Their accuracy is set by ``dt`` alone.

**Linear systems** (``dy/dt = A y + b(t)``, fixed particles): ``A`` is
constant, so a step is one solve with ``I - theta h A``, a matrix that depends
only on the step size: it is factorised once per distinct step
(:mod:`.linalg`: banded LU, or SuperLU for a wide band) and the factors are
reused for every step of that size. Before the run the operator is checked
for a growing mode (:mod:`.guard`).

**Nonlinear systems** (Burgers' ``u u_x``): each step solves
``G(z) = z - y - h [theta f(t + h, z) + (1 - theta) f(t, y)] = 0`` by Newton's
method with the system's sparse Jacobian, ``(I - theta h J(t + h, z)) dz =
G(z)``, from ``z = y``, refactorised at every iteration (full Newton:
quadratic convergence, so a few iterations per step). It stops when
``max |dz| <= NEWTON_RTOL * max(scale, max |y|)`` (raised to the round-off of
the solve, ``64 eps theta h ||J||``, for very stiff steps), and a step that
has not converged in ``NEWTON_MAX`` iterations stops the run with a
:class:`~sph1d.errors.SimulationError` naming the step and the time. With
quadratic convergence the error left is about the square of the last
correction, far below the truncation error of any useful step. Nothing
integrates part of a system: a system that is neither linear nor gives a
Jacobian is refused (``needs``).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any, ClassVar

import attrs
import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError, SimulationError
from ..restart import Restart
from ..system import LinearSystem
from ..validators import optional_float
from ..validators import positive as positive_or_none
from . import loop
from .base import (
    Integrator,
    Progress,
    Times,
    advective_rate,
    autonomous_reason,
    check_inputs,
    check_step_count,
    label,
    linear_solver_name,
    register,
)
from .linalg import FactorCache, LinearSolver, factorise, steady_state
from .spectrum import norm_bound

#: Newton's method: tolerance on the correction relative to the state's scale, and most iterations
NEWTON_RTOL = 1e-10
NEWTON_MAX = 20


@attrs.frozen
class ImplicitIntegrator(Integrator):
    """One-step implicit method with a constant step per output interval.

    ``dt`` [s] or ``dt_factor`` (default 1): ``dt = dt_factor x`` the shorter
    of the diffusive time ``h^2 / kappa`` and, for a system that advects, the
    advective time ``1 / a`` (``a ~ |c| / h`` its advective rate, so a Courant
    number of ``dt_factor``); for pure diffusion this is ``dt_factor h^2 /
    kappa``. ``dt`` wins if both are given. No stability limit: choose ``dt``
    for accuracy (the global error is about ``C dt^order``).
    ``linear_solver``: ``auto`` (banded LU when the band is narrow, else
    SuperLU), ``banded`` or ``splu``.
    """

    dt_factor: float | None = attrs.field(default=1.0, converter=optional_float, validator=positive_or_none)
    dt: float | None = attrs.field(default=None, converter=optional_float, validator=positive_or_none)
    linear_solver: str = attrs.field(default="auto", validator=linear_solver_name)

    needs: ClassVar[frozenset[str]] = frozenset({"rhs", "jacobian"})
    restartable: ClassVar[bool] = True
    #: theta of the theta-method: 1 backward Euler, 1/2 Crank-Nicolson
    theta: ClassVar[float] = 1.0
    check_every: ClassVar[int] = loop.CHUNK

    def time_step(self, system: Any, y0: np.ndarray | None = None) -> float:
        """The largest step used: ``dt`` if given, else ``dt_factor`` x the shorter time scale (the class)."""
        if self.dt is not None:
            return self.dt
        factor = 1.0 if self.dt_factor is None else self.dt_factor
        scales = []
        if system.diffusivity > 0:
            scales.append(system.h**2 / system.diffusivity)
        a = advective_rate(system, y0)
        if a > 0:
            scales.append(1.0 / a)
        if not scales:
            raise ParameterError(
                f"integrator {label(self)!r}: dt_factor scales the diffusive time h^2 / diffusivity or the"
                " advective time 1 / rate, and this system has neither (no diffusivity, no advective rate);"
                " give dt in seconds"
            )
        return factor * min(scales)

    def _prepare(self, system: Any, y0: np.ndarray, times: Times) -> tuple[np.ndarray, np.ndarray, float]:
        self.require(system, y0)
        times, y = check_inputs(system, y0, times)
        dt_max = self.time_step(system, y)
        check_step_count(self, times, dt_max)
        return times, y, dt_max

    def check(self, system: Any, y0: np.ndarray, times: Times) -> None:
        """Needs, inputs, the step count, and (a linear system) no growing mode."""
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
        if system.has("linear"):
            stepper: loop.Stepper = _ThetaLinear(self, system, v, dt_max)
        else:
            stepper = _ThetaNewton(self, system, v, dt_max)
        return loop.run(self, system, v, times, stepper, progress, chunk=self.check_every, restart=restart)


class _ThetaLinear(loop.VectorState, loop.FixedSteps):
    """``(I - theta h A) v' = (I + (1 - theta) h A) v + h [theta b(t + h) + (1 - theta) b(t)]``."""

    hint = "the operator or the source may make the solution grow"

    def __init__(self, integrator: ImplicitIntegrator, system: LinearSystem, v: np.ndarray, dt_max: float):
        super().__init__(dt_max)
        self.theta, self.system, self.v = integrator.theta, system, v
        self.solver = LinearSolver(system, integrator.linear_solver)
        self.cache = FactorCache()
        self.lu: Any = None

    def begin(self, h: float) -> None:
        # factorised once per step size, reused by every step of that size
        self.lu = self.cache.get(h, lambda: self._factor(h))

    def _factor(self, h: float) -> tuple[Any, int]:
        return self.solver.factor(-self.theta * h, 1.0), self.solver.factor_bytes(False)

    def checkpoint(self) -> dict[str, Any]:
        # the step sizes of the cached factors: a step within a few ulps of one reuses its factors
        return {**super().checkpoint(), "factored": np.array(self.cache.keys(), dtype=float)}

    def resume(self, state: Mapping[str, Any]) -> None:
        super().resume(state)
        self.cache.rebuild(np.asarray(state["factored"], dtype=float).tolist(), self._factor)

    def take(self, m: int) -> None:
        theta, system, lu, h = self.theta, self.system, self.lu, self.h
        A = system.A
        hb = h * system.b
        v = self.v
        for j in range(m):
            t_k = self.t0 + (self.k + j) * h
            rhs = v + hb
            if theta != 1.0:
                rhs += ((1.0 - theta) * h) * (A @ v)
            for vec, fn in system.forcing:
                rhs += (h * (theta * fn(t_k + h) + (1.0 - theta) * fn(t_k))) * vec
            v = lu.solve(rhs)
        self.v = v


class _ThetaNewton(loop.VectorState, loop.FixedSteps):
    """The theta-method on a nonlinear system, each step by Newton's method (module notes)."""

    hint = "the solution of these equations may blow up"

    def __init__(self, integrator: ImplicitIntegrator, system: Any, v: np.ndarray, dt_max: float):
        super().__init__(dt_max)
        self.integrator, self.system, self.v = integrator, system, v
        self.eye = sp.identity(system.size, format="csr")

    def take(self, m: int) -> None:
        v = self.v
        for j in range(m):
            v = self.newton(self.t0 + (self.k + j) * self.h, v, self.h, self.steps + j + 1)
        self.v = v

    def newton(self, t: float, y: np.ndarray, h: float, step: int) -> np.ndarray:
        """``z`` with ``z = y + h [theta f(t + h, z) + (1 - theta) f(t, y)]``."""
        theta, system = self.integrator.theta, self.system
        f = system.rhs
        const = y + ((1.0 - theta) * h) * f(t, y) if theta != 1.0 else y
        scale = max(float(system.scale), float(np.abs(y).max(initial=0.0)))
        z = y.copy()
        err, tol, iterations = np.inf, 0.0, 0
        while iterations < NEWTON_MAX:
            iterations += 1
            residual = z - const - (theta * h) * f(t + h, z)
            J = system.jacobian(t + h, z)
            tol = scale * max(NEWTON_RTOL, 64 * np.finfo(float).eps * theta * h * norm_bound(J))
            try:
                dz = factorise(self.eye - (theta * h) * J, self.integrator.linear_solver).solve(residual)
            except SimulationError as exc:
                raise SimulationError(
                    f"integrator {label(self.integrator)!r}: Newton's method failed at step {step}"
                    f" (t = {t + h:.6g} s): I - theta dt J is singular ({exc}); give a smaller dt"
                ) from None
            z = z - dz
            err = float(np.abs(dz).max(initial=0.0))
            if not np.isfinite(err):
                break
            if err <= tol:
                return z
        raise SimulationError(
            f"integrator {label(self.integrator)!r}: Newton's method did not converge at step {step}"
            f" (t = {t + h:.6g} s): after {iterations} iterations the last correction is {err:.3g}, above"
            f" the tolerance {tol:.3g} ({NEWTON_RTOL:g} of the state's scale {scale:.4g}); give a smaller dt"
        )


@register("backward_euler")
@attrs.frozen
class BackwardEuler(ImplicitIntegrator):
    """Backward (implicit) Euler, first order, L-stable: ``(I - dt A) v' = v + dt b(t + dt)``."""

    order = 1
    theta = 1.0


@register("crank_nicolson")
@attrs.frozen
class CrankNicolson(ImplicitIntegrator):
    """Crank-Nicolson (trapezoidal rule), second order, A-stable.

    ``(I - dt/2 A) v' = (I + dt/2 A) v + dt (b(t) + b(t + dt)) / 2`` (Crank &
    Nicolson, Proc. Camb. Phil. Soc. 43 (1947) 50); Newton's method on a
    nonlinear system.
    """

    order = 2
    theta = 0.5


class _Constant(loop.Stepper):
    """A state that does not change: the steady solution at every output time."""

    def __init__(self, y: np.ndarray) -> None:
        super().__init__()
        self.y = y

    def advance(self, target: float, limit: int) -> bool:
        self.t = target
        return True

    def state(self) -> np.ndarray:
        return self.y

    def checkpoint(self) -> dict[str, Any]:
        return self.clock()  # the steady state itself is solved again (the same solve)

    def resume(self, state: Mapping[str, Any]) -> None:
        self.set_clock(state)


@register("steady")
@attrs.frozen
class Steady(Integrator):
    """The steady state ``A v = -b`` (one sparse solve), yielded at every output time.

    Ignores the transient and ``v0``: meant for steady-state studies (the
    convergence of the steady profile with resolution, a steady regression
    check). Needs a linear system with a constant source, a non-singular
    ``A`` (a singular one, e.g. zero-gradient or periodic ends, has no unique
    steady state) and no growing mode (a steady state that the transient
    would never reach): both are refused by :meth:`check`. A nonlinear
    system is refused: Newton's method from an arbitrary start is not a
    reliable steady solver; run bdf or backward_euler to a long time instead.
    """

    linear_solver: str = attrs.field(default="auto", validator=linear_solver_name)

    order = 0
    needs: ClassVar[frozenset[str]] = frozenset({"linear"})
    restartable: ClassVar[bool] = True

    def unmet(self, system: Any, y0: np.ndarray | None = None) -> str | None:
        return super().unmet(system, y0) or autonomous_reason(system)

    def _prepare(
        self, system: Any, y0: np.ndarray, times: Times
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        self.require(system, y0)
        times, y = check_inputs(system, y0, times)
        try:  # the solve is the run; it is cached per system, so solve does not repeat it
            vs = steady_state(system, self.linear_solver)
        except SimulationError as exc:
            raise ParameterError(f"integrator {label(self)!r}: {exc}") from None
        return times, y, vs

    def check(self, system: Any, y0: np.ndarray, times: Times) -> None:
        """Needs (a linear system, a constant source), inputs, no growing mode, a unique steady state."""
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
        times, v, vs = self._prepare(system, v0, times)
        return loop.run(self, system, v, times, _Constant(vs), progress, growth=False, restart=restart)
