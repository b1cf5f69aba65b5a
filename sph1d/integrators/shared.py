"""What the integrator modules share below the base class: names in messages, step comparison, the cache.

A leaf module (it imports nothing of :mod:`sph1d.integrators`), so that :mod:`.base` can use the
stability guard (:mod:`.guard`), the spectrum estimates and the linear solvers, which use these.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from typing import Any

import numpy as np

from ..system import System

#: Relative difference below which two step sizes count as the same one (a few
#: ulps: output times from ``linspace`` give intervals that differ in the last bits).
SAME_STEP = 8.0 * np.finfo(float).eps


def label(integrator: Any) -> str:
    """The registered name of an integrator (for messages)."""
    cls = integrator if isinstance(integrator, type) else type(integrator)
    return getattr(cls, "registered_name", cls.__name__)


def same_step(a: float | None, b: float) -> bool:
    """True when two step sizes agree to a few ulps (so one factorisation serves both)."""
    return a is not None and bool(abs(a - b) <= SAME_STEP * max(abs(a), abs(b)))


# Quantities derived from an assembled system (its spectral radius, steady
# state, banded form) are cached per system object: a LinearSystem is frozen
# and its matrix is not modified after assembly.
_CACHE: weakref.WeakKeyDictionary[System, dict[Any, Any]] = weakref.WeakKeyDictionary()


def cached(system: System, key: Any, compute: Callable[[], Any]) -> Any:
    """``compute()`` once per ``(system, key)``; later calls return the stored value."""
    store = _CACHE.setdefault(system, {})
    if key not in store:
        store[key] = compute()
    return store[key]
