"""The ``shallow_water`` model of the case files: the shallow-water physics on the moving-particle engine.

Registered as ``[model] name = "shallow_water"``. The engine's sections are those of
:class:`~sph1d.moving.model.MovingModel` (domain, density, kernel, boundaries,
integrator, output); the physics adds

``[problem]``    dam_break, thacker, lake_at_rest, uniform_flow (with ``g``)
``[bed]``        the bed of lake_at_rest: expression (``z`` of ``x``) or table (``x``, ``z``)
``[friction]``   none, manning (``n``), linear (``k``)
``[viscosity]``  signal_velocity (alpha, beta), lax_friedrichs (alpha, approaching_only), none

What the model adds to the engine's: still water is moved to its discrete
equilibrium before the run (:func:`settle`); results hold the bed under each
particle, the gravity (``sph1d_gravity``) and the energy at t = 0, and their table
(:func:`error_table`) gives the L1 errors of depth and velocity, the depth error
relative to the water volume, and the mass and energy balances; the figure draws
depth over the bed and velocity at each output time (:mod:`.plotting`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any, ClassVar, cast

import attrs
import numpy as np

from ...errors import CaseError, ParameterError, ResultError, SPH1DError
from ...model import Progress, register
from ...restart import Restart
from .. import analysis as _analysis
from ..model import MovingModel
from ..state import MovingState
from ..system import MovingSystem
from .physics import ShallowWaterPhysics

#: Newton steps of :func:`settle` before it gives up
SETTLE_STEPS = 30


def settle(system: MovingSystem, state: MovingState, tolerance: float = 1e-14) -> int:
    """Move the particles of still water (``state.v = 0``) to where every acceleration vanishes.

    Newton's method on the positions, ``J dx = -a(x)``, with the Jacobian
    ``J = da/dx`` by forward differences: it is banded (a particle's
    acceleration depends on its neighbours' depths, which depend on theirs), so the
    columns ``k, k + w, k + 2 w, ...`` are perturbed together, one evaluation per
    colour, and ``J dx = -a`` is one banded solve. Stops when
    ``max |a| <= tolerance g`` or the residual stops falling; returns the number
    of steps. The masses stay as placed; ``state.x``, ``h`` and ``rho`` are updated.
    """
    from scipy.linalg import solve_banded  # here: only still water needs it

    g = cast(ShallowWaterPhysics, system.physics).g
    x, h = state.x.copy(), state.h.copy()
    v0 = np.zeros_like(x)

    def accel(pos: np.ndarray, hint: np.ndarray) -> Any:
        return system.evaluate(pos, v0, {}, hint)

    ev = accel(x, h)
    a = ev.acceleration
    spacing = float(np.min(np.diff(x))) if x.size > 1 else 1.0
    reach = float(np.max(ev.h)) * system.table.support / spacing
    half = min(x.size - 1, 2 * math.ceil(reach) + 2)  # the half-bandwidth of da/dx
    colours = 2 * half + 1
    best = float(np.max(np.abs(a)))
    rows = np.arange(x.size)
    steps = 0
    while steps < SETTLE_STEPS and best > tolerance * g:
        steps += 1
        delta = 1e-7 * spacing
        band = np.zeros((2 * half + 1, x.size))
        for c in range(min(colours, x.size)):  # one evaluation per colour, not per particle
            xp = x.copy()
            xp[c::colours] += delta
            da = (accel(xp, ev.h).acceleration - a) / delta
            # row r sees the one perturbed column k within half of it: band[half + r - k, k] = J[r, k]
            k = c + colours * ((rows - c + half) // colours)
            ok = (k >= 0) & (k < x.size)
            band[half + rows[ok] - k[ok], k[ok]] = da[ok]
        dx = solve_banded((half, half), band, -a)
        # backtracking: halve the step until the residual falls (and the particles keep their order)
        for _ in range(30):
            x_new = x + dx
            if np.all(np.diff(x_new) > 0):
                ev_new = accel(x_new, ev.h)
                res = float(np.max(np.abs(ev_new.acceleration)))
                if res < best:
                    break
            dx = 0.5 * dx
        else:
            break
        x, ev, a, best = x_new, ev_new, ev_new.acceleration, res
    state.x, state.h, state.rho = x, ev.h, ev.rho
    system.h_hint = ev.h
    return steps


#: the largest K dt accepted (:func:`check_damping`): beyond it an explicit kick overshoots
DAMPING_LIMIT = 2.0


def check_damping(model: ShallowWaterModel, system: MovingSystem, state: MovingState) -> None:
    """Refuse, before the run, velocity-dependent forces that the explicit step cannot follow.

    The dissipation and the friction act on the velocities as a damping
    ``du_a/dt = -K_a du_a``: for the shortest wave the particles carry (neighbours
    moving in turn against each other) ``K_a`` is measured here as the response of the
    accelerations to that velocity perturbation (of 1e-9 of the largest signal speed)
    at t = 0. An explicit kick multiplies it by ``1 - K dt``, which changes sign for
    ``K dt > 1`` and stops damping (the energy then grows: measured on Stoker's dam
    break, the energy falls at K dt = 1.7 and grows at 2.6) for
    ``K dt > 2`` (:data:`DAMPING_LIMIT`); ``K`` grows with ``alpha`` (and with the
    friction coefficient), ``dt`` with ``cfl``, so a refusal names both.
    """
    ev0 = system.evaluate(state.x, state.v, state.evolved, state.h)
    c_max = float(np.max(ev0.derived["c"])) if state.x.size else 0.0
    eps = 1e-9 * max(c_max, float(np.max(np.abs(state.v))), 1e-300)
    du = eps * (-1.0) ** np.arange(state.x.size)
    ev1 = system.evaluate(state.x, state.v + du, state.evolved, state.h)
    with np.errstate(all="ignore"):  # an infinite friction gives nan: refused below
        rate = -(ev1.acceleration - ev0.acceleration) / du
    step = model.integrator.dt if model.integrator.dt is not None else model.integrator.limit(ev0)[0]
    k_max = float(np.max(rate))
    worst = k_max * step
    if not worst <= DAMPING_LIMIT:  # nan and inf too
        water = model.water
        parts = [f"[integrator] cfl = {model.integrator.cfl:g}"]
        if model.integrator.dt is not None:
            parts = [f"[integrator] dt = {model.integrator.dt:g}"]
        if water.viscosity.active:
            parts.append(f"[viscosity] {section_text(water.viscosity)}")
        if water.friction.active:
            parts.append(f"[friction] {section_text(water.friction)}")
        raise ParameterError(
            f"{model.source}: {', '.join(parts)}: the dissipation and friction damp the shortest velocity"
            f" wave at t = 0 at the rate K = {k_max:.4g} s-1, and K dt = {worst:.3g} exceeds"
            f" {DAMPING_LIMIT:g} at the step dt = {step:.4g} s: an explicit step overshoots and the run"
            f" is unstable; reduce them or the step by a factor {worst / DAMPING_LIMIT:.3g} or more"
        )


def section_text(component: Any) -> str:
    """``name = 'x', a = 1`` for a message."""
    from ...schema import section_table

    return ", ".join(f"{k} = {v!r}" for k, v in section_table(component).items())


@register("shallow_water")
@attrs.frozen
class ShallowWaterModel(MovingModel):
    """A shallow-water case: water columns on moving particles over a bed, against an exact solution."""

    PHYSICS: ClassVar[type[ShallowWaterPhysics]] = ShallowWaterPhysics
    #: SPH for the shallow-water equations: depth from a summation density, a bed source
    REFERENCES: ClassVar[str] = "Rodriguez-Paz M. & Bonet J. 2005, Comput. Struct. 83:1396"
    ORDER: ClassVar[tuple[str, ...]] = (
        "title", "description", "model", "domain", "problem", "bed", "friction", "density", "kernel",
        "viscosity", "boundary", "integrator", "output",
    )  # fmt: skip

    @property
    def water(self) -> ShallowWaterPhysics:
        """The physics, as the shallow-water physics it is."""
        return cast(ShallowWaterPhysics, self.physics)

    # -- set-up and running ---------------------------------------------------------------------
    def setup(self) -> tuple[MovingSystem, MovingState]:
        """The engine's set-up; still water is then moved to its discrete equilibrium (:func:`settle`)."""
        try:
            system, state = super().setup()
        except SPH1DError as exc:  # the placement refused, or the bed is not finite where it samples
            text = str(exc)
            raise CaseError(text if text.startswith(self.source) else f"{self.source}: {text}") from None
        if self.water.problem.still:
            settle(system, state)
        return system, state

    def prepare(self) -> tuple[MovingSystem, MovingState]:
        """The engine's checks, then a refusal of dissipation or friction too strong for the step."""
        system, state = self.setup()
        water = self.water
        if water.viscosity.active or water.friction.active:  # first: it names the cause of a tiny step
            check_damping(self, system, state)
        self.integrator.check(system, state, self.times)
        return system, state

    def simulate(
        self,
        progress: Progress | None = None,
        prepared: tuple[MovingSystem, MovingState] | None = None,
        restart: Restart | None = None,
    ) -> Iterator[tuple[float, dict[str, np.ndarray]]]:
        """The engine's run; each output also carries the energy of the initial particles.

        The set-up is the t = 0 state also when ``restart`` continues a stopped run, so the
        energy reference is the same in a resumed run as in an uninterrupted one.
        """
        system, state = self.setup() if prepared is None else prepared
        e0 = self.water.energy(system.m, state.rho, state.v, state.x)
        for t, fields in super().simulate(progress, (system, state), restart):
            fields["initial_energy"] = np.array(e0)
            yield t, fields

    def to_dataset(self, times: np.ndarray, states: list[dict[str, np.ndarray]]) -> Any:
        ds = super().to_dataset(times, states)
        ds["mass"].attrs.update(units="m2", long_name="water volume per unit width carried by the particle")
        ds.attrs["sph1d_gravity"] = self.water.g
        ds["depth_exact_beyond"] = (
            ("time",),
            np.array([
                self.beyond(ds["x"].values[k], ds["depth"].values[k], ds["mass"].values, float(t))
                for k, t in enumerate(times)
            ]),
            {"units": "m2", "long_name": "L1 depth error over the window beyond the particles' span"},
        )  # fmt: skip
        if states and "initial_energy" in states[0]:
            ds.attrs["sph1d_initial_energy"] = float(states[0]["initial_energy"])
        return ds

    def beyond(self, x: np.ndarray, d: np.ndarray, m: np.ndarray, t: float) -> float:
        """The L1 depth error over the parts of the window outside the particles' span.

        The SPH water ends at the outermost particles' cells: particle ``a``
        carries the volume ``m_a`` at depth ``d_a``, so its water fills
        ``m_a / d_a``, half of it beyond the particle. Over that half cell the error
        is ``|d_a - d_exact|``; beyond it the bed is dry and the error is the exact
        depth itself (the water a dry front has not reached, the part of the
        bowl a shoreline has not wetted). Added to the L1 depth error
        (:func:`sph1d.moving.analysis.l1_norms`); the trapezoid rule on 4096
        intervals per part (far below the SPH error).
        """
        lo, hi = self.window
        ok = np.isfinite(x)
        x, d, m = x[ok], d[ok], m[ok]
        first, last = int(np.argmin(x)), int(np.argmax(x))
        total = 0.0

        def integral(a: float, b: float, level: float) -> float:
            if not b > a:
                return 0.0
            grid = np.linspace(a, b, 4097)
            exact = self.water.exact(grid, t, lo, hi)["depth"]
            return float(np.trapezoid(np.abs(exact - level), grid))

        for k, side in ((first, -1.0), (last, 1.0)):
            edge = x[k] + side * 0.5 * m[k] / d[k]
            near, far = sorted((x[k], edge))
            total += integral(max(lo, near), min(hi, far), float(d[k]))  # the half cell
            a, b = (lo, min(hi, near)) if side < 0 else (max(lo, far), hi)
            total += integral(a, b, 0.0)
        return total

    # -- results --------------------------------------------------------------------------------
    @classmethod
    def check_result(cls, ds: Any) -> None:
        super().check_result(ds)
        from ...model import is_study

        if not is_study(ds) and "sph1d_gravity" not in ds.attrs:
            raise ResultError("it has no sph1d_gravity attribute (the gravity of its energy)")

    @classmethod
    def error_table(cls, ds: Any) -> str:
        return error_table(ds)

    PLOTTING: ClassVar[str | None] = "sph1d.moving.shallow_water.plotting"


def energy_of(ds: Any) -> np.ndarray:
    """``sum m (u**2 / 2 + g d / 2 + g z)`` at each output time of a result (removed particles left out)."""
    g = float(ds.attrs["sph1d_gravity"])
    m = ds["mass"].values[None, :]
    d, v, z = ds["depth"].values, ds["velocity"].values, ds["bed"].values
    e = m * (0.5 * v * v + g * (0.5 * d + z))
    return np.nansum(e, axis=1)


def error_table(ds: Any) -> str:
    """The table ``sph1d run`` prints for a shallow-water result.

    Per output time: the L1 errors of depth and velocity over the window
    (``integral |q - q_exact| dx`` by the trapezoid rule on the particles), the depth
    error relative to the exact volume ``integral d_exact dx`` (same rule), the mass
    balance ``(M(t) + M_out(t) - M(0)) / M(0)`` with ``M_out`` the volume that left
    through open ends, and the energy change ``(E(t) - E(0)) / E(0)`` (a bore and
    the artificial dissipation remove energy; still water and smooth flows keep it).
    """
    n = _analysis.l1_norms(ds)
    w = n.attrs["window"]
    x, de = ds["x"].values, ds["depth_exact"].values if "depth_exact" in ds else None
    m = ds["mass"].values
    present = np.isfinite(x)
    mass = np.array([m[row].sum() for row in present])
    out = ds["outflow"].values if "outflow" in ds else np.zeros(ds.sizes["time"])
    m0 = float(ds.attrs.get("sph1d_initial_mass", m.sum()))
    e = energy_of(ds)
    e0 = float(ds.attrs.get("sph1d_initial_energy", e[0]))
    fields = [str(name)[3:] for name in n.data_vars]
    head = f"{'time [s]':>10}" + "".join(f" {'L1 ' + f:>12}" for f in fields)
    if de is not None:
        head += f" {'L1 d/V':>10}"
    head += f" {'dM/M':>10} {'dE/E':>10}" + (f" {'outflow':>10}" if "outflow" in ds else "")
    lines = [
        f"L1 errors over [{w[0]:g}, {w[1]:g}] (integral of |q - q_exact| dx; L1 d/V: the depth error over"
        " the exact volume integral d_exact dx); dM/M: (M(t) + outflow - M(0)) / M(0), the mass balance;"
        " dE/E: the energy change since t = 0",
        head,
    ]
    for k in range(ds.sizes["time"]):
        row = f"{float(ds['time'][k]):10.4g}" + "".join(f" {float(n[f'l1_{f}'][k]):12.3e}" for f in fields)
        if de is not None:
            xs, ds_ = x[k][present[k]], de[k][present[k]]
            order = np.argsort(xs)
            xs, ds_ = xs[order], ds_[order]
            inside = (xs >= w[0]) & (xs <= w[1])
            vol = float(np.trapezoid(ds_[inside], xs[inside])) if inside.sum() > 1 else 0.0
            rel = float(n["l1_depth"][k]) / vol if vol > 0 else float("nan")
            row += f" {rel:10.3e}"
        row += f" {(mass[k] + out[k] - m0) / m0:10.1e} {(e[k] - e0) / abs(e0):10.1e}"
        if "outflow" in ds:
            row += f" {out[k]:10.3e}"
        lines.append(row)
    return "\n".join(lines)
