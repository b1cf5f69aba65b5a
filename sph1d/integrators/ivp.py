"""Adapters to scipy.integrate's stiff solvers: ``bdf`` and ``radau``.

They run scipy's ``BDF`` (variable order 1-5, NDF form; Shampine & Reichelt,
SIAM J. Sci. Comput. 18 (1997) 1) and ``Radau`` (Radau IIA, order 5; Hairer &
Wanner, *Solving ODEs II*, IV.8) step by step, exactly as
``scipy.integrate.solve_ivp(fun, (0, t_end), v0, method=..., t_eval=times,
jac=A)`` does, with the constant sparse Jacobian ``A`` (factorised by SuperLU
inside scipy), and yield each output time as it is passed, from the solver's
dense output (the continuous extension, accurate to the tolerances). Step
sizes adapt to ``rtol`` and ``atol``; a time-dependent source is fine.

scipy.integrate is imported only when one of them runs (it is the slowest
scipy import).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import ClassVar

import attrs
import numpy as np

from ..errors import SimulationError
from ..system import LinearSystem
from ..validators import optional_float
from ..validators import positive as _positive
from ..validators import positive as positive_or_none
from .base import (
    Integrator,
    Progress,
    check_finite,
    initial_state,
    label,
    output_times,
    register,
)


@attrs.frozen
class SolveIVP(Integrator):
    """A scipy.integrate ``OdeSolver`` with the sparse Jacobian ``A``.

    ``rtol`` and ``atol`` are scipy's tolerances on the local error
    (``|err_i| <= atol + rtol |v_i|``); ``max_step`` [s] bounds the step
    (default: none).
    """

    rtol: float = attrs.field(default=1e-6, converter=float, validator=_positive)
    atol: float = attrs.field(default=1e-9, converter=float, validator=_positive)
    max_step: float | None = attrs.field(default=None, converter=optional_float, validator=positive_or_none)

    method: ClassVar[str]

    def solve(
        self, system: LinearSystem, v0: np.ndarray, times: Sequence[float], progress: Progress | None = None
    ) -> Iterator[tuple[float, np.ndarray]]:
        times = output_times(times)
        v = initial_state(system, v0)
        return self._run(system, v, times, progress)

    def _run(
        self, system: LinearSystem, v: np.ndarray, times: np.ndarray, progress: Progress | None
    ) -> Iterator[tuple[float, np.ndarray]]:
        t_end = float(times[-1]) if times.size else 0.0
        if t_end == 0.0:
            for t in times.tolist():
                yield t, v.copy()
            return
        import scipy.integrate

        options = {} if self.max_step is None else {"max_step": self.max_step}
        solver = getattr(scipy.integrate, self.method)(
            system.rhs, 0.0, v, t_end, rtol=self.rtol, atol=self.atol, jac=system.A, **options
        )
        steps = 0
        for target in times.tolist():
            while solver.t < target:
                message = solver.step()
                steps += 1
                if solver.status == "failed":
                    raise SimulationError(
                        f"integrator {label(self)!r} failed at t = {solver.t:.6g} s: {message}"
                    )
                check_finite(solver.y, solver.t, steps)
                if progress is not None:
                    progress(solver.t)
            y = solver.y.copy() if target == solver.t else solver.dense_output()(target)
            check_finite(y, target, steps)
            yield target, y


@register("bdf")
@attrs.frozen
class BDF(SolveIVP):
    """scipy's variable-order (1-5) BDF/NDF solver with the sparse Jacobian; adaptive steps."""

    method = "BDF"
    order = 5


@register("radau")
@attrs.frozen
class Radau(SolveIVP):
    """scipy's Radau IIA (order 5) implicit Runge-Kutta solver with the sparse Jacobian; adaptive steps."""

    method = "Radau"
    order = 5
