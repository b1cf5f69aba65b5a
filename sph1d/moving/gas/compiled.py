"""Compiled (numba) loops of the gas forces: momentum and energy equations in one pass over the pairs.

The same equations as :func:`sph1d.moving.gas.forces.gas_forces` (Price 2012,
eq. 34-35; Monaghan 1997 signal-velocity viscosity; Price 2008 conductivity;
see that module's docstring), with the same operations per pair, fused: one
loop gives the accelerations and keeps the three per-pair terms the energy
rate needs (``m_j grad_i W_ij(h_i)``, ``Pi_ij / 4`` and the conduction term),
and one loop per kick gives the energy and continuity rates from them
(:meth:`CompiledGasForces.rates_at`). Only the ``signal_velocity`` and
``none`` viscosities and the ``price`` and ``none`` conductivities have
these loops; :meth:`GasPhysics.forces_compiled
<sph1d.moving.gas.physics.GasPhysics.forces_compiled>` hands any other
component to the numpy path.

Importing this module imports numba (:mod:`sph1d.moving.compiled`); the
engine imports it only when a run on the compiled path evaluates.
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

from ..compiled import inlined, jit
from ..physics import Forces, Interactions, Particles
from .forces import (
    Conductivity,
    NoConductivity,
    NoViscosity,
    PriceConductivity,
    SignalVelocityViscosity,
    Viscosity,
)
from .switches import Switch

_NO_SWITCH = np.empty(0)


@jit
def ideal_gas(rho: np.ndarray, u: np.ndarray, gamma: float) -> tuple[np.ndarray, np.ndarray]:
    """``p = (gamma - 1) rho u`` and ``c = sqrt(gamma (gamma - 1) u)`` as :class:`IdealGas
    <sph1d.moving.gas.eos.IdealGas>` computes them (a negative ``u`` gives a nan ``c``)."""
    n = rho.size
    p = np.empty(n)
    c = np.empty(n)
    g1 = gamma - 1.0
    gg = gamma * g1
    for k in range(n):
        p[k] = g1 * rho[k] * u[k]
        c[k] = np.sqrt(gg * u[k])
    return p, c


@inlined
def _pressure_terms(n_all: int, p: np.ndarray, omega: np.ndarray, rho: np.ndarray) -> np.ndarray:
    """``P / (Omega rho**2)`` of every particle."""
    coef = np.empty(n_all)
    for a in range(n_all):
        coef[a] = p[a] / (omega[a] * rho[a] * rho[a])
    return coef


@inlined
def _sign(xk: float) -> float:
    """``np.sign(xk)`` (a nan stays nan)."""
    return 1.0 if xk > 0 else (-1.0 if xk < 0 else (0.0 if xk == 0 else xk))


@inlined
def _cfl_run_end(h: np.ndarray, prev: int, top: float, best: float, at: int, nan: bool) -> tuple[float, int]:
    """The CFL limit once target ``prev``'s run of pairs ends: ``h_prev / top`` if the smallest yet."""
    if prev >= 0 and not nan:
        t = h[prev] / top
        if t < best or at < 0:
            best, at = t, prev
    return best, at


@inlined
def _cfl_pair(d: float, a: int, best: float, at: int, top: float) -> tuple[bool, float, int, float]:
    """One pair's ``d = 0.5 (c_i + c_j) - w_app`` in the CFL limit: ``(nan, best, at, top)``,
    ``top`` the largest of the run, the first nan the result."""
    if d != d:
        return True, d, a, top
    if d > top:
        top = d
    return False, best, at, top


@inlined
def _viscous_pi(
    c_sum: float, wa: float, inv_rhobar: float, alpha: float, beta: float, switched: bool,
    half_inv_alpha: float, alpha_all: np.ndarray, a: int, b: Any,
) -> float:  # fmt: skip
    """The signal-velocity viscosity's ``Pi_ij`` (scaled by the switch's alphas if ``switched``)."""
    vsig = c_sum - beta * wa
    pi = (-0.5 * alpha) * vsig * wa * inv_rhobar
    if switched:
        pi = pi * (half_inv_alpha * (alpha_all[a] + alpha_all[b]))
    return pi


@inlined
def _force_limit(h: np.ndarray, acc: np.ndarray, n: int) -> tuple[float, int]:
    """The smallest ``h / |a|`` over the real particles and its particle (the first nan if any)."""
    best_f = np.inf
    at_f = 0
    for a in range(n):
        t = h[a] / abs(acc[a])
        if t != t:
            best_f, at_f = t, a
            break
        if t < best_f or a == 0:
            best_f, at_f = t, a
    return best_f, at_f


@inlined
def _forces_body(
    i: np.ndarray, j: np.ndarray, x: np.ndarray, dw: np.ndarray, n: int, sigma: float, m: np.ndarray,
    h: np.ndarray, rho: np.ndarray, omega: np.ndarray, p: np.ndarray, c: np.ndarray, u: np.ndarray,
    v: np.ndarray, equal: bool, viscous: bool, alpha: float, beta: float, conductive: bool,
    alpha_u: float, alpha_all: np.ndarray, half_inv_alpha: float, switched: bool,
) -> tuple[Any, ...]:  # fmt: skip
    """Accelerations of the real particles, ``P / (Omega rho**2)``, the per-pair rate terms, step limits.

    The step limits are those of :func:`sph1d.moving.compiled.step_limits` (the same operations
    per pair, so the same numbers bitwise), taken in this pass over the pairs instead of another:
    ``(dt_cfl, k_cfl, tf_min, k_f)``.

    ``alpha_all`` (with ``switched``): each particle's alpha, which scales ``Pi_ij`` by
    ``half_inv_alpha (alpha_i + alpha_j)`` (:func:`sph1d.moving.gas.switches.switched_forces`).
    """
    npairs = i.size
    coef = _pressure_terms(m.size, p, omega, rho)
    mg = np.empty(npairs)
    qpi = np.empty(npairs if viscous else 0)
    cown = np.empty(npairs if conductive else 0)
    onto_j = np.zeros(n)
    onto_i = np.zeros(n)
    m0 = m[0]
    # pairs come in runs of one target (grouped by the engine's search): its values are loaded once per
    # run and its sum kept in a register, added once (the same sum, in the same order, as np.bincount)
    prev = -1
    run = 0.0
    fac = coef_a = rho_a = v_a = c_a = p_a = u_a = m_a = 0.0
    # CFL limit (step_limits): per run the largest 0.5 (c_i + c_j) - w_app; the first nan is the result
    best = np.inf
    at = -1
    top = -np.inf
    nan = False
    for k in range(npairs):
        a = i[k]
        if a != prev:
            if 0 <= prev < n:
                onto_i[prev] += run
            best, at = _cfl_run_end(h, prev, top, best, at, nan)
            top = -np.inf
            run = 0.0
            prev = a
            fac = sigma / (h[a] * h[a])
            coef_a = coef[a]
            rho_a = rho[a]
            v_a = v[a]
            c_a = c[a]
            p_a = p[a]
            u_a = u[a]
            m_a = m[a]
        b = j[k]
        bu = np.uint64(b)  # an index known to be >= 0: no test for negative indices
        gw = dw[k] * (m0 * fac) if equal else dw[k] * fac * m[bu]
        s = _sign(x[k])
        mgk = s * gw
        mg[k] = mgk
        inv_rhobar = 2.0 / (rho_a + rho[bu])
        wa = (v_a - v[bu]) * s
        if wa >= 0.0:
            wa = 0.0
        if not nan:
            nan, best, at, top = _cfl_pair(0.5 * (c_a + c[bu]) - wa, a, best, at, top)
        if viscous:
            pi = _viscous_pi(
                c_a + c[bu], wa, inv_rhobar, alpha, beta, switched, half_inv_alpha, alpha_all, a, bu
            )
            a_pair = mgk * (coef_a + 0.5 * pi)
            qpi[k] = 0.25 * pi
        else:
            a_pair = mgk * coef_a
        if b < n:
            onto_j[bu] += a_pair if equal else a_pair * (m_a / m[bu])
        run += a_pair
        if conductive:
            kappa = alpha_u * np.sqrt(np.abs(p_a - p[bu]) * inv_rhobar) * inv_rhobar
            cown[k] = (0.5 * kappa) * gw * (u_a - u[bu])
    if 0 <= prev < n:
        onto_i[prev] += run
    best, at = _cfl_run_end(h, prev, top, best, at, nan)
    if nan:
        best = np.nan
    acc = onto_j - onto_i
    best_f, at_f = _force_limit(h, acc, n)
    return acc, coef[:n].copy(), mg, qpi, cown, best, at, best_f, at_f


@jit
def _forces(
    i: np.ndarray, j: np.ndarray, x: np.ndarray, dw: np.ndarray, n: int, sigma: float, m: np.ndarray,
    h: np.ndarray, rho: np.ndarray, omega: np.ndarray, p: np.ndarray, c: np.ndarray, u: np.ndarray,
    v: np.ndarray, equal: bool, viscous: bool, alpha: float, beta: float, conductive: bool,
    alpha_u: float, alpha_all: np.ndarray, half_inv_alpha: float,
) -> tuple[Any, ...]:  # fmt: skip
    """:func:`_forces_body` for any components (``alpha_all`` empty without a switch)."""
    return _forces_body(
        i, j, x, dw, n, sigma, m, h, rho, omega, p, c, u, v, equal, viscous, alpha, beta, conductive,
        alpha_u, alpha_all, half_inv_alpha, alpha_all.size > 0,
    )  # fmt: skip


@jit
def _forces_standard(
    i: np.ndarray, j: np.ndarray, x: np.ndarray, dw: np.ndarray, n: int, sigma: float, m: np.ndarray,
    h: np.ndarray, rho: np.ndarray, omega: np.ndarray, p: np.ndarray, c: np.ndarray, u: np.ndarray,
    v: np.ndarray, equal: bool, viscous: bool, alpha: float, beta: float, conductive: bool,
    alpha_u: float, alpha_all: np.ndarray, half_inv_alpha: float,
) -> tuple[Any, ...]:  # fmt: skip
    """:func:`_forces` for equal masses, viscosity and conduction, no switch (``sod``): its tests fixed."""
    return _forces_body(
        i, j, x, dw, n, sigma, m, h, rho, omega, p, c, u, v, True, True, alpha, beta, True, alpha_u,
        alpha_all, half_inv_alpha, False,
    )  # fmt: skip


@inlined
def _rates_body(
    i: np.ndarray, j: np.ndarray, mg: np.ndarray, qpi: np.ndarray, cown: np.ndarray, m: np.ndarray,
    equal: bool, coef: np.ndarray, v_all: np.ndarray, weight: float, viscous: bool, conductive: bool,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """``(du, div)``: the energy rate of :meth:`GasForces.rates` and the velocity divergence sum."""
    n = coef.size
    div = np.zeros(n)
    onto_i = np.zeros(n)
    onto_j = np.zeros(n)
    # pairs come in runs of one target: its sums are kept in registers and added once, the same
    # sums in the same order as adding each pair's term to the array
    prev = -1
    run_d = 0.0
    run_o = 0.0
    v_a = 0.0
    m_a = 0.0
    for k in range(i.size):
        a = i[k]
        if a != prev:
            if 0 <= prev < n:
                div[prev] += run_d
                onto_i[prev] += run_o
            prev = a
            run_d = 0.0
            run_o = 0.0
            v_a = v_all[a]
            m_a = m[a]
        b = j[k]
        bu = np.uint64(b)  # an index known to be >= 0: no test for negative indices
        d = mg[k] * (v_a - v_all[bu])
        run_d += d
        ratio = 1.0 if equal else m_a / m[bu]
        own = 0.0
        other = 0.0
        if viscous:
            own = qpi[k] * d
            other = own if equal else own * ratio
        if conductive:
            co = cown[k]
            c_other = -co if equal else -co * ratio
            if weight != 1.0:
                co = weight * co
                c_other = weight * c_other
            if viscous:
                own = own + co
                other = other + c_other
            else:
                own = co
                other = c_other
        if viscous or conductive:
            run_o += own
            if b < n:
                onto_j[bu] += other
    if 0 <= prev < n:
        div[prev] += run_d
        onto_i[prev] += run_o
    du = coef * div
    du += onto_i
    du += onto_j
    return du, div


@jit
def _rates(
    i: np.ndarray, j: np.ndarray, mg: np.ndarray, qpi: np.ndarray, cown: np.ndarray, m: np.ndarray,
    equal: bool, coef: np.ndarray, v_all: np.ndarray, weight: float,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`_rates_body` for any components (empty ``qpi``, ``cown``: no viscosity, no conduction)."""
    return _rates_body(i, j, mg, qpi, cown, m, equal, coef, v_all, weight, qpi.size > 0, cown.size > 0)


@jit
def _rates_standard(
    i: np.ndarray, j: np.ndarray, mg: np.ndarray, qpi: np.ndarray, cown: np.ndarray, m: np.ndarray,
    equal: bool, coef: np.ndarray, v_all: np.ndarray, weight: float,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`_rates` for equal masses with viscosity and conduction (``sod``), its tests fixed."""
    return _rates_body(i, j, mg, qpi, cown, m, True, coef, v_all, weight, True, True)


def supported(viscosity: Viscosity, conductivity: Conductivity) -> bool:
    """Whether these components have compiled loops (exact types: a subclass may change the formula)."""
    return type(viscosity) in (SignalVelocityViscosity, NoViscosity) and type(conductivity) in (
        PriceConductivity,
        NoConductivity,
    )


@attrs.frozen(eq=False)
class CompiledGasForces(Forces):
    """The gas forces of the compiled loops: accelerations, and the per-pair terms of the energy rate.

    ``mg``: ``m_j grad_i W_ij(h_i)``; ``quarter_pi``: ``Pi_ij / 4`` (empty without
    viscosity); ``cond_own``: the conduction onto ``i`` (empty without
    conductivity); ``m``, ``equal``: the masses, for the ratios ``m_i / m_j``.
    """

    coef: np.ndarray
    mg: np.ndarray
    quarter_pi: np.ndarray
    cond_own: np.ndarray
    m: np.ndarray
    equal: bool
    #: ``(dt_cfl, k_cfl, tf_min, k_f)`` of :func:`sph1d.moving.compiled.step_limits`, from the same pass
    limits: tuple[float, int, float, int] | None = None

    def rates(self, pairs, d, div, weight=1.0, v=None):
        """The energy rate from given ``d`` and ``div`` (the interface of :class:`Forces`), in numpy."""
        n, n_all = pairs.n, pairs.n_all
        du = self.coef * div
        ratio = None if self.equal else self.m[pairs.i] / self.m[pairs.j]
        own = other = None
        if self.quarter_pi.size:
            own = self.quarter_pi * d
            other = own if ratio is None else own * ratio
        if self.cond_own.size:
            c_own = weight * self.cond_own
            c_other = weight * (-self.cond_own if ratio is None else -self.cond_own * ratio)
            own = c_own if own is None else own + c_own
            other = c_other if other is None else other + c_other
        if own is not None:
            du += np.bincount(pairs.i, weights=own, minlength=n_all)[:n]
            du += np.bincount(pairs.j, weights=other, minlength=n_all)[:n]
        return {"u": du}

    def rates_at(
        self, pairs: Interactions, v_all: np.ndarray, weight: float = 1.0
    ) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """``({"u": du}, div)`` for the velocities ``v_all`` of all particles, in one compiled pass."""
        standard = self.equal and self.quarter_pi.size and self.cond_own.size
        du, div = (_rates_standard if standard else _rates)(
            pairs.i, pairs.j, self.mg, self.quarter_pi, self.cond_own, self.m, self.equal, self.coef,
            v_all, float(weight),
        )  # fmt: skip
        return {"u": du}, div


def gas_forces(
    pairs: Interactions,
    particles: Particles,
    viscosity: Viscosity,
    conductivity: Conductivity,
    alpha_all: np.ndarray = _NO_SWITCH,
) -> CompiledGasForces:
    """:func:`sph1d.moving.gas.forces.gas_forces` in compiled loops (components: see :func:`supported`).

    ``alpha_all``: with a switch, every particle's alpha (``Pi`` scaled by their mean over
    the viscosity's alpha, as :func:`~sph1d.moving.gas.switches.switched_forces` does).
    """
    viscous = conductive = False
    alpha = beta = alpha_u = 0.0
    if isinstance(viscosity, SignalVelocityViscosity):
        viscous, alpha, beta = True, viscosity.alpha, viscosity.beta
    if isinstance(conductivity, PriceConductivity):
        conductive, alpha_u = True, conductivity.alpha_u
    equal = pairs.equal
    # the usual components have a loop with their tests fixed when it is compiled (same numbers)
    standard = equal and viscous and conductive and not alpha_all.size
    acc, coef, mg, qpi, cown, *limits = (_forces_standard if standard else _forces)(
        pairs.i, pairs.j, pairs.x, pairs.dw, pairs.n, pairs.sigma, particles.m, particles.h,
        particles.rho, particles.omega, particles.derived["p"], particles.derived["c"],
        particles.evolved["u"], particles.v, equal, viscous, alpha, beta, conductive, alpha_u,
        alpha_all, 0.5 / alpha if alpha_all.size else 0.0,
    )  # fmt: skip
    return CompiledGasForces(acc, coef, mg, qpi, cown, particles.m, equal, tuple(limits))


@attrs.frozen(eq=False)
class CompiledSwitchedForces(Forces):
    """:class:`~sph1d.moving.gas.switches.SwitchedForces` of the compiled loops."""

    inner: CompiledGasForces
    dalpha: np.ndarray

    @property
    def limits(self) -> tuple[float, int, float, int] | None:
        return self.inner.limits

    def rates(self, pairs, d, div, weight=1.0, v=None):
        out = self.inner.rates(pairs, d, div, weight)
        out["alpha"] = weight * self.dalpha
        return out

    def rates_at(self, pairs, v_all, weight=1.0):
        out, div = self.inner.rates_at(pairs, v_all, weight)
        out["alpha"] = weight * self.dalpha  # independent of the kick's velocities
        return out, div


def switched_gas_forces(
    pairs: Interactions,
    particles: Particles,
    viscosity: SignalVelocityViscosity,
    conductivity: Conductivity,
    switch: Switch,
) -> CompiledSwitchedForces:
    """:func:`sph1d.moving.gas.switches.switched_forces` with its pair sums in compiled loops.

    The switch's per-particle formula is its own (numpy, :meth:`Switch.evaluate`); the
    gradients it takes on the pairs are compiled (:func:`~sph1d.moving.gas.gradients.normalised`
    follows ``pairs.backend``).
    """
    from .gsph_compiled import pressure_acceleration

    n = pairs.n
    effective, rate = switch.evaluate(
        pairs, particles, viscosity.alpha, pressure_acceleration(pairs, particles)
    )
    alpha_all = particles.extend(effective)
    ghosts = n + particles.ghost_source.size
    alpha_all[ghosts:] = particles.evolved["alpha"][ghosts:]  # buffer particles keep their own
    inner = gas_forces(pairs, particles, viscosity, conductivity, alpha_all)
    return CompiledSwitchedForces(inner.acceleration, inner, rate)
