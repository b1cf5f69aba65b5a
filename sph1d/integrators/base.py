"""The integrator registry, the base class, and what every integrator shares.

An integrator advances a :class:`~sph1d.system.System` ``dy/dt = rhs(t, y)``
from ``y0`` at ``t = 0`` and yields ``(t, y)`` at each requested output time,
landing on it exactly. Being a generator, it lets the caller keep every output
already reached when a run is interrupted.

Declared needs. Each integrator class declares the capabilities it needs of a
system (``needs``, see :data:`sph1d.system.CAPABILITIES`), and
:meth:`Integrator.check` refuses a system that lacks one, before anything
runs, with a :class:`~sph1d.errors.ParameterError` that names what is missing
and the registered integrators that would fit (:func:`fitting`), the way
scipy's ``OdeSolver`` takes an optional ``jac`` and says when it needs one.
Integrators with further conditions (a stable step, a constant source, no
growing mode) add them to ``check``; ``solve`` runs the same checks (they are
idempotent and their expensive parts cached per system), so calling ``check``
first only moves the refusal earlier.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np

from ..errors import ParameterError
from ..registry import Registry
from ..system import CAPABILITIES, LinearSystem, System, missing
from .guard import check_no_growing_mode
from .shared import SAME_STEP as SAME_STEP  # re-exported: the integrator modules import these from base
from .shared import cached as cached
from .shared import label as label  # re-exported: the integrators import it from here
from .shared import same_step as same_step

registry: Registry[Integrator] = Registry("integrator", "sph1d.integrators")
register = registry.register
create = registry.create
names = registry.names
get = registry.get

Progress = Callable[[float], None]
#: output times as integrators take them: any sequence of floats, or an array
Times = Sequence[float] | np.ndarray


def linear_solver_name(instance: Any, attribute: attrs.Attribute[str], value: str) -> None:
    allowed = ("auto", "banded", "splu")
    if value not in allowed:
        raise ValueError(f"{attribute.name} must be one of {', '.join(map(repr, allowed))}, got {value!r}")


@attrs.frozen
class Integrator:
    """Base class: ``solve(system, y0, times, progress) -> iterator of (t, y)``.

    ``order`` is the order of accuracy in time (``math.inf`` for an integrator
    that is exact in time, ``0`` for the steady solver). ``needs`` are the
    capabilities it requires of a system (:data:`sph1d.system.CAPABILITIES`);
    :meth:`check` refuses a system without them before anything runs.
    """

    order: ClassVar[float] = 0
    needs: ClassVar[frozenset[str]] = frozenset({"rhs"})
    #: True when ``solve`` takes ``restart=`` (a :class:`sph1d.restart.Restart`): it records its
    #: complete state at each output time and continues from a saved one bit for bit
    #: (:mod:`.loop` does both for a stepper that implements ``checkpoint`` and ``resume``)
    restartable: ClassVar[bool] = False

    def unmet(self, system: Any, y0: np.ndarray | None = None) -> str | None:
        """Why this integrator cannot run ``system`` at all (None if it can), whatever its parameters.

        The base checks :attr:`needs`; subclasses add structural conditions
        (a constant source, a stability region that covers the spectrum).
        :func:`fitting` asks this of every registered integrator.
        """
        lacking = missing(system, declared_needs(type(self)))
        if not lacking:
            return None
        what = "; ".join(f"{c!r} ({CAPABILITIES.get(c, c)})" for c in lacking)
        return f"it needs {what}, which this system does not declare"

    def require(self, system: Any, y0: Any = None) -> None:
        """Raise :class:`ParameterError` when :meth:`unmet` gives a reason, listing the integrators that fit,
        or when the system's operator has a growing mode (:func:`check_operator`).

        ``y0`` (unchecked; None if unknown) lets a nonlinear system's rates be judged at the initial state.
        Every built-in integrator calls this first in ``check`` and in ``solve``, so no integrator
        advances an operator with a growing mode.
        """
        state = as_state(y0)
        reason = self.unmet(system, state)
        if reason is not None:
            raise refusal(self, system, reason, state)
        check_operator(self, system)

    def check(self, system: Any, y0: Any, times: Times) -> None:
        """Raise :class:`ParameterError` before the run when this integrator cannot give the right answer.

        The base checks only :attr:`needs` (moving-particle integrators take
        other states and times); the fixed-system integrators also check the
        output times, the initial state, the step and the operator.
        """
        self.require(system, y0)

    def solve(
        self, system: Any, v0: Any, times: Times, progress: Progress | None = None
    ) -> Iterator[tuple[float, np.ndarray]]:
        raise NotImplementedError


registry.base = Integrator


def as_state(y0: Any) -> np.ndarray | None:
    """``y0`` as a float vector, or None when it is not one (it is checked properly later)."""
    if y0 is None:
        return None
    try:
        y = np.asarray(y0, dtype=float)
    except (TypeError, ValueError):
        return None
    return y if y.ndim == 1 else None


def declared_needs(cls: type[Integrator]) -> frozenset[str]:
    """``cls.needs``: what an integrator class declares it needs of a system, and all it is matched by.

    An engine's integrators are those whose needs its systems declare
    (:meth:`sph1d.engine.Engine.serves`): the moving engine's need ``moving``.
    """
    return frozenset(cls.needs)


def fitting(system: Any, y0: np.ndarray | None = None) -> list[str]:
    """The registered integrators that can run ``system`` (their :meth:`Integrator.unmet` is None)."""
    out = []
    for name in names():
        try:
            cls = get(name)
        except Exception:  # a broken plugin is not a fit
            continue
        try:
            reason = cls().unmet(system, y0)
        except Exception:  # no default instance: judge by the declared needs alone
            reason = "unmet" if missing(system, declared_needs(cls)) else None
        if reason is None:
            out.append(name)
    return out


def describe_system(system: Any) -> str:
    """``system.describe`` when the model filled it in, else the system's class."""
    text = str(getattr(system, "describe", "") or "")
    return text if text else f"a {type(system).__name__}"


def refusal(integrator: Any, system: Any, reason: str, y0: np.ndarray | None = None) -> ParameterError:
    """The :class:`ParameterError` for a system this integrator cannot run, with those that can."""
    fits = [n for n in fitting(system, y0) if n != label(integrator)]
    listed = ", ".join(fits) if fits else "none of the registered integrators"
    return ParameterError(
        f"integrator {label(integrator)!r} cannot run this system ({describe_system(system)}): {reason};"
        f" integrators that fit it: {listed}"
    )


def check_operator(integrator: Any, system: Any) -> None:
    """Refuse (:class:`ParameterError`) a linear system whose operator has a growing mode, for any integrator.

    An eigenvalue of ``A`` with a positive real part makes the semi-discrete solution grow whatever
    the time integration (:mod:`.guard`): the exponential and implicit integrators would hide it,
    the explicit and adaptive ones report the growth as output until the loop's growth check stops
    them far too late. A nonlinear or moving system is not checked here (it has no ``A``). The
    verdict is cached per system, so a second call costs nothing.
    """
    has = getattr(system, "has", None)
    if has is None or not has("linear"):
        return
    check_no_growing_mode(integrator, system)


def output_times(times: Times) -> np.ndarray:
    """The output times as a float array, checked: finite, ``>= 0``, non-decreasing."""
    t = np.atleast_1d(np.asarray(times, dtype=float))
    if t.ndim != 1:
        raise ParameterError(f"output times must be a 1D sequence, got an array of shape {t.shape}")
    if t.size and not (np.isfinite(t).all() and t[0] >= 0 and (np.diff(t) >= 0).all()):
        raise ParameterError(
            f"output times must be finite, non-negative and non-decreasing (t0 = 0), got {t.tolist()[:10]}"
        )
    return t


def initial_state(system: System, v0: np.ndarray) -> np.ndarray:
    """``v0`` as a fresh float array of the system's size, checked finite."""
    v = np.array(v0, dtype=float)
    n = system.size
    if v.shape != (n,):
        per = "one value per particle" if len(system.fields) == 1 else f"fields {', '.join(system.fields)}"
        raise ParameterError(f"initial state must have shape ({n},) ({per}), got {v.shape}")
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
    if times.size == 0 or dt_max == math.inf:
        return
    if not dt_max > 0:  # a dt_factor so small that dt underflows to 0 (or a NaN) would never end
        raise ParameterError(
            f"integrator {label(integrator)!r}: the step is {dt_max:.4g} s (a dt or dt_factor so small"
            " that it rounds to zero); give a positive dt that the run can take in fewer than"
            f" {max_steps:.0e} steps"
        )
    estimate = float(times[-1]) / dt_max  # the count, to within one step per output interval
    if not estimate <= max_steps:  # also catches inf and nan
        raise ParameterError(
            f"integrator {label(integrator)!r}: reaching t = {float(times[-1]):.4g} s with steps of at most"
            f" {dt_max:.4g} s takes about {estimate:.3g} steps, more than the {max_steps:.0e} a run may take;"
            " give fewer or earlier output times, a larger dt (below the stability limit), or use the"
            " exponential, steady or an adaptive (bdf, radau) integrator"
        )


def advective_rate(system: Any, y: np.ndarray | None) -> float:
    """The advective spectral radius at ``(0, y)``: a linear system's declared ``advective``, else
    ``rates(0, y).advective`` (0 for a system that declares no rates, or a nonlinear one without ``y``).

    A linear system's is read directly, so that asking it costs no spectrum estimate.
    """
    if isinstance(system, LinearSystem):
        return float(system.advective)
    if getattr(system, "has", lambda c: False)("step_limit") and y is not None:
        return float(system.rates(0.0, y).advective)
    return 0.0


def autonomous_reason(system: Any) -> str | None:
    """Why a system fails an integrator that needs a constant source ``b`` (None if it is constant)."""
    if getattr(system, "autonomous", False):
        return None
    count = len(getattr(system, "forcing", ()))
    return (
        f"it needs a constant source b (dv/dt = A v + b), but this system has {count} time-dependent"
        " boundary value(s)"
    )


def require_autonomous(integrator: Any, system: LinearSystem) -> None:
    """Refuse (:class:`ParameterError`) a time-dependent source for integrators that need a constant ``b``."""
    reason = autonomous_reason(system)
    if reason is not None:
        raise refusal(integrator, system, reason)


def check_inputs(system: System, y0: np.ndarray, times: Times) -> tuple[np.ndarray, np.ndarray]:
    """The output times and the initial state, checked (:func:`output_times`, :func:`initial_state`)."""
    return output_times(times), initial_state(system, y0)
