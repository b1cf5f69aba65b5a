"""The system interface integrators see: a right-hand side on a state, and declared capabilities.

A model (:mod:`sph1d.model`) turns a case into a :class:`System`: the
semi-discrete equations ``dy/dt = rhs(t, y)`` on a flat float vector ``y``
holding the fields one after another (``fields``, ``n`` values each). What
more a system can give, it declares in :attr:`System.capabilities`, and each
integrator declares what it needs (``Integrator.needs``), so a case whose
system lacks it is refused before anything runs, the way scipy's solvers
take an optional ``jac`` (scipy.integrate, ``OdeSolver``):

================  ===========================================================
capability        what the system provides
================  ===========================================================
``rhs``           ``rhs(t, y)``
``linear``        ``A`` (sparse CSR) and ``b_at(t)``: ``rhs = A y + b(t)``
``jacobian``      ``jacobian(t, y)``: the sparse ``d rhs / d y``
``step_limit``    ``rates(t, y)``: spectral radii of the diffusive and the
                  advective part, for a stable explicit step
``real_spectrum`` the linear operator's eigenvalues lie on the real axis
                  (a diffusion operator), as a rational approximation of
                  ``exp`` on the negative axis assumes
``moving``        a moving-particle state: positions, velocities and
                  thermodynamic fields advanced by kick-drift integrators
================  ===========================================================

The time loop (:mod:`sph1d.integrators.loop`) checks every state it lands on
against ``scale``: a non-finite value, or growth far beyond the initial and
boundary data, stops the run naming the step, the time and the particle.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from typing import Any

import attrs
import numpy as np
import scipy.sparse as sp

from .errors import ParameterError, SPH1DError
from .spectrum import spectral_radius

#: Every capability a system may declare, with what it means (for messages and docs); an engine
#: adds its own when it registers (:class:`sph1d.engine.Engine` ``described``: the moving one's)
CAPABILITIES: dict[str, str] = {
    "rhs": "a right-hand side rhs(t, y)",
    "linear": "a linear form dy/dt = A y + b(t) with a constant sparse A",
    "jacobian": "a sparse Jacobian d rhs/dy",
    "step_limit": "the spectral radii of its diffusive and advective parts (a stable explicit step)",
    "real_spectrum": "a real, non-positive spectrum (a diffusion operator)",
}


@attrs.frozen
class Rates:
    """Spectral radii [s-1] of the parts of a right-hand side, for explicit time steps.

    ``diffusive`` is the largest ``|lambda|`` of the part whose eigenvalues are
    real and negative (``~ 4 nu / h**2``); ``advective`` that of the part whose
    eigenvalues are imaginary (``~ |c| / h``). An explicit method with
    real-axis stability interval ``z_r`` and imaginary-axis interval ``z_i``
    is stable for ``dt (diffusive / z_r + advective / z_i) <= 1``.
    """

    diffusive: float = 0.0
    advective: float = 0.0


class System:
    """Base class of the systems integrators advance: ``dy/dt = rhs(t, y)``.

    ``fields`` names the state's fields and ``n`` the values of each (the
    state vector has ``len(fields) * n`` entries); ``scale`` is the magnitude
    of the initial and boundary data, against which the time loop measures
    growth; ``h`` is the smoothing length (the explicit step scale
    ``h**2 / diffusivity``). Subclasses implement the methods of the
    capabilities they declare.
    """

    fields: tuple[str, ...] = ("value",)
    n: int = 0
    scale: float = 1.0
    h: float = 1.0
    diffusivity: float = 0.0
    describe: str = ""  # what the system is (operator, kernel, ratio, boundaries), for messages

    @property
    def capabilities(self) -> frozenset[str]:
        return frozenset({"rhs"})

    def has(self, capability: str) -> bool:
        return capability in self.capabilities

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def jacobian(self, t: float, y: np.ndarray) -> sp.csr_matrix:
        raise NotImplementedError(f"{type(self).__name__} has no Jacobian")

    def rates(self, t: float, y: np.ndarray) -> Rates:
        raise NotImplementedError(f"{type(self).__name__} declares no step limit")

    def unpack(self, y: np.ndarray) -> dict[str, np.ndarray]:
        """The state vector as ``{field: values}`` (views into ``y``)."""
        return {name: y[k * self.n : (k + 1) * self.n] for k, name in enumerate(self.fields)}

    def pack(self, fields: dict[str, np.ndarray]) -> np.ndarray:
        """``{field: values}`` as one state vector, in the order of :attr:`fields`."""
        return np.concatenate([np.asarray(fields[name], dtype=float).ravel() for name in self.fields])

    @property
    def size(self) -> int:
        return len(self.fields) * self.n


@attrs.frozen(eq=False)
class LinearSystem(System):
    """``dy/dt = A @ y + b(t)`` with ``A`` sparse CSR, plus the scales integrators need.

    ``b(t) = b + sum_k vector_k * f_k(t)`` where ``forcing`` holds the
    ``(vector_k, f_k)`` of time-dependent boundary values (an oscillating
    wall); it is empty for an autonomous system. ``h`` is the smoothing
    length and ``diffusivity`` the coefficient, so ``h**2 / diffusivity`` is
    the explicit time-step scale. ``real_spectrum`` says whether ``A`` is a
    diffusion operator (eigenvalues real and non-positive); ``advective`` is
    the spectral radius of its advective (imaginary-spectrum) part, 0 for
    pure diffusion, and ``diffusive`` that of its diffusive part (None: the
    spectral radius of ``A``, measured when first asked).
    """

    A: sp.csr_matrix
    b: np.ndarray
    h: float
    diffusivity: float
    forcing: tuple[tuple[np.ndarray, Callable[[float], float]], ...] = ()
    fields: tuple[str, ...] = ("value",)
    scale: float = 1.0
    real_spectrum: bool = True
    advective: float = 0.0
    diffusive: float | None = None
    describe: str = ""  # the operator, kernel, ratio and boundaries, for messages

    @property
    def n(self) -> int:  # type: ignore[override]
        return int(self.A.shape[0]) // len(self.fields)

    @property
    def capabilities(self) -> frozenset[str]:
        caps = {"rhs", "linear", "jacobian", "step_limit"}
        if self.real_spectrum:
            caps.add("real_spectrum")
        return frozenset(caps)

    @property
    def autonomous(self) -> bool:
        """True when ``b`` does not depend on time."""
        return not self.forcing

    def b_at(self, t: float) -> np.ndarray:
        """The source vector ``b(t)``."""
        if not self.forcing:
            return self.b
        out = self.b.copy()
        for vec, fn in self.forcing:
            out += vec * fn(t)
        return out

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """The right-hand side ``A @ y + b(t)``; a ``y`` that is not a state of this system is refused.

        Checked only when the product fails (no cost on the integrators' path): a
        :class:`~sph1d.errors.ParameterError` naming the expected shape.
        """
        try:
            out: np.ndarray = self.A @ y + (self.b if not self.forcing else self.b_at(t))
        except (TypeError, ValueError) as exc:
            raised = not_a_state(self, y, exc)
            if raised is exc:
                raise
            raise raised from exc
        return out

    def jacobian(self, t: float, y: np.ndarray) -> sp.csr_matrix:
        return self.A

    def rates(self, t: float, y: np.ndarray) -> Rates:
        if self.diffusive is not None:
            return Rates(diffusive=self.diffusive, advective=self.advective)
        if self not in _RADIUS:
            _RADIUS[self] = spectral_radius(self.A)
        return Rates(diffusive=_RADIUS[self], advective=self.advective)


@attrs.frozen(eq=False)
class NonlinearSystem(System):
    """``dy/dt = f(t, y)`` given by functions: the right-hand side, its sparse Jacobian, its rates.

    For physics whose right-hand side is not linear in the state (Burgers'
    ``u u_x``): ``rhs_fn(t, y)``, ``jacobian_fn(t, y)`` (sparse, or None when
    the physics gives none) and ``rates_fn(t, y) -> Rates``.
    """

    rhs_fn: Callable[[float, np.ndarray], np.ndarray]
    jacobian_fn: Callable[[float, np.ndarray], sp.csr_matrix] | None
    rates_fn: Callable[[float, np.ndarray], Rates] | None
    n: int
    h: float
    diffusivity: float
    fields: tuple[str, ...] = ("value",)
    scale: float = 1.0
    describe: str = ""

    @property
    def capabilities(self) -> frozenset[str]:
        caps = {"rhs"}
        if self.jacobian_fn is not None:
            caps.add("jacobian")
        if self.rates_fn is not None:
            caps.add("step_limit")
        return frozenset(caps)

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """``rhs_fn(t, y)``; a ``y`` that is not a state of this system is a ParameterError."""
        try:
            return self.rhs_fn(t, y)
        except (TypeError, ValueError) as exc:
            raised = not_a_state(self, y, exc)
            if raised is exc:
                raise
            raise raised from exc

    def jacobian(self, t: float, y: np.ndarray) -> sp.csr_matrix:
        if self.jacobian_fn is None:
            raise NotImplementedError("this system has no Jacobian")
        return self.jacobian_fn(t, y)

    def rates(self, t: float, y: np.ndarray) -> Rates:
        if self.rates_fn is None:
            raise NotImplementedError("this system declares no step limit")
        return self.rates_fn(t, y)


def not_a_state(system: System, y: Any, exc: Exception) -> Exception:
    """The error for a ``y`` that is not a state of ``system`` (``rhs(t, None)``, another size, text).

    ``exc`` itself (an sph1d error, or a failure inside a right-hand side given a proper state)
    when ``y`` is a float array of the system's shape.
    """
    if isinstance(exc, SPH1DError):
        return exc
    if isinstance(y, np.ndarray) and y.dtype.kind == "f" and y.shape == (system.size,):
        return exc
    shape = getattr(y, "shape", None)
    got = f"an array of shape {shape}" if shape is not None else f"{type(y).__name__} {y!r:.40}"
    per = "one value per particle" if len(system.fields) == 1 else f"fields {', '.join(system.fields)}"
    return ParameterError(
        f"a state of this system is a float array of shape ({system.size},) ({per}), got {got}"
        f" ({type(exc).__name__}: {exc})"
    )


#: the measured spectral radius of each linear system's A (a frozen system's A never changes)
_RADIUS: weakref.WeakKeyDictionary[LinearSystem, float] = weakref.WeakKeyDictionary()


def missing(system: Any, needs: frozenset[str]) -> list[str]:
    """The capabilities in ``needs`` that ``system`` does not declare.

    Any object may declare them with a ``capabilities`` attribute (a moving-particle
    system need not derive from :class:`System`); one without declares none.
    """
    have: Any = getattr(system, "capabilities", frozenset())
    return sorted(needs - frozenset(have))
