"""Individual (hierarchical, block) time steps for the moving gas: ``leapfrog_individual``.

Each particle takes a step ``dt_max / 2**k`` of its own, ``k = 0 .. bins``, the largest such step
within its own limit

    dt_a = min( cfl * min_b h_a / vsig_ab ,  force * sqrt(h_a / |a_a|) ,  cfl * rho_a / |drho_a/dt| )

The first two are ``leapfrog_kdk``'s limits (:mod:`sph1d.moving.integrators`) taken per particle,
whose minimum is the global step; the third, never taken below that minimum, bounds a particle's
own compression or expansion (the CFL term sees only approaching pairs, and a cold particle
receding from its neighbours, at Noh's free edge, would cool below zero in one long step).
``dt_max``, the slowest bin's step, is chosen where every particle is synchronised: the largest
``dt_a``, at most ``2**bins`` times the smallest, landing exactly on the output times. These are
the block steps of Springel (2005, MNRAS 364:1105, GADGET-2, section 5): every particle drifts at
every synchronisation point, and only the particles whose step ends there (the *active* ones) are
evaluated, their density, forces and rates, on the pairs with an active member only (the others'
state is predicted to the time from their last evaluation, as GADGET-2 predicts it).
``sph1d_pair_evaluations`` counts those pairs. A particle may lengthen its step by one bin at a
time, at a time that is a multiple of the longer step, and shorten it at any of its own
synchronisation points.

**Limiter** (Saitoh & Makino 2009, ApJ 697:L99): no particle's step is more than 4 times that of a
neighbour (a particle within ``support h`` of it, or within its neighbour's ``support h``): ``k_a
>= k_b - 2``. Where a particle's new short step breaks that, or where an active neighbour
approaches it faster than its own step allows, the particle with the long step is woken up: its
step ends at the next synchronisation point of its new bin.

**Kicks.** Every pair with an active member is kicked when evaluated, on both members at once
(the active one and its inactive neighbour), by the pair's own half steps: the time since the later
of its members' last synchronisations, and until the earlier of their next (the kernel gradient
of each pair carries that weight into the physics' sums). The internal energy takes the work at
the mean of the velocities before and after the kick, as in ``leapfrog_kdk``, so momentum and
energy move between a pair's two particles and are conserved to rounding; the hoop terms off the
plane, which are a particle's own, are kicked over its own step. Kicking each active particle by
its own net force instead (GADGET-2's kick) loses 9 % of the energy on the Sedov blast. The price
of pair kicks is noise where neighbours under pressure sit in different bins (a slower particle's
pairs with faster neighbours are kicked more often than its others): docs/gas_dynamics.md. With
every particle in one bin (``bins = 0``, or equal limits) these are ``leapfrog_kdk``'s operations,
bit for bit.

Supported: the summation density, grad-h SPH gas without a viscosity switch (planar or
curvilinear), walls at both ends; anything else (continuity density, GSPH, switches, periodic,
open or buffer ends, another physics, a fixed ``dt``) is refused before the run.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np

from ... import cost
from ...errors import CaseError, RestartError, SimulationError
from ...integrators import registry
from ...restart import INDEX, TIME, Restart
from ..boundaries import MovingBoundary
from ..integrators import MovingIntegrator
from ..pairs import gather_pairs
from ..physics import Interactions, Particles
from ..state import MovingState
from ..system import MARGIN, WIDENINGS, Evaluation, MovingSystem, describe_particles
from . import schemes, switches
from .geometry import CurvilinearForces
from .physics import GasPhysics

#: the limiter's largest step ratio between neighbours, as a number of bins (4 = 2**2)
LIMITER_BINS = 2
#: the restart entry of each particle's last step (a step may grow by one bin from it)
STEP_KEY = "moving.individual.step"
_EMPTY = np.empty(0)


def _bins(instance: Any, attribute: attrs.Attribute, value: int) -> None:
    """A whole number of bins in [0, 40]: steps down to dt_max / 2**40 (beyond, ticks lose bits)."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 40:
        raise ValueError(
            f"{attribute.name} must be a whole number from 0 to 40 (steps dt_max / 2**k, k = 0 .. bins;"
            f" 0: one global step), got {value!r}"
        )


#: limits this close are one: equal limits that differ in their last bits share a bin
SAME = 1e-9


def levels(dt_max: float, dt: np.ndarray, bins: int) -> np.ndarray:
    """The smallest ``k`` in ``[0, bins]`` with ``dt_max / 2**k <= dt (1 + SAME)`` (``bins`` if none)."""
    dt = dt * (1.0 + SAME)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        k = np.ceil(np.log2(dt_max / dt))
    k = np.clip(np.nan_to_num(k, nan=0.0, posinf=bins, neginf=0.0), 0, bins).astype(np.int64)
    k += (dt_max * np.ldexp(1.0, -k) > dt) & (k < bins)  # log2's rounding
    return k


def windows(x: np.ndarray, radius: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``[lo, hi)``: the particles (sorted positions) within ``radius`` of each, itself included."""
    return np.searchsorted(x, x - radius, side="right"), np.searchsorted(x, x + radius, side="left")


def _floor_log2(length: np.ndarray) -> np.ndarray:
    return (np.frexp(length.astype(float))[1] - 1).astype(np.intp)


def window_max(k: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``max k[lo:hi]`` per particle, from a sparse table of window maxima (O(N log N), no loop over N)."""
    n = k.size
    depth = int(_floor_log2(np.array([n]))[0]) + 1
    table = np.full((depth, n), -1, dtype=np.int64)
    table[0] = k
    for d in range(1, depth):
        w = 1 << (d - 1)
        table[d, : n - 2 * w + 1] = np.maximum(table[d - 1, : n - 2 * w + 1], table[d - 1, w : n - w + 1])
    level = _floor_log2(hi - lo)
    return np.maximum(table[level, lo], table[level, hi - (1 << level)])


def spread_max(value: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Per ``b``: the largest ``value_a`` of the particles ``a`` whose window ``[lo_a, hi_a)`` holds it."""
    n = value.size
    depth = int(_floor_log2(np.array([n]))[0]) + 1
    table = np.full((depth, n), -1, dtype=np.int64)
    level = _floor_log2(hi - lo)
    np.maximum.at(table, (level, lo), value)
    np.maximum.at(table, (level, hi - (1 << level)), value)
    for d in range(depth - 1, 0, -1):  # a block of 2**d is two blocks of 2**(d - 1)
        w = 1 << (d - 1)
        m = n - 2 * w + 1
        np.maximum(table[d - 1, :m], table[d, :m], out=table[d - 1, :m])
        np.maximum(table[d - 1, w : w + m], table[d, :m], out=table[d - 1, w : w + m])
    return table[0]


def limit(k: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The levels raised until no neighbours' steps differ by more than ``2**LIMITER_BINS``.

    Neighbours: ``b`` in ``a``'s window or ``a`` in ``b``'s. Levels only grow (steps only shorten),
    so the fixed point is reached in at most ``max k / LIMITER_BINS`` passes.
    """
    while True:
        need = np.maximum(window_max(k, lo, hi), spread_max(k, lo, hi)) - LIMITER_BINS
        if not (need > k).any():
            return k
        k = np.maximum(k, need)


def evaluate_active(
    system: MovingSystem,
    x: np.ndarray,
    v: np.ndarray,
    evolved: Mapping[str, np.ndarray],
    h_guess: np.ndarray,
    predicted: tuple[np.ndarray, np.ndarray, np.ndarray],
    active: np.ndarray,
) -> Evaluation:
    """The evaluation of the ``active`` particles only, the others at their ``predicted`` state.

    ``predicted``: density, smoothing length and grad-h factor of every particle (those of the
    active ones are replaced by their summation, started from ``h_guess``). The pairs are those
    the full evaluation has (:meth:`MovingSystem.evaluate`) with an active member, a ghost counting
    as the particle it images: the active targets' (gather, ``r < support h_a``), then those of
    the other targets with an active source and of the active particles' ghosts (``r < support
    h_b``). Its accelerations and rates are whole for the active particles only, and its pair
    terms are those of every pair kicked now; the step limits are left to the caller
    (:func:`particle_limits`).
    """
    n = x.size
    table, physics = system.table, system.physics
    support = table.support
    idx = np.flatnonzero(active)
    rho_p, h_p, om_p = predicted
    H = np.array(h_guess[idx], dtype=float)
    equal = bool(system.m.min() == system.m.max())
    for _attempt in range(WIDENINGS + 1):
        reach = np.array(h_p, dtype=float)
        reach[idx] = H
        src, sign, x_img = system.images(x, (1.0 + MARGIN) * support * float(reach.max()))
        x_all = np.concatenate([x, x_img])
        m_all = np.concatenate([system.m, system.m[src]])
        p = gather_pairs(x[idx], x_all, (1.0 + MARGIN) * support * H)
        own = p.j != idx[p.i]  # the self pairs' terms are the density's W(0)
        i, j, xij, r = p.i[own], p.j[own], p.x[own], p.r[own]
        m_j = m_all[0] if equal else m_all[j]
        dens = system.density.solve(i, r, m_j, system.m[idx], H, table, None, (1.0 + MARGIN) * H)
        if dens.outgrown is not None and dens.outgrown.any():
            H = np.where(dens.outgrown, 2.0 * H, np.maximum(H, dens.h))
            continue
        if np.all(dens.h <= H * (1.0 + MARGIN)):
            break
        H = np.maximum(H, dens.h)
    else:
        raise SimulationError(
            f"particles {describe_particles(idx, x)} find no neighbours within {2**WIDENINGS} times"
            " their smoothing length: they have separated from the rest"
        )
    rho, h, omega = rho_p.copy(), h_p.copy(), om_p.copy()
    rho[idx], h[idx], omega[idx] = dens.rho, dens.h, dens.omega
    derived = physics.derive_at(x, rho, evolved, False)

    def extend(a: np.ndarray) -> np.ndarray:
        return np.concatenate([a, a[src]])

    h_all, c_all = extend(h), extend(derived["c"])
    v_all = np.concatenate([v, sign * v[src]])
    # the kernel at h_b of the other targets b on active neighbours (the real targets gather from
    # real and ghost particles, the ghosts from real ones), and of the active particles' ghosts
    lively = np.concatenate([active, active[src]])
    others, sources = np.flatnonzero(~lively), np.flatnonzero(lively)
    q = gather_pairs(x_all[others], x_all[sources], support * h_all[others])
    i_b, j_b, x_b, r_b = others[q.i], sources[q.j], q.x, q.r
    onto_real = (i_b < n) | (j_b < n)
    i_b, j_b, x_b, r_b = i_b[onto_real], j_b[onto_real], x_b[onto_real], r_b[onto_real]
    images = n + np.flatnonzero(active[src])
    g = gather_pairs(x_all[images], x, support * h_all[images])
    i_b, j_b = np.concatenate([i_b, images[g.i]]), np.concatenate([j_b, g.j])
    x_b, r_b = np.concatenate([x_b, g.x]), np.concatenate([r_b, g.r])
    _, dw_b = table(r_b / h_all[i_b])
    i, j = np.concatenate([idx[i], i_b]), np.concatenate([j, j_b])
    xij, dw = np.concatenate([xij, x_b]), np.concatenate([dens.dw, dw_b])
    inter = Interactions.build(n, i, j, xij, dw, table.sigma, m_all, h_all, c_all, v_all, equal=equal)
    particles = Particles(
        n, m_all, h_all, extend(rho), extend(omega), v_all, {k: extend(a) for k, a in derived.items()},
        {k: extend(np.asarray(a)) for k, a in evolved.items()}, x=x_all, ghost_source=src, ghost_sign=sign,
    )  # fmt: skip
    forces = physics.forces(inter, particles)
    system.pair_evaluations += int(i.size)
    return Evaluation(
        rho, h, omega, derived, forces.acceleration, inter, forces, 1.0 / omega, np.inf, np.inf, -1, -1,
        src, sign, _EMPTY, dens.iterations, int(i.size), particles,
    )  # fmt: skip


def particle_limits(
    ev: Evaluation, cfl: float, force: float, active: np.ndarray | None = None, signal: bool = False
) -> np.ndarray:
    """Each particle's ``min(cfl min_b h_a / vsig_ab, force sqrt(h_a / |a_a|))`` (inf where not active).

    ``signal``: the CFL term of the others instead, over their pairs with active particles (the
    approach of a faster neighbour, which wakes them up).
    """
    if signal:
        assert active is not None
        return cfl * _cfl_terms(ev, ~active)
    return np.minimum(cfl * _cfl_terms(ev, active), _force_terms(ev, force, active))


def _force_terms(ev: Evaluation, force: float, active: np.ndarray | None) -> np.ndarray:
    with np.errstate(divide="ignore"):
        tf = force * np.sqrt(ev.h / np.abs(ev.acceleration))
    if active is not None:
        tf[~active] = np.inf
    return tf


def _cfl_terms(ev: Evaluation, targets: np.ndarray | None) -> np.ndarray:
    """``min_b h_a / vsig_ab`` over the pairs of ``ev`` whose target ``a`` is one of ``targets``."""
    inter = ev.interactions
    n = ev.h.size
    i = inter.i
    with np.errstate(divide="ignore"):
        tcfl = inter.h[i] / (0.5 * inter.c_sum - inter.w_app)
    real = i < n
    if targets is not None:
        real &= np.concatenate([targets, np.zeros(inter.n_all - n, dtype=bool)])[i]
    out = np.full(n, np.inf)
    np.minimum.at(out, i[real], tcfl[real])
    return out


def expansion_limits(ev: Evaluation, cfl: float, active: np.ndarray | None = None) -> np.ndarray:
    """``cfl rho_a / |drho_a/dt|`` per particle (inf where not active): the step within which a
    particle's own compression or expansion stays a fraction ``cfl`` (the CFL term sees only
    approaching pairs; a cold particle receding from its neighbours needs this one)."""
    inter = ev.interactions
    n = ev.h.size
    i, j = inter.i, inter.j
    real = i < n
    if active is not None:
        real &= np.concatenate([active, np.zeros(inter.n_all - n, dtype=bool)])[i]
    d = inter.mg[real] * (inter.v[i[real]] - inter.v[j[real]])
    div = np.bincount(i[real], weights=d, minlength=n)  # Omega drho/dt
    with np.errstate(divide="ignore", invalid="ignore"):
        out: np.ndarray = cfl * ev.rho * ev.omega / np.abs(div)
    out[~(out > 0)] = np.inf
    if active is not None:
        out[~active] = np.inf
    return out


@attrs.define(eq=False)
class _Bins:
    """Each particle's step in the current block, in ticks of ``dt_max / 2**bins``, and its last evaluation.

    ``floor``: the smallest particle limit at the block's start; ``start``, ``end``: the ticks of
    its last synchronisation and of its next; ``k``: its bin; ``half``: half its current step (s);
    ``acc``, ``rate``, ``rate_rho``: the acceleration and the rates of the evolved fields and
    density at its last evaluation (per unit time), from which its state is predicted; ``rho``,
    ``h``, ``omega``, ``t``: that evaluation's density, smoothing length, grad-h factor and time.
    """

    dt_max: float
    floor: float
    start: np.ndarray
    end: np.ndarray
    k: np.ndarray
    half: np.ndarray
    acc: np.ndarray
    rate: dict[str, np.ndarray]
    rate_rho: np.ndarray
    rho: np.ndarray
    h: np.ndarray
    omega: np.ndarray
    t: np.ndarray


@registry.register("leapfrog_individual")
@attrs.frozen
class IndividualLeapfrog(MovingIntegrator):
    """Kick-drift-kick leapfrog with individual power-of-two steps and the Saitoh-Makino limiter.

    cfl: Courant factor (0.3); force: acceleration factor (0.25); bins: the deepest bin, steps down
    to ``dt_max / 2**bins`` (16; 0 is ``leapfrog_kdk``'s global step).
    """

    bins: int = attrs.field(default=16, validator=_bins)

    evaluations_per_step: ClassVar[int] = 1

    # -- refusals ------------------------------------------------------------------
    def _support(self, system: MovingSystem) -> None:
        """Refuse, before the run, what the active-subset evaluation does not handle."""
        physics = system.physics
        why = None
        if self.dt is not None:
            why = (
                f"[integrator] dt = {self.dt:g}: leapfrog_individual chooses each particle's step;"
                " leave dt out, or use leapfrog_kdk for one fixed step"
            )
        elif system.density.evolves:
            why = (
                f"[density] name = {getattr(type(system.density), 'registered_name', '?')!r}:"
                " leapfrog_individual needs the summation density (name = 'summation')"
            )
        elif not isinstance(physics, GasPhysics):
            why = (
                f"[model]: leapfrog_individual evaluates the gas only, not {type(physics).__name__};"
                " use leapfrog_kdk"
            )
        elif not isinstance(physics.switch, switches.NoSwitch):
            why = (
                f"[switch] name = {getattr(type(physics.switch), 'registered_name', '?')!r}:"
                " leapfrog_individual evaluates grad-h SPH without a viscosity switch (name = 'none')"
            )
        elif type(physics) is not GasPhysics:  # a subclass may change the formulas it evaluates
            why = (
                f"[model]: leapfrog_individual evaluates the gas physics itself, not its subclass"
                f" {type(physics).__name__}; use leapfrog_kdk"
            )
        elif type(physics.scheme) is not schemes.StandardSPH:
            why = (
                f"[scheme] name = {getattr(type(physics.scheme), 'registered_name', '?')!r}:"
                " leapfrog_individual evaluates grad-h SPH only (name = 'sph')"
            )
        else:
            for side, bc in (("left", system.left), ("right", system.right)):
                if bc.periodic or bc.removes or type(bc).frozen is not MovingBoundary.frozen:
                    why = (
                        f"[boundary.{side}] name = {getattr(type(bc), 'registered_name', '?')!r}:"
                        " leapfrog_individual takes walls and mirror ends only (no periodic, open or"
                        " buffer ends)"
                    )
                    break
        if why is not None:
            raise CaseError(why)

    def check(self, system: MovingSystem, v0: MovingState, times: Sequence[float] | np.ndarray) -> None:
        self._require(system, v0)
        self._support(system)
        super().check(system, v0, times)

    # -- the time loop ---------------------------------------------------------------
    # a moving system and state, not the flat vector of the fixed-particle integrators' signature
    def solve(  # type: ignore[override]
        self,
        system: MovingSystem,
        v0: MovingState,
        times: Sequence[float] | np.ndarray,
        progress: Callable[[float], None] | None = None,
        *,
        restart: Restart | None = None,
    ) -> Iterator[tuple[float, MovingState]]:
        """Yield ``(t, state)`` at each output time; all bins are synchronised there.

        The restart record is ``leapfrog_kdk``'s (a settled state and the inputs of its
        evaluation) with each particle's last step, from which its next may grow by one bin.
        """
        self._require(system, v0)
        self._support(system)
        s = v0.copy()
        ev = self.evaluate(system, s)
        system.freeze_state(ev)
        targets = [float(t) for t in np.asarray(times, dtype=float)]
        first = 0
        last = np.full(s.x.size, np.inf)
        if restart is not None and restart.start is not None:
            first = restart.begin(targets)
            s, ev = self._resume(system, restart)
            last = _saved_steps(restart, s.x.size)
            cost.record(s.step, system.pair_evaluations)
        for index in range(first, len(targets)):
            target = targets[index]
            bins: _Bins | None = None
            while s.t < target:
                s, ev, bins, last = self._block(system, s, ev, bins, last, target, progress)
            if bins is not None:
                self._settle(system, s, ev, bins)
            cost.record(s.step, system.pair_evaluations)
            if restart is not None:
                record = {INDEX: index + 1, TIME: target, **self._checkpoint(system, s), STEP_KEY: last}
                restart.record(record)
            yield s.t, s.copy()

    def _dt_max(self, s: MovingState, dt: np.ndarray, target: float) -> float:
        """The slowest bin's step: the largest particle limit, at most ``2**bins`` times the smallest."""
        low = float(dt.min())
        if not low > 0:
            k = int(np.argmin(dt))
            raise SimulationError(
                f"unstable run at step {s.step} (t = {s.t:.6g}): the time-step limit of particle {k}"
                f" (x = {s.x[k]:.6g}) is {low!r}"
            )
        step = min(float(dt.max()), low * 2.0**self.bins)
        # no particle's step above its own limit: limits within SAME of each other share a bin
        step = min(step, float(np.min(dt * np.ldexp(1.0, levels(step, dt, self.bins)))))
        remaining = target - s.t
        if step >= remaining * (1.0 - 1e-12):
            return remaining
        if 2.0 * step > remaining:  # two even steps rather than a long one and a sliver
            return 0.5 * remaining
        return step

    def _ticks(self, dt_max: float, ticks: np.ndarray) -> np.ndarray:
        """``ticks`` in seconds (exact for every step of one bin: ``dt_max`` times a power of two)."""
        return dt_max * (ticks / float(1 << self.bins))

    def _block(
        self,
        system: MovingSystem,
        s: MovingState,
        ev: Evaluation,
        bins: _Bins | None,
        last: np.ndarray,
        target: float,
        progress: Callable[[float], None] | None,
    ) -> tuple[MovingState, Evaluation, _Bins, np.ndarray]:
        """One block of ``dt_max`` from a time where every particle is synchronised (evaluated: ``ev``).

        ``bins`` holds the last block's steps, whose second kicks are pending (None after an
        output: none are). Returns the state at the block's end with its full evaluation, the
        bins and the steps taken last.
        """
        n, top = s.x.size, 1 << self.bins
        dt = particle_limits(ev, self.cfl, self.force)
        # the expansion limit lengthens no step beyond the others' limits, nor shortens any below
        # the smallest of them (the global step, as stable as leapfrog_kdk's)
        floor = float(dt.min())
        dt = np.minimum(dt, np.maximum(expansion_limits(ev, self.cfl), floor))
        dt_max = self._dt_max(s, dt, target)
        k = np.maximum(levels(dt_max, dt, self.bins), levels(dt_max, 2.0 * last, self.bins))
        lo, hi = windows(s.x, system.table.support * ev.h)
        k = limit(k, lo, hi)
        everyone = np.ones(n, dtype=bool)
        if bins is None:  # nothing pending: a block of zero-length steps ends here
            zero = np.zeros(n)
            ticks = np.zeros(n, dtype=np.int64)
            bins = _Bins(
                dt_max, floor, ticks, ticks, k, zero, ev.acceleration, {f: zero for f in s.evolved}, zero,
                ev.rho, ev.h, ev.omega, np.full(n, s.t),
            )  # fmt: skip
            old = (zero, np.zeros(ev.interactions.i.size))
        else:
            old = self._pending(bins, ev, top)
        bins.dt_max, bins.floor, bins.start = dt_max, floor, np.zeros(n, dtype=np.int64)
        t0, now = s.t, 0
        x, v, u_half = s.x, s.v, dict(s.evolved)
        v, u_half = self._sync(system, bins, ev, everyone, k, 0, old, v, u_half, v, s.t)
        last = dt_max * np.ldexp(1.0, -k)
        s.pending = None
        while True:
            tick = int(bins.end.min())
            dt_sub = self._ticks(dt_max, np.array(tick - now))
            x = x + dt_sub * v
            now = tick
            t = t0 + float(self._ticks(dt_max, np.array(tick)))
            active = bins.end == tick
            # predicted velocities, fields, smoothing lengths (for the active: at their steps' end)
            elapsed = np.where(active, 2.0 * bins.half, (t - bins.t))
            lag = np.where(active, bins.half, elapsed - bins.half)
            v_pred = v + lag * bins.acc
            f_pred = {f: u_half[f] + lag * bins.rate[f] for f in u_half}
            h_pred = bins.h * np.exp(-elapsed * bins.rate_rho / bins.rho)
            step = s.step + 1
            new = MovingState(t, step, x, v_pred, f_pred, bins.rho * (bins.h / h_pred), h_pred)
            if active.all():
                ev = self.evaluate(system, new, float(dt_sub))
            else:
                self._check(system, new, float(dt_sub))
                ev = evaluate_active(system, x, v_pred, f_pred, h_pred, (new.rho, h_pred, bins.omega), active)
            s = new
            if progress is not None and step % self.progress_every == 0:
                progress(t)
            if tick == top:  # the block's end: every particle is synchronised
                s.v, s.evolved = v, u_half
                return s, ev, bins, last
            old = self._pending(bins, ev, tick)
            k_new = self._rebin(system, bins, ev, active, tick, dt_max, x, h_pred)
            v, u_half = self._sync(system, bins, ev, active, k_new, tick, old, v, u_half, v_pred, t)
            last = np.where(active, dt_max * np.ldexp(1.0, -bins.k), last)

    def _pending(self, bins: _Bins, ev: Evaluation, tick: int) -> tuple[np.ndarray, np.ndarray]:
        """The half steps of the second kicks due at ``tick``: per particle, and per pair of ``ev``.

        A pair is kicked whenever either member is synchronised, over the time since the later of
        their last synchronisations.
        """
        owner = _owners(ev)
        inter = ev.interactions
        since = np.maximum(bins.start[owner[inter.i]], bins.start[owner[inter.j]])
        return 0.5 * self._ticks(bins.dt_max, tick - bins.start), 0.5 * self._ticks(bins.dt_max, tick - since)

    def _rebin(
        self,
        system: MovingSystem,
        bins: _Bins,
        ev: Evaluation,
        active: np.ndarray,
        tick: int,
        dt_max: float,
        x: np.ndarray,
        h_pred: np.ndarray,
    ) -> np.ndarray:
        """New bins of the active particles at ``tick``; the neighbours they wake up end their steps
        at the next tick of their new bin."""
        dt = particle_limits(ev, self.cfl, self.force, active)
        dt = np.minimum(dt, np.maximum(expansion_limits(ev, self.cfl, active), bins.floor))
        want = np.maximum(levels(dt_max, dt, self.bins), bins.k - 1)  # one bin longer at most
        # a longer step must start at a multiple of itself
        aligned = (tick % (np.int64(1) << (self.bins - want).astype(np.int64))) == 0
        want = np.where(aligned, want, bins.k)
        # an inactive particle that a faster neighbour approaches too fast for its step wakes up
        alert = levels(dt_max, particle_limits(ev, self.cfl, self.force, active, signal=True), self.bins)
        k = np.where(active, want, np.maximum(bins.k, alert))
        h = np.where(active, ev.h, h_pred)
        lo, hi = windows(x, system.table.support * h)
        k = limit(k, lo, hi)
        woken = np.flatnonzero((k > bins.k) & ~active)
        if woken.size:
            size = np.int64(1) << (self.bins - k[woken]).astype(np.int64)
            bins.end[woken] = (tick // size + 1) * size
            bins.half[woken] = 0.5 * self._ticks(dt_max, bins.end[woken] - bins.start[woken])
            bins.k[woken] = k[woken]
        return k

    def _sync(
        self,
        system: MovingSystem,
        bins: _Bins,
        ev: Evaluation,
        active: np.ndarray,
        k: np.ndarray,
        tick: int,
        old: tuple[np.ndarray, np.ndarray],
        v: np.ndarray,
        u_half: dict[str, np.ndarray],
        v_pred: np.ndarray,
        t: float,
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Second kicks due at ``tick`` and first kicks of the steps starting there (bins ``k``).

        Returns the velocities and evolved fields after the kicks; the active particles' new steps
        and evaluation go into ``bins``.
        """
        length = np.int64(1) << (self.bins - k).astype(np.int64)
        end = np.where(active, tick + length, bins.end)
        own_old, pair_old = old
        owner = _owners(ev)
        inter = ev.interactions
        own_new = 0.5 * self._ticks(bins.dt_max, end - tick)
        pair_new = 0.5 * self._ticks(bins.dt_max, np.minimum(end[owner[inter.i]], end[owner[inter.j]]) - tick)
        w_own = np.where(active, own_old + own_new, 0.0)
        w_pair = pair_old + pair_new
        if active.all() and w_own.min() == w_own.max() and w_pair.min() == w_pair.max():
            v, u_half, rate, rate_rho = self._kick(ev, own_old[0], own_new[0], v, u_half)
        else:
            v, u_half, rate, rate_rho = self._pair_kick(system, ev, w_own, w_pair, v, u_half)
        bins.start = np.where(active, tick, bins.start)
        bins.end = end
        bins.k = np.where(active, k, bins.k)
        bins.half = np.where(active, own_new, bins.half)
        bins.acc = np.where(active, ev.acceleration, bins.acc)
        bins.rate = {f: np.where(active, rate[f], bins.rate[f]) for f in rate}
        bins.rate_rho = np.where(active, rate_rho, bins.rate_rho)
        bins.rho = np.where(active, ev.rho, bins.rho)
        bins.h = np.where(active, ev.h, bins.h)
        bins.omega = np.where(active, ev.omega, bins.omega)
        bins.t = np.where(active, t, bins.t)
        return v, u_half

    @staticmethod
    def _kick(
        ev: Evaluation, w_old: float, w_new: float, v: np.ndarray, u_half: dict[str, np.ndarray]
    ) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, np.ndarray], np.ndarray]:
        """Every particle in one bin: ``leapfrog_kdk``'s kicks, operation for operation.

        Returns the velocities and fields after them, and the rates of the fields and density.
        """
        acc = ev.acceleration
        v_end = v + w_old * acc
        v_next = v_end + w_new * acc
        weight = w_old + w_new
        inc, drho = ev.rates(w_old * 0.5 * (v + v_end) + w_new * (0.5 * (v_end + v_next)), weight)
        return v_next, _add(u_half, inc), {f: a / weight for f, a in inc.items()}, drho / weight

    @staticmethod
    def _pair_kick(
        system: MovingSystem,
        ev: Evaluation,
        w_own: np.ndarray,
        w_pair: np.ndarray,
        v: np.ndarray,
        u_half: dict[str, np.ndarray],
    ) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, np.ndarray], np.ndarray]:
        """Kick every pair with an active member by its own weight, both members at once.

        Each pair's terms are multiplied by its weight (the kernel gradient carries it), so both
        of its particles receive equal and opposite impulses and the energy its work moves, taken
        at the mean velocities of the kick: momentum and energy change only by the wall and the
        per-particle (hoop) terms, which each active particle takes over its own step.
        """
        assert ev.particles is not None
        scaled = attrs.evolve(ev.interactions, dw=ev.interactions.dw * w_pair)
        f = system.physics.forces(scaled, ev.particles)
        planar, source = (f.planar, f.source) if isinstance(f, CurvilinearForces) else (f, None)
        dv = planar.acceleration if source is None else planar.acceleration + w_own * source
        v_bar = v + 0.5 * dv
        inc, div = planar.rates_at(scaled, ev.expand(v_bar), 1.0)
        if source is not None:
            inc = {**inc, "u": inc["u"] - w_own * source * v_bar}
        with np.errstate(divide="ignore", invalid="ignore"):
            rate = {k: a / w_own for k, a in inc.items()}
            rate_rho = div * ev.inv_omega / w_own
        return v + dv, _add(u_half, inc), rate, rate_rho

    def _settle(self, system: MovingSystem, s: MovingState, ev: Evaluation, bins: _Bins) -> None:
        """The pending second kicks at an output time (every particle synchronised): a complete state."""
        top = 1 << self.bins
        own_old, pair_old = self._pending(bins, ev, top)
        if own_old.min() == own_old.max() and pair_old.min() == pair_old.max():
            s.v, s.evolved, _, _ = self._kick(ev, own_old[0], 0.0, s.v, s.evolved)
        else:
            s.v, s.evolved, _, _ = self._pair_kick(system, ev, own_old, pair_old, s.v, s.evolved)
        s.rho, s.h = ev.rho, ev.h
        s.pending = None


def _owners(ev: Evaluation) -> np.ndarray:
    """The real particle each particle of ``ev``'s pairs is (itself, or the one a ghost images)."""
    n = ev.h.size
    return np.concatenate([np.arange(n), ev.ghost_source])


def _add(base: dict[str, np.ndarray], inc: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    return {k: base[k] + inc[k] for k in base}


def _saved_steps(restart: Restart, n: int) -> np.ndarray:
    """Each particle's last step from the saved state (refused if it is not one per particle)."""
    st = restart.start
    assert st is not None
    if STEP_KEY not in st or np.shape(st[STEP_KEY]) != (n,):
        raise RestartError(
            f"the saved state has no {STEP_KEY} of {n} values: it was not saved by leapfrog_individual"
        )
    return np.array(st[STEP_KEY], dtype=float)
