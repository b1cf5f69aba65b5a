"""What a moving-particle physics provides (:class:`MovingPhysics`), and what the engine hands it.

The engine (:mod:`sph1d.moving`) owns everything that is the same for every
physics on moving particles: the neighbour pairs (:mod:`~sph1d.moving.pairs`),
the variable-h summation density (:mod:`~sph1d.moving.density`), the ghost
images, walls and buffers (:mod:`~sph1d.moving.boundaries`), the state and its
evaluation (:mod:`~sph1d.moving.system`), the kick-drift integrators
(:mod:`~sph1d.moving.integrators`), the case sections of a moving model
(:mod:`~sph1d.moving.model`) and the analysis of its results. A physics says
what the particles carry and how they push each other; it is one
:class:`MovingPhysics` subclass (plus its components), and the gas
(:mod:`sph1d.moving.gas`) is one.

One evaluation, as the engine runs it (:meth:`~sph1d.moving.system.MovingSystem.evaluate`):

1. ghosts (images of the real particles, frozen buffer particles) and the
   gather pairs ``r_ab < support h_a``;
2. the summed density and ``h`` of each real particle, ``rho_a = sum_b m_b
   W(r_ab, h_a)`` with ``h_a = eta m_a / rho_a`` (or the continuity
   equation), and the grad-h factor ``Omega_a``;
3. :meth:`MovingPhysics.derive`: the physics' per-particle quantities from
   ``rho`` and its evolved fields (a gas: pressure and sound speed), copied to
   the ghosts by the engine; the key ``"c"`` is the particle's *signal speed*,
   from which the engine takes the time step
   ``cfl min_ab h_a / ((c_a + c_b) / 2 + max(-w_ab, 0))``;
4. :meth:`MovingPhysics.forces` on the :class:`Interactions` (the pairs with
   their kernel gradients ``m_b grad_a W_ab(h_a)``, the approach speeds
   ``w_ab``) and the :class:`Particles`: the accelerations, and a
   :class:`Forces` object whose :meth:`Forces.rates` gives the rates of the
   evolved fields.

The integrators advance ``x``, ``v``, the physics' evolved fields
(:attr:`MovingPhysics.EVOLVED`) and, with the continuity density, ``rho``;
they ask :meth:`Forces.rates` for the increments of a kick with the work
taken at a velocity they choose (the mean of the velocities before and after
the kick). A physics whose rates are linear in that velocity, with the same
pair terms as its accelerations, conserves its energy to rounding at every
kick (the gas does; see :mod:`sph1d.moving.gas.forces`); one whose rates do
not depend on it simply returns ``weight`` times its rates.

**Shallow water, the next physics, fits without copying the engine**
(Rodriguez-Paz & Bonet 2005, Comput. Struct. 83:1396; Vacondio et al. 2010-2013;
PySPH ``pysph/sph/swe/basic.py``): a particle carries a water volume per unit
width ``m``, and the depth is the engine's summation density unchanged,
``d_a = sum_b m_b W(r_ab, hs_a)`` with ``hs_a = eta m_a / d_a`` by the same
Newton iteration (``[density] name = "summation"``), the same images and walls,
the same integrators. Its physics class would declare ``DENSITY = "depth"``,
``FIELDS`` depth, velocity (and the surface elevation), ``EVOLVED = {}``
(no energy equation: the depth is summed); ``derive`` gives the pressure
``g d**2 / 2`` and the signal speed ``c = sqrt(g d)`` (the engine's step then
follows ``sqrt(g d)`` plus the approach speed on every pair: the Lagrangian
form of the ``|u| + sqrt(g d)`` limit a dry front needs, the advection being
carried by the particles; a front particle's depth must stay bounded below);
``forces`` sums ``coef_a = p_a / (Omega_a d_a**2) = g / (2 Omega_a)`` over the
pairs with :meth:`Interactions.antisymmetric` exactly as the gas does with
its pressure, adds the bed source ``-g dz/dx`` evaluated with the same kernel
sums as the surface gradient (well-balanced: ``d + z = const``, ``u = 0`` is
a discrete equilibrium), and a Lax-Friedrichs-type viscosity on
``Interactions.w_app``; ``TOTALS = {"energy": ...}`` with
``m (v**2 / 2 + g d / 2 + g z)``; its problems (Stoker's and Ritter's dam
breaks, Thacker's bowl, the lake at rest; SWASHES, Delestre et al. 2013)
give ``place``, ``initial`` and ``exact``. A ``ShallowWaterModel(MovingModel)``
with ``PHYSICS`` set to that class is then the whole model.

**A physics needs no model of its own** when the engine's sections and
results suit it: registered in :data:`registry` (``sph1d list
moving_physics``; a plugin adds one through the entry-point group
``sph1d.moving_physics``), it is chosen by a case with ``[model] name =
"moving"`` and ``[physics] name = "..."`` (:class:`sph1d.moving.model.GenericMovingModel`),
and the base class reads its attrs fields from ``[physics]``. A physics whose
exact solution is written in the Lagrangian coordinate (an elastic solid)
declares :attr:`MovingPhysics.EXACT_KEYWORDS`, and :meth:`MovingPhysics.exact`
then also receives the particles' identities and their initial positions.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, ClassVar

import attrs
import numpy as np

from ..registry import Registry
from ..schema import Schema

if TYPE_CHECKING:
    from ..case import Reader


@attrs.frozen
class Field:
    """A field of a result: its units, long name, and the short label of the error table."""

    units: str
    long_name: str
    label: str = ""

    @property
    def short(self) -> str:
        return self.label or self.long_name


@attrs.frozen
class Placement:
    """Initial particles: positions ``x`` and masses ``m`` (nominal, before any lattice calibration)."""

    x: np.ndarray
    m: np.ndarray


@attrs.frozen
class Initial:
    """The state at t = 0 at the placed particles: velocity, evolved fields, and the nominal density.

    ``density`` is the density the placement was made for (its exact value at
    t = 0); the engine starts each particle's smoothing length from
    ``eta m / density`` before the summation finds its own.
    """

    v: np.ndarray
    evolved: dict[str, np.ndarray]
    density: np.ndarray


@attrs.frozen(eq=False)
class Particles:
    """Per-particle arrays over the real particles (the first ``n``), then ghosts, then frozen ones.

    ``m``, ``h``, ``rho``, ``omega`` and ``v`` come from the engine (a ghost
    takes its source's values, with the reflected velocity at a wall);
    ``derived`` holds what :meth:`MovingPhysics.derive` returned and
    ``evolved`` the physics' evolved fields, extended to the ghosts the same way.
    ``x`` holds the positions (real, ghost, frozen), for forces that depend on
    where a particle is (shallow water: the bed slope under it); None when the
    caller has none to give. ``ghost_source``: the real particle each ghost images (so a
    position-dependent quantity can be copied rather than evaluated outside the tube).
    """

    n: int
    m: np.ndarray
    h: np.ndarray
    rho: np.ndarray
    omega: np.ndarray
    v: np.ndarray
    derived: dict[str, np.ndarray]
    evolved: dict[str, np.ndarray]
    x: np.ndarray | None = None
    #: the real particle each ghost copies (ghosts follow the real particles), and its velocity factor
    ghost_source: np.ndarray = attrs.field(factory=lambda: np.empty(0, dtype=np.intp))
    ghost_sign: np.ndarray = attrs.field(factory=lambda: np.empty(0))

    def extend(self, real: np.ndarray, odd: bool = False, frozen: float = 0.0) -> np.ndarray:
        """A per-particle quantity of the real particles carried to the ghosts and frozen particles.

        A ghost takes its source's value, times the ghost's velocity factor when
        ``odd`` (a quantity that flips with the axis, e.g. a density gradient at a
        mirror wall, where the factor is -1); frozen (buffer) particles take ``frozen``.
        """
        ghosts = real[self.ghost_source]
        if odd:
            ghosts = ghosts * self.ghost_sign
        rest = self.m.size - self.n - ghosts.size
        return np.concatenate([real, ghosts, np.full(rest, frozen)])


@attrs.frozen(eq=False)
class Interactions:
    """The gather pairs of one evaluation with the kernel terms every physics sums over.

    Pairs ``(i, j)`` run over the real targets (``r_ij < support h_i``) and the
    ghost targets (so that their kernels' terms reach the real particles);
    indices refer to :class:`Particles` arrays (``n_all`` entries, the first
    ``n`` real). In 1D ``grad_i W_ij(h) = s_ij dW/dr(r_ij, h)`` with
    ``s_ij = sign(x_i - x_j)``; the terms of the kernel at ``h_j`` acting on
    ``i`` are those of the pair ``(j, i)``, so every symmetric sum is two
    ``np.bincount`` over one list (:meth:`antisymmetric`), and momentum is
    conserved to rounding by construction.

    Stored: ``x``: ``x_i - x_j``; ``dw``: ``w'(r_ij / h_i)``; the kernel's
    ``sigma``, the masses ``m``, smoothing lengths ``h``, signal speeds ``c``
    and velocities ``v`` of all particles; ``equal``: whether all masses are
    equal; ``backend``: the engine's loops (``"compiled"`` or ``"numpy"``,
    :mod:`sph1d.moving.backend`), which a physics may follow with loops of its own.
    Computed when first asked for (a physics with compiled loops never asks):
    ``s``; ``gw``: ``m_j dW/dr(r_ij, h_i)`` (``<= 0``); ``mg``: ``m_j grad_i
    W_ij(h_i) = s_ij gw``; ``ratio``: ``m_i / m_j`` (None when all masses are
    equal); ``c_sum``: ``c_i + c_j`` of the signal speeds; ``w_app``: the
    approach speed ``min((v_i - v_j) s_ij, 0)``.
    """

    n: int
    n_all: int
    i: np.ndarray
    j: np.ndarray
    x: np.ndarray
    dw: np.ndarray
    sigma: float
    m: np.ndarray
    h: np.ndarray
    c: np.ndarray
    v: np.ndarray
    equal: bool
    backend: str = "numpy"
    #: the engine's kernel table (``q -> (w(q), w'(q))``), for a physics that needs the kernel's
    #: values as well as its gradients (:attr:`w`); None when the caller has none to give
    table: Any = None

    @classmethod
    def build(
        cls,
        n: int,
        i: np.ndarray,
        j: np.ndarray,
        x: np.ndarray,
        dw: np.ndarray,
        sigma: float,
        m: np.ndarray,
        h: np.ndarray,
        c: np.ndarray,
        v: np.ndarray,
        *,
        equal: bool | None = None,
        backend: str = "numpy",
        table: Any = None,
    ) -> Interactions:
        """The pairs and what their kernel gradients ``dW/dr(r, h) = sigma / h**2 w'(r / h)`` (1D) need.

        ``equal``: whether all masses are equal, if the caller knows already.
        """
        if equal is None:
            equal = bool(m.min() == m.max())
        return cls(n, m.size, i, j, x, dw, float(sigma), m, h, c, v, equal, backend, table)

    @functools.cached_property
    def w(self) -> np.ndarray:
        """``w(r_ij / h_i)``, the dimensionless kernel of each pair (``W = sigma / h_i w``)."""
        if self.table is None:
            raise TypeError("these pairs were built without the kernel table that their kernel values need")
        out: np.ndarray = self.table(np.abs(self.x) / self.h[self.i])[0]
        return out

    @functools.cached_property
    def s(self) -> np.ndarray:
        """``sign(x_i - x_j)``."""
        out: np.ndarray = np.sign(self.x)
        return out

    @functools.cached_property
    def gw(self) -> np.ndarray:
        """``m_j dW/dr(r_ij, h_i)``."""
        fac = self.sigma / (self.h * self.h)
        if self.equal:
            equal: np.ndarray = self.dw * (self.m[0] * fac)[self.i]
            return equal
        out: np.ndarray = self.dw * fac[self.i] * self.m[self.j]
        return out

    @functools.cached_property
    def mg(self) -> np.ndarray:
        """``m_j grad_i W_ij(h_i)``."""
        if self.backend == "compiled":
            from .compiled import gradients

            out: np.ndarray = gradients(
                self.i, self.j, self.x, self.dw, self.sigma, self.m, self.h, self.equal
            )
        else:
            out = self.s * self.gw
        return out

    @functools.cached_property
    def ratio(self) -> np.ndarray | None:
        """``m_i / m_j``, or None when all masses are equal."""
        return None if self.equal else self.m[self.i] / self.m[self.j]

    @functools.cached_property
    def c_sum(self) -> np.ndarray:
        """``c_i + c_j``."""
        out: np.ndarray = self.c[self.i] + self.c[self.j]
        return out

    @functools.cached_property
    def w_app(self) -> np.ndarray:
        """The approach speed ``min((v_i - v_j) s_ij, 0)``."""
        out: np.ndarray = np.minimum((self.v[self.i] - self.v[self.j]) * self.s, 0.0)
        return out

    def onto_targets(self, values: np.ndarray) -> np.ndarray:
        """``sum_j values_ij`` onto each real particle ``i``."""
        out: np.ndarray = np.bincount(self.i, weights=values, minlength=self.n_all)[: self.n]
        return out

    def onto_sources(self, values: np.ndarray) -> np.ndarray:
        """``sum_i values_ij`` onto each real particle ``j``."""
        out: np.ndarray = np.bincount(self.j, weights=values, minlength=self.n_all)[: self.n]
        return out

    def antisymmetric(self, a_pair: np.ndarray) -> np.ndarray:
        """``-sum_j a_ij`` onto ``i`` plus ``sum_i a_ij m_i / m_j`` onto ``j``: a force pair per pair.

        With ``a_ij = m_j grad_i W_ij(h_i) coef_i`` this is the momentum equation
        ``dv_i/dt = -sum_j m_j [coef_i grad_i W_ij(h_i) + coef_j grad_i W_ij(h_j)]``.
        """
        out = self.onto_sources(a_pair if self.ratio is None else a_pair * self.ratio)
        out -= self.onto_targets(a_pair)
        return out


@attrs.frozen(eq=False)
class Forces:
    """What :meth:`MovingPhysics.forces` returns: the accelerations, and the rates of the evolved fields.

    Subclasses keep the pair terms their rates need. :meth:`rates` receives
    ``d = m_j grad_i W_ij(h_i) (v_i - v_j)`` per pair and its sum ``div`` onto
    the real particles for the velocities the integrator chose (the engine
    computes them once for the continuity rate too).
    """

    acceleration: np.ndarray

    #: whether :meth:`rates` needs the kick velocities themselves (passed as ``v``, over all
    #: particles), not only their pair differences ``d`` (a Riemann-solver scheme's work term
    #: ``p* (v* - v_a)`` does); a class that declares it must take ``v`` (checked when it is defined)
    WANTS_VELOCITY: ClassVar[bool] = False

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if cls.WANTS_VELOCITY:
            import inspect

            if "v" not in inspect.signature(cls.rates).parameters:
                raise TypeError(
                    f"{cls.__module__}.{cls.__qualname__} declares WANTS_VELOCITY = True, so its"
                    " rates(pairs, d, div, weight, v=None) must take the kick velocities v"
                )

    @property
    def limits(self) -> tuple[float, int, float, int] | None:
        """The step limits ``(dt_cfl, k_cfl, tf_min, k_f)`` if the force loop took them in its pass.

        A physics' compiled force loop may find the CFL and force limits as it goes over the pairs
        (:func:`sph1d.moving.compiled.step_limits` gives the same numbers); None: the engine
        computes them.
        """
        return None

    def rates(
        self,
        pairs: Interactions,
        d: np.ndarray,
        div: np.ndarray,
        weight: float = 1.0,
        v: np.ndarray | None = None,
    ) -> dict[str, np.ndarray]:
        """Increments of the evolved fields for a kick with the work at the given velocities.

        The result must be linear in those velocities (``d`` and ``div``), and
        ``weight`` times any term that does not depend on them, so that
        ``rates(sum_k w_k v_k, sum_k w_k) = sum_k w_k rates(v_k, 1)`` (the
        leapfrog joins two kicks that share an evaluation this way). ``v``, the
        kick velocities of all particles, is passed only to a class that declares
        :attr:`WANTS_VELOCITY` (one that does not may leave the keyword out).
        """
        return {}

    def rates_at(
        self, pairs: Interactions, v_all: np.ndarray, weight: float = 1.0
    ) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """``(rates(pairs, d, div, weight), div)`` for the velocities ``v_all`` of all particles.

        ``d = m_j grad_i W_ij(h_i) (v_i - v_j)`` per pair and ``div`` its sum onto
        the real particles, in the engine's loops (``pairs.backend``). A physics
        with compiled loops overrides this to take both in one pass.
        """
        if pairs.backend == "compiled":
            from .compiled import divergence

            d, div = divergence(pairs.i, pairs.j, pairs.mg, v_all, pairs.n)
        else:
            d = pairs.mg * (v_all[pairs.i] - v_all[pairs.j])
            div = np.bincount(pairs.i, weights=d, minlength=pairs.n_all)[: pairs.n]
        if self.WANTS_VELOCITY:
            return self.rates(pairs, d, div, weight, v=v_all), div
        return self.rates(pairs, d, div, weight), div


class MovingPhysics:
    """Base class of a moving-particle physics: the contract (the module docstring shows it in use).

    Subclasses are attrs classes whose fields are their components (a gas: the
    problem, the equation of state, the viscosity and conductivity). Class attributes:

    ``FIELDS``
        the result fields ``{name: Field}``, each with ``<name>_exact`` beside it
        when :meth:`exact` gives it; they must include ``"velocity"`` (the
        particles' velocity) and :attr:`DENSITY`.
    ``DENSITY``
        the name of the field that is the engine's summed density (``"density"``
        for a gas, ``"depth"`` for shallow water); also the result's main variable.
    ``EVOLVED``
        the fields the integrators advance besides ``x`` and ``v``, ``{name:
        description}`` (a gas: ``{"u": "internal energy"}``); empty for a physics
        whose state is its positions and velocities.
    ``TOTALS``
        the conserved totals besides mass and momentum, ``{name: (symbol,
        long name)}``, computed by :meth:`totals`; the first is the scale of the
        conservation columns of the error table (a gas: the total energy; with
        none, the momentum is).
    ``SECTIONS``, ``COMPONENTS``
        the case sections the physics reads (by default ``("physics",)``: its
        attrs fields are the keys of ``[physics]``), and their registries (for
        ``--set SECTION.name=OTHER``).
    ``HINT``
        the advice an unstable run's message ends with.
    ``GEOMETRIES``
        the ``[domain] geometry`` values it runs in (``("planar",)`` by default); off the
        plane the engine asks :meth:`geometry_refusal`, then runs :meth:`in_geometry`, and
        hands the positions (the radii) to :meth:`derive_at` and :meth:`output_at` (the gas:
        :mod:`sph1d.moving.gas.geometry`).
    ``EXACT_KEYWORDS``
        what :meth:`exact` takes besides ``x, t, left, right``, as keywords (a
        subset of :data:`EXACT_ARGUMENTS`): ``"ids"``, the particles' identities
        (their indices in the initial placement, ``0 .. n - 1``), and ``"x0"``,
        their initial positions (the Lagrangian coordinate ``X``), one per
        position of ``x``. Empty by default: ``exact(x, t, left, right)``. A
        declaration that names another argument, or an :meth:`exact` that does
        not accept the declared keywords, is refused when the class is defined
        (a plugin's: when it loads, in one line naming the plugin).

    A physics that reads ``[physics]`` only (the defaults of :meth:`from_document`
    and :meth:`document`) is an attrs class whose fields are its
    parameters, like a fixed-particle physics; registered in :data:`registry`, the
    generic model ``[model] name = "moving"`` runs it with ``[physics] name``.
    """

    FIELDS: ClassVar[Mapping[str, Field]] = {}
    DENSITY: ClassVar[str] = "density"
    EVOLVED: ClassVar[Mapping[str, str]] = {}
    TOTALS: ClassVar[Mapping[str, tuple[str, str]]] = {}
    SECTIONS: ClassVar[tuple[str, ...]] = ("physics",)
    #: what an unstable run's message advises (through :attr:`hint`)
    HINT: ClassVar[str] = "reduce [integrator] cfl"
    COMPONENTS: ClassVar[Mapping[str, tuple[Registry[Any], tuple[str, ...]]]] = {}
    #: the physics' component sections, declared once (:mod:`sph1d.schema`): a class that
    #: declares them gets its ``SECTIONS``, ``COMPONENTS``, :meth:`document` and
    #: :meth:`components` from them, and reads each with ``cls.SCHEMA.read(rd, doc, key)``; the
    #: document holds only what it declares (numbers read from ``[physics]``: ``Table("physics", ...)``)
    SCHEMA: ClassVar[Schema] = Schema()
    EXACT_KEYWORDS: ClassVar[frozenset[str]] = frozenset()
    #: the ``[domain] geometry`` values the physics can run in (:data:`GEOMETRIES` names them all)
    GEOMETRIES: ClassVar[tuple[str, ...]] = ("planar",)
    #: set on each registered physics class by :data:`registry`
    registered_name: ClassVar[str]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Check the declaration :attr:`EXACT_KEYWORDS` against :data:`EXACT_ARGUMENTS` and ``exact``."""
        super().__init_subclass__(**kwargs)
        if "SCHEMA" in vars(cls):
            keys = tuple(dict.fromkeys(s.key.partition(".")[0] for s in cls.SCHEMA.items))
            if "SECTIONS" not in vars(cls):
                cls.SECTIONS = keys
            if "COMPONENTS" not in vars(cls):
                cls.COMPONENTS = cls.SCHEMA.registries()
        where = f"{cls.__module__}.{cls.__qualname__}"
        declared = cls.EXACT_KEYWORDS
        if not isinstance(declared, frozenset) or not declared <= EXACT_ARGUMENTS.keys():
            raise TypeError(
                f"{where}: EXACT_KEYWORDS = {declared!r}; expected a frozenset of"
                f" {', '.join(map(repr, EXACT_ARGUMENTS))}"
            )
        params = inspect.signature(cls.exact).parameters
        takes_any = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
        missing = sorted(
            k for k in declared if not takes_any and (k not in params or params[k].kind not in _KEYWORD)
        )
        if missing:
            raise TypeError(
                f"{where}: EXACT_KEYWORDS declares {', '.join(map(repr, missing))}, but its exact() takes no"
                f" such keyword; write exact(self, x, t, left, right, *, {', '.join(sorted(declared))})"
            )

    # -- the case ----------------------------------------------------------------------------
    @classmethod
    def from_document(cls, rd: Reader, doc: Mapping[str, Any], left: float, right: float) -> MovingPhysics:
        """The physics from its sections of a case document (``rd`` names the file in errors).

        By default: an instance of ``cls`` whose attrs fields are the keys of
        ``[physics]`` besides ``name``; an unknown key or a bad value is refused
        naming the file, the key and what is allowed.
        """
        from ..errors import SPH1DError

        params = rd.table(doc, "physics")
        params.pop("name", None)
        try:
            return registry.create(cls, **params)
        except SPH1DError as exc:
            raise rd.fail("[physics]", str(exc)) from None

    def document(self) -> dict[str, Any]:
        """Its sections of the resolved case, re-runnable (by default those of :attr:`SCHEMA`, or
        with none declared ``[physics]``: its attrs fields).

        The generic model puts the physics' registered ``name`` first in that section.
        """
        if self.SCHEMA.items:
            return self.SCHEMA.document(self)
        from ..registry import parameters

        return {"physics": {k: v for k, v in parameters(self).items() if v is not None}}

    def components(self) -> dict[str, Any]:
        """Its components by role, for provenance (the generic model adds the physics itself)."""
        return self.SCHEMA.components(self)

    def check_domain(self, rd: Reader, left: float, right: float, periodic: bool) -> None:
        """Refuse (``raise rd.fail(...)``) a tube or boundaries the physics' problem cannot use."""

    @property
    def hint(self) -> str:
        """What an unstable run's message advises: :attr:`HINT`, unless the components know better."""
        return self.HINT

    def boundary_refusal(self, boundary: Any) -> str | None:
        """Why this physics, with its components, cannot take ``boundary`` at an end (None if it can)."""
        return None

    def density_refusal(self, density: Any) -> str | None:
        """Why this physics, with its components, cannot run with the ``[density]`` given (None if it can)."""
        return None

    def geometry_refusal(self, geometry: str) -> str | None:
        """Why this physics, with its components, cannot run in ``geometry`` (None if it can).

        By default a physics runs in the geometries it declares (:attr:`GEOMETRIES`).
        """
        if geometry in self.GEOMETRIES:
            return None
        return f"{type(self).__name__} is written for {' or '.join(self.GEOMETRIES)} geometry only"

    def in_geometry(self, geometry: str) -> MovingPhysics:
        """The same physics in ``geometry`` (one it accepts); the planar physics is itself."""
        if geometry != "planar":
            raise NotImplementedError(f"{type(self).__name__} declares no {geometry} form")
        return self

    # -- initial state and exact solution ----------------------------------------------------
    def place(self, left: float, right: float, n: int) -> Placement:
        """The initial particles in ``[left, right]``."""
        raise NotImplementedError

    def initial(self, x: np.ndarray, left: float, right: float) -> Initial:
        """The state at t = 0 at positions ``x``."""
        raise NotImplementedError

    def exact(self, x: np.ndarray, t: float, left: float, right: float) -> dict[str, np.ndarray] | None:
        """The exact solution at ``x`` and ``t`` by result field name, or None if there is none.

        A physics that declares :attr:`EXACT_KEYWORDS` takes them as keyword arguments too
        (``exact(x, t, left, right, *, ids, x0)``): ``ids[k]`` is the identity of the particle
        at ``x[k]`` and ``x0[k]`` its initial position (NaN where ``x`` is: a particle that
        left through an open end).
        """
        return None

    def valid_until(self, left: float, right: float, reach: float) -> float:
        """The last time the exact solution applies in the bounded tube (``inf`` if always)."""
        return float("inf")

    def default_window(self, left: float, right: float) -> tuple[float, float]:
        """Where the L1 norms are taken unless ``[output] window`` says otherwise."""
        return left, right

    def check_output(
        self,
        rd: Reader,
        times: np.ndarray,
        window: tuple[float, float],
        left: float,
        right: float,
        reach: float,
    ) -> None:
        """Refuse (``raise rd.fail(...)``) output times or a window the exact solution cannot serve.

        E.g. a reference solution that exists at one time only, or a disturbance
        from an end that reaches the window before the last output time.
        """

    # -- the rates -------------------------------------------------------------------------------
    def derive(self, rho: np.ndarray, evolved: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Per-particle quantities from the summed density and the evolved fields.

        Must contain ``"c"``, the signal speed (``>= 0``) that sets the time step.
        """
        raise NotImplementedError

    def forces(self, pairs: Interactions, particles: Particles) -> Forces:
        """The accelerations of the real particles, and the rates of the evolved fields."""
        raise NotImplementedError

    # -- optional compiled loops: the engine's compiled path calls these, the numpy path the above
    def derive_compiled(self, rho: np.ndarray, evolved: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """:meth:`derive` on the engine's compiled path (:mod:`sph1d.moving.backend`).

        A physics with compiled loops of its own overrides it, with the same operations as
        :meth:`derive` (the tests compare the two bitwise); by default it is :meth:`derive`.
        """
        return self.derive(rho, evolved)

    def forces_compiled(self, pairs: Interactions, particles: Particles) -> Forces:
        """:meth:`forces` on the engine's compiled path; by default :meth:`forces`."""
        return self.forces(pairs, particles)

    def derive_at(
        self, x: np.ndarray, rho: np.ndarray, evolved: Mapping[str, np.ndarray], compiled: bool = False
    ) -> dict[str, np.ndarray]:
        """:meth:`derive` (:meth:`derive_compiled` if ``compiled``) for real particles at ``x``.

        The engine calls this; a physics whose per-particle quantities depend on where the
        particle is (a curvilinear geometry: the radius) overrides it.
        """
        return self.derive_compiled(rho, evolved) if compiled else self.derive(rho, evolved)

    def invalid(self, evolved: Mapping[str, np.ndarray]) -> list[tuple[str, np.ndarray]]:
        """States that stop a run: ``(what went wrong, particle indices)``, e.g. a negative energy."""
        return []

    @property
    def forces_use_velocity(self) -> bool:
        """Whether the accelerations depend on the velocities (a viscosity, a Riemann solver, friction).

        A loop that changes the velocities between steps (the species loop's drag) evaluates such a
        physics again before its next kick. True unless a physics knows better.
        """
        return True

    # -- results ---------------------------------------------------------------------------------
    def output(
        self, rho: np.ndarray, v: np.ndarray, evolved: Mapping[str, np.ndarray]
    ) -> dict[str, np.ndarray]:
        """The result fields (:attr:`FIELDS`) from the state."""
        raise NotImplementedError

    def located(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """Result fields that depend on the particles' positions only (shallow water: the bed under them).

        Merged into :meth:`output`'s fields by the model; none by default.
        """
        return {}

    def output_at(
        self, x: np.ndarray, rho: np.ndarray, v: np.ndarray, evolved: Mapping[str, np.ndarray]
    ) -> dict[str, np.ndarray]:
        """The result fields of the particles at ``x``: :meth:`output`, then :meth:`located`."""
        return {**self.output(rho, v, evolved), **self.located(x)}

    @classmethod
    def totals(cls, m: Any, fields: Mapping[str, Any]) -> dict[str, Any]:
        """Per-particle contributions to each of :attr:`TOTALS`, from the result fields and masses.

        Works on numpy arrays (the totals at t = 0) and on DataArrays of a result alike.
        """
        return {}


#: the values of ``[domain] geometry``, and the power ``k`` of the radius in each (the area of a
#: shell of radius r is proportional to r**k)
GEOMETRIES: Mapping[str, int] = {"planar": 0, "cylindrical": 1, "spherical": 2}

#: parameter kinds that can be passed by keyword
_KEYWORD = (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)

#: What :meth:`MovingPhysics.exact` may receive besides ``x, t, left, right``, by name
#: (:attr:`MovingPhysics.EXACT_KEYWORDS`).
EXACT_ARGUMENTS: Mapping[str, str] = {
    "ids": "the identity of each particle: its index in the initial placement (0 .. n - 1)",
    "x0": "the initial position of each particle: its Lagrangian coordinate X",
}

#: The moving-particle physics a case chooses with ``[physics] name`` under ``[model] name = "moving"``
#: (entry-point group ``sph1d.moving_physics``); only subclasses of :class:`MovingPhysics` register.
registry: Registry[MovingPhysics] = Registry(
    "moving physics",
    "sph1d.moving_physics",
    base=MovingPhysics,
    key="moving_physics",
    plural="moving physics",
)
register = registry.register
