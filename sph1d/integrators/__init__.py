"""Time integrators, and their registry.

An integrator advances a :class:`~sph1d.model.LinearSystem` ``dv/dt = A v + b(t)``
from ``v0`` at ``t = 0`` and yields ``(t, v)`` at each requested output time,
landing on it exactly: ``solve(system, v0, times, progress=None)``.

========================  ======================================================================
name                      what it is
========================  ======================================================================
``euler``, ``rk2``,       explicit Runge-Kutta, orders 1, 2, 3, 4 (:mod:`.explicit`); default step
``ssprk3``, ``rk4``       ``safety`` (0.9) x the stability limit measured on the operator; a
                          given ``dt``/``dt_factor`` above the limit is refused
``backward_euler``,       implicit, orders 1 and 2, unconditionally stable, one factorisation per
``crank_nicolson``        step size (:mod:`.implicit`); ``dt_factor`` default 1
``exponential``           exact in time for constant ``A`` and ``b``: one Caratheodory-Fejer
                          rational step (8 complex banded solves) per output interval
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

from .base import Integrator, Progress, create, get, names, register, registry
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
