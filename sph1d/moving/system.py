"""One evaluation of the moving-particle system: ghosts, pairs, density, pressure, forces.

:class:`GasSystem` holds the components of a gas case and the particle
masses; :meth:`GasSystem.evaluate` takes positions, velocities and internal
energies (and the density, if it is advanced by the continuity equation)
and returns an :class:`Evaluation`: density, smoothing length, pressure,
sound speed, accelerations, the time-step limits, and the pair sums that give
the energy and density rates for any velocity at which the work is taken.

The order of operations (the same at every evaluation):

1. ghosts of the two ends from the current positions (images) plus the
   frozen buffer particles;
2. gather pairs of all particles (real and ghost) within ``(1 + MARGIN)``
   times the support of their predicted ``h``, by sorted search
   (:func:`sph1d.moving.pairs.gather_pairs`);
3. density and ``h`` of the real particles (Newton on ``h = eta m / rho``),
   repeating the search if some ``h`` outgrew the margin;
4. ghost states copied from their sources, pressure and sound speed from
   the equation of state;
5. the momentum equation and the energy-rate coefficients
   (:func:`sph1d.moving.forces.pair_forces`).
"""

from __future__ import annotations

import attrs
import numpy as np

from ..errors import SimulationError
from ..kernels import Kernel
from .boundaries import End, Frozen, GasBoundary
from .density import DensityEstimate
from .gas.eos import Eos
from .gas.forces import Conductivity, PairForces, Viscosity, pair_forces
from .pairs import KernelTable, gather_pairs

#: search radius in units of the support of the predicted h: room for h to grow within a step
MARGIN = 0.1
#: how many times a particle's search radius may double within one evaluation
WIDENINGS = 8


@attrs.frozen
class Evaluation:
    """Everything one evaluation produced; ``forces`` gives the energy rates."""

    rho: np.ndarray
    h: np.ndarray
    omega: np.ndarray
    p: np.ndarray
    c: np.ndarray
    acceleration: np.ndarray
    forces: PairForces
    dt_cfl: float  # min h / vsig over the pairs (multiply by the CFL number)
    dt_force: float  # min sqrt(h / |a|) (multiply by the force factor)
    cfl_particle: int
    force_particle: int
    ghost_source: np.ndarray
    ghost_sign: np.ndarray
    frozen_v: np.ndarray
    iterations: int
    pairs: int

    def expand(self, v: np.ndarray) -> np.ndarray:
        """Velocities of real, ghost and frozen particles from those of the real ones."""
        return np.concatenate([v, self.ghost_sign * v[self.ghost_source], self.frozen_v])

    def energy_rates(self, v: np.ndarray, weight: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """``(du/dt, drho/dt)`` of the real particles with the work taken at real velocities ``v``.

        See :meth:`PairForces.energy_rates` for ``weight``; the frozen
        particles' velocities are scaled by it too, so the rates stay linear.
        """
        v_all = np.concatenate([v, self.ghost_sign * v[self.ghost_source], weight * self.frozen_v])
        return self.forces.energy_rates(v_all, weight)


@attrs.define
class GasSystem:
    """The assembled gas model: components, domain ``[left, right]``, masses ``m``."""

    kernel: Kernel
    eos: Eos
    density: DensityEstimate
    viscosity: Viscosity
    conductivity: Conductivity
    left: GasBoundary
    right: GasBoundary
    x_left: float
    x_right: float
    m: np.ndarray
    table: KernelTable = attrs.field(init=False)
    frozen: Frozen | None = attrs.field(default=None, init=False)
    frozen_state: dict[str, np.ndarray] | None = attrs.field(default=None, init=False)

    def __attrs_post_init__(self) -> None:
        self.table = KernelTable(self.kernel)

    @property
    def ends(self) -> tuple[End, End]:
        return End("left", self.x_left, self.x_right), End("right", self.x_right, self.x_left)

    @property
    def periodic(self) -> bool:
        return bool(self.left.periodic and self.right.periodic)

    @property
    def length(self) -> float:
        return self.x_right - self.x_left

    # -- set-up -------------------------------------------------------------
    def set_frozen(self, x: np.ndarray, v: np.ndarray, u: np.ndarray, h: np.ndarray) -> None:
        """Create the buffer particles of both ends from the initial particles (state from h0 = h)."""
        parts = []
        for end, bc, k in ((self.ends[0], self.left, 0), (self.ends[1], self.right, x.size - 1)):
            f = bc.frozen(end, x, self.m, v, u, float(h[k]))
            if f is not None:
                parts.append((f, k))
        if not parts:
            self.frozen, self.frozen_state = None, None
            return
        self.frozen = Frozen(
            *(np.concatenate([getattr(f, n) for f, _ in parts]) for n in ("x", "m", "v", "u"))
        )
        self.frozen_state = {"end": np.concatenate([np.full(f.x.size, k) for f, k in parts])}

    def freeze_state(self, ev: Evaluation) -> None:
        """Give the buffer particles the density, h and Omega of the end particle they continue."""
        if self.frozen is None:
            return
        k = self.frozen_state["end"]
        rho = ev.rho[k]
        self.frozen_state.update(
            rho=rho,
            h=ev.h[k],
            omega=ev.omega[k],
            p=self.eos.pressure(rho, self.frozen.u),
            c=self.eos.sound_speed(rho, self.frozen.u),
        )

    # -- evaluation ---------------------------------------------------------
    def evaluate(
        self,
        x: np.ndarray,
        v: np.ndarray,
        u: np.ndarray,
        h_guess: np.ndarray,
        rho: np.ndarray | None = None,
    ) -> Evaluation:
        """All rates at one instant (see the module docstring for the order)."""
        n = x.size
        support = self.table.support
        fz = self.frozen
        fs = self.frozen_state
        settled = fz is not None and "h" in fs  # False until freeze_state has run
        H = np.asarray(h_guess, dtype=float)
        for _attempt in range(WIDENINGS + 1):
            reach = (1.0 + MARGIN) * support * float(H.max())
            srcs, xs, signs = [], [], []
            for end, bc in zip(self.ends, (self.left, self.right), strict=True):
                img = bc.images(end, x, reach)
                if img is not None and img.source.size:
                    srcs.append(img.source)
                    xs.append(img.x)
                    signs.append(np.full(img.source.size, img.sign))
            src = np.concatenate(srcs) if srcs else np.empty(0, dtype=np.intp)
            x_all = np.concatenate([x, *xs, fz.x if fz is not None else np.empty(0)])
            m_all = np.concatenate([self.m, self.m[src], fz.m if fz is not None else np.empty(0)])
            # real targets gather from everything; ghost targets only from real particles
            pairs = gather_pairs(x, x_all, (1.0 + MARGIN) * support * H, skip_self=True)
            m_j = m_all[0] if m_all.min() == m_all.max() else m_all[pairs.j]
            dens = self.density.solve(pairs.i, pairs.r, m_j, self.m, H, self.table, rho, (1.0 + MARGIN) * H)
            if dens.outgrown is not None and dens.outgrown.any():
                outgrown = dens.outgrown
                H = np.where(outgrown, 2.0 * H, np.maximum(H, dens.h))
                continue
            if np.all(dens.h <= H * (1.0 + MARGIN)):
                break
            outgrown = dens.h > H * (1.0 + MARGIN)
            H = np.maximum(H, dens.h)
        else:
            raise SimulationError(
                f"particles {describe_particles(np.flatnonzero(outgrown), x)} find no neighbours within"
                f" {2**WIDENINGS} times their smoothing length: they have separated from the rest"
                " (an unstable run, or a gas expanding into vacuum)"
            )

        h, rho_r, omega_r = dens.h, dens.rho, dens.omega
        p_r = self.eos.pressure(rho_r, u)
        c_r = self.eos.sound_speed(rho_r, u)
        sign = np.concatenate(signs) if signs else np.empty(0)
        if fz is not None:
            if not settled:  # the first evaluation: the end particles' values
                k = fs["end"]
                fs_rho, fs_h, fs_om = rho_r[k], h[k], omega_r[k]
                fs_p, fs_c = self.eos.pressure(fs_rho, fz.u), self.eos.sound_speed(fs_rho, fz.u)
            else:
                fs_rho, fs_h, fs_om, fs_p, fs_c = fs["rho"], fs["h"], fs["omega"], fs["p"], fs["c"]
            f_v, f_u = fz.v, fz.u
        else:
            fs_rho = fs_h = fs_om = fs_p = fs_c = f_v = f_u = np.empty(0)
        rho_all = np.concatenate([rho_r, rho_r[src], fs_rho])
        h_all = np.concatenate([h, h[src], fs_h])
        om_all = np.concatenate([omega_r, omega_r[src], fs_om])
        p_all = np.concatenate([p_r, p_r[src], fs_p])
        c_all = np.concatenate([c_r, c_r[src], fs_c])
        v_all = np.concatenate([v, sign * v[src], f_v])
        u_all = np.concatenate([u, u[src], f_u])

        # ghost targets: the kernel at their own h, for the terms their kernel brings to real particles
        i, j, xij, dw = pairs.i, pairs.j, pairs.x, dens.dw
        if x_all.size > n:
            gp = gather_pairs(x_all[n:], x, (1.0 + MARGIN) * support * h_all[n:])
            if len(gp):
                i_g = gp.i + n
                _, dw_g = self.table(gp.r / h_all[i_g])
                i, j = np.concatenate([i, i_g]), np.concatenate([j, gp.j])
                xij, dw = np.concatenate([xij, gp.x]), np.concatenate([dw, dw_g])
        forces = pair_forces(
            n, i, j, xij, dw, self.table.sigma, m_all, h_all, rho_all, om_all, p_all, c_all, v_all, u_all,
            self.viscosity, self.conductivity,
        )  # fmt: skip

        acc = forces.acceleration
        with np.errstate(divide="ignore"):
            tf = h / np.abs(acc)
        k_f = int(np.argmin(tf))
        k_cfl = int(i[forces.cfl_pair])
        return Evaluation(
            rho_r, h, omega_r, p_r, c_r, acc, forces,
            forces.dt_cfl, float(np.sqrt(tf[k_f])), k_cfl if k_cfl < n else -1, k_f,
            src, sign, f_v, dens.iterations, i.size,
        )  # fmt: skip

    def ghost_count(self, x: np.ndarray, h: np.ndarray) -> int:
        """Number of ghost and frozen particles at these positions (for reports)."""
        reach = (1.0 + MARGIN) * self.table.support * float(np.max(h))
        count = 0 if self.frozen is None else self.frozen.x.size
        for end, bc in zip(self.ends, (self.left, self.right), strict=True):
            img = bc.images(end, x, reach)
            count += 0 if img is None else img.source.size
        return count


def describe_particles(index: np.ndarray, x: np.ndarray, limit: int = 8) -> str:
    """``"12 (x = 0.0123), 13 (x = 0.0125) ..."`` for error messages."""
    index = np.asarray(index)
    shown = ", ".join(f"{int(k)} (x = {x[k]:.6g})" for k in index[:limit])
    return shown + (f" and {index.size - limit} more" if index.size > limit else "")
