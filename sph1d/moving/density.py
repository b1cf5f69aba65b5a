"""Density of moving particles with variable smoothing length, and the registry of density estimates.

``summation`` (the default): each particle's density is the kernel sum over
its neighbours at its own smoothing length, and that length follows the
density,

    rho_a = sum_b m_b W(r_ab, h_a),        h_a = eta m_a / rho_a          (1D),

solved together per particle by Newton's method on
``f(h) = rho_sum(h) - eta m / h`` (Price 2012, J. Comput. Phys. 231:759,
eq. 10-13; Springel & Hernquist 2002, MNRAS 333:649). The grad-h term that
makes the equations of motion exact derivatives of the discrete Lagrangian is

    Omega_a = 1 - (dh_a / drho_a) sum_b m_b dW(r_ab, h_a)/dh_a
            = 1 + (h_a / rho_a) d rho_sum / dh,

with ``dW/dh = -sigma / h**2 (w(q) + q w'(q))`` in 1D.

``continuity``: the density is a state variable advanced by
``drho_a/dt = (1 / Omega_a) sum_b m_b (v_a - v_b) dW(r_ab, h_a)/dx_a`` with
``h = eta m / rho`` and no iteration (Monaghan 1992, ARA&A 30:543, eq. 2.6;
Price 2012, section 3.2.3); ``Omega`` is taken from the kernel sum at that h,
as above, so that the force stays the gradient of the same density (with
``Omega = 1`` a lattice's sound speed is off by about 1 % and an acoustic
wave's error stalls at 3 % of its amplitude). Useful for weakly compressible
liquids; the initial density is the kernel sum.

``eta`` is the smoothing length in units of the local spacing: 1.2 gives
h = 1.2 dx on a uniform lattice (the set-up of Sod tests in PySPH and
ndspmhd); with the cubic spline a particle then has about five neighbours.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import attrs
import numpy as np

from ..errors import SimulationError
from ..registry import Registry
from ..validators import positive as _positive
from .pairs import KernelTable

registry: Registry[DensityEstimate] = Registry(
    "density estimate", "sph1d.density", key="density", plural="density estimates (moving particles)"
)
register = registry.register
create = registry.create
names = registry.names
get = registry.get


_EMPTY = np.empty(0)


def _iterations(instance: Any, attribute: attrs.Attribute, value: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{attribute.name} must be a whole number >= 1, got {value!r}")


@attrs.frozen
class Density:
    """Densities, smoothing lengths, grad-h factors, and the kernel at the pairs they came from.

    ``w`` and ``dw`` are the dimensionless kernel and its q-derivative at
    ``q = r / h[i]`` for the pairs given to :meth:`DensityEstimate.solve`.
    """

    rho: np.ndarray
    h: np.ndarray
    omega: np.ndarray
    w: np.ndarray
    dw: np.ndarray
    iterations: int
    #: particles whose h reached ``h_max`` unconverged: they need a wider neighbour search
    outgrown: np.ndarray | None = None


@attrs.frozen(eq=False)
class GatheredPairs:
    """Pairs of the real targets from :meth:`DensityEstimate.gather_solve_compiled`, with room for more.

    ``s``, ``order``: all sources sorted and their indices; ``i``, ``j``, ``x``, ``dw``: arrays
    whose first ``count`` entries are the pairs (grouped by target) and the kernel's
    q-derivative at them, with room after them for the ghost targets' pairs.
    """

    s: np.ndarray
    order: np.ndarray
    i: np.ndarray
    j: np.ndarray
    x: np.ndarray
    dw: np.ndarray
    count: int


@attrs.frozen
class DensityEstimate:
    """Base class: ``solve(i, r, m_j, m, h_guess, table, rho=None) -> Density``.

    ``i``, ``r``: target index and distance of each gather pair, the self
    pairs left out (their term ``m_a W(0, h_a)`` is added here); ``m_j``: the
    source masses per pair (or one number if all masses are equal); ``m``:
    the targets' masses.
    """

    eta: float = attrs.field(default=1.2, converter=float, validator=_positive)

    #: true if the density is a state variable the integrator advances
    evolves: ClassVar[bool] = False

    def h_of(self, m: np.ndarray, rho: np.ndarray) -> np.ndarray:
        """Smoothing length ``eta m / rho`` (1D)."""
        return self.eta * m / rho

    def solve(
        self,
        i: np.ndarray,
        r: np.ndarray,
        m_j: np.ndarray,
        m: np.ndarray,
        h_guess: np.ndarray,
        table: KernelTable,
        rho: np.ndarray | None = None,
        h_max: np.ndarray | None = None,
    ) -> Density:
        raise NotImplementedError

    def solve_compiled(
        self,
        i: np.ndarray,
        r: np.ndarray,
        m_j: np.ndarray,
        m: np.ndarray,
        h_guess: np.ndarray,
        table: KernelTable,
        rho: np.ndarray | None = None,
        h_max: np.ndarray | None = None,
    ) -> Density:
        """:meth:`solve` in compiled loops (:mod:`sph1d.moving.compiled`); by default, :meth:`solve`."""
        return self.solve(i, r, m_j, m, h_guess, table, rho, h_max)

    def gather_solve_compiled(
        self,
        x_all: np.ndarray,
        n: int,
        radius: np.ndarray,
        m_all: np.ndarray,
        equal: bool,
        h_guess: np.ndarray,
        table: KernelTable,
        h_max: np.ndarray,
        extra: int,
        guess: int = 0,
    ) -> tuple[GatheredPairs, Density] | None:
        """The real particles' gather pairs and density in one compiled pass, or None if not fused.

        ``extra``: room to leave for the ghost targets' pairs; ``guess``: how many pairs to
        expect (the last evaluation's count). None (the default) makes the engine gather the
        pairs, then call :meth:`solve_compiled`.
        """
        return None


registry.base = DensityEstimate


@register("summation")
@attrs.frozen
class SummationDensity(DensityEstimate):
    """Kernel-sum density with h = eta m / rho and grad-h terms, by Newton iteration (Price 2012).

    eta: h in units of the local particle spacing m / rho (1.2 by default).
    tolerance: stop when every |dh| / h of the Newton step is below it (the
    energy update is conservative whatever the tolerance; 1e-6 keeps h
    consistent with rho far below the discretisation error).
    max_iterations: Newton steps before the run stops with an error.
    """

    tolerance: float = attrs.field(default=1e-6, converter=float, validator=_positive)
    max_iterations: int = attrs.field(default=30, validator=_iterations)

    #: whether :meth:`gather_solve_compiled`'s fused pass computes this class's Newton iteration:
    #: False for a subclass that defines a :meth:`solve_compiled` of its own (set when it is defined)
    FUSED: ClassVar[bool] = True

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "solve_compiled" in vars(cls):
            cls.FUSED = False

    def solve(self, i, r, m_j, m, h_guess, table, rho=None, h_max=None):
        n = m.size
        h = np.array(h_guess, dtype=float)
        sigma = table.sigma
        inv_h = 1.0 / h
        q = r * inv_h[i]
        w, dw = table(q)
        mj_w = m_j * w
        mj_qdw = m_j * q * dw
        self_w = m * table(np.zeros(1))[0][0]  # the self pair: q = 0, w(0), q w'(0) = 0
        for it in range(1, self.max_iterations + 1):
            s0 = np.bincount(i, weights=mj_w, minlength=n) + self_w
            s1 = np.bincount(i, weights=mj_qdw, minlength=n)
            rho_sum = sigma * inv_h * s0
            drho_dh = -sigma * inv_h * inv_h * (s0 + s1)
            target = self.eta * m * inv_h
            fprime = drho_dh + target * inv_h
            # Newton where f' > 0, else the fixed point h = eta m / rho_sum; at most a factor 2 per step
            newton = h - (rho_sum - target) / np.where(fprime > 0, fprime, np.inf)
            h_new = np.where(fprime > 0, newton, self.eta * m / rho_sum)
            h_new = np.clip(h_new, 0.5 * h, 2.0 * h)
            if h_max is not None:
                stuck = (h_new > h_max) & (h >= h_max * (1.0 - 1e-12))
                if stuck.any():  # h wants to grow past the pairs searched for: search wider
                    return Density(rho_sum, h, np.ones(n), w, dw, it, stuck)
                h_new = np.minimum(h_new, h_max)
            change = np.abs(h_new - h) / h
            active = change >= self.tolerance
            if not active.any():
                omega = 1.0 + h / rho_sum * drho_dh
                return Density(rho_sum, h, omega, w, dw, it)
            # only the unconverged particles move on, and only their pairs are re-evaluated
            h = np.where(active, h_new, h)
            inv_h = 1.0 / h
            sel = np.flatnonzero(active[i])
            q_s = r[sel] * inv_h[i[sel]]
            w_s, dw_s = table(q_s)
            w[sel], dw[sel] = w_s, dw_s
            mj_s = m_j if np.ndim(m_j) == 0 else m_j[sel]
            mj_w[sel] = mj_s * w_s
            mj_qdw[sel] = mj_s * q_s * dw_s
        raise self._unconverged(change)

    def gather_solve_compiled(self, x_all, n, radius, m_all, equal, h_guess, table, h_max, extra, guess=0):
        """Gather and Newton iteration in one pass (:func:`sph1d.moving.compiled.gather_summation`).

        The same pairs, densities and smoothing lengths, bitwise, as gathering the pairs and
        calling :meth:`solve_compiled`; a particle stuck at its cap or not converging sends the
        pairs to :meth:`solve_compiled`, whose sweeps over all particles decide what is reported.
        """
        if not self.FUSED:
            return None  # a subclass with a loop of its own: the engine gathers, then calls it
        from .compiled import gather_summation, sorted_sources

        order, s, done = sorted_sources(x_all, n)
        if not done:
            order = np.argsort(x_all, kind="stable")
            s = x_all[order]
        args = (
            s, order, x_all[:n], radius, m_all, equal, np.asarray(h_guess, dtype=float), h_max,
            *table.compiled_args, table.sigma, self.eta, self.tolerance, self.max_iterations, extra,
        )  # fmt: skip
        i, j, x, dw, count, rho, h, omega, it, status = gather_summation(*args, guess)
        if status == 4:  # more pairs than guessed: count them first
            i, j, x, dw, count, rho, h, omega, it, status = gather_summation(*args, -1)
        pairs = GatheredPairs(s, order, i, j, x, dw, int(count))
        if status == 0:
            return pairs, Density(rho, h, omega, _EMPTY, dw[:count], int(it))
        m_j = m_all[:1] if equal else m_all[j[:count]]
        dens = self.solve_compiled(i[:count], np.abs(x[:count]), m_j, m_all[:n], h_guess, table, None, h_max)
        dw[:count] = dens.dw
        return pairs, dens

    def _unconverged(self, change: np.ndarray) -> SimulationError:
        worst = np.argsort(change)[::-1][:10]
        return SimulationError(
            f"summation density: h = eta m / rho did not converge in {self.max_iterations} Newton steps;"
            f" worst particles {worst.tolist()} (|dh|/h up to {change.max():.3g})"
        )

    def solve_compiled(self, i, r, m_j, m, h_guess, table, rho=None, h_max=None):
        """The same Newton iteration in one compiled function (:func:`sph1d.moving.compiled.summation`).

        The same operations per particle and pair, so the same densities and
        smoothing lengths, bitwise, for the same pairs in the same order per target.
        """
        from .compiled import summation, summation_grouped

        mj = np.atleast_1d(np.asarray(m_j, dtype=float))
        caps = _EMPTY if h_max is None else np.asarray(h_max, dtype=float)
        args = (
            i, r, mj, m, np.asarray(h_guess, dtype=float), *table.compiled_args, table.sigma, self.eta,
            self.tolerance, self.max_iterations, caps,
        )  # fmt: skip
        rho_s, h, omega, w, dw, it, status, stuck, change = summation_grouped(*args)
        if status == 3:  # pairs not grouped by target: sums scattered over the pair list
            rho_s, h, omega, w, dw, it, status, stuck, change = summation(*args)
        if status == 2:
            raise self._unconverged(change)
        return Density(rho_s, h, omega, w, dw, int(it), stuck if status == 1 else None)


@register("continuity")
@attrs.frozen
class ContinuityDensity(DensityEstimate):
    """Density advanced by the continuity equation, h = eta m / rho, grad-h Omega from the kernel sum.

    eta: h in units of the local particle spacing m / rho (1.2 by default).
    The initial density is the kernel sum of the initial particles.
    """

    evolves: ClassVar[bool] = True

    def solve(self, i, r, m_j, m, h_guess, table, rho=None, h_max=None):
        if rho is None:
            raise SimulationError("continuity density: no density given to advance")
        rho = np.asarray(rho, dtype=float)
        h = self.h_of(m, rho)
        inv_h = 1.0 / h
        q = r * inv_h[i]
        w, dw = table(q)
        # grad-h factor from the kernel sum at this h (Price 2012, section 3.2.3):
        # Omega = 1 + h / rho drho_sum/dh
        s01 = np.bincount(i, weights=m_j * (w + q * dw), minlength=m.size) + m * table(np.zeros(1))[0][0]
        omega = 1.0 - table.sigma * inv_h * s01 / rho
        return Density(rho, h, omega, w, dw, 1)

    def solve_compiled(self, i, r, m_j, m, h_guess, table, rho=None, h_max=None):
        """The same in one compiled function (:func:`sph1d.moving.compiled.continuity`)."""
        from .compiled import continuity

        if rho is None:
            raise SimulationError("continuity density: no density given to advance")
        rho = np.asarray(rho, dtype=float)
        mj = np.atleast_1d(np.asarray(m_j, dtype=float))
        h, omega, w, dw = continuity(i, r, mj, m, rho, self.eta, *table.compiled_args, table.sigma)
        return Density(rho, h, omega, w, dw, 1)


def lattice_ratio(table: KernelTable, eta: float) -> float:
    """``xi = h / dx`` on an infinite uniform lattice where ``h = eta m / rho_sum`` holds.

    On a lattice of spacing ``dx`` the kernel sum is ``rho_sum = (m / dx) S(xi) / xi``
    with ``S(xi) = sigma sum_k w(|k| / xi)``, so ``h = eta m / rho_sum`` means
    ``S(xi) = eta``; solved by the fixed point ``xi <- xi eta / S(xi)``. The
    summation density of the lattice then exceeds ``m / dx`` by the factor
    ``eta / xi`` (near 1 + 7/3888 for the cubic spline at h = 1.2 dx, the lattice sum
    ``S`` of docs/components.md, "Corrections"). Scaling the masses by ``xi / eta`` makes the
    summation density of a uniform state equal its nominal density without
    changing the wave speeds (pressure and density scale together).
    """
    xi = float(eta)
    for _ in range(200):
        reach = math.ceil(table.support * xi) + 1
        k = np.abs(np.arange(-reach, reach + 1, dtype=float))
        s = table.sigma * float(np.sum(table(k / xi)[0]))
        new = xi * eta / s
        if abs(new - xi) <= 1e-15 * xi:
            return new
        xi = new
    return xi  # pragma: no cover - the map is a strong contraction
