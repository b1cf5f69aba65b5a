"""Time integrators, and their registry.

An integrator advances a :class:`~sph1d.system.System` ``dy/dt = rhs(t, y)``
(a :class:`~sph1d.system.LinearSystem` ``dv/dt = A v + b(t)`` on fixed
particles, or a :class:`~sph1d.system.NonlinearSystem`) from ``y0`` at
``t = 0`` and yields ``(t, y)`` at each requested output time, landing on it
exactly: ``solve(system, y0, times, progress=None)``. Each declares the
capabilities it ``needs`` of a system, and ``check(system, y0, times)``
refuses, before anything runs, a system it cannot give the right answer for
(a missing capability, a step above the stability limit, a run that would
not end, a time-dependent source where a constant one is needed, a growing
mode: :mod:`.guard`), naming the integrators that would fit. All of them run
through one time loop (:mod:`.loop`), which checks every state for
non-finite values and runaway growth.

========================  ======================================================================
name                      what it is
========================  ======================================================================
``euler``, ``rk2``,       explicit Runge-Kutta, orders 1, 2, 3, 4 (:mod:`.explicit`); default step
``ssprk3``, ``rk4``       ``safety`` (0.9) x the stability limit measured on the operator; a
                          given ``dt``/``dt_factor`` above the limit is refused
``backward_euler``,       implicit, orders 1 and 2, unconditionally stable, one factorisation per
``crank_nicolson``        step size on a linear system, Newton's method with the sparse
                          Jacobian on a nonlinear one (:mod:`.implicit`); ``dt_factor`` default 1
``exponential``           exact in time for constant ``A`` and ``b``: one Caratheodory-Fejer
                          rational step (8 complex banded solves) per output interval, or
                          ``expm_multiply`` for an operator without a real spectrum
                          (:mod:`.exponential`)
``steady``                the steady state ``A v = -b`` at every output time, ignoring the
                          transient
``bdf``, ``radau``        scipy.integrate's stiff solvers with the sparse Jacobian, adaptive steps
                          (``rtol``, ``atol``) (:mod:`.ivp`)
========================  ======================================================================

Which to use: ``exponential`` for a constant source (the film-flow cases): it
separates the spatial error from the temporal one at the cost of a few banded
solves per output; ``crank_nicolson`` or ``bdf`` for a time-dependent wall;
the explicit methods to reproduce the paper's procedure. Timings:
docs/performance.md.
"""

from __future__ import annotations

from .base import Integrator, Progress, create, fitting, get, names, register, registry
from .explicit import RK2, RK4, SSPRK3, Euler, ExplicitIntegrator
from .exponential import Exponential, cf_poles
from .implicit import BackwardEuler, CrankNicolson, ImplicitIntegrator, Steady
from .ivp import BDF, Radau, SolveIVP
from .linalg import LinearSolver, steady_state
from .spectrum import (
    norm_bound,
    polynomial_stability_limit,
    real_stability_limit,
    spectral_radius,
    system_spectral_radius,
)

__all__ = [
    "BDF",
    "RK2",
    "RK4",
    "SSPRK3",
    "BackwardEuler",
    "CrankNicolson",
    "Euler",
    "ExplicitIntegrator",
    "Exponential",
    "ImplicitIntegrator",
    "Integrator",
    "LinearSolver",
    "Progress",
    "Radau",
    "SolveIVP",
    "Steady",
    "cf_poles",
    "create",
    "fitting",
    "get",
    "names",
    "norm_bound",
    "polynomial_stability_limit",
    "real_stability_limit",
    "register",
    "registry",
    "spectral_radius",
    "steady_state",
    "system_spectral_radius",
]
