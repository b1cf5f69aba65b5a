"""The ``gas`` model of the case files: Lagrangian SPH gas dynamics through the common runner.

Registered as ``[model] name = "gas"`` in :data:`sph1d.model.registry`, so
``sph1d run sod`` goes through the same :func:`sph1d.run`, results and
command line as the fixed-particle cases. Sections:

``[domain]``      left, right (the tube), particles (total), masses
                  ("lattice": scaled so a uniform state's summation density is
                  its nominal density; "nominal": m = rho dx)
``[problem]``     initial conditions with an exact solution (riemann, acoustic_wave)
``[eos]``         equation of state (ideal_gas, tait)
``[density]``     summation (eta, tolerance, max_iterations) or continuity (eta)
``[kernel]``      any registered kernel (its shape; h is per particle)
``[viscosity]``   signal_velocity (alpha, beta) or none
``[conductivity]`` price (alpha_u) or none
``[boundary.left]``, ``[boundary.right]``  reflecting_wall, gas_periodic, buffer
``[integrator]``  leapfrog_kdk or predictor_corrector (cfl, force, dt)
``[output]``      time (list, s); window = [a, b] for the L1 norms
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from .. import boundaries as shared_boundaries
from .. import integrators as shared_integrators
from .. import kernels
from ..case import Reader, component_table, for_engine
from ..model import Model, register
from . import analysis as _analysis
from . import density as density_mod
from .gas import eos as eos_mod
from .gas import forces, problems
from .integrators import GasIntegrator, GasState
from .pairs import KernelTable
from .system import MARGIN, GasSystem

#: the fields of a result, with units and long names
FIELDS: dict[str, tuple[str, str]] = {
    "density": ("kg m-3", "density"),
    "velocity": ("m s-1", "velocity"),
    "pressure": ("Pa", "pressure"),
    "internal_energy": ("J kg-1", "specific internal energy"),
}


@register("gas")
@attrs.frozen
class GasCase(Model):
    """A Lagrangian gas-dynamics case: moving particles, an equation of state, an exact solution."""

    source: str
    title: str
    x_left: float
    x_right: float
    particles: int
    masses: str
    problem: problems.Problem
    eos: eos_mod.Eos
    density: density_mod.DensityEstimate
    kernel: kernels.Kernel
    viscosity: forces.Viscosity
    conductivity: forces.Conductivity
    left: Any
    right: Any
    integrator: GasIntegrator
    times: np.ndarray = attrs.field(eq=False)
    window: tuple[float, float]

    SECTIONS: ClassVar[list[str]] = [
        "title", "description", "model", "domain", "problem", "eos", "density", "kernel", "viscosity",
        "conductivity", "boundary", "integrator", "output",
    ]  # fmt: skip

    # -- reading ------------------------------------------------------------
    @classmethod
    def from_document(cls, doc: Mapping[str, Any], source: str) -> GasCase:
        rd = Reader(source)
        title, _ = rd.heading(doc, cls.SECTIONS)

        dom = rd.table(doc, "domain")
        rd.only("[domain]", dom, ["left", "right", "particles", "masses"])
        a = rd.number("[domain]", dom, "left", positive=False)
        b = rd.number("[domain]", dom, "right", positive=False)
        if not b > a:
            raise rd.fail(f"[domain] right = {b!r}", f"must exceed left = {a!r}")
        n = rd.integer("[domain]", dom, "particles", minimum=8)
        masses = dom.get("masses", "lattice")
        if masses not in ("lattice", "nominal"):
            raise rd.fail(f"[domain] masses = {masses!r}", "expected 'lattice' or 'nominal'")

        eos = rd.component("[eos]", rd.table(doc, "eos"), eos_mod.registry)
        prob = rd.component("[problem]", rd.table(doc, "problem"), problems.registry)
        prob.check(eos, a, b, "[problem]")
        dens = rd.component("[density]", rd.table(doc, "density", required=False) or {"name": "summation"},
                            density_mod.registry)  # fmt: skip
        kern = rd.component("[kernel]", rd.table(doc, "kernel"), kernels.registry, h=dens.eta * (b - a) / n)
        if kern.support * dens.eta <= 1.0:
            raise rd.fail(
                f"[density] eta = {dens.eta!r}",
                f"the {type(kern).registered_name} kernel's support ({kern.support:g} h = "
                f"{kern.support * dens.eta:g} dx) reaches no neighbour; use eta > {1.0 / kern.support:g}"
                " (1.2 is usual)",
            )
        visc = rd.component(
            "[viscosity]", rd.table(doc, "viscosity", required=False) or {"name": "signal_velocity"},
            forces.viscosities,
        )  # fmt: skip
        cond = rd.component(
            "[conductivity]", rd.table(doc, "conductivity", required=False) or {"name": "none"},
            forces.conductivities,
        )  # fmt: skip

        bnd = rd.table(doc, "boundary")
        rd.only("[boundary]", bnd, ["left", "right"])
        sides = {}
        for side in ("left", "right"):
            t = bnd.get(side)
            if not isinstance(t, dict):
                raise rd.fail(f"[boundary.{side}]", "missing section (a table with a 'name')")
            sides[side] = for_engine(rd, f"[boundary.{side}]", t, shared_boundaries.registry, "moving")
        periodic = [sides[s].periodic for s in ("left", "right")]
        if periodic[0] != periodic[1]:
            raise rd.fail("[boundary]", "gas_periodic must be used at both ends or at neither")
        if prob.needs_periodic and not periodic[0]:
            raise rd.fail(
                f"[problem] name = {type(prob).registered_name!r}",
                "needs gas_periodic boundaries at both ends",
            )
        if prob.forbids_periodic and periodic[0]:
            raise rd.fail(
                f"[problem] name = {type(prob).registered_name!r}",
                "cannot be periodic (its two states would meet again at the ends); use reflecting_wall or"
                " buffer",
            )

        integ = for_engine(
            rd, "[integrator]", rd.table(doc, "integrator"), shared_integrators.registry, "moving"
        )

        out = rd.table(doc, "output")
        rd.only("[output]", out, ["time", "window"])
        times = rd.times("[output]", out, "time")
        window = out.get("window", list(prob.default_window(a, b)))
        if (
            not isinstance(window, list)
            or len(window) != 2
            or not all(isinstance(w, int | float) and not isinstance(w, bool) for w in window)
            or not a <= window[0] < window[1] <= b
        ):
            raise rd.fail(
                f"[output] window = {window!r}", f"expected [lo, hi] with {a:g} <= lo < hi <= {b:g}"
            )
        # the exact solution holds until the first wave reaches an end (less a kernel reach)
        reach = 2.0 * kern.support * dens.eta * (b - a) / n
        t_valid = prob.valid_until(a, b, eos, reach)
        if times[-1] > t_valid:
            raise rd.fail(
                f"[output] time = {times.tolist()!r}",
                f"the fastest wave reaches an end of the tube at t = {t_valid:.4g}; after that the exact"
                " solution no longer applies (shorten the times or lengthen the tube)",
            )
        return cls(
            source, title, a, b, n, masses, prob, eos, dens, kern, visc, cond, sides["left"], sides["right"],
            integ, times, (float(window[0]), float(window[1])),
        )  # fmt: skip

    # -- provenance ---------------------------------------------------------
    def document(self) -> dict[str, Any]:
        """The fully resolved case (every component parameter), re-runnable as is."""

        def table(c: Any, **kw: Any) -> dict[str, Any]:
            return {k: v for k, v in component_table(c, **kw).items() if v is not None}

        return {
            "title": self.title,
            "model": {"name": "gas"},
            "domain": {
                "left": self.x_left,
                "right": self.x_right,
                "particles": self.particles,
                "masses": self.masses,
            },
            "problem": table(self.problem),
            "eos": table(self.eos),
            "density": table(self.density),
            "kernel": table(self.kernel, skip=("h",)),
            "viscosity": table(self.viscosity),
            "conductivity": table(self.conductivity),
            "boundary": {"left": table(self.left), "right": table(self.right)},
            "integrator": table(self.integrator),
            "output": {"time": [float(t) for t in self.times], "window": list(self.window)},
        }

    def components(self) -> dict[str, Any]:
        """Each component by its role, for provenance attributes."""
        return {
            "problem": self.problem,
            "eos": self.eos,
            "density": self.density,
            "kernel": self.kernel,
            "viscosity": self.viscosity,
            "conductivity": self.conductivity,
            "boundary_left": self.left,
            "boundary_right": self.right,
            "integrator": self.integrator,
        }

    # -- set-up -------------------------------------------------------------
    def mass_factor(self) -> float:
        """``xi / eta`` for ``masses = "lattice"`` (see :func:`density.lattice_ratio`), else 1."""
        if self.masses == "nominal":
            return 1.0
        eta = self.density.eta
        return density_mod.lattice_ratio(KernelTable(self.kernel), eta) / eta

    def setup(self) -> tuple[GasSystem, GasState]:
        """The assembled system and the initial state (density and h from the kernel sum)."""
        a, b = self.x_left, self.x_right
        place = self.problem.place(a, b, self.particles)
        x, m = place.x, place.m * self.mass_factor()
        v, u = self.problem.initial(x, self.eos, a, b)
        rho_nom = self.problem.exact(x, 0.0, self.eos, a, b)["density"]
        h0 = self.density.eta * m / rho_nom
        system = GasSystem(
            self.kernel,
            self.eos,
            self.density,
            self.viscosity,
            self.conductivity,
            self.left,
            self.right,
            a,
            b,
            m,
        )
        system.set_frozen(x, v, u, h0)
        # the initial density is the kernel sum, whichever estimate advances it afterwards
        summation = density_mod.SummationDensity(eta=self.density.eta, tolerance=1e-12)
        probe = attrs.evolve(system, density=summation) if self.density.evolves else system
        if probe is not system:
            probe.frozen, probe.frozen_state = system.frozen, dict(system.frozen_state or {})
        ev = probe.evaluate(x, v, u, h0)
        state = GasState(0.0, 0, x, np.asarray(v, dtype=float), np.asarray(u, dtype=float), ev.rho, ev.h)
        return system, state

    # -- running ------------------------------------------------------------
    def simulate(self, progress: Any = None) -> Iterator[tuple[float, dict[str, np.ndarray]]]:
        """Set up, then yield ``(t, fields)`` at each output time."""
        system, state = self.setup()
        for t, s in self.integrator.solve(system, state, self.times, progress):
            yield t, self._fields(s)

    def _fields(self, s: GasState) -> dict[str, np.ndarray]:
        return {
            "x": s.x,
            "density": s.rho,
            "velocity": s.v,
            "pressure": self.eos.pressure(s.rho, s.u),
            "internal_energy": s.u,
            "smoothing_length": s.h,
        }

    def to_dataset(self, times: np.ndarray, states: list[dict[str, np.ndarray]]) -> Any:
        """Fields on (time, particle), each with its exact solution sampled at the particle positions."""
        import xarray as xr

        times = np.asarray(times, dtype=float)
        n = self.particles
        x = np.array([s["x"] for s in states]).reshape(times.size, n)
        data: dict[str, Any] = {}
        exact = [
            self.problem.exact(x[k], float(t), self.eos, self.x_left, self.x_right)
            for k, t in enumerate(times)
        ]
        for name, (units, long) in FIELDS.items():
            values = np.array([s[name] for s in states]).reshape(times.size, n)
            data[name] = (("time", "particle"), values, {"units": units, "long_name": f"{long} (SPH)"})
            ex = np.array([e[name] for e in exact]).reshape(times.size, n)
            data[f"{name}_exact"] = (
                ("time", "particle"), ex, {"units": units, "long_name": f"{long} (exact solution)"},
            )  # fmt: skip
        h = np.array([s["smoothing_length"] for s in states]).reshape(times.size, n)
        data["smoothing_length"] = (("time", "particle"), h, {"units": "m", "long_name": "smoothing length"})
        place = self.problem.place(self.x_left, self.x_right, n)
        m = place.m * self.mass_factor()
        data["mass"] = (("particle",), m, {"units": "kg m-2", "long_name": "particle mass"})
        # the totals at t = 0, so conservation is measured from the start whatever times were asked
        v0, u0 = self.problem.initial(place.x, self.eos, self.x_left, self.x_right)
        coords = {
            "time": ("time", times, {"units": "s", "long_name": "simulation time", "axis": "T"}),
            "particle": (
                "particle",
                np.arange(n),
                {"long_name": "particle index", "cf_role": "trajectory_id"},
            ),
            "x": (("time", "particle"), x, {"units": "m", "long_name": "particle position", "axis": "X"}),
        }
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update(
            {
                "sph1d_model": "gas",
                "sph1d_variable": "density",
                "sph1d_value_scale": 1.0,
                "sph1d_value_scale_name": "1",
                "sph1d_particles": n,
                "sph1d_left": self.x_left,
                "sph1d_right": self.x_right,
                "sph1d_window": [float(w) for w in self.window],
                "sph1d_periodic": int(bool(self.left.periodic and self.right.periodic)),
                "sph1d_search_margin": MARGIN,
                "sph1d_initial_momentum": float(np.sum(m * v0)),
                "sph1d_initial_energy": float(np.sum(m * (0.5 * v0 * v0 + u0))),
            }
        )
        return ds

    # -- results: the model interface ------------------------------------------
    analysis: ClassVar[Any] = _analysis

    @classmethod
    def error_table(cls, ds: Any) -> str:
        """L1 errors over the window at each output time, and the conservation totals."""
        return _analysis.error_table(ds)

    @classmethod
    def norms(cls, ds: Any) -> Any:
        return _analysis.l1_norms(ds)

    @classmethod
    def figure(cls, ds: Any, **kwargs: Any) -> Any:
        from .plotting import gas_profile_figure

        return gas_profile_figure(ds, **kwargs)

    @classmethod
    def study(cls, runs: Any) -> Any:
        return _analysis.study(runs)

    @classmethod
    def study_table(cls, study: Any) -> str:
        return _analysis.convergence_table(study)

    @classmethod
    def study_figure(cls, study: Any, **kwargs: Any) -> Any:
        from .plotting import gas_convergence_figure

        return gas_convergence_figure(study, **kwargs)
