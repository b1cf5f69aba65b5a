"""The moving-particle model: the case sections every moving physics shares, run through the common runner.

:class:`MovingModel` implements :class:`sph1d.model.Model` for any
:class:`~sph1d.moving.physics.MovingPhysics`; a physics becomes a model by a
subclass that names it (``PHYSICS``) and registers it, as
:class:`sph1d.moving.gas.model.GasModel` does for ``[model] name = "gas"``.
The engine's sections:

``[domain]``      left, right (the tube), particles (total), masses
                  ("lattice": scaled so a uniform state's summation density is
                  its nominal density; "nominal": m = rho dx)
``[density]``     summation (eta, tolerance, max_iterations) or continuity (eta)
``[kernel]``      any registered kernel (its shape; h is per particle)
``[boundary.left]``, ``[boundary.right]``  reflecting_wall, periodic, buffer, open
                  (the engine's own registry, :data:`sph1d.moving.boundaries.registry`)
``[integrator]``  leapfrog_kdk or predictor_corrector (cfl, force, dt), leapfrog_individual
                  (cfl, force, bins)
``[output]``      time (list, s); window = [a, b] for the L1 norms

and the physics reads its own (:attr:`MovingPhysics.SECTIONS`). Results
hold the physics' fields (:attr:`MovingPhysics.FIELDS`) on ``(time,
particle)`` with their exact solutions, the positions ``x``, the smoothing
lengths and the masses; their norms are L1 over the window, their study the
L1 orders (:mod:`sph1d.moving.analysis`).

:class:`GenericMovingModel` (``[model] name = "moving"``) is the model of
any physics registered in :data:`sph1d.moving.physics.registry`, chosen by
``[physics] name``: a plugin's physics needs no model of its own.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from .. import integrators as shared_integrators
from .. import kernels
from ..case import Reader
from ..errors import CaseError, SPH1DError
from ..model import Model, Progress, integrator_refusal, register
from ..registry import Registry
from ..restart import Restart
from ..schema import Schema, Section, Table
from . import analysis as _analysis
from . import boundaries as moving_boundaries
from . import density as density_mod
from . import physics as physics_mod
from .engine import ENGINE
from .integrators import MovingIntegrator
from .pairs import KernelTable
from .physics import MovingPhysics
from .state import MovingState
from .system import MARGIN, MovingSystem

#: the most particles a moving-particle case may ask for, far beyond what a 1D study needs (the
#: bundled ones use 1e2 to 1e4 per species); more is refused when the case is read, instead of
#: failing in numpy's allocator when the particles are placed (1e11 asked it for 662 GiB)
MAX_PARTICLES = 10**7


#: the tube's ends and its smallest mean spacing, in metres: positions, h and the masses stay far
#: from overflow and underflow in the sums the forces and the conserved totals take (ends at 1e308
#: printed NaN energies, a tube of length inf failed placing its particles)
TUBE_RANGE = (1e-100, 1e100)

#: the densities the pair forces can divide by: they divide by rho**2 (grad-h SPH, the Maxwell
#: stress, the drag), which a float holds only between about 1e-154 and 1e154
DENSITY_RANGE = (1e-150, 1e150)


def _check_density_range(source: str, physics: MovingPhysics, density: np.ndarray) -> None:
    """Refuse an initial density whose square a float cannot hold (a 0/0 in the first force pass)."""
    lo, hi = DENSITY_RANGE
    d = np.asarray(density, dtype=float)
    if d.size and not (np.all(d >= lo) and np.all(d <= hi)):
        name = type(physics).DENSITY
        raise CaseError(
            f"{source}: the initial {name} ranges over [{d.min():.4g}, {d.max():.4g}]: the pair forces"
            f" divide by its square, which a float holds only for values in [{lo:g}, {hi:g}]; give the"
            " problem in units that bring it into that range"
        )


@attrs.frozen
class MovingModel(Model[tuple[MovingSystem, MovingState]]):
    """A moving-particle case: a tube, particles, a physics, the engine's components, output times."""

    source: str
    title: str
    x_left: float
    x_right: float
    particles: int
    masses: str
    physics: MovingPhysics
    density: density_mod.DensityEstimate
    kernel: kernels.Kernel
    left: Any
    right: Any
    integrator: MovingIntegrator
    times: np.ndarray = attrs.field(eq=False)
    window: tuple[float, float]
    #: ``[domain] geometry``: "planar", or "cylindrical" / "spherical" (x is then the radius)
    geometry: str = "planar"

    #: the physics (a subclass names its own)
    PHYSICS: ClassVar[type[MovingPhysics]] = MovingPhysics
    #: the order of the case sections (None: the engine's around the physics')
    ORDER: ClassVar[tuple[str, ...] | None] = None
    #: the engine's sections of a case (:mod:`sph1d.schema`): the document is written from them
    #: and the physics' own, the component sections read with ``SCHEMA.read``
    SCHEMA: ClassVar[Schema] = Schema(
        (
            Table(
                "domain",
                {
                    "left": "x_left",
                    "right": "x_right",
                    "particles": "particles",
                    "masses": "masses",
                    "geometry": "geometry",
                },
                defaults={"geometry": "planar"},
            ),
            Section("density", density_mod.registry, default="summation"),
            Section("kernel", kernels.registry, skip=("h",)),
            Section("boundary.left", moving_boundaries.registry, "left", engine=ENGINE, kind="boundary"),
            Section("boundary.right", moving_boundaries.registry, "right", engine=ENGINE, kind="boundary"),
            Section("integrator", shared_integrators.registry, engine=ENGINE),
            Table("output", {"time": "times", "window": "window"}),
        )
    )
    ENGINE_COMPONENTS: ClassVar[dict[str, tuple[Registry[Any], tuple[str, ...]]]] = SCHEMA.registries()
    COMPONENTS: ClassVar[Mapping[str, tuple[Registry[Any], tuple[str, ...]]]] = ENGINE_COMPONENTS

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "SCHEMA" in vars(cls) and "ENGINE_COMPONENTS" not in vars(cls):  # a subclass's own sections
            cls.ENGINE_COMPONENTS = cls.SCHEMA.registries()
        # --set SECTION.name=OTHER drops the parameters OTHER does not take, for engine and physics
        cls.COMPONENTS = {**cls.ENGINE_COMPONENTS, **cls.PHYSICS.COMPONENTS}

    @classmethod
    def sections(cls, physics: type[MovingPhysics] | None = None) -> tuple[str, ...]:
        """The top-level keys of a case, in the order of the resolved document.

        ``physics``: the case's physics class (default :attr:`PHYSICS`), whose sections sit
        between the domain and the engine's.
        """
        if cls.ORDER is not None:
            return cls.ORDER
        keys = tuple(dict.fromkeys(item.key.partition(".")[0] for item in cls.SCHEMA.items))
        at = keys.index("domain") + 1 if "domain" in keys else 0
        return ("title", "description", "model", *keys[:at], *(physics or cls.PHYSICS).SECTIONS, *keys[at:])

    @classmethod
    def physics_class(cls, rd: Reader, doc: Mapping[str, Any]) -> type[MovingPhysics]:
        """The physics class a case document is read with: :attr:`PHYSICS` (a subclass names its own)."""
        return cls.PHYSICS

    # -- reading ------------------------------------------------------------
    @classmethod
    def from_document(cls, doc: Mapping[str, Any], source: str) -> MovingModel:
        rd = Reader(source)
        physics_cls = cls.physics_class(rd, doc)
        title, _ = rd.heading(doc, list(cls.sections(physics_cls)))

        dom = rd.table(doc, "domain")
        rd.only("[domain]", dom, ["left", "right", "particles", "masses", "geometry"])
        a = rd.number("[domain]", dom, "left", positive=False)
        b = rd.number("[domain]", dom, "right", positive=False)
        if not b > a:
            raise rd.fail(f"[domain] right = {b!r}", f"must exceed left = {a!r}")
        n = rd.integer("[domain]", dom, "particles", minimum=8, maximum=MAX_PARTICLES)
        lo, hi = TUBE_RANGE
        if max(abs(a), abs(b)) > hi or not (b - a) / n >= lo:
            raise rd.fail(
                f"[domain] left = {a!r}, right = {b!r}, particles = {n!r}",
                f"the ends must lie within +-{hi:g} m and the mean spacing (right - left) / particles"
                f" be at least {lo:g} m (lengths are in metres); give the problem in units that bring"
                " the tube near 1",
            )
        masses = dom.get("masses", "lattice")
        if masses not in ("lattice", "nominal"):
            raise rd.fail(f"[domain] masses = {masses!r}", "expected 'lattice' or 'nominal'")

        physics = physics_cls.from_document(rd, doc, a, b)
        read = cls.SCHEMA.read
        dens = read(rd, doc, "density")
        kern = read(rd, doc, "kernel", h=dens.eta * (b - a) / n)
        if kern.support * dens.eta <= 1.0:
            raise rd.fail(
                f"[density] eta = {dens.eta!r}",
                f"the {type(kern).registered_name} kernel's support ({kern.support:g} h = "
                f"{kern.support * dens.eta:g} dx) reaches no neighbour; use eta > {1.0 / kern.support:g}"
                " (1.2 is usual)",
            )
        if kern.support * dens.eta > n:  # a kernel wider than the tube: every sum over all images of all
            raise rd.fail(  # particles (and a lattice calibration over as many), a run that never ends
                f"[density] eta = {dens.eta!r}",
                f"the {type(kern).registered_name} kernel's support ({kern.support:g} h = "
                f"{kern.support * dens.eta:g} dx) is wider than the tube of {n} particles; use eta <="
                f" {n / kern.support:g} (1.2 is usual)",
            )

        if (why := physics.density_refusal(dens)) is not None:
            raise rd.fail(f"[density] eta = {dens.eta!r}", why)

        bnd = rd.table(doc, "boundary")
        rd.only("[boundary]", bnd, ["left", "right"])
        sides = {side: read(rd, doc, f"boundary.{side}") for side in ("left", "right")}
        periodic = [sides[s].periodic for s in ("left", "right")]
        if periodic[0] != periodic[1]:
            raise rd.fail("[boundary]", "periodic must be used at both ends or at neither")
        physics.check_domain(rd, a, b, periodic[0])
        for side, bc in sides.items():
            if (why := physics.boundary_refusal(bc)) is not None:
                raise rd.fail(f"[boundary.{side}] name = {getattr(type(bc), 'registered_name', '?')!r}", why)
        geometry = dom.get("geometry", "planar")
        if geometry != "planar":
            physics = cls.curvilinear(rd, physics, geometry, a, sides)
        elif (why := physics.geometry_refusal(geometry)) is not None:  # a problem posed off the plane only
            raise rd.fail("[domain] geometry = 'planar' (the default)", why)

        integ = read(rd, doc, "integrator")

        out = rd.table(doc, "output")
        rd.only("[output]", out, ["time", "window"])
        times = rd.times("[output]", out, "time")
        window = out.get("window", list(physics.default_window(a, b)))
        if (
            not isinstance(window, list)
            or len(window) != 2
            or not all(isinstance(w, int | float) and not isinstance(w, bool) for w in window)
            or not a <= window[0] < window[1] <= b
        ):
            raise rd.fail(
                f"[output] window = {window!r}", f"expected [lo, hi] with {a:g} <= lo < hi <= {b:g}"
            )
        spacing = (b - a) / n
        if window[1] - window[0] < 2.0 * spacing:  # the trapezoid rule needs two particles inside
            raise rd.fail(
                f"[output] window = {window!r}",
                f"narrower than two mean spacings ({2.0 * spacing:.4g} m: {n} particles on [{a:g},"
                f" {b:g}]): the trapezoid rule takes an L1 error over the particles inside, and over fewer"
                " than two it is zero; widen the window or use more particles",
            )
        # the exact solution holds until the first wave reaches an end (less a kernel reach)
        reach = 2.0 * kern.support * dens.eta * (b - a) / n
        try:
            t_valid = physics.valid_until(a, b, reach)
        except SPH1DError:
            raise
        except (ArithmeticError, ValueError, RuntimeError) as exc:  # e.g. a Riemann solve of 1e308
            raise rd.fail(
                "[problem]",
                f"its exact solution cannot be computed for these values ({type(exc).__name__}: {exc});"
                " give them in units that bring them near 1",
            ) from None
        if not t_valid > 0:  # the waves start within a kernel reach of an end (or no number came out)
            raise rd.fail(
                f"[output] time = {times.tolist()!r}",
                f"the initial jump lies within the kernels' reach ({reach:.4g} = 2 x support x eta x the"
                f" mean spacing) of an end of the tube [{a:g}, {b:g}], or its waves have no finite speed:"
                " the exact solution of an unbounded tube never applies (move the jump away from the"
                " ends, use more particles or a smaller eta)",
            )
        if times[-1] > t_valid:
            raise rd.fail(
                f"[output] time = {times.tolist()!r}",
                f"the fastest wave reaches an end of the tube at t = {t_valid:.4g}; after that the exact"
                " solution no longer applies (shorten the times or lengthen the tube)",
            )
        physics.check_output(rd, times, (float(window[0]), float(window[1])), a, b, reach)
        return cls(
            source, title, a, b, n, masses, physics, dens, kern, sides["left"], sides["right"], integ, times,
            (float(window[0]), float(window[1])), geometry,
        )  # fmt: skip

    @classmethod
    def curvilinear(
        cls, rd: Reader, physics: MovingPhysics, geometry: Any, left: float, sides: Mapping[str, Any]
    ) -> MovingPhysics:
        """The physics in ``[domain] geometry`` (cylindrical or spherical), or the reason it cannot be.

        The tube is then ``0 <= r <= right``: its left end is the centre, a reflecting wall (the
        mirror images across r = 0 are the particles on the other side of the axis or centre, so no
        particle crosses it), and neither end may be a buffer (its frozen particles have no radius).
        """
        where = f"[domain] geometry = {geometry!r}"
        if not isinstance(geometry, str) or geometry not in physics_mod.GEOMETRIES:
            raise rd.fail(where, f"expected one of {', '.join(map(repr, physics_mod.GEOMETRIES))}")
        why = physics.geometry_refusal(geometry)
        if why is not None:
            raise rd.fail(where, why)
        if left != 0.0:
            raise rd.fail(
                f"[domain] left = {left!r}",
                f"a {geometry} tube starts at the centre: left = 0 (x is the radius)",
            )
        for side, end in sides.items():
            name = getattr(type(end), "registered_name", type(end).__name__)
            if side == "left" and not isinstance(end, moving_boundaries.ReflectingWall):
                raise rd.fail(
                    f"[boundary.left] name = {name!r}",
                    f"the centre of a {geometry} geometry is a reflecting wall (the particles' mirror"
                    " images across r = 0, so none crosses it): use 'reflecting_wall'",
                )
            if isinstance(end, moving_boundaries.Buffer):
                raise rd.fail(
                    f"[boundary.{side}] name = {name!r}",
                    f"buffer particles have no radius in a {geometry} geometry; use 'reflecting_wall' or"
                    " 'open'",
                )
        return physics.in_geometry(geometry)

    # -- provenance ---------------------------------------------------------
    def document(self) -> dict[str, Any]:
        """The fully resolved case (every component parameter), re-runnable as is."""
        doc = {
            "title": self.title,
            "model": {"name": type(self).registered_name},
            **self.SCHEMA.document(self),
            **self.physics.document(),
        }
        order = self.sections(type(self.physics))
        return {k: doc[k] for k in sorted(doc, key=lambda k: order.index(k) if k in order else len(order))}

    def components(self) -> dict[str, Any]:
        """Each component by its role, in the order of the sections, for provenance attributes."""
        roles = {**self.physics.components(), **self.SCHEMA.components(self)}
        order = self.sections(type(self.physics))

        def rank(role: str) -> int:
            section = role if role in order else role.partition("_")[0]
            return order.index(section) if section in order else len(order)

        return {k: roles[k] for k in sorted(roles, key=rank)}

    # -- set-up -------------------------------------------------------------
    def mass_factor(self) -> float:
        """``xi / eta`` for ``masses = "lattice"`` (see :func:`density.lattice_ratio`), else 1."""
        if self.masses == "nominal":
            return 1.0
        eta = self.density.eta
        return density_mod.lattice_ratio(KernelTable(self.kernel), eta) / eta

    def masses_of(self, placement: Any) -> np.ndarray:
        """The particle masses of a placement, calibrated for ``masses = "lattice"``."""
        return placement.m * self.mass_factor()

    def setup(self) -> tuple[MovingSystem, MovingState]:
        """The assembled system and the initial state (density and h from the kernel sum)."""
        a, b = self.x_left, self.x_right
        place = self.physics.place(a, b, self.particles)
        x, m = place.x, self.masses_of(place)
        init = self.physics.initial(x, a, b)
        v, evolved = init.v, init.evolved
        h0 = self.density.eta * m / init.density
        system = MovingSystem(self.physics, self.kernel, self.density, self.left, self.right, a, b, m)
        system.set_frozen(x, v, evolved, h0)
        # the initial density is the kernel sum, whichever estimate advances it afterwards
        summation = density_mod.SummationDensity(eta=self.density.eta, tolerance=1e-12)
        probe = attrs.evolve(system, density=summation) if self.density.evolves else system
        if probe is not system:
            probe.frozen, probe.frozen_state = system.frozen, dict(system.frozen_state or {})
        _check_density_range(self.source, self.physics, init.density)
        ev = probe.evaluate(x, v, evolved, h0)
        system.h_hint = ev.h
        start = {k: np.asarray(f, dtype=float) for k, f in evolved.items()}
        state = MovingState(0.0, 0, x, np.asarray(v, dtype=float), start, ev.rho, ev.h)
        return system, state

    # -- running ------------------------------------------------------------
    def prepare(self) -> tuple[MovingSystem, MovingState]:
        """Set up, and let the integrator refuse what it cannot advance (before anything runs)."""
        system, state = self.setup()
        self.integrator.check(system, state, self.times)
        return system, state

    def simulate(
        self,
        progress: Progress | None = None,
        prepared: tuple[MovingSystem, MovingState] | None = None,
        restart: Restart | None = None,
    ) -> Iterator[tuple[float, dict[str, np.ndarray]]]:
        """Set up (unless ``prepared``), then yield ``(t, fields)`` at each output time.

        ``restart``: a :class:`sph1d.restart.Restart`, handed to the integrator (which records
        its state at each output time, and continues from ``restart.start`` if given).
        """
        system, state = self.setup() if prepared is None else prepared
        extra = {} if restart is None else {"restart": restart}
        for t, s in self.integrator.solve(system, state, self.times, progress, **extra):
            fields = self.output(s)
            if system.ids is not None:  # some particles left through an open end
                fields["particle_id"] = system.ids.copy()
            if system.left.removes or system.right.removes:
                fields["outflow"] = np.array(system.outflow)
            yield t, fields

    def restart_refusal(self) -> str | None:
        """None when the integrator saves its state (both built-in ones do).

        With an open end the saved state holds the particles still in the tube and the outflow
        (:meth:`MovingIntegrator._checkpoint <sph1d.moving.integrators.MovingIntegrator._checkpoint>`).
        """
        return integrator_refusal(self.integrator)

    def output(self, s: MovingState) -> dict[str, np.ndarray]:
        """The result fields of a state: positions, the physics' fields, smoothing lengths."""
        return {
            "x": s.x,
            **self.physics.output_at(s.x, s.rho, s.v, s.evolved),
            "smoothing_length": s.h,
        }

    def to_dataset(self, times: np.ndarray, states: list[dict[str, np.ndarray]]) -> Any:
        """Fields on (time, particle), each with its exact solution sampled at the particle positions."""
        import xarray as xr

        physics = self.physics
        a, b = self.x_left, self.x_right
        times = np.asarray(times, dtype=float)
        n = self.particles

        def stacked(name: str) -> np.ndarray:
            """A field on (time, particle); the slots of particles removed through an open end are NaN."""
            rows = np.full((times.size, n), np.nan)
            for k, s in enumerate(states):
                ids = s.get("particle_id")
                rows[k, slice(None) if ids is None else ids] = s[name]
            return rows

        x = stacked("x")
        data: dict[str, Any] = {}
        place = physics.place(a, b, n)
        found = [
            physics.exact(x[k], float(t), a, b, **self.exact_keywords(x[k], place.x))
            for k, t in enumerate(times)
        ]
        exact = [e for e in found if e is not None]
        for name, field in physics.FIELDS.items():
            values = stacked(name)
            data[name] = (
                ("time", "particle"), values, {"units": field.units, "long_name": f"{field.long_name} (SPH)"},
            )  # fmt: skip
            if len(exact) == len(found) and all(name in e for e in exact):
                ex = np.array([e[name] for e in exact]).reshape(times.size, n)
                data[f"{name}_exact"] = (
                    ("time", "particle"), ex,
                    {"units": field.units, "long_name": f"{field.long_name} (exact solution)"},
                )  # fmt: skip
        h = stacked("smoothing_length")
        data["smoothing_length"] = (("time", "particle"), h, {"units": "m", "long_name": "smoothing length"})
        if states and "outflow" in states[0]:
            data["outflow"] = (
                ("time",), np.array([float(s["outflow"]) for s in states]),
                {"units": "kg m-2", "long_name": "mass removed through open ends since t = 0"},
            )  # fmt: skip
        m = self.masses_of(place)
        data["mass"] = (("particle",), m, {"units": "kg m-2", "long_name": "particle mass"})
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
                "sph1d_model": type(self).registered_name,
                "sph1d_variable": physics.DENSITY,
                "sph1d_value_scale": 1.0,
                "sph1d_value_scale_name": "1",
                "sph1d_particles": n,
                "sph1d_left": a,
                "sph1d_right": b,
                "sph1d_window": [float(w) for w in self.window],
                "sph1d_periodic": int(bool(self.left.periodic and self.right.periodic)),
                "sph1d_search_margin": MARGIN,
                # masses = "lattice": each particle carries this fraction of its nominal mass, so
                # that a uniform state sums to its nominal density (1 for "nominal")
                "sph1d_mass_factor": self.mass_factor(),
            }
        )
        if self.geometry != "planar":
            ds.attrs["sph1d_geometry"] = self.geometry
        # the totals at t = 0, so conservation is measured from the start whatever times were asked
        init = physics.initial(place.x, a, b)
        fields0 = physics.output_at(place.x, init.density, init.v, init.evolved)
        ds.attrs["sph1d_initial_momentum"] = float(np.sum(m * init.v))
        for name, per_particle in physics.totals(m, fields0).items():
            ds.attrs[f"sph1d_initial_{name}"] = float(np.sum(per_particle))
        return ds

    def exact_keywords(self, x: np.ndarray, x0: np.ndarray) -> dict[str, np.ndarray]:
        """What :meth:`MovingPhysics.exact` declared it takes (:attr:`MovingPhysics.EXACT_KEYWORDS`).

        For the result's columns (one per particle identity): ``ids`` their identities
        ``0 .. n - 1`` and ``x0`` the initial positions ``x0`` of the placement (NaN where
        ``x`` is: a particle no longer in the tube).
        """
        wanted = type(self.physics).EXACT_KEYWORDS
        values = {"ids": np.arange(x.size), "x0": np.where(np.isnan(x), np.nan, x0)}
        return {k: v for k, v in values.items() if k in wanted}

    # -- results: the model interface (the defaults read _analysis and PLOTTING) ---
    analysis: ClassVar[Any] = _analysis
    PLOTTING: ClassVar[str | None] = "sph1d.moving.plotting"

    @classmethod
    def check_result(cls, ds: Any) -> None:
        """The variables the moving-particle analysis reads, for a run or a study; one line if wrong."""
        _analysis.check_result(ds, cls.PHYSICS)


@register("moving")
@attrs.frozen
class GenericMovingModel(MovingModel):
    """Any registered moving-particle physics, chosen by ``[physics] name`` (a plugin's needs no model).

    The physics class comes from :data:`sph1d.moving.physics.registry` (entry-point group
    ``sph1d.moving_physics``); the case's other sections are the engine's
    (:class:`MovingModel`). Results record the physics' name in ``sph1d_physics``, from
    which their analysis finds its fields again.
    """

    ENGINE_COMPONENTS: ClassVar[dict[str, tuple[Registry[Any], tuple[str, ...]]]] = {
        **MovingModel.ENGINE_COMPONENTS,
        "physics": (physics_mod.registry, ()),
    }

    @classmethod
    def sections(cls, physics: type[MovingPhysics] | None = None) -> tuple[str, ...]:
        """The engine's sections around the physics', ``[physics]`` always among them (it names it)."""
        keys = super().sections(physics)
        if "physics" in keys:
            return keys
        at = keys.index("domain") + 1
        return (*keys[:at], "physics", *keys[at:])

    @classmethod
    def component_sections(
        cls, doc: Mapping[str, Any]
    ) -> Mapping[str, tuple[Registry[Any], tuple[str, ...]]]:
        """The engine's component sections and those of the physics ``[physics] name`` chooses."""
        table = doc.get("physics")
        name = table.get("name") if isinstance(table, Mapping) else None
        if not isinstance(name, str) or name not in physics_mod.registry:
            return cls.COMPONENTS  # reading the case reports it
        return {**cls.COMPONENTS, **physics_mod.registry.get(name).COMPONENTS}

    @classmethod
    def physics_class(cls, rd: Reader, doc: Mapping[str, Any]) -> type[MovingPhysics]:
        """The class registered as ``[physics] name``; a missing or unknown name lists the registered ones."""
        table = rd.table(doc, "physics")
        name = table.get("name")
        registry = physics_mod.registry
        if name is None:
            known = ", ".join(registry.names()) or "(none)"
            raise rd.fail("[physics]", f"missing key 'name'; registered: {known}")
        if not isinstance(name, str):
            raise rd.fail(f"[physics] name = {name!r}", "expected a string naming a moving physics")
        try:
            return registry.get(name)
        except SPH1DError as exc:
            raise rd.fail(f"[physics] name = {name!r}", str(exc)) from None

    def document(self) -> dict[str, Any]:
        """The engine's resolved case, with ``[physics] name`` first in its section."""
        doc = super().document()
        section = {"name": type(self.physics).registered_name, **doc.get("physics", {})}
        doc["physics"] = section
        order = self.sections(type(self.physics))
        return {k: doc[k] for k in sorted(doc, key=lambda k: order.index(k) if k in order else len(order))}

    def components(self) -> dict[str, Any]:
        """The engine's components, and the physics itself as ``physics`` (its name and parameters)."""
        # [physics] follows [domain], so it leads the components (whose order follows the sections)
        return {"physics": self.physics, **super().components()}

    def to_dataset(self, times: np.ndarray, states: list[dict[str, np.ndarray]]) -> Any:
        """The engine's result, with the physics' registered name in ``sph1d_physics``."""
        ds = super().to_dataset(times, states)
        ds.attrs["sph1d_physics"] = type(self.physics).registered_name
        return ds

    @classmethod
    def check_result(cls, ds: Any) -> None:
        """The engine's checks, against the fields of the physics named in ``sph1d_physics``."""
        from ..model import is_study

        _analysis.check_result(ds, None if is_study(ds) else _analysis.physics_of(ds))
