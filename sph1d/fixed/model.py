"""The fixed-particle model: any 1D PDE on particles that do not move, through the system interface.

A fixed-particle case names a physics (:mod:`sph1d.fixed.physics`), a
kernel, a Laplacian with its correction, a boundary treatment at each end,
and an integrator. Every SPH sum is a sparse matrix over real and ghost
particles built once (:mod:`sph1d.fixed.assembly`), so the system the
integrator sees is ``dv/dt = A v + b`` for a linear physics.

Sections: ``[domain]`` (depth, particles, smoothing_ratio), ``[physics]``,
``[kernel]``, ``[laplacian]`` (name, correction), ``[boundary.bottom]``,
``[boundary.top]``, ``[integrator]``, ``[output]`` (t_star or time).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from .. import integrators, kernels
from ..case import Reader, component_table, for_engine
from ..errors import CaseError, SPH1DError
from ..model import Model, register
from ..registry import Registry
from . import analysis as _analysis
from . import boundaries, corrections, laplacians, physics

#: Most particles a fixed-particle case accepts. Each particle costs about a kilobyte (its
#: neighbour pairs, the sparse operator, the output rows), and an explicit run needs
#: (N / 25)**2 times the reference case's steps, so 1e8 is already far beyond one machine.
MAX_PARTICLES = 10**8
#: Smallest and largest smoothing length in metres: W'' divides by h**3, which must stay a
#: normal float (h**3 between about 1e-308 and 1e308).
H_RANGE = (1e-100, 1e100)


@register("fixed")
@attrs.frozen
class FixedModel(Model):
    """A fixed-particle diffusion case: ``dv/dt = kappa v_yy + s`` on a column of particles.

    Sections: ``[domain]`` (depth, particles, smoothing_ratio), ``[physics]``,
    ``[kernel]``, ``[laplacian]`` (name, correction), ``[boundary.bottom]``,
    ``[boundary.top]``, ``[integrator]``, ``[output]`` (t_star or time).
    """

    source: str
    title: str
    depth: float
    particles: int
    smoothing_ratio: float
    physics: physics.Physics
    kernel: kernels.Kernel
    laplacian: laplacians.Laplacian
    correction: corrections.Correction
    bottom: boundaries.Boundary
    top: boundaries.Boundary
    integrator: integrators.Integrator
    times: np.ndarray = attrs.field(eq=False)
    description: str | None = None
    #: whether [output] gave t_star (else time, in s): the resolved case keeps the form it was given
    dimensionless_times: bool = True

    #: component sections: registry, and keys that are not parameters of the component
    COMPONENTS: ClassVar[dict[str, tuple[Registry[Any], tuple[str, ...]]]] = {
        "physics": (physics.registry, ()),
        "kernel": (kernels.registry, ()),
        "laplacian": (laplacians.registry, ("correction",)),
        "boundary.bottom": (boundaries.registry, ()),
        "boundary.top": (boundaries.registry, ()),
        "integrator": (integrators.registry, ()),
    }
    SECTIONS: ClassVar[list[str]] = [
        "title", "description", "model", "domain", "physics", "kernel", "laplacian", "boundary",
        "integrator", "output",
    ]  # fmt: skip

    @classmethod
    def from_document(cls, doc: Mapping[str, Any], source: str) -> FixedModel:
        rd = Reader(source)
        title, description = rd.heading(doc, cls.SECTIONS)

        dom = rd.table(doc, "domain")
        rd.only("[domain]", dom, ["depth", "particles", "smoothing_ratio"])
        depth = rd.number("[domain]", dom, "depth")
        n = rd.integer("[domain]", dom, "particles", minimum=2, maximum=MAX_PARTICLES)
        ratio = rd.number("[domain]", dom, "smoothing_ratio", default=1.2)
        dy = depth / n
        if not H_RANGE[0] <= ratio * dy <= H_RANGE[1]:
            raise rd.fail(
                f"[domain] depth = {depth!r}, particles = {n!r}, smoothing_ratio = {ratio!r}",
                f"they give h = {ratio * dy:g} m; h must lie between {H_RANGE[0]:g} and {H_RANGE[1]:g} m"
                " (lengths are in metres)",
            )

        phys = rd.component("[physics]", rd.table(doc, "physics"), physics.registry, depth=depth)
        kern = rd.component("[kernel]", rd.table(doc, "kernel"), kernels.registry, h=ratio * dy)
        if kern.support * ratio <= 1.0:
            raise rd.fail(
                f"[domain] smoothing_ratio = {ratio!r}",
                f"the {type(kern).registered_name} kernel's support ({kern.support:g} h ="
                f" {kern.support * ratio:g} dy) reaches no neighbour; use smoothing_ratio >"
                f" {1.0 / kern.support:g} (1.2 to 1.5 is usual)",
            )

        lap = rd.table(doc, "laplacian")
        corr = lap.pop("correction", "none")
        corr_table = corr if isinstance(corr, dict) else {"name": corr}
        laplacian = rd.component("[laplacian]", lap, laplacians.registry)
        correction = rd.component("[laplacian] correction", corr_table, corrections.registry)

        bnd = rd.table(doc, "boundary")
        rd.only("[boundary]", bnd, ["bottom", "top"])
        sides = {}
        for side in ("bottom", "top"):
            t = bnd.get(side)
            if t is None:
                raise rd.fail(f"[boundary.{side}]", "missing section (a table with a 'name')")
            if not isinstance(t, dict):
                raise rd.fail(f"boundary.{side} = {t!r}", f"expected a table [boundary.{side}] with a 'name'")
            sides[side] = for_engine(rd, f"[boundary.{side}]", t, boundaries.registry, "fixed")
        try:
            boundaries.check_ends(sides["bottom"], sides["top"])
        except SPH1DError as exc:
            raise rd.fail("[boundary]", str(exc)) from None
        if getattr(sides["bottom"], "condition", None) == "periodic" and kern.radius >= depth:
            raise rd.fail(
                f"[domain] depth = {depth!r}",
                f"a periodic column must be longer than the kernel's support radius ({kern.radius:g} m"
                " here), or particles would see their own images",
            )

        integ = for_engine(rd, "[integrator]", rd.table(doc, "integrator"), integrators.registry, "fixed")

        out = rd.table(doc, "output")
        rd.only("[output]", out, ["t_star", "time"])
        if ("t_star" in out) == ("time" in out):
            raise rd.fail("[output]", "give exactly one of t_star (dimensionless) and time (s)")
        if "t_star" in out:
            times = rd.times("[output]", out, "t_star") * phys.time_scale
        else:
            times = rd.times("[output]", out, "time")
        return cls(
            source, title, depth, n, ratio, phys, kern, laplacian, correction,
            sides["bottom"], sides["top"], integ, times, description, "t_star" in out,
        )  # fmt: skip

    analysis: ClassVar[Any] = _analysis

    # -- what a run needs ---------------------------------------------------
    @property
    def comment(self) -> str:
        """The result's CF ``comment``: what the physics' dimensionless numbers mean."""
        return str(getattr(self.physics, "comment", ""))

    @property
    def t_star(self) -> np.ndarray:
        return self.times / self.physics.time_scale

    def document(self) -> dict[str, Any]:
        """The fully resolved case (every component parameter), re-runnable as is."""
        corr = component_table(self.correction)
        doc: dict[str, Any] = {
            "title": self.title,
            "model": {"name": "fixed"},
            "domain": {
                "depth": self.depth,
                "particles": self.particles,
                "smoothing_ratio": self.smoothing_ratio,
            },
            "physics": component_table(self.physics, skip=("depth",)),
            "kernel": component_table(self.kernel, skip=("h",)),
            "laplacian": {
                **component_table(self.laplacian),
                "correction": corr["name"] if len(corr) == 1 else corr,
            },
            "boundary": {"bottom": component_table(self.bottom), "top": component_table(self.top)},
            "integrator": component_table(self.integrator),
            "output": (
                {"t_star": [float(t) for t in self.t_star]}
                if self.dimensionless_times
                else {"time": [float(t) for t in self.times]}
            ),
        }
        if self.description is not None:
            doc["description"] = self.description
        return doc

    def components(self) -> dict[str, Any]:
        """Each component by its role, for provenance attributes."""
        return {
            "physics": self.physics,
            "kernel": self.kernel,
            "laplacian": self.laplacian,
            "correction": self.correction,
            "boundary_bottom": self.bottom,
            "boundary_top": self.top,
            "integrator": self.integrator,
        }

    def discretise(self) -> Any:
        from .assembly import assemble, uniform_particles

        y, volume = uniform_particles(self.depth, self.particles)
        return assemble(
            self.physics, self.kernel, self.laplacian, self.correction, self.bottom, self.top, y, volume
        )

    def simulate(self, progress: Any = None) -> Iterator[tuple[float, dict[str, np.ndarray]]]:
        """Assemble, then yield ``(t, {variable: values})`` at each output time."""
        disc = self.discretise()
        v0 = self.physics.initial(disc.y)
        name = self.physics.variable
        for t, v in self.integrator.solve(disc.system, v0, self.times, progress):
            yield t, {name: v}

    def to_dataset(self, times: np.ndarray, states: list[dict[str, np.ndarray]]) -> Any:
        """The run's fields on (time, particle), with the exact solution beside them."""
        import xarray as xr

        from .assembly import uniform_particles

        y, _ = uniform_particles(self.depth, self.particles)
        ph = self.physics
        name = ph.variable
        times = np.asarray(times, dtype=float)
        values = np.array([s[name] for s in states]).reshape(times.size, y.size)
        var_attrs = {"units": ph.units, "long_name": f"{ph.long_name} (SPH)"}
        data = {name: (("time", "particle"), values, var_attrs)}
        if ph.has_exact:
            exact = np.array([ph.exact(y, t) for t in times]).reshape(times.size, y.size)
            data[f"{name}_exact"] = (
                ("time", "particle"),
                exact,
                {"units": ph.units, "long_name": f"{ph.long_name} (exact solution)"},
            )
        coords = {
            "time": ("time", times, {"units": "s", "long_name": "simulation time", "axis": "T"}),
            "t_star": ("time", times / ph.time_scale, {"units": "1", "long_name": "dimensionless time"}),
            "particle": (
                "particle",
                np.arange(y.size),
                {"long_name": "particle index", "cf_role": "trajectory_id"},
            ),
            "y": ("particle", y, {"units": "m", "long_name": "distance from the bed", "axis": "Y"}),
        }
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update(
            {
                "sph1d_variable": name,
                "sph1d_value_scale": ph.value_scale,
                "sph1d_value_scale_name": ph.value_scale_name,
                "sph1d_time_scale": ph.time_scale,
                "sph1d_depth": self.depth,
                "sph1d_particles": self.particles,
                "sph1d_smoothing_ratio": self.smoothing_ratio,
                "sph1d_dy": self.depth / self.particles,
            }
        )
        for k, v in ph.derived().items():
            ds.attrs[f"physics_{k}"] = v
        return ds

    # -- results: the model interface ------------------------------------------
    @classmethod
    def error_table(cls, ds: Any) -> str:
        """max and RMS error over the value scale at each output time (nothing without an exact solution)."""
        if f"{ds.attrs.get('sph1d_variable')}_exact" not in ds:
            return ""
        return _analysis.error_table(ds)

    @classmethod
    def norms(cls, ds: Any) -> Any:
        return _analysis.norms(ds)

    @classmethod
    def figure(cls, ds: Any, **kwargs: Any) -> Any:
        from .plotting import profile_figure

        return profile_figure(ds, **kwargs)

    def check_study(self) -> None:
        """A study needs an exact solution; a boundary value that contradicts it is warned about."""
        import warnings

        from ..convergence import BoundaryMismatchWarning

        ph = self.physics
        if not ph.has_exact:
            raise CaseError(
                f"{self.source}: physics {type(ph).registered_name!r} has no exact solution, so there is no"
                " error to converge; a convergence study needs a case with an exact solution"
            )
        for msg in physics.boundary_mismatches(ph, self.bottom, self.top):
            warnings.warn(f"{self.source}: {msg}", BoundaryMismatchWarning, stacklevel=3)

    @classmethod
    def study(cls, runs: Any) -> Any:
        return _analysis.study(runs)

    @classmethod
    def study_table(cls, study: Any) -> str:
        return _analysis.convergence_table(study)

    @classmethod
    def study_figure(cls, study: Any, **kwargs: Any) -> Any:
        from .plotting import convergence_figure

        return convergence_figure(study, **kwargs)
