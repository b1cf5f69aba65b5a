"""Implicit integrators (``backward_euler``, ``crank_nicolson``) and the ``steady`` solver.

On fixed particles ``A`` is constant, so an implicit step is one solve with a
matrix that depends only on the step size: it is factorised once per distinct
step (:mod:`.linalg`: banded LU, or SuperLU for a wide band) and the factors
are reused for every step of that size. Both methods are unconditionally
stable (A-stable; backward Euler also L-stable, so it damps the stiffest
modes in one step where Crank-Nicolson lets them oscillate with factor close
to -1). Their accuracy is set by ``dt`` alone.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import ClassVar

import attrs
import numpy as np

from ..system import LinearSystem
from ..validators import optional_float
from ..validators import positive as positive_or_none
from .base import (
    Integrator,
    Progress,
    check_finite,
    check_step_count,
    initial_state,
    linear_solver_name,
    output_times,
    register,
    require_autonomous,
    substeps,
)
from .linalg import FactorCache, LinearSolver, steady_state


@attrs.frozen
class ImplicitIntegrator(Integrator):
    """One-step implicit method with a constant step per output interval.

    ``dt`` [s] or ``dt_factor`` (``dt = dt_factor h^2 / kappa``, default 1;
    ``dt`` wins if both are given). No stability limit: choose ``dt`` for
    accuracy (the global error is about ``C dt^order``). ``linear_solver``:
    ``auto`` (banded LU when the band is narrow, else SuperLU), ``banded`` or
    ``splu``.
    """

    dt_factor: float | None = attrs.field(default=1.0, converter=optional_float, validator=positive_or_none)
    dt: float | None = attrs.field(default=None, converter=optional_float, validator=positive_or_none)
    linear_solver: str = attrs.field(default="auto", validator=linear_solver_name)

    #: theta of the theta-method: 1 backward Euler, 1/2 Crank-Nicolson
    theta: ClassVar[float] = 1.0
    check_every: ClassVar[int] = 1024

    def time_step(self, system: LinearSystem) -> float:
        """The largest step used: ``dt`` if given, else ``dt_factor h^2 / kappa``."""
        if self.dt is not None:
            return self.dt
        factor = 1.0 if self.dt_factor is None else self.dt_factor
        return factor * system.h**2 / system.diffusivity

    def solve(
        self, system: LinearSystem, v0: np.ndarray, times: Sequence[float], progress: Progress | None = None
    ) -> Iterator[tuple[float, np.ndarray]]:
        times = output_times(times)
        v = initial_state(system, v0)
        dt_max = self.time_step(system)
        check_step_count(self, times, dt_max)
        return self._run(system, v, times, dt_max, LinearSolver(system, self.linear_solver), progress)

    def _run(
        self,
        system: LinearSystem,
        v: np.ndarray,
        times: np.ndarray,
        dt_max: float,
        solver: LinearSolver,
        progress: Progress | None,
    ) -> Iterator[tuple[float, np.ndarray]]:
        # theta-method: (I - theta h A) v' = (I + (1 - theta) h A) v + h [theta b(t + h) + (1 - theta) b(t)]
        theta = self.theta
        A = system.A
        cache = FactorCache()
        t, count = 0.0, 0
        for target in times.tolist():
            span = target - t
            n = substeps(span, dt_max)
            if n:
                h = span / n
                # factorised once per step size, reused by every step of that size
                lu = cache.get(h, lambda h=h: (solver.factor(-theta * h, 1.0), solver.factor_bytes(False)))
                hb = h * system.b
                for k in range(n):
                    t_k = t + k * h
                    rhs = v + hb
                    if theta != 1.0:
                        rhs += ((1.0 - theta) * h) * (A @ v)
                    for vec, fn in system.forcing:
                        rhs += (h * (theta * fn(t_k + h) + (1.0 - theta) * fn(t_k))) * vec
                    v = lu.solve(rhs)
                    count += 1
                    if count % self.check_every == 0:
                        check_finite(v, t_k + h, count)
                        if progress is not None:
                            progress(t_k + h)
            t = target
            check_finite(v, t, count)
            if progress is not None:
                progress(t)
            yield t, v.copy()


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
    Nicolson, Proc. Camb. Phil. Soc. 43 (1947) 50).
    """

    order = 2
    theta = 0.5


@register("steady")
@attrs.frozen
class Steady(Integrator):
    """The steady state ``A v = -b`` (one sparse solve), yielded at every output time.

    Ignores the transient and ``v0``: meant for steady-state studies (the
    convergence of the steady profile with resolution, a steady regression
    check). Needs a constant source and a non-singular ``A``.
    """

    linear_solver: str = attrs.field(default="auto", validator=linear_solver_name)

    order = 0

    def solve(
        self, system: LinearSystem, v0: np.ndarray, times: Sequence[float], progress: Progress | None = None
    ) -> Iterator[tuple[float, np.ndarray]]:
        times = output_times(times)
        initial_state(system, v0)
        require_autonomous(self, system)
        vs = steady_state(system, self.linear_solver)

        def run() -> Iterator[tuple[float, np.ndarray]]:
            for t in times.tolist():
                if progress is not None:
                    progress(t)
                yield t, vs.copy()

        return run()
