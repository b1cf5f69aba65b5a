"""The integrator registry, the base class, and what every integrator shares.

An integrator advances a :class:`~sph1d.model.LinearSystem` ``dv/dt = A v + b(t)``
from ``v0`` at ``t = 0`` and yields ``(t, v)`` at each requested output time,
landing on it exactly. Being a generator, it lets the caller keep every output
already reached when a run is interrupted.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable, Iterator, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np

from ..errors import ParameterError, SimulationError
from ..registry import Registry
from ..system import LinearSystem

registry: Registry[Integrator] = Registry("integrator", "sph1d.integrators")
register = registry.register
create = registry.create
names = registry.names
get = registry.get

Progress = Callable[[float], None]

#: Relative difference below which two step sizes count as the same one (a few
#: ulps: output times from ``linspace`` give intervals that differ in the last bits).
SAME_STEP = 8.0 * np.finfo(float).eps


def linear_solver_name(instance: Any, attribute: attrs.Attribute, value: str) -> None:
    allowed = ("auto", "banded", "splu")
    if value not in allowed:
        raise ValueError(f"{attribute.name} must be one of {', '.join(map(repr, allowed))}, got {value!r}")


@attrs.frozen
class Integrator:
    """Base class: ``solve(system, v0, times, progress) -> iterator of (t, v)``.

    ``order`` is the order of accuracy in time (``math.inf`` for an integrator
    that is exact in time, ``0`` for the steady solver).
    """

    order: ClassVar[float] = 0

    def solve(
        self, system: LinearSystem, v0: np.ndarray, times: Sequence[float], progress: Progress | None = None
    ) -> Iterator[tuple[float, np.ndarray]]:
        raise NotImplementedError


registry.base = Integrator


def label(integrator: Any) -> str:
    """The registered name of an integrator (for messages)."""
    return getattr(type(integrator), "registered_name", type(integrator).__name__)


def output_times(times: Sequence[float]) -> np.ndarray:
    """The output times as a float array, checked: finite, ``>= 0``, non-decreasing."""
    t = np.atleast_1d(np.asarray(times, dtype=float))
    if t.ndim != 1:
        raise ParameterError(f"output times must be a 1D sequence, got an array of shape {t.shape}")
    if t.size and not (np.isfinite(t).all() and t[0] >= 0 and (np.diff(t) >= 0).all()):
        raise ParameterError(
            f"output times must be finite, non-negative and non-decreasing (t0 = 0), got {t.tolist()[:10]}"
        )
    return t


def initial_state(system: LinearSystem, v0: np.ndarray) -> np.ndarray:
    """``v0`` as a fresh float array of the system's size, checked finite."""
    v = np.array(v0, dtype=float)
    n = system.A.shape[0]
    if v.shape != (n,):
        raise ParameterError(f"initial state must have shape ({n},) (one value per particle), got {v.shape}")
    if not np.isfinite(v).all():
        raise ParameterError("initial state has non-finite values")
    return v


def substeps(span: float, dt_max: float) -> int:
    """Number of equal steps no longer than ``dt_max`` that cover ``span`` (0 for an empty span)."""
    if not span > 0:
        return 0
    if not math.isfinite(dt_max):
        return 1
    return max(1, math.ceil(span / dt_max * (1.0 - 1e-12)))


#: a fixed-step run above this many steps is refused before it starts (it would not end)
MAX_STEPS = 10**9


def check_step_count(integrator: Any, times: np.ndarray, dt_max: float, max_steps: int = MAX_STEPS) -> None:
    """Refuse a fixed-step run that would take more than ``max_steps`` steps, saying why."""
    if times.size == 0 or not math.isfinite(dt_max) or dt_max <= 0:
        return
    estimate = float(times[-1]) / dt_max  # the count, to within one step per output interval
    if not estimate <= max_steps:  # also catches inf and nan
        raise ParameterError(
            f"integrator {label(integrator)!r}: reaching t = {float(times[-1]):.4g} s with steps of at most"
            f" {dt_max:.4g} s takes about {estimate:.3g} steps, more than the {max_steps:.0e} a run may take;"
            " give fewer or earlier output times, a larger dt (below the stability limit), or use the"
            " exponential, steady or an adaptive (bdf, radau) integrator"
        )


def same_step(a: float | None, b: float) -> bool:
    """True when two step sizes agree to a few ulps (so one factorisation serves both)."""
    return a is not None and abs(a - b) <= SAME_STEP * max(abs(a), abs(b))


def check_finite(v: np.ndarray, t: float, step: int, hint: str = "") -> None:
    """Raise :class:`SimulationError` naming the first non-finite particles."""
    if not np.isfinite(v).all():
        bad = np.flatnonzero(~np.isfinite(v))
        raise SimulationError(
            f"the solution became non-finite at step {step} (t = {t:.6g} s), particles {bad[:10].tolist()}"
            f"{' ...' if bad.size > 10 else ''}{'; ' + hint if hint else ''}"
        )


def require_autonomous(integrator: Any, system: LinearSystem) -> None:
    """Refuse a time-dependent source for integrators that need a constant ``b``."""
    if not system.autonomous:
        raise SimulationError(
            f"integrator {label(integrator)!r} needs a constant source b (dv/dt = A v + b), but this system"
            f" has {len(system.forcing)} time-dependent boundary value(s); use crank_nicolson, bdf, radau"
            " or an explicit integrator (rk4) for it"
        )


# Quantities derived from an assembled system (its spectral radius, steady
# state, banded form) are cached per system object: a LinearSystem is frozen
# and its matrix is not modified after assembly.
_CACHE: weakref.WeakKeyDictionary[LinearSystem, dict[Any, Any]] = weakref.WeakKeyDictionary()


def cached(system: LinearSystem, key: Any, compute: Callable[[], Any]) -> Any:
    """``compute()`` once per ``(system, key)``; later calls return the stored value."""
    store = _CACHE.setdefault(system, {})
    if key not in store:
        store[key] = compute()
    return store[key]
