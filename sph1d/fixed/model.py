"""The fixed-particle model: any 1D PDE on particles that do not move, through the system interface.

A fixed-particle case names a physics (:mod:`sph1d.fixed.physics`), a
kernel, a Laplacian with its correction, a first-derivative operator, a
boundary treatment at each end of each field, and an integrator. Every SPH
sum is a sparse matrix over real and ghost particles built once
(:mod:`sph1d.fixed.operators`); the physics writes its right-hand side from
them, and the model hands the integrator a :class:`~sph1d.system.LinearSystem`
(``dv/dt = A v + b(t)``) for a linear physics or a
:class:`~sph1d.system.NonlinearSystem` (right-hand side, sparse Jacobian,
step rates) for a nonlinear one. An integrator whose needs the system cannot
meet is refused when the case is loaded, naming those that fit.

Sections: ``[domain]`` (the extent the physics names, ``depth`` or
``length``; ``particles``; ``smoothing_ratio``), ``[physics]``, ``[kernel]``,
``[laplacian]`` (name, correction), ``[gradient]`` (optional, default
``corrected``), ``[boundary.<side>]`` for each of the physics' two sides
(``bottom``/``top`` or ``left``/``right``; with several fields
``[boundary.<field>.<side>]``), ``[integrator]``, ``[output]`` (``t_star`` or
``time``).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from typing import TYPE_CHECKING, Any, ClassVar

import attrs
import numpy as np

from .. import integrators, kernels
from ..case import TINY, Reader, for_engine
from ..errors import CaseError, SPH1DError
from ..integrators.base import check_operator, declared_needs
from ..model import Model, integrator_refusal, register
from ..registry import Registry, parameters
from ..schema import Derived, Schema, Section, section_table
from . import analysis as _analysis
from . import boundaries, corrections, laplacians, operators, physics
from . import physics as _physics  # the module, where a class body's ``physics`` is the field
from .engine import ENGINE

if TYPE_CHECKING:  # assembly is imported when a case is set up, not when the model registers
    from .assembly import Discretisation

#: Most particles a fixed-particle case accepts. Each particle costs about a kilobyte (its
#: neighbour pairs, the sparse operator, the output rows), and an explicit run needs
#: (N / 25)**2 times the reference case's steps, so 1e8 is already far beyond one machine.
MAX_PARTICLES = 10**8
#: Smallest and largest smoothing length in metres: W'' divides by h**3, which must stay a
#: normal float (h**3 between about 1e-308 and 1e308).
H_RANGE = (1e-100, 1e100)
#: Smallest and largest value scale (and largest value reference) of a physics, in its field's
#: units: the squares and sums of the field's values, which integrators' error norms take, must
#: stay far from overflow (a wall moving at 1e150 m/s overflowed radau's first step).
VALUE_RANGE = (1e-100, 1e100)
#: Largest rate of the operator (``kappa / h**2``, ``c / h``) in s-1: beyond it the matrix entries
#: times the values overflow, and no step could be taken (it would be below 1e-200 s).
RATE_MAX = 1e200


@register("fixed")
@attrs.frozen
class FixedModel(Model["tuple[Discretisation, np.ndarray]"]):
    """A fixed-particle case: a physics' PDE on a column of particles that do not move.

    ``bottom`` and ``top`` are the treatments of the low and high end of the
    first field (``left``/``right`` in the case file of a physics on ``x``);
    ``field_boundaries`` holds ``(low, high)`` for every field.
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
    gradient: operators.Gradient = attrs.field(factory=operators.CorrectedGradient)
    #: (low, high) treatments of every field, the first field's being (bottom, top)
    field_boundaries: dict[str, tuple[boundaries.Boundary, boundaries.Boundary]] = attrs.field(
        factory=dict, eq=False
    )

    #: the case's sections in the order of the resolved document (:mod:`sph1d.schema`); the
    #: domain, boundaries and output times take a form that depends on the case, so this model
    #: writes them itself (``_domain_section``, ...)
    SCHEMA: ClassVar[Schema] = Schema(
        (
            Derived("domain", "_domain_section"),
            Section("physics", _physics.registry, skip=("depth",)),
            Section("kernel", kernels.registry, skip=("h",)),
            Section("laplacian", laplacians.registry, extra=("correction",)),
            Section("laplacian.correction", corrections.registry, "correction", default="none", short=True),
            Section(
                "gradient", operators.gradients, default="corrected", include=lambda m: m.writes_gradient
            ),
            Derived("boundary", "_boundary_section"),
            Section("integrator", integrators.registry, engine=ENGINE),
            Derived("output", "_output_section"),
        )
    )
    #: component sections: registry, and keys that are not parameters of the component
    COMPONENTS: ClassVar[dict[str, tuple[Registry[Any], tuple[str, ...]]]] = {
        **SCHEMA.registries(),
        **{f"boundary.{side}": (boundaries.registry, ()) for side in ("bottom", "top", "left", "right")},
        # a physics of several fields: [boundary.FIELD.SIDE]
        **{f"boundary.*.{side}": (boundaries.registry, ()) for side in ("bottom", "top", "left", "right")},
    }
    SECTIONS: ClassVar[list[str]] = [
        "title", "description", "model", "domain", "physics", "kernel", "laplacian", "gradient",
        "boundary", "integrator", "output",
    ]  # fmt: skip

    @classmethod
    def from_document(cls, doc: Mapping[str, Any], source: str) -> FixedModel:
        rd = Reader(source)
        title, description = rd.heading(doc, cls.SECTIONS)

        ptab = rd.table(doc, "physics")
        pname = ptab.get("name")
        pcls = physics.registry.get(pname) if isinstance(pname, str) and pname in physics.registry else None
        extent = getattr(pcls, "extent", "depth")
        dom = rd.table(doc, "domain")
        rd.only("[domain]", dom, [extent, "particles", "smoothing_ratio"])
        depth = rd.number("[domain]", dom, extent)
        n = rd.integer("[domain]", dom, "particles", minimum=2, maximum=MAX_PARTICLES)
        ratio = rd.number("[domain]", dom, "smoothing_ratio", default=1.2)
        dy = depth / n
        if not H_RANGE[0] <= ratio * dy <= H_RANGE[1]:
            raise rd.fail(
                f"[domain] {extent} = {depth!r}, particles = {n!r}, smoothing_ratio = {ratio!r}",
                f"they give h = {ratio * dy:g} m; h must lie between {H_RANGE[0]:g} and {H_RANGE[1]:g} m"
                " (lengths are in metres)",
            )

        read = cls.SCHEMA.read
        phys = read(rd, doc, "physics", depth=depth)
        _check_scales(rd, phys, extent, ratio * dy)
        kern = read(rd, doc, "kernel", h=ratio * dy)
        if kern.support * ratio <= 1.0:
            raise rd.fail(
                f"[domain] smoothing_ratio = {ratio!r}",
                f"the {type(kern).registered_name} kernel's support ({kern.support:g} h ="
                f" {kern.support * ratio:g} dy) reaches no neighbour; use smoothing_ratio >"
                f" {1.0 / kern.support:g} (1.2 to 1.5 is usual)",
            )

        lap = rd.table(doc, "laplacian")
        lap.pop("correction", None)
        laplacian = rd.component("[laplacian]", lap, laplacians.registry)
        correction = read(rd, doc, "laplacian.correction")
        grad = read(rd, doc, "gradient")

        field_boundaries = _read_boundaries(rd, rd.table(doc, "boundary"), phys, kern, depth)
        first = field_boundaries[phys.field_names()[0]]
        _refuse_contradicting_values(rd, phys, first)

        integ = read(rd, doc, "integrator")
        _check_needs(rd, integ, capabilities(phys), advects=_advects(phys))

        out = rd.table(doc, "output")
        rd.only("[output]", out, ["t_star", "time"])
        if ("t_star" in out) == ("time" in out):
            raise rd.fail("[output]", "give exactly one of t_star (dimensionless) and time (s)")
        if "t_star" in out:
            t_star = rd.times("[output]", out, "t_star")
            with np.errstate(all="ignore"):
                times = t_star * phys.time_scale
            if not (np.isfinite(times).all() and np.all(np.diff(times) > 0)) or any(
                0 < t < TINY for t in times.tolist()
            ):
                raise rd.fail(
                    f"[output] t_star = {t_star.tolist()!r}",
                    f"in seconds (t_star x the time scale {phys.time_scale:g} s) these are"
                    f" {times.tolist()!r}, which are not finite, strictly increasing times of at least"
                    f" {TINY:.4g} s (or 0); give times a float can hold in seconds",
                )
        else:
            times = rd.times("[output]", out, "time")
        _check_wall_values(rd, phys, field_boundaries, times)
        return cls(
            source, title, depth, n, ratio, phys, kern, laplacian, correction,
            first[0], first[1], integ, times, description, "t_star" in out, grad, field_boundaries,
        )  # fmt: skip

    # -- what a run needs ---------------------------------------------------
    analysis: ClassVar[Any] = _analysis

    @property
    def comment(self) -> str:
        """The result's CF ``comment``: what the physics' dimensionless numbers mean."""
        return str(getattr(self.physics, "comment", ""))

    @property
    def t_star(self) -> np.ndarray:
        return self.times / self.physics.time_scale

    def boundaries_of(self, field: str) -> tuple[boundaries.Boundary, boundaries.Boundary]:
        """The (low, high) treatments of ``field``."""
        return self.field_boundaries.get(field) or (self.bottom, self.top)

    @property
    def writes_gradient(self) -> bool:
        """Whether the resolved case names its gradient: not the default, or a physics that uses it."""
        ph = self.physics
        return (
            type(self.gradient) is not operators.CorrectedGradient
            or ph.linear is False
            or bool(ph.advective_speed())
        )

    def document(self) -> dict[str, Any]:
        """The fully resolved case (every component parameter), re-runnable as is (from :attr:`SCHEMA`)."""
        doc: dict[str, Any] = {"title": self.title, "model": {"name": "fixed"}, **self.SCHEMA.document(self)}
        if self.description is not None:
            doc["description"] = self.description
        return doc

    def _domain_section(self) -> dict[str, Any]:
        return {
            self.physics.extent: self.depth,
            "particles": self.particles,
            "smoothing_ratio": self.smoothing_ratio,
        }

    def _boundary_section(self) -> dict[str, Any]:
        """``{side: table}``, or ``{field: {side: table}}`` for a physics of several fields."""
        ph = self.physics
        names = ph.field_names()
        if len(names) == 1:
            return {
                side: section_table(bc) for side, bc in zip(ph.sides, (self.bottom, self.top), strict=True)
            }
        return {
            f: {side: section_table(bc) for side, bc in zip(ph.sides, self.boundaries_of(f), strict=True)}
            for f in names
        }

    def _output_section(self) -> dict[str, Any]:
        """The output times as the case gave them: ``t_star`` (dimensionless) or ``time`` (s)."""
        if self.dimensionless_times:
            return {"t_star": [float(t) for t in self.t_star]}
        return {"time": [float(t) for t in self.times]}

    def components(self) -> dict[str, Any]:
        """Each component by its role, for provenance attributes."""
        ph = self.physics
        out: dict[str, Any] = {
            "physics": ph,
            "kernel": self.kernel,
            "laplacian": self.laplacian,
            "correction": self.correction,
        }
        if self.writes_gradient:
            out["gradient"] = self.gradient
        names = ph.field_names()
        for f in names:
            for side, bc in zip(ph.sides, self.boundaries_of(f), strict=True):
                out[f"boundary_{side}" if len(names) == 1 else f"boundary_{f}_{side}"] = bc
        out["integrator"] = self.integrator
        return out

    def describe(self) -> str:
        """The operator, kernel, smoothing ratio and boundaries, for messages about the operator."""
        corr = type(self.correction).registered_name
        ends = ", ".join(
            f"{side} {type(bc).registered_name}"
            for side, bc in zip(self.physics.sides, (self.bottom, self.top), strict=True)
        )
        return (
            f"laplacian {type(self.laplacian).registered_name} (correction {corr}),"
            f" kernel {type(self.kernel).registered_name}, smoothing_ratio {self.smoothing_ratio:g},"
            f" {self.particles} particles, boundaries {ends}"
        )

    def discretise(self) -> Discretisation:
        """The particles, each field's ghosts and operators, and the system the integrator advances."""
        from .assembly import Discretisation, field_operators, system_of, uniform_particles

        y, volume = uniform_particles(self.depth, self.particles)
        ops, ghosts = {}, {}
        for f in self.physics.field_names():
            low, high = self.boundaries_of(f)
            ops[f], ghosts[f] = field_operators(
                self.physics, self.kernel, low, high, y, volume,
                laplacian=self.laplacian, correction=self.correction, gradient=self.gradient,
            )  # fmt: skip
        d = physics.Discrete(y, volume, ops)
        system = system_of(self.physics, d, self.kernel.h, self.describe())
        first = self.physics.field_names()[0]
        return Discretisation(
            y, volume, ghosts[first], ops[first].stencil, ops[first].laplacian_matrix(), system, d
        )

    def initial_state(self, y: np.ndarray) -> np.ndarray:
        """The initial state vector (fields one after another)."""
        v0 = self.physics.initial(y)
        if isinstance(v0, dict):
            return np.concatenate([np.asarray(v0[f], dtype=float) for f in self.physics.field_names()])
        return np.asarray(v0, dtype=float)

    def prepare(self) -> tuple[Discretisation, np.ndarray]:
        """Assemble, and let the integrator refuse what it cannot advance (before anything runs).

        An operator with a growing mode is refused here whatever the integrator
        (:func:`sph1d.integrators.base.check_operator`), an integrator plugin whose
        ``check`` does not call :meth:`~sph1d.integrators.Integrator.require` included.
        """
        disc = self.discretise()
        v0 = self.initial_state(disc.y)
        self._check_exact(disc.y)
        check_operator(self.integrator, disc.system)
        check = getattr(self.integrator, "check", None)
        if check is not None:
            check(disc.system, v0, self.times)
        return disc, v0

    def _check_exact(self, y: np.ndarray) -> None:
        """Refuse output times at which the exact solution the run is compared with cannot be evaluated.

        Evaluated at the first, middle and last particle: a failure or a non-finite value depends
        on the time and the parameters (a phase ``omega t`` beyond any float), not on the point.
        The result would otherwise carry NaN as the exact solution and report NaN errors.
        """
        ph = self.physics
        if not ph.has_exact:
            return
        points = y[[0, y.size // 2, -1]]
        for t, t_star in zip(self.times.tolist(), self.t_star.tolist(), strict=True):
            try:
                values = _exact(ph, points, t)
                ok = all(np.isfinite(np.asarray(v, dtype=float)).all() for v in values.values())
                why = "" if ok else "it is not finite there"
            except (ArithmeticError, ValueError) as exc:
                why = f"{type(exc).__name__}: {exc}"
            if why:
                when = f"t_star = {t_star!r} (t = {t!r} s)" if self.dimensionless_times else f"time = {t!r} s"
                raise CaseError(
                    f"{self.source}: [output] {when}: the exact solution of"
                    f" {type(ph).registered_name!r} cannot be evaluated at this time ({why});"
                    " give earlier output times"
                )

    def simulate(
        self,
        progress: Any = None,
        prepared: tuple[Discretisation, np.ndarray] | None = None,
        restart: Any = None,
    ) -> Iterator[tuple[float, dict[str, np.ndarray]]]:
        """Assemble (unless ``prepared``), then yield ``(t, {field: values})`` at each output time.

        ``restart``: a :class:`sph1d.restart.Restart`, handed to the integrator (which records
        its state at each output time, and continues from ``restart.start`` if given).
        """
        disc, v0 = self.prepare() if prepared is None else prepared
        system = disc.system
        extra = {} if restart is None else {"restart": restart}
        for t, v in self.integrator.solve(system, v0, self.times, progress, **extra):
            yield t, {k: np.array(a) for k, a in system.unpack(np.asarray(v)).items()}

    def restart_refusal(self) -> str | None:
        """None when the integrator saves its state (every built-in one does)."""
        return integrator_refusal(self.integrator)

    def to_dataset(self, times: np.ndarray, states: list[dict[str, np.ndarray]]) -> Any:
        """The run's fields on (time, particle), with the exact solution beside them."""
        import xarray as xr

        from .assembly import uniform_particles

        y, _ = uniform_particles(self.depth, self.particles)
        ph = self.physics
        names = ph.field_names()
        times = np.asarray(times, dtype=float)
        data: dict[str, Any] = {}
        exact = [_exact(ph, y, float(t)) for t in times] if ph.has_exact else None
        for k, name in enumerate(names):
            units, long = _field_meta(ph, name, k)
            values = np.array([s[name] for s in states]).reshape(times.size, y.size)
            data[name] = (("time", "particle"), values, {"units": units, "long_name": f"{long} (SPH)"})
            if exact is not None:
                ex = np.array([e[name] for e in exact]).reshape(times.size, y.size)
                data[f"{name}_exact"] = (
                    ("time", "particle"), ex, {"units": units, "long_name": f"{long} (exact solution)"},
                )  # fmt: skip
        coord = ph.coordinate
        coords = {
            "time": ("time", times, {"units": "s", "long_name": "simulation time", "axis": "T"}),
            "t_star": ("time", times / ph.time_scale, {"units": "1", "long_name": "dimensionless time"}),
            "particle": (
                "particle",
                np.arange(y.size),
                {"long_name": "particle index", "cf_role": "trajectory_id"},
            ),
            coord: (
                "particle",
                y,
                {"units": "m", "long_name": ph.coordinate_long_name, "axis": coord.upper()},
            ),
        }
        ds = xr.Dataset(data, coords=coords)
        attrs_: dict[str, Any] = {
            "sph1d_variable": names[0],
            "sph1d_value_scale": ph.value_scale,
            "sph1d_value_scale_name": ph.value_scale_name,
            "sph1d_time_scale": ph.time_scale,
            "sph1d_depth": self.depth,
            "sph1d_particles": self.particles,
            "sph1d_smoothing_ratio": self.smoothing_ratio,
            "sph1d_dy": self.depth / self.particles,
        }
        ds.attrs.update(attrs_)
        if coord != "y":
            ds.attrs["sph1d_coordinate"] = coord
        for key, value in ph.derived().items():
            ds.attrs[f"physics_{key}"] = value
        return ds

    # -- results: the model interface (the defaults read _analysis and PLOTTING) ---
    PLOTTING: ClassVar[str | None] = "sph1d.fixed.plotting"

    @classmethod
    def error_table(cls, ds: Any) -> str:
        """max and RMS error over the value scale at each output time (nothing without an exact solution)."""
        if f"{ds.attrs.get('sph1d_variable')}_exact" not in ds:
            return ""
        return _analysis.error_table(ds)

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


def _exact(ph: physics.Physics, y: np.ndarray, t: float) -> dict[str, np.ndarray]:
    """The exact solution at ``t``, field by field, without floating-point warnings.

    Its decaying terms overflow to zero at late times, silently; a non-finite value is refused
    before the run (:meth:`FixedModel._check_exact`).
    """
    with np.errstate(all="ignore"):
        value = ph.exact(y, t)
    return value if isinstance(value, dict) else {ph.field_names()[0]: value}


def _check_scales(rd: Reader, ph: physics.Physics, extent: str, h: float) -> None:
    """Refuse a physics whose parameters, each valid, combine to a scale no float can hold.

    Every parameter may be a positive finite number and their combination still overflow or
    underflow: ``film_flow`` with ``reynolds = 5e-324`` has an infinite viscosity, with
    ``gravity = 5e-324`` a zero one; a value scale beyond :data:`VALUE_RANGE` overflows the
    integrators' error norms, and a rate ``kappa / h**2`` or ``c / h`` beyond :data:`RATE_MAX`
    overflows the operator. The run would fail (or print NaN errors) only after assembly;
    here the case is refused, naming the parameters and the scale.
    """
    lo, hi = VALUE_RANGE
    checks: list[tuple[str, Any, Any, str]] = [
        ("diffusivity", ph.diffusivity, lambda v: v >= 0, "a non-negative finite number"),
        ("time scale", lambda: ph.time_scale, lambda v: v > 0, "a positive finite number"),
        ("value scale", lambda: ph.value_scale, lambda v: lo <= v <= hi, f"between {lo:g} and {hi:g}"),
        ("value reference", lambda: ph.value_reference, lambda v: abs(v) <= hi, f"within +-{hi:g}"),
        ("advective speed", ph.advective_speed, lambda v: v >= 0, "a non-negative finite number"),
        (
            "diffusion rate kappa / h**2",
            lambda: ph.diffusivity() / h**2,
            lambda v: v <= RATE_MAX,
            f"at most {RATE_MAX:g} s-1",
        ),
        (
            "advection rate c / h",
            lambda: ph.advective_speed() / h,
            lambda v: v <= RATE_MAX,
            f"at most {RATE_MAX:g} s-1",
        ),
    ]
    for label, get, good, rule in checks:
        try:
            with np.errstate(all="raise"):
                value = float(get())
        except NotImplementedError:  # a physics that does not define this scale
            continue
        except (ArithmeticError, ValueError) as exc:  # FloatingPointError is an ArithmeticError
            shown = f"no value ({type(exc).__name__}: {exc})"
        else:
            if math.isfinite(value) and good(value):
                continue
            shown = f"{value:.6g}"
        given = ", ".join(
            f"{k} = {v!r}"
            for k, v in parameters(ph).items()
            if k != "depth" and v is not None and not callable(v)
        )
        article = "an" if label[0] in "aeiou" else "a"
        raise rd.fail(
            f"[physics] {type(ph).registered_name}({given}) with [domain] {extent} = {ph.depth!r}"
            + (f" (h = {h:g} m)" if "h**2" in label or "/ h" in label else ""),
            f"these give {article} {label} of {shown}; it must be {rule} (a parameter is too large or"
            " too small for the others, or for floating point)",
        )


def _check_wall_values(
    rd: Reader,
    ph: physics.Physics,
    field_boundaries: dict[str, tuple[boundaries.Boundary, boundaries.Boundary]],
    times: np.ndarray,
) -> None:
    """Refuse a wall value, gradient or curvature beyond :data:`VALUE_RANGE` at t = 0 or an output time.

    The physics' scales are checked (:func:`_check_scales`), but a treatment of another kind than
    the exact solution assumes is not compared with it: a wall gradient of 1e150 overflowed radau's
    error norm ('Factor is exactly singular' after the run started). A gradient counts over the
    column (times its extent), a curvature over its square; an expression of t is evaluated at
    t = 0 and at each output time.
    """
    from .. import expressions

    hi = VALUE_RANGE[1]
    several = len(ph.field_names()) > 1
    for f, ends in field_boundaries.items():
        for side, bc in zip(ph.sides, ends, strict=True):
            where = f"[boundary.{f}.{side}]" if several else f"[boundary.{side}]"
            for key, reach, unit in (("value", 1.0, ""), ("gradient", ph.depth, " x the extent"),
                                     ("curvature", ph.depth**2, " x the extent squared")):  # fmt: skip
                given = getattr(bc, key, None)
                if given is None:
                    continue
                fn = expressions.evaluate(given) if isinstance(given, str) else given
                for t in (0.0, *times.tolist()):
                    try:
                        v = float(fn(t)) if callable(fn) else float(fn)
                        bad = "" if math.isfinite(v) and abs(v) * reach <= hi else f"is {v:.6g}"
                    except (SPH1DError, ArithmeticError, ValueError, TypeError) as exc:
                        bad = f"cannot be evaluated ({exc})"
                    if bad:
                        raise rd.fail(
                            f"{where} {key} = {given!r}",
                            f"it {bad} at t = {t:.6g} s; a wall {key}{unit} must stay within +-{hi:g}"
                            " (in the field's units), or the values overflow",
                        )


def _field_meta(ph: physics.Physics, name: str, k: int) -> tuple[str, str]:
    """Units and long name of field ``name`` (from ``field_units``/``field_long_names`` if it has them)."""
    units = getattr(ph, "field_units", {}).get(name, ph.units)
    long = getattr(ph, "field_long_names", {}).get(name, ph.long_name if k == 0 else name)
    return units, long


def capabilities(ph: physics.Physics) -> frozenset[str]:
    """What the system of physics ``ph`` will declare (known before assembly, for load-time checks)."""
    if ph.linear:
        caps = {"rhs", "linear", "jacobian", "step_limit"}
        if not ph.advective_speed():
            caps.add("real_spectrum")
        return frozenset(caps)
    caps = {"rhs"}
    if "jacobian" in ph.PROVIDES:
        caps.add("jacobian")
    if "rates" in ph.PROVIDES:
        caps.add("step_limit")
    return frozenset(caps)


def _advects(ph: physics.Physics) -> bool:
    """Whether the physics' right-hand side has an advective part (eigenvalues off the real axis)."""
    return bool(ph.advective_speed()) if ph.linear else ph.advects


def _fits(name: str, caps: frozenset[str], advects: bool) -> bool:
    """Whether integrator ``name`` can run a system with ``caps`` (and an advective part if ``advects``)."""
    cls = integrators.registry.get(name)
    if not declared_needs(cls) <= caps:  # the engine's integrators are those its systems can meet
        return False
    interval = getattr(cls, "imaginary_interval", None)
    if advects and interval is not None:
        try:
            return interval(cls()) != 0.0  # central advection needs part of the imaginary axis
        except Exception:  # no default instance: judged when the system is built
            return True
    return True


def _check_needs(rd: Reader, integ: Any, caps: frozenset[str], *, advects: bool = False) -> None:
    """Refuse an integrator whose declared needs the case's system will not meet, naming those that fit."""
    from ..system import CAPABILITIES

    needs = frozenset(getattr(integ, "needs", frozenset({"rhs"})))
    lacking = sorted(needs - caps)
    if not lacking:
        return
    fits = [n for n in integrators.registry.names() if _fits(n, caps, advects)]
    what = "; ".join(f"{c} ({CAPABILITIES.get(c, c)})" for c in lacking)
    raise rd.fail(
        f"[integrator] name = {type(integ).registered_name!r}",
        f"this integrator needs {what}, which this case's system does not have; integrators that fit:"
        f" {', '.join(fits)}",
    )


def _refuse_contradicting_values(
    rd: Reader, ph: physics.Physics, ends: tuple[boundaries.Boundary, boundaries.Boundary]
) -> None:
    """A wall value that differs from the one the exact solution assumes is refused: one source of truth.

    Compared with that exact solution, such a run would report the error of a
    different problem. A treatment of another kind (``none``, or a gradient
    where a value is assumed) is a deliberate experiment with the boundary
    rule and stays allowed; convergence studies warn about it.
    """
    if not ph.has_exact:
        return
    for side, bc in zip(ph.sides, ends, strict=True):
        expected = ph.expected_boundary(side)
        msg = ph.boundary_mismatch(side, bc)
        if msg and expected is not None and getattr(bc, "condition", None) == expected[0]:
            raise rd.fail(
                f"[boundary.{side}]",
                f"{msg}; the exact solution the run is compared with holds only for that value"
                f" (set [boundary.{side}] {expected[0]} = {expected[1]!r}, or change the physics)",
            )


def _read_boundaries(
    rd: Reader, bnd: dict[str, Any], ph: physics.Physics, kern: kernels.Kernel, depth: float
) -> dict[str, tuple[boundaries.Boundary, boundaries.Boundary]]:
    """``[boundary.<side>]`` (one field) or ``[boundary.<field>.<side>]`` (several), checked."""
    names = ph.field_names()
    sides = ph.sides
    if len(names) == 1:
        tables = {names[0]: (bnd, "[boundary")}
        rd.only("[boundary]", bnd, list(sides))
    else:
        rd.only("[boundary]", bnd, list(names))
        tables = {}
        for f in names:
            t = bnd.get(f)
            if not isinstance(t, dict):
                raise rd.fail(
                    f"[boundary.{f}]", f"missing section (tables [boundary.{f}.{sides[0]}] and .{sides[1]})"
                )
            rd.only(f"[boundary.{f}]", t, list(sides))
            tables[f] = (t, f"[boundary.{f}")
    out = {}
    for f, (table, prefix) in tables.items():
        pair = []
        for side in sides:
            t = table.get(side)
            where = f"{prefix}.{side}]"
            if t is None:
                raise rd.fail(where, "missing section (a table with a 'name')")
            if not isinstance(t, dict):
                raise rd.fail(f"{where[1:-1]} = {t!r}", f"expected a table {where} with a 'name'")
            pair.append(for_engine(rd, where, t, boundaries.registry, ENGINE))
        try:
            boundaries.check_ends(pair[0], pair[1])
        except SPH1DError as exc:
            raise rd.fail(prefix + "]", str(exc)) from None
        if getattr(pair[0], "condition", None) == "periodic" and kern.radius >= depth:
            raise rd.fail(
                f"[domain] {ph.extent} = {depth!r}",
                f"a periodic column must be longer than the kernel's support radius ({kern.radius:g} m"
                " here), or particles would see their own images",
            )
        out[f] = (pair[0], pair[1])
    return out
