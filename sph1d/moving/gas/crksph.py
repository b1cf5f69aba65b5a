"""CRKSPH (``[scheme] name = "crksph"``): reproducing kernels, a limited viscosity, compatible energy.

**Reproducing kernel** (Frontiere, Raskin & Owen 2017, J. Comput. Phys. 332:160, sect. 2; 1D,
linear order): with the volumes ``V_b = 1 / sum_c W_bc`` (the particle itself included) and the
moments of each target ``a`` over its gather pairs,

    m0_a = sum_b V_b W_ab,   m1_a = sum_b V_b x_ab W_ab,   m2_a = sum_b V_b x_ab**2 W_ab,

(``x_ab = x_a - x_b``, ``W_ab = W(|x_ab|, h_a)``), the corrected kernel

    WR_ab = A_a (1 + B_a x_ab) W_ab,   A_a = 1 / (m0_a - m1_a**2 / m2_a),   B_a = -m1_a / m2_a

interpolates constant and linear fields exactly: ``sum_b V_b WR_ab f_b = f_a``. Its gradient
``GR_ab`` is the derivative with respect to the evaluation point ``x_a``, the
neighbours and their volumes held fixed, so that ``A`` and ``B`` are differentiated through the
moments; ``sum_b V_b GR_ab f_b = f'_a`` for a linear ``f``.

**Momentum** (Spheral's "type III" interpoint force): each pair pushes its two particles
apart with the equal and opposite force

    F_ab = 1/2 V_a V_b (P_a + P_b + Q_a + Q_b) (GR_ab - GR_ba),   m_a dv_a/dt = - sum_b F_ab,

so momentum is conserved to rounding; on the engine's gather pairs each pair carries its
``GR_ab`` half and the ``GR_ba`` half is the pair ``(b, a)`` (:meth:`.Interactions.antisymmetric`).

**Viscosity** (Frontiere et al. 2017; Spheral's ``CRKSPHMonaghanGingoldViscosity``):
a Monaghan & Gingold (1983, J. Comput. Phys. 52:374) viscous pressure on the velocity jump at
the pair's midpoint, each particle's velocity carried there along its CRK gradient ``v'`` with a
van Leer-type limiter of the ratio of the two gradients:

    v_a* = v_a - phi v'_a x_ab / 2,   v_b* = v_b + phi v'_b x_ab / 2,
    phi = L(min(v'_a / v'_b, v'_b / v'_a)),
    mu_a = (v_a* - v_b*) x_ab h_a / (x_ab**2 + eps2 h_a**2),
    Q_a = rho_a (-C_l c_a min(mu_a, 0) + C_q min(mu_a, 0)**2),

with ``L(r) = 4 r / (1 + r)**2`` (van Leer) or ``2 min(1, r) / (1 + r)`` (minmod), zero for
``r <= 0``, and ``phi = 0`` with ``limiter = "none"`` (the plain pairwise viscosity). In a
linear velocity field the reconstructed jump vanishes: no viscosity in smooth compression. A
pair closer than ``eta_crit`` local spacings ``m / rho`` (the larger of the two) has ``phi``
multiplied by ``exp(-((s - eta_crit) / eta_fold)**2)``, ``s`` its separation in those spacings
(Frontiere et al. 2017; Spheral's ``etaCritFrac = 1``, ``etaFoldFrac = 0.2``): particles
crowding together at a shock get the viscosity on their whole jump. The reconstruction never
reverses the jump (here, not in Spheral: at a free edge an overshooting gradient made a receding
pair approach, and the viscosity cooled it).

**Compatible energy** (Owen 2014, J. Comput. Phys. 258:529; Frontiere et al. 2017 sect. 2.5):
the work ``F_ab (vbar_a - vbar_b)`` each pair's force does in a kick, at the kick's mean
velocities ``vbar``, heats its two particles, a fraction ``f_ab`` the first,

    m_a du_a += f_ab F_ab (vbar_a - vbar_b),   m_b du_b += (1 - f_ab) F_ab (vbar_a - vbar_b),

so the total energy is conserved to rounding with the leapfrog's kicks. ``energy_split =
"owen"`` takes Owen's (2014) weighting ``f_ab = (1 + s (u_b - u_a) / (|u_b - u_a| + u_s))
/ 2``, ``s`` the sign of the pair's work at the evaluation's velocities and ``u_s = 1/2`` (as in
Spheral's ``SpecificThermalEnergyPolicy``): more of the heating goes to the colder particle.
The weights are fixed per evaluation, so the rates stay linear in the kick velocities (as the
leapfrog's joined kicks need); ``"equal"`` splits every pair's work in halves.

**Time step**: the viscosity's signal speed joins the sound speed on every compressing pair,
``h_a / ((c_a + c_b) / 2 - w_ab + 1.2 (C_l max(c_a, c_b) + C_q |mu|))`` (Monaghan 1992, ARA&A
30:543, sect. 10.3), through :attr:`CRKForces.limits`.

The density is the engine's (``[density]``, summation or continuity, with the uncorrected kernel);
``V`` only weights the corrected sums. Planar geometry only, and no ``buffer`` end (its frozen
particles keep ``A = 1``, ``B = 0``, so the forces beside them do not balance); the scheme brings
its own viscosity, so ``[viscosity]``, ``[conductivity]`` and ``[switch]`` must be ``none``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import ClassVar

import attrs
import numpy as np

from ...validators import one_of, positive
from ..physics import Forces, Interactions, Particles
from .forces import _non_negative
from .gradients import minmod, van_leer
from .schemes import Scheme, registry


def _van_leer(r: np.ndarray) -> np.ndarray:
    pos = np.maximum(r, 0.0)
    out: np.ndarray = 4.0 * pos / (1.0 + pos) ** 2
    return out


def _minmod(r: np.ndarray) -> np.ndarray:
    pos = np.maximum(r, 0.0)
    out: np.ndarray = 2.0 * np.minimum(1.0, pos) / (1.0 + pos)
    return out


def _no_reconstruction(r: np.ndarray) -> np.ndarray:
    return np.zeros_like(r)


#: the limiters of the midpoint reconstruction, as functions of the ratio of the two gradients
LIMITERS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "van_leer": _van_leer,
    "minmod": _minmod,
    "none": _no_reconstruction,
}
#: the same limiters of a particle's gradient against its pair's slope (``reconstruction = "pair"``)
PAIR_LIMITERS: dict[str, Callable[[np.ndarray, np.ndarray], np.ndarray]] = {
    "van_leer": van_leer,
    "minmod": minmod,
    "none": lambda a, b: np.zeros_like(a),
}
SPLITS = ("owen", "equal")


@attrs.frozen(eq=False)
class Corrections:
    """The linear reproducing-kernel corrections of one evaluation, over all particles and pairs.

    ``volume``, ``a``, ``b``, ``grad_a``, ``grad_b``: per particle (real, ghost, frozen; a ghost
    takes its source's, ``b`` and ``grad_a`` flipped at a mirror, a frozen particle ``A = 1``,
    ``B = 0`` and ``V = m / rho``); ``w``, ``g``: per pair, the corrected kernel ``WR_ab`` and its
    gradient ``GR_ab``; ``self_w``, ``self_g``: the same for ``b = a``.
    """

    volume: np.ndarray
    a: np.ndarray
    b: np.ndarray
    grad_a: np.ndarray
    grad_b: np.ndarray
    w: np.ndarray
    g: np.ndarray
    self_w: np.ndarray
    self_g: np.ndarray


def corrections(pairs: Interactions, particles: Particles) -> Corrections:
    """``A``, ``B``, their gradients and the corrected kernel of every pair (module docstring)."""
    i, j, n, x = pairs.i, pairs.j, pairs.n, pairs.x
    h = pairs.h
    fac = pairs.sigma / h
    kernel = fac[i] * pairs.w
    grad = pairs.s * (fac / h)[i] * pairs.dw
    w_self = fac * float(pairs.table(np.zeros(1))[0][0])
    n_frozen = pairs.n_all - n - particles.ghost_source.size

    def extend(real: np.ndarray, odd: bool, frozen: np.ndarray | float) -> np.ndarray:
        ghosts = real[particles.ghost_source]
        if odd:
            ghosts = ghosts * particles.ghost_sign
        return np.concatenate([real, ghosts, np.broadcast_to(frozen, n_frozen)])

    vol_r = 1.0 / (pairs.onto_targets(kernel) + w_self[:n])
    frozen = slice(pairs.n_all - n_frozen, pairs.n_all)
    vol = extend(vol_r, False, particles.m[frozen] / particles.rho[frozen])
    vw = vol[j] * kernel
    vg = vol[j] * grad
    own = vol[:n] * w_self[:n]
    m0 = pairs.onto_targets(vw) + own
    m1 = pairs.onto_targets(vw * x)
    m2 = pairs.onto_targets(vw * x * x)
    dm0 = pairs.onto_targets(vg)
    dm1 = pairs.onto_targets(vw + vg * x) + own
    dm2 = pairs.onto_targets((2.0 * vw + vg * x) * x)
    b_r = -m1 / m2
    a_r = 1.0 / (m0 + b_r * m1)
    db_r = -(dm1 + b_r * dm2) / m2
    da_r = -a_r * a_r * (dm0 + b_r * dm1 + db_r * m1)
    a, b = extend(a_r, False, 1.0), extend(b_r, True, 0.0)
    da, db = extend(da_r, True, 0.0), extend(db_r, False, 0.0)
    lin = 1.0 + b[i] * x
    wr = a[i] * lin * kernel
    gr = (da[i] * lin + a[i] * (db[i] * x + b[i])) * kernel + a[i] * lin * grad
    return Corrections(vol, a, b, da, db, wr, gr, a * w_self, (da + a * b) * w_self)


def interpolate(pairs: Interactions, corr: Corrections, f: np.ndarray) -> np.ndarray:
    """``sum_b V_b WR_ab f_b`` (the particle itself included) at the real particles."""
    n = pairs.n
    own: np.ndarray = corr.volume[:n] * corr.self_w[:n] * f[:n]
    return pairs.onto_targets(corr.volume[pairs.j] * corr.w * f[pairs.j]) + own


def gradient(pairs: Interactions, corr: Corrections, f: np.ndarray) -> np.ndarray:
    """``sum_b V_b (f_b - f_a) GR_ab``, the CRK gradient in difference form, at the real particles."""
    df = f[pairs.j] - f[pairs.i]
    return pairs.onto_targets(corr.volume[pairs.j] * df * corr.g)


@attrs.frozen(eq=False)
class CRKForces(Forces):
    """Accelerations, and each pair's force ``F_ab`` and heating share ``f_ab`` (compatible energy)."""

    force: np.ndarray
    share: np.ndarray
    step_limits: tuple[float, int, float, int]

    WANTS_VELOCITY: ClassVar[bool] = True

    @property
    def limits(self) -> tuple[float, int, float, int]:
        """The engine's CFL and force limits, the viscosity's signal speed added to the pairs'."""
        return self.step_limits

    def rates(self, pairs, d, div, weight=1.0, v=None):
        """``{"u": du}``: each pair's work ``F_ab (v_a - v_b)`` at the kick velocities ``v``, split."""
        if v is None:
            raise TypeError("CRKForces.rates needs the kick velocities v")
        work = self.force * (v[pairs.i] - v[pairs.j])
        heat = pairs.onto_targets(self.share * work) + pairs.onto_sources((1.0 - self.share) * work)
        return {"u": heat / pairs.m[: pairs.n]}


@registry.register("crksph")
@attrs.frozen
class CRKSPH(Scheme):
    """CRKSPH (Frontiere, Raskin & Owen 2017): linear reproducing kernels, compatible energy.

    cl, cq: the viscosity's linear and quadratic coefficients (Spheral's Noh: 2 and 1);
    epsilon2: the viscosity's softening; limiter: "van_leer", "minmod" or "none" (the midpoint
    reconstruction of the velocities); reconstruction: "ratio" (Spheral's) or "pair" (each
    gradient limited against the pair's slope); eta_crit, eta_fold: where close pairs get the whole
    jump back (in local spacings); energy_split: "owen" or "equal" (who a pair's work heats).
    """

    references: ClassVar[str] = (
        "Frontiere N., Raskin C.D. & Owen J.M. 2017, J. Comput. Phys. 332:160;"
        " Owen J.M. 2014, J. Comput. Phys. 258:529"
    )

    cl: float = attrs.field(default=2.0, converter=float, validator=_non_negative)
    cq: float = attrs.field(default=1.0, converter=float, validator=_non_negative)
    epsilon2: float = attrs.field(default=0.01, converter=float, validator=_non_negative)
    limiter: str = attrs.field(default="van_leer", validator=one_of(*LIMITERS))
    reconstruction: str = attrs.field(default="ratio", validator=one_of("ratio", "pair"))
    eta_crit: float = attrs.field(default=1.0, converter=float, validator=_non_negative)
    eta_fold: float = attrs.field(default=0.2, converter=float, validator=positive)
    energy_split: str = attrs.field(default="owen", validator=one_of(*SPLITS))

    default_viscosity: ClassVar[str] = "none"
    planar_reason: ClassVar[str] = (
        "its corrected kernels reproduce linear fields in x, not the area-weighted r**k form"
    )
    hint: ClassVar[str | None] = (
        "reduce [integrator] cfl, or check [scheme] cl and cq (CRKSPH's own viscosity; [viscosity] is none)"
    )
    min_eta: ClassVar[tuple[float, str] | None] = (
        1.7,
        "CRKSPH's corrected kernel has a growing mode on smooth flow at fewer spacings per h: an"
        " acoustic wave's density error grew 35 to 24000-fold from t = 1 to 3-6 at eta = 1.2, 1.3 and"
        " 1.5 (128 particles), and grew as grad-h SPH's does (3-4-fold) from eta = 1.7 to 2.5; use"
        " eta >= 1.7 (2.0 is the tested one)",
    )
    frozen_reason: ClassVar[str | None] = (
        "leaves the kernels of a buffer's frozen particles uncorrected (A = 1, B = 0), so their pair"
        " forces do not balance and a gas at rest beside them moves"
    )

    def refuse(self, eos, viscosity, conductivity, switch):
        why = "CRKSPH brings its own viscosity ([scheme] cl, cq, limiter); another would dissipate twice"
        if viscosity.active:
            return "[viscosity]", f"{why}: use name = 'none' with [scheme] name = 'crksph'"
        if conductivity.active:
            return "[conductivity]", "CRKSPH has no artificial conductivity: use name = 'none'"
        if switch.active:
            return "[switch]", "CRKSPH's viscosity has no switch: use name = 'none'"
        return None

    def viscous_pressures(
        self, pairs: Interactions, particles: Particles, corr: Corrections
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(Q_a, Q_b, min(mu_a, mu_b))`` of every pair from the limited midpoint velocity jump."""
        i, j, x, h = pairs.i, pairs.j, pairs.x, pairs.h
        v = particles.v
        dvdx = particles.extend(gradient(pairs, corr, v))
        gi, gj = dvdx[i], dvdx[j]
        tiny = 1e-30
        ri = gi / np.copysign(np.maximum(np.abs(gj), tiny), gj)
        rj = gj / np.copysign(np.maximum(np.abs(gi), tiny), gi)
        half = 0.5 * x
        dv = v[i] - v[j]
        if self.reconstruction == "pair":
            slope = dv / x
            lim = PAIR_LIMITERS[self.limiter]
            recon = v[i] - v[j] - (lim(gi, slope) + lim(gj, slope)) * half
            jump = np.clip(recon, np.minimum(dv, 0.0), np.maximum(dv, 0.0))
        else:
            phi = LIMITERS[self.limiter](np.minimum(ri, rj))
            jump = dv - phi * (gi + gj) * half
        if self.eta_crit > 0.0:
            # a pair closer than eta_crit local spacings m / rho gets its whole jump back
            spacing = particles.m / particles.rho
            close = np.abs(x) / np.maximum(spacing[i], spacing[j])
            fold = np.exp(-(((close - self.eta_crit) / self.eta_fold) ** 2))
            jump = dv - np.where(close < self.eta_crit, fold, 1.0) * (dv - jump)
        # the reconstruction narrows the jump, never reverses it (an overshooting gradient at a
        # free edge would make a receding pair approach and the viscosity cool it)
        jump = np.clip(jump, np.minimum(dv, 0.0), np.maximum(dv, 0.0))
        rho, c = particles.rho, particles.derived["c"]
        out = []
        for k in (i, j):
            mu = np.minimum(jump * x * h[k] / (x * x + self.epsilon2 * h[k] * h[k]), 0.0)
            out.append(rho[k] * (-self.cl * c[k] * mu + self.cq * mu * mu))
            out.append(mu)
        return out[0], out[2], np.minimum(out[1], out[3])

    def forces(self, pairs, particles, gas):
        corr = corrections(pairs, particles)
        i, j = pairs.i, pairs.j
        p = particles.derived["p"]
        q_i, q_j, mu = self.viscous_pressures(pairs, particles, corr)
        force = 0.5 * corr.volume[i] * corr.volume[j] * (p[i] + p[j] + q_i + q_j) * corr.g
        acc = pairs.antisymmetric(force / pairs.m[i])
        # the step follows the viscosity's signal speed too (Monaghan 1992, ARA&A 30:543, sect. 10.3)
        c = particles.derived["c"]
        active = mu < 0.0
        signal = 0.5 * pairs.c_sum - pairs.w_app
        signal = signal + 1.2 * (self.cl * np.maximum(c[i], c[j]) * active - self.cq * mu)
        with np.errstate(divide="ignore"):
            tcfl = pairs.h[i] / signal
            tf = pairs.h[: pairs.n] / np.abs(acc)
        k_cfl = int(np.argmin(tcfl)) if tcfl.size else -1
        k_f = int(np.argmin(tf))
        limits = (
            float(tcfl[k_cfl]) if k_cfl >= 0 else np.inf,
            int(i[k_cfl]) if k_cfl >= 0 else -1,
            float(tf[k_f]),
            k_f,
        )
        if self.energy_split == "equal":
            share = np.full(force.size, 0.5)
        else:
            u = particles.evolved["u"]
            du = u[j] - u[i]
            sign = np.sign(force * (particles.v[i] - particles.v[j]))
            share = 0.5 * (1.0 + sign * du / (np.abs(du) + 0.5))
        return CRKForces(acc, force, share, limits)
