"""SPMHD as a moving-particle physics: the Lorentz force, the induction and energy equations in 1D.

**Variables.** In 1D (``d/dy = d/dz = 0``) ``div B = dB_x/dx = 0`` makes
``B_x`` a constant of the problem. The particles carry ``v_x`` (the engine's
velocity), and as evolved fields ``v_y``, ``v_z``, ``B_y / rho``, ``B_z / rho``
and ``w = u + (v_y**2 + v_z**2) / 2 + B**2 / (2 rho)``, the specific total
energy less ``v_x**2 / 2`` (which the engine's velocity carries). Units with
``mu_0 = 1`` (Brio & Wu 1988; Ryu & Jones 1995 differ by ``sqrt(4 pi)``).

**Equations** (Price & Monaghan 2004a, MNRAS 348:123; 2005, 364:384; Price
2012, J. Comput. Phys. 231:759, section 4; variable-h gather form, ``grad_a
W_ab(h) = s_ab dW/dr``): with the Maxwell stress ``S^ij = -(P + B**2 / 2)
delta^ij + B^i B^j`` of which 1D needs the column ``S^ix``,

    dv^i_a/dt = sum_b m_b [ S^ix_a / (Omega_a rho_a**2) grad_a W_ab(h_a)
                          + S^ix_b / (Omega_b rho_b**2) grad_a W_ab(h_b) ],

    d(B_perp / rho)_a/dt = - B_x / (Omega_a rho_a**2) sum_b m_b (v_perp,a - v_perp,b) grad_a W_ab(h_a),

    dw_a/dt = - S^xx_a / (Omega_a rho_a**2) sum_b m_b (v_x,a - v_x,b) grad_a W_ab(h_a)
              + sum_b m_b [ S^perp_a . v_perp,b / (Omega_a rho_a**2) grad_a W_ab(h_a)
                            + S^perp_b . v_perp,a / (Omega_b rho_b**2) grad_a W_ab(h_b) ],

``S^xx = -(P + B_perp**2 / 2 - B_x**2 / 2)``, ``S^perp = B_x B_perp``. The
energy equation is the conservative total-energy form (Price 2012, eq. 131)
less ``v_x`` times the x-momentum equation: its pair terms cancel in ``sum m
(v_x**2 / 2 + w)`` for any velocities, and the ``v_x`` work is taken, like the
gas's (:mod:`sph1d.moving.gas.forces`), at the velocities of each kick, so the
total energy ``sum m (v**2 / 2 + u + B**2 / (2 rho))`` is conserved to rounding.

**Tensile instability** (Phillips & Monaghan 1985). Where ``S^xx > 0``
(``B_x**2 / 2 > P + B_perp**2 / 2``) the x-force attracts particles and they
clump. Borve, Omang & Trulsen (2001, ApJ 561:82; Price 2012, section 4.5)
subtract the force ``B (div B)`` with the same SPH ``div B``; its x part, with
``B_x`` the same at every particle, is ``B_x**2`` times the gradient of a
constant, so in 1D the correction (``[lorentz] correction = "borve"``, the
default) is ``S^xx -> -(P + B**2 / 2)`` in the x-force: a positive pressure,
momentum still conserved to rounding. The energy equation keeps the physical
``S^xx`` (a constant pressure does no work in the continuum, but its SPH pdV
work would heat every compression by ``B_x**2 / rho``); instead each particle
pays the correction's work ``v_a . f_a`` (at the kick velocity) from its own
``w``, so the total energy stays conserved to rounding and the heating is the
size of the correction, which vanishes with ``h`` (in the continuum ``f = -B_x
div B = 0``). Its transverse part ``-B_perp div B`` is left out: it conserves
neither momentum nor energy, and ``div B`` in 1D is the SPH gradient of a
constant, an error of the scheme rather than of the field.

**Walls.** A reflecting wall's images (:mod:`sph1d.moving.boundaries`) reverse
``v_x``; here they reverse ``v_y`` and ``v_z`` too (a rigid wall at rest) and
keep ``B_perp``. Then the pair terms between particle ``a`` and the image of
``b`` and those between ``b`` and the image of ``a`` cancel in the energy, as
the gas's do: the total energy is conserved with walls too. (Copying ``v_perp``
instead would let a wall do work on a flow along it.)

**Dissipation** (Price & Monaghan 2005; signal speeds from the fast
magnetosonic speed ``c_f``, which also sets the time step): the gas's
viscosity (:mod:`sph1d.moving.gas.forces`) acts on approaching pairs on all
three velocity components, ``Pi_ab = -q_ab w_ab`` with ``q = alpha (c_f,a +
c_f,b - beta w) / (2 rhobar)``; the gas's conductivity on ``u``; the
resistivity (:mod:`sph1d.moving.mhd.dissipation`) on ``B_perp``; the gas's
viscosity switches (:mod:`sph1d.moving.gas.switches`) make ``alpha`` an evolved
field (:class:`SwitchedMhdPhysics`), ``Pi_ab`` scaled by ``(alpha_a + alpha_b) /
(2 alpha)``. Each enters
the energy equation in the conservative pair form (``q Fbar (v_a**2 -
v_b**2) / 2`` and so on), whose difference with the work it does is the
heating ``q |v_a - v_b|**2 |Fbar| / 2 >= 0``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from ...case import Reader
from ...schema import Derived, Schema, Section
from ..gas import eos as eos_mod
from ..gas import forces as gas_forces
from ..gas import switches
from ..physics import Field, Forces, Initial, Interactions, MovingPhysics, Particles, Placement
from . import dissipation, problems

#: ``[lorentz] correction``: the Borve et al. (2001) tensile correction, or none
CORRECTIONS = ("borve", "none")


@attrs.frozen
class Lorentz:
    """How the Lorentz force is taken: ``correction = "borve"`` (B_x**2 out of the x-stress) or ``"none"``."""

    correction: str = attrs.field(default="borve", validator=attrs.validators.in_(CORRECTIONS))

    references: ClassVar[str] = "Borve S., Omang M. & Trulsen J. 2001, ApJ 561:82"


@attrs.frozen(eq=False)
class MhdForces(Forces):
    """The accelerations, the rates that do not depend on the kick velocity, and the x-work terms.

    ``coef_w``: ``-S^xx / (Omega rho**2)`` of the real particles; ``quarter_pi``: ``Pi_ab / 4`` per
    pair (None without viscosity); ``fixed``: the rates of ``vy, vz, by, bz`` and the part of ``w``'s
    at the evaluation's own state.
    """

    coef_w: np.ndarray
    quarter_pi: np.ndarray | None
    fixed: dict[str, np.ndarray]
    correction: np.ndarray | None = None  # the tensile correction's acceleration (None without it)

    WANTS_VELOCITY: ClassVar[bool] = True

    def rates(self, pairs, d, div, weight=1.0, v=None):
        """The evolved fields' increments; ``w``'s x-work at the kick velocities (``d``, ``div``, ``v``)."""
        out = {k: (a if weight == 1.0 else weight * a) for k, a in self.fixed.items()}
        dw = self.coef_w * div + out["w"]
        if self.correction is not None:
            assert v is not None
            dw -= v[: pairs.n] * self.correction  # its work, taken from the particle's own energy
        if self.quarter_pi is not None:
            own = self.quarter_pi * d
            other = own if pairs.ratio is None else own * pairs.ratio
            dw += np.bincount(pairs.i, weights=own, minlength=pairs.n_all)[: pairs.n]
            dw += np.bincount(pairs.j, weights=other, minlength=pairs.n_all)[: pairs.n]
        out["w"] = dw
        return out


def _exchange(pairs: Interactions, t: np.ndarray) -> np.ndarray:
    """``t_ij`` onto ``i`` and ``-t_ij m_i / m_j`` onto ``j``: a pair term whose mass-weighted sum is zero."""
    out: np.ndarray = -pairs.antisymmetric(t)
    return out


@attrs.frozen
class MhdPhysics(MovingPhysics):
    """Ideal MHD in 1.5D/1.75D on moving particles: B_x constant, B_perp / rho evolved, total energy kept."""

    problem: problems.Problem
    eos: eos_mod.IdealGas
    viscosity: gas_forces.Viscosity
    conductivity: gas_forces.Conductivity
    resistivity: dissipation.Resistivity
    lorentz: Lorentz = attrs.field(factory=Lorentz)
    switch: switches.Switch = attrs.field(factory=switches.NoSwitch)

    FIELDS: ClassVar[Mapping[str, Field]] = {
        "density": Field("kg m-3", "density"),
        "velocity": Field("m s-1", "velocity v_x", "v_x"),
        "velocity_y": Field("m s-1", "velocity v_y", "v_y"),
        "velocity_z": Field("m s-1", "velocity v_z", "v_z"),
        "pressure": Field("Pa", "pressure"),
        "internal_energy": Field("J kg-1", "specific internal energy", "energy"),
        "magnetic_field_x": Field("Pa^0.5", "magnetic field B_x (mu_0 = 1: B^2 / 2 is a pressure)", "B_x"),
        "magnetic_field_y": Field("Pa^0.5", "magnetic field B_y (mu_0 = 1: B^2 / 2 is a pressure)", "B_y"),
        "magnetic_field_z": Field("Pa^0.5", "magnetic field B_z (mu_0 = 1: B^2 / 2 is a pressure)", "B_z"),
    }
    EVOLVED: ClassVar[Mapping[str, str]] = {
        "vy": "velocity v_y",
        "vz": "velocity v_z",
        "by": "B_y / rho",
        "bz": "B_z / rho",
        "w": "energy u + (v_y^2 + v_z^2) / 2 + B^2 / (2 rho)",
    }
    TOTALS: ClassVar[Mapping[str, tuple[str, str]]] = {
        "energy": ("E", "kinetic, thermal and magnetic energy")
    }
    HINT: ClassVar[str] = (
        "reduce [integrator] cfl, or check the dissipation ([viscosity] alpha, [resistivity] alpha_b):"
        " a shock tube needs them"
    )
    SCHEMA: ClassVar[Schema] = Schema(
        (
            Section("problem", problems.registry),
            Section("eos", eos_mod.registry),
            Section("viscosity", gas_forces.viscosities, default="signal_velocity"),
            Section("switch", switches.registry, default="none"),
            Section("conductivity", gas_forces.conductivities, default="none"),
            Section("resistivity", dissipation.registry, default="signal_velocity"),
            Derived("lorentz", "_lorentz_section"),
        )
    )

    # -- the case ----------------------------------------------------------------------------
    @classmethod
    def from_document(cls, rd: Reader, doc: Mapping[str, Any], left: float, right: float) -> MhdPhysics:
        read = cls.SCHEMA.read
        eos = read(rd, doc, "eos")
        if not isinstance(eos, eos_mod.IdealGas):
            raise rd.fail(
                f"[eos] name = {type(eos).registered_name!r}", "the MHD physics needs name = 'ideal_gas'"
            )
        prob = read(rd, doc, "problem")
        prob.check(eos, left, right, f"{rd.source}: [problem]")
        visc, cond, res = (read(rd, doc, key) for key in ("viscosity", "conductivity", "resistivity"))
        table = dict(rd.table(doc, "lorentz", required=False) or {})
        rd.only("[lorentz]", table, ["correction"])
        value = table.get("correction", "borve")
        if value not in CORRECTIONS:
            raise rd.fail(
                f"[lorentz] correction = {value!r}", f"expected one of {', '.join(map(repr, CORRECTIONS))}"
            )
        switch = read(rd, doc, "switch")
        if switch.active:
            if not isinstance(visc, gas_forces.SignalVelocityViscosity):
                raise rd.fail("[switch]", "a viscosity switch needs [viscosity] name = 'signal_velocity'")
            why = switch.check(visc.alpha)
            if why is not None:
                raise rd.fail("[switch]", why)
            return SwitchedMhdPhysics(prob, eos, visc, cond, res, Lorentz(value), switch)
        return cls(prob, eos, visc, cond, res, Lorentz(value), switch)

    def _lorentz_section(self) -> dict[str, Any]:
        return {"correction": self.lorentz.correction}

    def check_domain(self, rd: Reader, left: float, right: float, periodic: bool) -> None:
        name = getattr(type(self.problem), "registered_name", type(self.problem).__name__)
        if self.problem.needs_periodic and not periodic:
            raise rd.fail(f"[problem] name = {name!r}", "needs periodic boundaries at both ends")
        if self.problem.forbids_periodic and periodic:
            raise rd.fail(
                f"[problem] name = {name!r}", "cannot be periodic; use reflecting_wall at both ends"
            )

    # -- initial state and exact solution ----------------------------------------------------
    @property
    def field_x(self) -> float:
        return self.problem.bx

    def place(self, left: float, right: float, n: int) -> Placement:
        return self.problem.place(left, right, n)

    def _evolved_at(self, rho: np.ndarray, s: problems.MhdState) -> dict[str, np.ndarray]:
        u = np.asarray(self.eos.internal_energy(s.rho, s.p), dtype=float)
        b2 = self.field_x**2 + s.by**2 + s.bz**2
        return {
            "vy": s.vy.copy(),
            "vz": s.vz.copy(),
            "by": s.by / rho,
            "bz": s.bz / rho,
            "w": u + 0.5 * (s.vy**2 + s.vz**2) + 0.5 * b2 / rho,
        }

    def initial(self, x: np.ndarray, left: float, right: float) -> Initial:
        s = self.problem.state(np.asarray(x, dtype=float), left, right, self.eos.gamma)
        return Initial(s.vx.copy(), self.evolved_at(s.rho, s), s.rho.copy())

    def evolved_at(self, rho: np.ndarray, s: problems.MhdState) -> dict[str, np.ndarray]:
        """The evolved fields of the primitive state ``s`` at the density ``rho`` (B and u kept)."""
        out = self._evolved_at(rho, s)
        if "alpha" in self.EVOLVED:
            out["alpha"] = self.switch.initial(rho.size, getattr(self.viscosity, "alpha", 1.0))
        return out

    def exact(self, x: np.ndarray, t: float, left: float, right: float) -> dict[str, np.ndarray] | None:
        s = self.problem.exact(np.asarray(x, dtype=float), t, left, right, self.eos.gamma)
        return None if s is None else s.fields(self.eos, self.field_x)

    def valid_until(self, left: float, right: float, reach: float) -> float:
        return self.problem.valid_until(left, right, self.eos, reach)

    def default_window(self, left: float, right: float) -> tuple[float, float]:
        return self.problem.default_window(left, right)

    def check_output(self, rd, times, window, left, right, reach):
        waves = getattr(self.problem, "waves", None)
        if waves is not None and (right - left) / waves < reach:  # sin(k x) aliased on the lattice
            raise rd.fail(
                f"[problem] waves = {waves!r}",
                f"its wavelength {(right - left) / waves:.4g} is shorter than the kernels' reach"
                f" ({reach:.4g} = 2 x support x eta x the mean spacing), which the particles cannot"
                f" resolve; use at most {int((right - left) / reach)} waves or more particles",
            )
        why = self.problem.check_output(times, window, left, right)
        if why is not None:
            raise rd.fail(f"[output] time = {times.tolist()!r}, window = {list(window)!r}", why)

    # -- the rates -------------------------------------------------------------------------------
    def derive(self, rho: np.ndarray, evolved: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Pressure, ``u``, ``B_y``, ``B_z`` and the fast speed ``c`` (the signal speed; NaN if u <= 0)."""
        bx2 = self.field_x**2
        by, bz = rho * evolved["by"], rho * evolved["bz"]
        perp2 = by * by + bz * bz
        vy, vz = evolved["vy"], evolved["vz"]
        u = evolved["w"] - 0.5 * (vy * vy + vz * vz) - 0.5 * (bx2 + perp2) / rho
        g = self.eos.gamma
        cs2 = g * (g - 1.0) * u
        s = cs2 + (bx2 + perp2) / rho
        cf2 = 0.5 * (s + np.sqrt(np.maximum(s * s - 4.0 * cs2 * bx2 / rho, 0.0)))
        with np.errstate(invalid="ignore"):
            c = np.where(u > 0, np.sqrt(np.maximum(cf2, 0.0)), np.nan)
        return {"p": (g - 1.0) * rho * u, "c": c, "u": u, "By": by, "Bz": bz}

    def forces(self, pairs: Interactions, particles: Particles) -> MhdForces:
        i, j, mg = pairs.i, pairs.j, pairs.mg
        n = pairs.n
        rho, omega = particles.rho, particles.omega
        der, ev = particles.derived, particles.evolved
        p, u, by, bz = der["p"], der["u"], der["By"], der["Bz"]
        # a mirror wall reverses the whole velocity (a rigid wall at rest): the images' v_perp flips
        # with their v_x, which keeps the energy exchanged with them zero (module docstring)
        vy = particles.extend(ev["vy"][:n], odd=True)
        vz = particles.extend(ev["vz"][:n], odd=True)
        bx = self.field_x
        perp2 = by * by + bz * bz
        orho2 = 1.0 / (omega * rho * rho)
        coef_w = (p + 0.5 * perp2 - 0.5 * bx * bx) * orho2  # -S^xx / (Omega rho^2)
        borve = self.lorentz.correction == "borve" and bx != 0.0
        dissipative = self.viscosity.active or self.conductivity.active or self.resistivity.active
        if dissipative:
            inv_rhobar = 2.0 / (rho[i] + rho[j])
            half_gw = 0.5 * pairs.gw
        quarter_pi = None
        dalpha = None
        if self.viscosity.active:
            w_app = pairs.w_app
            pi = self.viscosity.pi(w_app, pairs.c_sum, inv_rhobar)
            if self.switch.active:  # Pi scaled by alphabar_ab / alpha_max (gas.switches)
                pressure_acc = pairs.antisymmetric(mg * coef_w[i])
                alpha_max = self.viscosity.alpha  # type: ignore[attr-defined]
                effective, dalpha = self.switch.evaluate(pairs, particles, alpha_max, pressure_acc)
                alpha_all = particles.extend(effective)
                pi = pi * ((0.5 / alpha_max) * (alpha_all[i] + alpha_all[j]))
            a_pair = mg * (coef_w[i] + 0.5 * pi)
            quarter_pi = 0.25 * pi
        else:
            a_pair = mg * coef_w[i]
        acc = pairs.antisymmetric(a_pair)
        correction = pairs.antisymmetric(mg * (bx * bx * orho2)[i]) if borve else None
        if correction is not None:
            acc = acc + correction

        # transverse: the stress B_x B_perp, the induction equation, and their work on w
        stress_y, stress_z = (bx * by) * orho2, (bx * bz) * orho2
        ay = pairs.antisymmetric(mg * -stress_y[i])
        az = pairs.antisymmetric(mg * -stress_z[i])
        dby = -(bx * orho2[:n]) * pairs.onto_targets(mg * (vy[i] - vy[j]))
        dbz = -(bx * orho2[:n]) * pairs.onto_targets(mg * (vz[i] - vz[j]))
        dw = _exchange(pairs, mg * (stress_y[i] * vy[j] + stress_z[i] * vz[j]))

        if self.viscosity.active:
            # Pi = -q w on approaching pairs: the same q on the transverse velocity differences
            with np.errstate(divide="ignore", invalid="ignore"):
                q = np.where(w_app < 0, -pi / np.where(w_app < 0, w_app, 1.0), 0.0)
            qg = q * half_gw
            dvy, dvz = vy[i] - vy[j], vz[i] - vz[j]
            ay += _exchange(pairs, qg * dvy)
            az += _exchange(pairs, qg * dvz)
            dw += _exchange(pairs, qg * 0.5 * (vy[i] ** 2 + vz[i] ** 2 - vy[j] ** 2 - vz[j] ** 2))
        if self.resistivity.active:
            dv_perp = np.hypot(vy[i] - vy[j], vz[i] - vz[j])
            alpha = None
            if self.resistivity.switched:  # alpha_B from h |dB/dx| / |B| of each particle
                grad = -1.0 / (omega[:n] * rho[:n])
                gy = grad * pairs.onto_targets(mg * (by[i] - by[j]))
                gz = grad * pairs.onto_targets(mg * (bz[i] - bz[j]))
                b = np.sqrt(bx * bx + perp2[:n])
                own = particles.extend(self.resistivity.alpha(particles.h[:n], np.hypot(gy, gz), b))
                alpha = 0.5 * (own[i] + own[j])
            rg = self.resistivity.coefficient(pairs.c_sum, pairs.w_app, dv_perp, inv_rhobar, alpha) * half_gw
            dby += _exchange(pairs, rg * (by[i] - by[j]))
            dbz += _exchange(pairs, rg * (bz[i] - bz[j]))
            dw += _exchange(pairs, rg * 0.5 * (perp2[i] - perp2[j]))
        if self.conductivity.active:
            cg = self.conductivity.coefficient(p[i], p[j], inv_rhobar) * half_gw
            dw += _exchange(pairs, cg * (u[i] - u[j]))
        fixed = {"vy": ay, "vz": az, "by": dby, "bz": dbz, "w": dw}
        if dalpha is not None:
            fixed["alpha"] = dalpha
        return MhdForces(acc, coef_w[:n], quarter_pi, fixed, correction)

    # -- results ---------------------------------------------------------------------------------
    def output(
        self, rho: np.ndarray, v: np.ndarray, evolved: Mapping[str, np.ndarray]
    ) -> dict[str, np.ndarray]:
        d = self.derive(rho, evolved)
        return {
            "density": rho,
            "velocity": v,
            "velocity_y": evolved["vy"],
            "velocity_z": evolved["vz"],
            "pressure": d["p"],
            "internal_energy": d["u"],
            "magnetic_field_x": np.full(np.shape(rho), self.field_x),
            "magnetic_field_y": d["By"],
            "magnetic_field_z": d["Bz"],
        }

    @classmethod
    def totals(cls, m: Any, fields: Mapping[str, Any]) -> dict[str, Any]:
        """The total energy ``sum m (v**2 / 2 + u + B**2 / (2 rho))``, per particle."""
        v2 = fields["velocity"] ** 2 + fields["velocity_y"] ** 2 + fields["velocity_z"] ** 2
        b2 = (
            fields["magnetic_field_x"] ** 2
            + fields["magnetic_field_y"] ** 2
            + fields["magnetic_field_z"] ** 2
        )
        return {"energy": m * (0.5 * v2 + fields["internal_energy"] + 0.5 * b2 / fields["density"])}


@attrs.frozen
class SwitchedMhdPhysics(MhdPhysics):
    """The MHD physics with a viscosity switch: each particle's ``alpha`` is evolved (the gas's switches)."""

    EVOLVED: ClassVar[Mapping[str, str]] = {**MhdPhysics.EVOLVED, "alpha": "viscosity coefficient alpha"}
