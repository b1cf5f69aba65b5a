"""The Sedov-Taylor blast wave: the self-similar solution of a point explosion in a cold uniform gas.

Energy ``E`` released at the centre of gas at rest of density ``rho_0`` and no pressure drives a
strong shock to ``R(t) = xi_0 (E t**2 / rho_0)**(1 / (k + 3))``, ``dR/dt = delta R / t`` with
``delta = 2 / (k + 3)`` (``k`` = 2 for a sphere; Sedov 1959; Taylor 1950, Proc. R. Soc. A 201:159;
Kamm & Timmes 2007, LA-UR-07-2849, give the closed form). Behind it ``v = dR/dt phi(xi)``,
``rho = rho_0 psi(xi)``, ``p = rho_0 (dR/dt)**2 pi(xi)`` with ``xi = r / R``. Put into the
Lagrangian Euler equations (``R R'' / R'**2 = (delta - 1) / delta``)
these are the ordinary differential equations

    (phi - xi) psi' + psi (phi' + k phi / xi) = 0
    (phi - xi) phi' + pi' / psi = -(delta - 1) / delta phi
    (phi - xi) (pi' / pi - gamma psi' / psi) = -2 (delta - 1) / delta

from the strong-shock state at ``xi = 1``, ``phi = 2 / (gamma + 1)``, ``psi = (gamma + 1) /
(gamma - 1)``, ``pi = 2 / (gamma + 1)``, integrated inwards (:func:`similarity`). The energy
``E = s_k rho_0 R'**2 R**(k + 1) int_0^1 (psi phi**2 / 2 + pi / (gamma - 1)) xi**k dxi`` (``s_k``
= 4 pi for a sphere) fixes ``xi_0``: 1.0328 for ``gamma = 1.4`` (tested against Kamm & Timmes).
"""

from __future__ import annotations

import math
from functools import cache

import attrs
import numpy as np

__all__ = ["Similarity", "similarity"]

#: the area of a unit shell: 2 (both sides of a plane), 2 pi (a cylinder of unit length), 4 pi
SHELL = {0: 2.0, 1: 2.0 * math.pi, 2: 4.0 * math.pi}


@attrs.frozen(eq=False)
class Similarity:
    """The self-similar profiles on ``xi`` in (0, 1] (increasing), and the shock constant ``xi_0``."""

    gamma: float
    k: int
    xi: np.ndarray
    phi: np.ndarray
    psi: np.ndarray
    pi: np.ndarray
    xi0: float

    @property
    def delta(self) -> float:
        return 2.0 / (self.k + 3)

    def radius(self, t: float, energy: float, rho0: float) -> float:
        """The shock radius ``xi_0 (E t**2 / rho_0)**(1 / (k + 3))``."""
        return float(self.xi0 * (energy * t * t / rho0) ** (1.0 / (self.k + 3)))

    def profile(
        self, r: np.ndarray, t: float, energy: float, rho0: float, p0: float
    ) -> dict[str, np.ndarray]:
        """Density, velocity, pressure and internal energy at radii ``r`` and time ``t > 0``.

        Ahead of the shock the gas is at rest at ``rho_0`` and the ambient ``p0`` (which the
        self-similar solution takes as 0: it holds while ``p0`` is far below the shock's pressure).
        """
        r = np.asarray(r, dtype=float)
        big_r = self.radius(t, energy, rho0)
        speed = self.delta * big_r / t
        xi = r / big_r
        inside = xi <= 1.0
        q = np.clip(xi, self.xi[0], 1.0)
        rho = np.where(inside, rho0 * np.interp(q, self.xi, self.psi), rho0)
        v = np.where(inside, speed * np.interp(q, self.xi, self.phi), 0.0)
        p = np.where(inside, rho0 * speed * speed * np.interp(q, self.xi, self.pi), p0)
        return {
            "density": rho,
            "velocity": v,
            "pressure": p,
            "internal_energy": p / ((self.gamma - 1.0) * rho),
        }


@cache
def similarity(gamma: float, k: int = 2, points: int = 4000) -> Similarity:
    """The Sedov-Taylor profiles for ``gamma`` and geometry ``k`` (module docstring), by scipy's solver."""
    from scipy.integrate import solve_ivp

    delta = 2.0 / (k + 3)
    a = (delta - 1.0) / delta

    def rates(xi: float, y: np.ndarray) -> np.ndarray:
        phi, psi, pi = y
        d = phi - xi
        m = np.array(
            [
                [psi, d, 0.0],
                [d, 0.0, 1.0 / psi],
                [0.0, -gamma * d / psi, d / pi],
            ]
        )
        rhs = np.array([-k * psi * phi / xi, -a * phi, -2.0 * a])
        return np.linalg.solve(m, rhs)

    y0 = [2.0 / (gamma + 1.0), (gamma + 1.0) / (gamma - 1.0), 2.0 / (gamma + 1.0)]
    end = 1e-4
    grid = np.linspace(1.0, end, points)
    sol = solve_ivp(rates, (1.0, end), y0, t_eval=grid, method="LSODA", rtol=1e-10, atol=1e-13)
    if not sol.success:
        raise RuntimeError(f"the Sedov-Taylor profiles did not integrate for gamma = {gamma}: {sol.message}")
    xi = sol.t[::-1]
    phi, psi, pi = (np.asarray(c)[::-1] for c in sol.y)
    integrand = (0.5 * psi * phi * phi + pi / (gamma - 1.0)) * xi**k
    integral = float(np.trapezoid(integrand, xi))  # the part below xi = 1e-4 is below 1e-12 of it
    xi0 = (1.0 / (SHELL[k] * delta * delta * integral)) ** (delta / 2.0)
    return Similarity(gamma, k, xi, phi, psi, pi, float(xi0))
