"""One evaluation of a moving-particle system: ghosts, pairs, density, then the physics' rates.

:class:`MovingSystem` holds a physics (:class:`~sph1d.moving.physics.MovingPhysics`),
the engine's components (kernel, density estimate, the two ends) and the
particle masses; :meth:`MovingSystem.evaluate` takes positions, velocities
and the physics' evolved fields (and the density, if the continuity equation
advances it) and returns an :class:`Evaluation`: density, smoothing length,
grad-h factor, the physics' derived quantities, accelerations, the time-step
limits, and the pair sums that give the rates of the evolved fields and of
the density for any velocity at which the work is taken.

The order of operations (the same at every evaluation, for every physics):

1. ghosts of the two ends from the current positions (images) plus the
   frozen buffer particles;
2. gather pairs of all particles (real and ghost) within ``(1 + MARGIN)``
   times the support of their predicted ``h``, by sorted search
   (:func:`sph1d.moving.pairs.gather_pairs`);
3. density and ``h`` of the real particles (Newton on ``h = eta m / rho``),
   repeating the search if some ``h`` outgrew the margin (on the compiled path a
   density estimate may do 2 and 3 in one pass,
   :meth:`~sph1d.moving.density.DensityEstimate.gather_solve_compiled`);
4. the physics' per-particle quantities (:meth:`MovingPhysics.derive`), and
   every per-particle array extended to the ghosts (copied from their
   sources, the velocity reflected at a wall) and the frozen particles;
5. the pairs' kernel gradients (:class:`~sph1d.moving.physics.Interactions`),
   the time-step limits from the physics' signal speed, and the physics'
   forces (:meth:`MovingPhysics.forces`).

The system is an :class:`sph1d.system.System` that declares the capability
``"moving"`` (the structured evaluation the kick-drift integrators use), the
moving engine's (:mod:`sph1d.moving.engine`). Its :meth:`MovingSystem.rhs` on
the flat state ``x, v, evolved..., [rho]`` is there to be inspected, not
declared as ``"rhs"``: an integrator stepping the flat state would skip the
engine's work between steps (periodic wrapping, open ends, buffers, the
smoothing lengths carried over), so the fixed-particle integrators, which need
``rhs``, do not serve it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, NamedTuple

import attrs
import numpy as np

from ..errors import SimulationError
from ..kernels import Kernel
from ..system import System
from . import backend as _backend
from .boundaries import End, Frozen, MovingBoundary
from .density import DensityEstimate
from .memory import keep_freed_memory
from .pairs import KernelTable, gather_pairs, gather_pairs_compiled
from .physics import Forces, Interactions, MovingPhysics, Particles

#: search radius in units of the support of the predicted h: room for h to grow within a step
MARGIN = 0.1
#: how many times a particle's search radius may double within one evaluation
WIDENINGS = 8
#: room for pairs per ghost target in the fused pass's arrays (more are copied in, fewer waste a little)
GHOST_ROOM = 16

_EMPTY = np.empty(0)


@attrs.frozen(eq=False)
class Evaluation:
    """Everything one evaluation produced; :meth:`rates` gives the evolved fields' and density's rates."""

    rho: np.ndarray
    h: np.ndarray
    omega: np.ndarray
    derived: dict[str, np.ndarray]  # the physics' per-particle quantities, real particles
    acceleration: np.ndarray
    interactions: Interactions
    forces: Forces
    inv_omega: np.ndarray
    dt_cfl: float  # min h / vsig over the pairs (multiply by the CFL number)
    dt_force: float  # min sqrt(h / |a|) (multiply by the force factor)
    cfl_particle: int
    force_particle: int
    ghost_source: np.ndarray
    ghost_sign: np.ndarray
    frozen_v: np.ndarray
    iterations: int
    pairs: int
    #: the per-particle arrays the forces were computed from (individual steps kick with them again)
    particles: Particles | None = None

    def expand(self, v: np.ndarray) -> np.ndarray:
        """Velocities of real, ghost and frozen particles from those of the real ones."""
        return np.concatenate([v, self.ghost_sign * v[self.ghost_source], self.frozen_v])

    def rates(self, v: np.ndarray, weight: float = 1.0) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """``({field: increment}, drho)`` of the real particles with the work taken at real velocities ``v``.

        ``drho = (1 / Omega) sum_b m_b (v_a - v_b) grad_a W_ab(h_a)`` is the
        continuity rate (it advances the continuity density, and predicts h).
        Both are linear in ``v`` except for the terms the physics multiplies by
        ``weight`` (see :meth:`Forces.rates <sph1d.moving.physics.Forces.rates>`);
        the frozen particles' velocities are scaled by it too, so the rates stay linear.
        """
        v_all = np.concatenate([v, self.ghost_sign * v[self.ghost_source], weight * self.frozen_v])
        inc, div = self.forces.rates_at(self.interactions, v_all, weight)
        return inc, div * self.inv_omega


@attrs.define(eq=False)
class MovingSystem(System):
    """The assembled moving-particle model: a physics, the engine's components, domain, masses ``m``."""

    physics: MovingPhysics
    kernel: Kernel
    density: DensityEstimate
    left: MovingBoundary
    right: MovingBoundary
    x_left: float
    x_right: float
    m: np.ndarray
    table: KernelTable = attrs.field(init=False)
    frozen: Frozen | None = attrs.field(default=None, init=False)
    #: the buffer particles' end particle ("end"), then their density, h, Omega and derived state
    frozen_state: dict[str, Any] = attrs.field(factory=dict, init=False)
    #: the smoothing lengths of the last :meth:`rhs`, its next Newton start
    h_hint: np.ndarray | None = attrs.field(default=None, init=False)
    #: with an open end: the initial index of each particle still in the tube (None: all are)
    ids: np.ndarray | None = attrs.field(default=None, init=False)
    #: the mass of the particles removed through open ends so far
    outflow: float = attrs.field(default=0.0, init=False)
    #: ((x_left, x_right, backend), the two ends) of :attr:`ends`
    ends_cache: tuple[Any, tuple[End, End]] | None = attrs.field(default=None, init=False, repr=False)
    #: the real targets' pairs at the last evaluation (the fused pass's first guess of their number)
    pair_count: int = attrs.field(default=0, init=False, repr=False)
    #: pair interactions evaluated so far, summed over every evaluation (the result's cost)
    pair_evaluations: int = attrs.field(default=0, init=False, repr=False)
    #: (masses, buffers, whether all are equal): :meth:`_equal_masses` for these masses
    equal_cache: tuple[Any, ...] | None = attrs.field(default=None, init=False, repr=False)
    #: the engine's loops, "compiled" or "numpy" (:func:`sph1d.moving.backend.resolve`)
    backend: str = attrs.field(factory=_backend.resolve, kw_only=True)

    def __attrs_post_init__(self) -> None:
        self.table = KernelTable(self.kernel)
        keep_freed_memory()  # an evaluation's arrays are reused, not faulted in anew (sph1d.moving.memory)

    # -- the System interface ---------------------------------------------------------
    @property
    def capabilities(self) -> frozenset[str]:
        return frozenset({"moving"})

    @property
    def n(self) -> int:  # type: ignore[override]
        return int(self.m.size)

    @property
    def fields(self) -> tuple[str, ...]:  # type: ignore[override]
        """The segments of the flat state: ``x``, ``v``, the evolved fields, and ``rho`` if it evolves."""
        return ("x", "v", *self.physics.EVOLVED, *(("rho",) if self.density.evolves else ()))

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """``d/dt`` of the flat state (positions inside the tube), work taken at the state's velocities.

        The smoothing lengths start from those of the previous call (or
        :attr:`h_hint`, set by the model's set-up); buffer particles must have
        been set (:meth:`set_frozen`).
        """
        parts = self.unpack(np.asarray(y, dtype=float))
        x, v = parts["x"], parts["v"]
        evolved = {k: parts[k] for k in self.physics.EVOLVED}
        if self.h_hint is None:
            raise SimulationError("MovingSystem.rhs needs h_hint, the smoothing lengths to start from")
        ev = self.evaluate(x, v, evolved, self.h_hint, parts.get("rho"))
        self.h_hint = ev.h
        inc, drho = ev.rates(v)
        return self.pack({"x": v, "v": ev.acceleration, **inc, "rho": drho})

    # -- geometry -------------------------------------------------------------------------
    @property
    def ends(self) -> tuple[End, End]:
        key = (self.x_left, self.x_right, self.backend)
        if self.ends_cache is None or self.ends_cache[0] != key:
            if self.backend == "compiled":
                from .compiled import near as finder
            else:
                from .boundaries import near_numpy as finder
            self.ends_cache = (key, (End("left", self.x_left, self.x_right, finder),
                                     End("right", self.x_right, self.x_left, finder)))  # fmt: skip
        return self.ends_cache[1]

    @property
    def periodic(self) -> bool:
        return bool(self.left.periodic and self.right.periodic)

    @property
    def length(self) -> float:
        return self.x_right - self.x_left

    def drop_outside(self, s: Any) -> bool:
        """Remove the particles of state ``s`` that left through an open end; True if any did.

        The removed particles' mass is added to :attr:`outflow` and their
        indices drop out of :attr:`ids`; the state's arrays (and a pending
        leapfrog kick) and the masses shrink with them. Ends that do not
        remove particles are left to the integrator's checks.
        """
        if not (self.left.removes or self.right.removes):
            return False
        out = np.zeros(s.x.size, dtype=bool)
        if self.left.removes:
            out |= s.x < self.x_left
        if self.right.removes:
            out |= s.x > self.x_right
        if not out.any():
            return False
        keep = ~out
        if keep.sum() < 2:
            raise SimulationError(f"at t = {s.t:.6g} fewer than two particles are left in the tube")
        if self.ids is None:
            self.ids = np.arange(s.x.size)
        self.outflow += float(self.m[out].sum())
        self.ids, self.m = self.ids[keep], self.m[keep]
        s.x, s.v, s.rho, s.h = s.x[keep], s.v[keep], s.rho[keep], s.h[keep]
        s.evolved = {k: a[keep] for k, a in s.evolved.items()}
        if s.pending is not None:
            vw, weight, f0, rho0 = s.pending
            s.pending = (vw[keep], weight, {k: a[keep] for k, a in f0.items()}, rho0[keep])
        if self.frozen is not None:  # buffer particles continue an end particle: renumber it
            self.frozen_state["end"] = (np.cumsum(keep) - 1)[self.frozen_state["end"]]
        self.h_hint = None if self.h_hint is None else self.h_hint[keep]
        return True

    # -- set-up -------------------------------------------------------------
    def set_frozen(
        self, x: np.ndarray, v: np.ndarray, evolved: Mapping[str, np.ndarray], h: np.ndarray
    ) -> None:
        """Create the buffer particles of both ends from the initial particles (state from h0 = h)."""
        parts = []
        for end, bc, k in ((self.ends[0], self.left, 0), (self.ends[1], self.right, x.size - 1)):
            f = bc.frozen(end, x, self.m, v, dict(evolved), float(h[k]))
            if f is not None:
                parts.append((f, k))
        if not parts:
            self.frozen, self.frozen_state = None, {}
            return
        self.frozen = Frozen(
            np.concatenate([f.x for f, _ in parts]),
            np.concatenate([f.m for f, _ in parts]),
            np.concatenate([f.v for f, _ in parts]),
            {name: np.concatenate([f.evolved[name] for f, _ in parts]) for name in parts[0][0].evolved},
        )
        self.frozen_state = {"end": np.concatenate([np.full(f.x.size, k) for f, k in parts])}

    def freeze_state(self, ev: Evaluation) -> None:
        """Give the buffer particles the density, h and Omega of the end particle they continue."""
        if self.frozen is None:
            return
        k = self.frozen_state["end"]
        rho = ev.rho[k]
        self.frozen_state.update(rho=rho, h=ev.h[k], omega=ev.omega[k])
        self.frozen_state["derived"] = self.physics.derive(rho, self.frozen.evolved)

    # -- evaluation ---------------------------------------------------------
    def evaluate(
        self,
        x: np.ndarray,
        v: np.ndarray,
        evolved: Mapping[str, np.ndarray],
        h_guess: np.ndarray,
        rho: np.ndarray | None = None,
    ) -> Evaluation:
        """All rates at one instant (see the module docstring for the order)."""
        n = x.size
        compiled = self.backend == "compiled"
        H = np.asarray(h_guess, dtype=float)
        _check_smoothing(H, x)
        nb = self._neighbours(x, H, rho)
        dens, src, sign, m_all, equal = nb.dens, nb.src, nb.sign, nb.m_all, nb.equal

        physics = self.physics
        h, rho_r, omega_r = dens.h, dens.rho, dens.omega
        # a physics may have a compiled form of its per-particle formulas (the same operations)
        derived_r = physics.derive_at(x, rho_r, evolved, compiled)
        fs_rho, fs_h, fs_om, fs_derived, f_v, f_evolved = self._frozen_values(rho_r, h, omega_r)

        def extend(real: np.ndarray, frozen: np.ndarray) -> np.ndarray:
            return np.concatenate([real, real[src], frozen])

        rho_all = extend(rho_r, fs_rho)
        h_all = extend(h, fs_h)
        om_all = extend(omega_r, fs_om)
        derived_all = {k: extend(a, fs_derived.get(k, _EMPTY)) for k, a in derived_r.items()}
        evolved_all = {k: extend(np.asarray(a), f_evolved.get(k, _EMPTY)) for k, a in evolved.items()}
        v_all = np.concatenate([v, sign * v[src], f_v])

        i, j, xij, dw = self._all_pairs(nb, x, h_all)
        c_all = derived_all["c"]
        inter = Interactions.build(
            n,
            i,
            j,
            xij,
            dw,
            self.table.sigma,
            m_all,
            h_all,
            c_all,
            v_all,
            equal=equal,
            backend=self.backend,
            table=self.table,
        )
        particles = Particles(
            n, m_all, h_all, rho_all, om_all, v_all, derived_all, evolved_all,
            x=nb.x_all, ghost_source=src, ghost_sign=sign,
        )  # fmt: skip
        # a physics with loops of its own for the compiled path overrides forces_compiled
        forces = physics.forces_compiled(inter, particles) if compiled else physics.forces(inter, particles)
        acc = forces.acceleration
        dt_cfl, k_cfl, tf_min, k_f = self._step_limits(forces, inter, i, j, xij, h_all, c_all, v_all, h)
        self.pair_evaluations += int(i.size)
        return Evaluation(
            rho_r, h, omega_r, derived_r, acc, inter, forces, 1.0 / omega_r,
            float(dt_cfl), float(np.sqrt(tf_min)), int(k_cfl) if k_cfl < n else -1, int(k_f),
            src, sign, f_v, dens.iterations, i.size, particles,
        )  # fmt: skip

    def images(self, x: np.ndarray, reach: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The images both ends make of the particles at ``x`` within ``reach``: the real particle
        each copies, its velocity factor (-1 at a mirror wall) and its position."""
        srcs, xs, signs = [], [], []
        for end, bc in zip(self.ends, (self.left, self.right), strict=True):
            img = bc.images(end, x, reach)
            if img is not None and img.source.size:
                srcs.append(img.source)
                xs.append(img.x)
                signs.append(np.full(img.source.size, img.sign))
        if not srcs:
            return np.empty(0, dtype=np.intp), _EMPTY, _EMPTY
        return np.concatenate(srcs), np.concatenate(signs), np.concatenate(xs)

    def _with_ghosts(
        self, x: np.ndarray, reach: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The ends' ghosts within ``reach``: their sources and signs, and the positions and masses
        of the real particles, the ghosts and the frozen ones, in that order."""
        fz = self.frozen
        src, sign, x_img = self.images(x, reach)
        x_all = np.concatenate([x, x_img, fz.x if fz is not None else _EMPTY])
        m_all = np.concatenate([self.m, self.m[src], fz.m if fz is not None else _EMPTY])
        return src, sign, x_all, m_all

    def _neighbours(self, x: np.ndarray, H: np.ndarray, rho: np.ndarray | None) -> _Neighbours:
        """The density and the pairs it was summed over, widening the search until every
        particle's smoothing length fits in it (at most ``WIDENINGS`` times)."""
        n = x.size
        support = self.table.support
        compiled = self.backend == "compiled"
        gather = gather_pairs_compiled if compiled else gather_pairs
        solve = self.density.solve_compiled if compiled else self.density.solve
        for _attempt in range(WIDENINGS + 1):
            src, sign, x_all, m_all = self._with_ghosts(x, (1.0 + MARGIN) * support * float(H.max()))
            # real targets gather from everything; ghost targets only from real particles
            equal = self._equal_masses()
            fused = compiled and self.density.gather_solve_compiled(
                x_all, n, (1.0 + MARGIN) * support * H, m_all, equal, H, self.table, (1.0 + MARGIN) * H,
                GHOST_ROOM * (x_all.size - n), self.pair_count + self.pair_count // 16 + 64,
            )  # fmt: skip
            if fused:
                gathered, dens = fused
                self.pair_count = gathered.count
                pairs = None
            else:
                gathered = None
                pairs = gather(x, x_all, (1.0 + MARGIN) * support * H, skip_self=True)
                m_j = m_all[0] if equal else m_all[pairs.j]
                dens = solve(pairs.i, pairs.r, m_j, self.m, H, self.table, rho, (1.0 + MARGIN) * H)
            if dens.outgrown is not None and dens.outgrown.any():
                outgrown = dens.outgrown
                H = np.where(outgrown, 2.0 * H, np.maximum(H, dens.h))
                continue
            if fused or np.all(dens.h <= H * (1.0 + MARGIN)):  # the fused pass caps h there itself
                return _Neighbours(src, sign, x_all, m_all, equal, dens, gathered, pairs)
            outgrown = dens.h > H * (1.0 + MARGIN)
            H = np.maximum(H, dens.h)
        raise SimulationError(
            f"particles {describe_particles(np.flatnonzero(outgrown), x)} find no neighbours within"
            f" {2**WIDENINGS} times their smoothing length: they have separated from the rest"
            " (an unstable run, or a flow expanding into vacuum)"
        )

    def _frozen_values(
        self, rho_r: np.ndarray, h: np.ndarray, omega_r: np.ndarray
    ) -> tuple[
        np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray], np.ndarray, Mapping[str, np.ndarray]
    ]:
        """The frozen particles' density, smoothing length, omega, derived fields, velocity and
        evolved fields (empty without frozen particles)."""
        fz = self.frozen
        fs = self.frozen_state
        if fz is None:
            return _EMPTY, _EMPTY, _EMPTY, {}, _EMPTY, {}
        if "h" not in fs:  # the first evaluation (before freeze_state has run): the end particles' values
            k = fs["end"]
            fs_rho, fs_h, fs_om = rho_r[k], h[k], omega_r[k]
            fs_derived = self.physics.derive(fs_rho, fz.evolved)
        else:
            fs_rho, fs_h, fs_om, fs_derived = fs["rho"], fs["h"], fs["omega"], fs["derived"]
        return fs_rho, fs_h, fs_om, fs_derived, fz.v, fz.evolved

    def _all_pairs(
        self, nb: _Neighbours, x: np.ndarray, h_all: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The pairs ``i, j, x_ij, dW`` of the real targets, then of the ghost targets: the kernel
        at their own h, for the terms their kernel brings to real particles."""
        n = x.size
        support = self.table.support
        x_all = nb.x_all
        if nb.gathered is not None:  # appended to the fused pass's arrays, in the order of the branch below
            from .compiled import ghost_pairs

            g = nb.gathered
            i, j, xij, dw = ghost_pairs(
                g.i, g.j, g.x, g.dw, g.count, n, g.s, g.order, x_all[n:],
                (1.0 + MARGIN) * support * h_all[n:], h_all[n:], *self.table.compiled_args,
            )  # fmt: skip
            return i, j, xij, dw
        assert nb.pairs is not None
        i, j, xij, dw = nb.pairs.i, nb.pairs.j, nb.pairs.x, nb.dens.dw
        if x_all.size > n:
            gather = gather_pairs_compiled if self.backend == "compiled" else gather_pairs
            gp = gather(x_all[n:], x, (1.0 + MARGIN) * support * h_all[n:])
            if len(gp):
                i_g = gp.i + n
                if self.backend == "compiled":
                    from .compiled import ghost_kernel

                    dw_g = ghost_kernel(i_g, gp.r, h_all, *self.table.compiled_args)
                else:
                    _, dw_g = self.table(gp.r / h_all[i_g])
                i, j = np.concatenate([i, i_g]), np.concatenate([j, gp.j])
                xij, dw = np.concatenate([xij, gp.x]), np.concatenate([dw, dw_g])
        return i, j, xij, dw

    def _step_limits(
        self,
        forces: Forces,
        inter: Interactions,
        i: np.ndarray,
        j: np.ndarray,
        xij: np.ndarray,
        h_all: np.ndarray,
        c_all: np.ndarray,
        v_all: np.ndarray,
        h: np.ndarray,
    ) -> tuple[float, int, float, int]:
        """The smallest CFL step ``h_i / ((c_i + c_j) / 2 + max(-w, 0))`` over the pairs (Monaghan
        1992, 10.3) and the pair's target, the smallest ``h / |a|`` and its particle."""
        acc = forces.acceleration
        compiled = self.backend == "compiled"
        limits = forces.limits
        if limits is not None:  # the force loop took them in its pass over the pairs
            return limits
        if compiled:
            from .compiled import step_limits

            return step_limits(i, j, xij, h_all, c_all, v_all, h, acc)
        with np.errstate(divide="ignore"):
            tcfl = h_all[i] / (0.5 * inter.c_sum - inter.w_app)
            tf = h / np.abs(acc)
        k_cfl = int(np.argmin(tcfl)) if tcfl.size else -1
        dt_cfl = float(tcfl[k_cfl]) if tcfl.size else np.inf
        k_f = int(np.argmin(tf))
        k_cfl = int(i[k_cfl]) if k_cfl >= 0 else -1
        tf_min = tf[k_f]
        return dt_cfl, k_cfl, tf_min, k_f

    def _equal_masses(self) -> bool:
        """Whether all particles, buffers included, have one mass (ghosts copy theirs), kept per masses."""
        cached = self.equal_cache
        if cached is None or cached[0] is not self.m or cached[1] is not self.frozen:
            m = self.m if self.frozen is None else np.concatenate([self.m, self.frozen.m])
            cached = (self.m, self.frozen, bool(m.min() == m.max()))
            self.equal_cache = cached
        return cached[2]

    def ghost_count(self, x: np.ndarray, h: np.ndarray) -> int:
        """Number of ghost and frozen particles at these positions (for reports)."""
        reach = (1.0 + MARGIN) * self.table.support * float(np.max(h))
        count = 0 if self.frozen is None else self.frozen.x.size
        for end, bc in zip(self.ends, (self.left, self.right), strict=True):
            img = bc.images(end, x, reach)
            count += 0 if img is None else img.source.size
        return count


class _Neighbours(NamedTuple):
    """What :meth:`MovingSystem._neighbours` found: ghosts, all particles' positions and masses,
    the density, and the pairs (``gathered`` from the fused compiled pass, else ``pairs``)."""

    src: np.ndarray
    sign: np.ndarray
    x_all: np.ndarray
    m_all: np.ndarray
    equal: bool
    dens: Any
    gathered: Any
    pairs: Any


def _check_smoothing(H: np.ndarray, x: np.ndarray) -> None:
    """Refuse smoothing lengths that are not positive finite numbers."""
    if not (H.min() > 0 and H.max() < np.inf):  # a nan fails the first test
        bad = np.flatnonzero(~((H > 0) & np.isfinite(H)))
        raise SimulationError(
            f"particles {describe_particles(bad, x)} have a smoothing length that is not a positive"
            " finite number (an unstable run, or a state beyond floating point)"
        )


def describe_particles(index: np.ndarray, x: np.ndarray, limit: int = 8) -> str:
    """``"12 (x = 0.0123), 13 (x = 0.0125) ..."`` for error messages."""
    index = np.asarray(index)
    shown = ", ".join(f"{int(k)} (x = {x[k]:.6g})" for k in index[:limit])
    return shown + (f" and {index.size - limit} more" if index.size > limit else "")
