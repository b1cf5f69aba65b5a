"""The ``species`` model: several moving-particle species in one tube, coupled by interactions.

A case file::

    [model]            name = "species"
    [domain]           left, right, masses          (shared by every species)
    [kernel], [density], [boundary.left], [boundary.right]   shared defaults
    [species.gas]      model = "gas", particles = 100, and the sections of a "gas"
                       case ([species.gas.problem], [species.gas.eos], ...; it may
                       also give its own kernel, density or boundary)
    [species.dust]     model = "gas", particles = 100, [species.dust.eos] name = "pressureless", ...
    [interaction.drag] name = "linear_drag", between = ["gas", "dust"], coefficient = 1.0
    [exact]            name = "dustybox"            (optional: the coupled exact solution)
    [integrator], [output]                          one time loop, one set of output times

Each ``[species.NAME]`` is read as a case of its own moving model (the shared
sections filled in), so everything a single-species case checks is checked
for each species, and its errors are named ``[species.NAME] ...``. The
species are then stepped together by one integrator
(:mod:`~sph1d.moving.species.loop`), with the interactions split around each
step. The result is one Dataset: each species' variables named
``<species>_<variable>`` on its own dimension ``<species>_particle``,
positions ``<species>_x``, its attributes ``<species>_sph1d_...``, and the
exact solution of ``[exact]`` (:mod:`~sph1d.moving.species.solutions`) as
``<species>_<variable>_exact``. A species' own exact solution (that of its
problem alone) is kept only in a case without interactions: coupled, it
would ignore what the other species do to it.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from ... import integrators as shared_integrators
from ... import model as model_mod
from ...case import Reader
from ...errors import CaseError, SPH1DError
from ...model import Model, Progress, integrator_refusal, register
from ...restart import Restart
from ...schema import Derived, Schema, Section, Table, section_table
from ..engine import ENGINE
from ..integrators import MovingIntegrator
from ..model import MovingModel
from ..state import MovingState
from . import analysis as _analysis
from . import interactions as interactions_mod
from . import solutions as solutions_mod
from .loop import CoupledLoop, Coupling

#: a species name: it prefixes variable and dimension names in the result
NAME = re.compile(r"^[a-z][a-z0-9]*$")
#: sections every species takes from the top level unless it gives its own
SHARED = ("density", "kernel", "boundary")
#: keys of a [species.NAME] table that are not sections of the species' own case
OWN_KEYS = ("model", "particles")
#: sections a species cannot set for itself (one time loop, one set of outputs, one tube)
TOP_ONLY = ("domain", "integrator", "output", "title", "description")


def overlay(shared: Any, own: Any) -> Any:
    """A species' own section over the shared one: its keys replace the shared ones'.

    ``[species.dust.density] eta = 1.5`` keeps the shared ``name`` and changes ``eta``; a
    species that names another component (``name = "continuity"``) gets that component alone,
    since the shared parameters belong to the shared one. Tables of tables (``[boundary]``)
    are overlaid side by side.
    """
    if not (isinstance(shared, dict) and isinstance(own, dict)):
        return own
    if "name" in own and own.get("name") != shared.get("name"):
        return own
    return {**shared, **{k: overlay(shared.get(k), v) for k, v in own.items()}}


class _Sections(Mapping[str, Any]):
    """The component sections of a species case, for ``--set SECTION.name=OTHER``.

    The shared ones, ``interaction.*`` and ``exact``, and every moving model's own under
    ``species.*.`` (``*`` matches any species; :func:`sph1d.case._drop_stale_parameters`),
    collected when first asked for, once the models have registered.
    """

    def __init__(self) -> None:
        self._table: dict[str, Any] | None = None

    def _get(self) -> dict[str, Any]:
        if self._table is None:
            table: dict[str, Any] = dict(MovingModel.ENGINE_COMPONENTS)
            table["interaction.*"] = (interactions_mod.registry, ("between",))
            table["exact"] = (solutions_mod.registry, ())
            for name in model_mod.registry.names():
                cls = model_mod.registry.get(name)
                if isinstance(cls, type) and issubclass(cls, MovingModel):
                    for section, spec in cls.COMPONENTS.items():
                        if section != "integrator":
                            table.setdefault(f"species.*.{section}", spec)
            self._table = table
        return self._table

    def __getitem__(self, key: str) -> Any:
        return self._get()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._get())

    def __len__(self) -> int:
        return len(self._get())


@attrs.frozen
class Species:
    """One species: its name and its validated single-species case (a :class:`MovingModel`)."""

    name: str
    model: MovingModel


@register("species")
@attrs.frozen
class SpeciesModel(Model[tuple[CoupledLoop, list[MovingState]]]):
    """Several species on moving particles, coupled by interactions, stepped by one time loop."""

    source: str
    title: str
    description: str | None
    x_left: float
    x_right: float
    masses: str
    shared: dict[str, Any] = attrs.field(eq=False)
    species: tuple[Species, ...]
    couplings: tuple[Coupling, ...]
    solution: solutions_mod.Solution | None
    integrator: MovingIntegrator
    times: np.ndarray = attrs.field(eq=False)
    window: tuple[float, float]

    ORDER: ClassVar[tuple[str, ...]] = (
        "title", "description", "model", "domain", "kernel", "density", "boundary", "species",
        "interaction", "exact", "integrator", "output",
    )  # fmt: skip
    analysis: ClassVar[Any] = _analysis
    COMPONENTS: ClassVar[Mapping[str, Any]] = _Sections()
    #: the case's sections (:mod:`sph1d.schema`); what the species share and what each holds
    #: comes from the species' own models, so this model writes those sections itself
    SCHEMA: ClassVar[Schema] = Schema(
        (
            Table("domain", {"left": "x_left", "right": "x_right", "masses": "masses"}),
            Derived("kernel", "_kernel_section"),
            Derived("density", "_density_section"),
            Derived("boundary", "_boundary_section"),
            Derived("species", "_species_section"),
            Derived("interaction", "_interaction_section"),
            Section("exact", solutions_mod.registry, "solution", include=lambda m: m.solution is not None),
            Section("integrator", shared_integrators.registry, engine=ENGINE),
            Derived("output", "_output_section"),
        )
    )

    @classmethod
    def component_sections(cls, doc: Mapping[str, Any]) -> Mapping[str, Any]:
        """The shared sections, the interactions and each species' own by its model's sections.

        ``species.NAME.problem`` is a gas problem for a gas species: a pattern ``species.*.``
        over every moving model's sections held the first model's registry for a key that
        several models have (a one-fluid dust problem for every ``problem``).
        """
        table = doc.get("species")
        if not isinstance(table, Mapping):
            return cls.COMPONENTS
        out = {k: v for k, v in cls.COMPONENTS.items() if not k.startswith("species.*.")}
        for name, spec in table.items():
            if not isinstance(spec, Mapping):
                continue
            model_name = spec.get("model", "gas")
            try:
                model = model_mod.registry.get(model_name) if isinstance(model_name, str) else None
            except SPH1DError:
                model = None
            if isinstance(model, type) and issubclass(model, MovingModel):
                for section, entry in model.component_sections(spec).items():
                    if section != "integrator":
                        out[f"species.{name}.{section}"] = entry
        return out

    @property
    def particles(self) -> int:  # type: ignore[override]
        """The particles of all species together."""
        return sum(sp.model.particles for sp in self.species)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(sp.name for sp in self.species)

    def member(self, name: str) -> MovingModel:
        """The single-species case of species ``name``."""
        for sp in self.species:
            if sp.name == name:
                return sp.model
        raise KeyError(name)

    # -- reading -----------------------------------------------------------------------------
    @classmethod
    def from_document(cls, doc: Mapping[str, Any], source: str) -> SpeciesModel:
        rd = Reader(source)
        title, description = rd.heading(doc, list(cls.ORDER))
        dom = rd.table(doc, "domain")
        rd.only("[domain]", dom, ["left", "right", "masses"])
        a = rd.number("[domain]", dom, "left", positive=False)
        b = rd.number("[domain]", dom, "right", positive=False)
        if not b > a:
            raise rd.fail(f"[domain] right = {b!r}", f"must exceed left = {a!r}")
        masses = dom.get("masses", "lattice")
        if masses not in ("lattice", "nominal"):
            raise rd.fail(f"[domain] masses = {masses!r}", "expected 'lattice' or 'nominal'")
        shared = {k: doc[k] for k in SHARED if k in doc}
        out = rd.table(doc, "output")
        integ_table = rd.table(doc, "integrator")
        integ = cls.SCHEMA.read(rd, doc, "integrator")
        if type(integ).advance is MovingIntegrator.advance:  # its own time loop only (solve)
            raise rd.fail(
                f"[integrator] name = {getattr(type(integ), 'registered_name', type(integ).__name__)!r}",
                "a species case steps every species by one common step, which this integrator does not"
                " take (it has its own time loop); use leapfrog_kdk or predictor_corrector",
            )

        table = rd.table(doc, "species")
        if len(table) < 1:
            raise rd.fail("[species]", "a species case needs at least one [species.NAME] section")
        species = []
        for name, spec in table.items():
            where = f"[species.{name}]"
            if not isinstance(name, str) or not NAME.match(name):
                raise rd.fail(
                    f"[species] {name!r}",
                    "a species name is a lower-case letter and then letters or digits (it prefixes the"
                    " result's variables: gas_density, dust_x)",
                )
            if not isinstance(spec, dict):
                raise rd.fail(where, f"expected a table, got {spec!r}")
            species.append(
                Species(name, cls._member(rd, name, spec, title, (a, b, masses), shared, integ_table, out))
            )

        couplings = cls._couplings(rd, doc, species)
        solution = None
        if rd.table(doc, "exact", required=False):
            solution = cls.SCHEMA.read(rd, doc, "exact")
        first = species[0].model
        model = cls(
            source, title, description, a, b, masses, shared, tuple(species), couplings, solution, integ,
            first.times, first.window,
        )  # fmt: skip
        if solution is not None:
            why = solution.refusal(model)
            if why is not None:
                name = type(solution).registered_name
                raise rd.fail(f"[exact] name = {name!r}", why)
        return model

    @staticmethod
    def _member(
        rd: Reader,
        name: str,
        spec: Mapping[str, Any],
        title: str,
        domain: tuple[float, float, str],
        shared: Mapping[str, Any],
        integrator: Mapping[str, Any],
        output: Mapping[str, Any],
    ) -> MovingModel:
        """The species' own case, read by its model with the shared sections filled in."""
        where = f"[species.{name}]"
        for key in TOP_ONLY:
            if key in spec:
                raise rd.fail(
                    f"{where} {key}",
                    f"[{key}] is the case's, shared by every species (set it at the top level)",
                )
        model_name = spec.get("model", "gas")
        if not isinstance(model_name, str):
            raise rd.fail(f"{where} model = {model_name!r}", "expected the name of a moving-particle model")
        try:
            cls = model_mod.registry.get(model_name)
        except SPH1DError as exc:
            raise rd.fail(f"{where} model = {model_name!r}", str(exc)) from None
        if not (isinstance(cls, type) and issubclass(cls, MovingModel)):
            moving = [
                n for n in model_mod.registry.names() if issubclass(model_mod.registry.get(n), MovingModel)
            ]
            raise rd.fail(
                f"{where} model = {model_name!r}",
                f"a species is a moving-particle model; registered: {', '.join(moving)}",
            )
        if "particles" not in spec:
            raise rd.fail(where, "missing key 'particles' (the species' particle count)")
        particles = spec["particles"]
        a, b, masses = domain
        sub: dict[str, Any] = {
            "title": f"{title}: {name}",
            "model": {"name": model_name},
            "domain": {"left": a, "right": b, "particles": particles, "masses": masses},
            **{k: v for k, v in shared.items()},
            **{k: overlay(shared.get(k), v) for k, v in spec.items() if k not in OWN_KEYS},
            "integrator": dict(integrator),
            "output": dict(output),
        }
        try:
            return cls.from_document(sub, rd.source)
        except CaseError as exc:
            message = str(exc)
            prefix = f"{rd.source}: "
            body = message[len(prefix) :] if message.startswith(prefix) else message
            raise CaseError(f"{rd.source}: {where} {body}") from None

    @staticmethod
    def _couplings(rd: Reader, doc: Mapping[str, Any], species: list[Species]) -> tuple[Coupling, ...]:
        names = [sp.name for sp in species]
        out: list[Coupling] = []
        for name, table in rd.table(doc, "interaction", required=False).items():
            where = f"[interaction.{name}]"
            if not isinstance(table, dict):
                raise rd.fail(where, f"expected a table, got {table!r}")
            between = table.get("between")
            if (
                not isinstance(between, list)
                or len(between) != 2
                or not all(isinstance(s, str) for s in between)
                or between[0] == between[1]
            ):
                raise rd.fail(
                    f"{where} between = {between!r}",
                    'expected two different species names, e.g. ["gas", "dust"]',
                )
            unknown = [s for s in between if s not in names]
            if unknown:
                raise rd.fail(
                    f"{where} between = {between!r}",
                    f"no species {', '.join(map(repr, unknown))}; the case has {', '.join(map(repr, names))}",
                )
            inter = rd.component(where, interactions_mod.parameters_of(table), interactions_mod.registry)
            i, j = names.index(between[0]), names.index(between[1])
            ends = [bool(species[k].model.left.periodic) for k in (i, j)]
            if ends[0] != ends[1]:  # one sees the other's periodic images, the other does not see back
                kinds = ["periodic ends" if e else "non-periodic ends" for e in ends]
                raise rd.fail(
                    f"{where} between = {between!r}",
                    f"species {between[0]!r} has {kinds[0]} and {between[1]!r} has {kinds[1]}: the pairs"
                    " across the periodic end would act on one species only, an exchange that does not"
                    " conserve momentum; give both species the same ends",
                )
            why = inter.refusal((between[0], between[1]), (species[i].model, species[j].model))
            if why is not None:
                raise rd.fail(f"{where} name = {type(inter).registered_name!r}", why)
            for c in out:  # the same interaction twice on one pair would silently add up
                if type(c.interaction) is type(inter) and {c.first, c.second} == {i, j}:
                    raise rd.fail(
                        f"{where} between = {between!r}",
                        f"[interaction.{c.name}] already couples these species with"
                        f" name = {table.get('name')!r}; give one interaction per pair",
                    )
            out.append(Coupling(name, inter, i, j))
        return tuple(out)

    # -- provenance --------------------------------------------------------------------------
    def document(self) -> dict[str, Any]:
        """The fully resolved case (from :attr:`SCHEMA`): shared sections, each species' own, interactions."""
        doc: dict[str, Any] = {"title": self.title}
        if self.description is not None:
            doc["description"] = self.description
        doc["model"] = {"name": "species"}
        doc.update(self.SCHEMA.document(self))
        return {k: doc[k] for k in sorted(doc, key=self.ORDER.index)}

    def _members(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """The shared sections (as the first species resolved them) and each species' own table."""
        species: dict[str, Any] = {}
        for sp in self.species:
            own = sp.model.document()
            entry: dict[str, Any] = {"model": own["model"]["name"], "particles": sp.model.particles}
            entry.update({k: v for k, v in own.items() if k not in (*TOP_ONLY, "model")})
            species[sp.name] = entry
        first = self.species[0].model.document()
        shared = {key: first[key] for key in SHARED if key in first}
        for entry in species.values():  # a species keeps only what differs from the shared default
            for key in SHARED:
                if key in entry and entry[key] == shared.get(key):
                    del entry[key]
        return shared, species

    def _shared_section(self, key: str) -> Any:
        return self._members()[0].get(key)

    def _density_section(self) -> Any:
        return self._shared_section("density")

    def _kernel_section(self) -> Any:
        return self._shared_section("kernel")

    def _boundary_section(self) -> Any:
        return self._shared_section("boundary")

    def _species_section(self) -> dict[str, Any]:
        return self._members()[1]

    def _interaction_section(self) -> dict[str, Any] | None:
        if not self.couplings:
            return None
        return {
            c.name: {**section_table(c.interaction), "between": [self.names[c.first], self.names[c.second]]}
            for c in self.couplings
        }

    def _output_section(self) -> dict[str, Any]:
        return dict(self.species[0].model.document()["output"])

    def components(self) -> dict[str, Any]:
        """Each component by its role, ``<species>_<role>`` for the species' own."""
        roles: dict[str, Any] = {}
        for sp in self.species:
            for role, comp in sp.model.components().items():
                if role != "integrator":
                    roles[f"{sp.name}_{role}"] = comp
        for c in self.couplings:
            roles[f"interaction_{c.name}"] = c.interaction
        if self.solution is not None:
            roles["exact"] = self.solution
        roles["integrator"] = self.integrator
        return roles

    def at_resolution(self, particles: int) -> SpeciesModel:
        """The same case with ``particles`` particles in the first species, the others in proportion.

        A count below a species' minimum is refused when the case is read, not raised to it: a
        study of 2 and 4 ran 8 and 8 particles and printed them as two resolutions.
        """
        doc = self.document()
        base = self.species[0].model.particles
        for sp in self.species:
            doc["species"][sp.name]["particles"] = max(1, round(sp.model.particles * particles / base))
        case = type(self).from_document(doc, self.source)
        return attrs.evolve(case, source=self.source)

    # -- running -----------------------------------------------------------------------------
    def setup(self) -> tuple[CoupledLoop, list[MovingState]]:
        systems, states = [], []
        for sp in self.species:
            try:
                system, state = sp.model.setup()
            except CaseError as exc:  # a species' own input: named as its section
                message, prefix = str(exc), f"{self.source}: "
                body = message[len(prefix) :] if message.startswith(prefix) else message
                raise CaseError(f"{self.source}: [species.{sp.name}] {body}") from None
            systems.append(system)
            states.append(state)
        return CoupledLoop(self.names, tuple(systems), self.integrator, self.couplings), states

    def prepare(self) -> tuple[CoupledLoop, list[MovingState]]:
        loop, states = self.setup()
        loop.check(states, self.times)
        return loop, states

    def simulate(
        self,
        progress: Progress | None = None,
        prepared: tuple[CoupledLoop, list[MovingState]] | None = None,
        restart: Restart | None = None,
    ) -> Iterator[tuple[float, dict[str, np.ndarray]]]:
        loop, states = self.setup() if prepared is None else prepared
        extra = {} if restart is None else {"restart": restart}
        for t, out in loop.solve(states, self.times, progress, **extra):
            fields: dict[str, np.ndarray] = {}
            for sp, system, s in zip(self.species, loop.systems, out, strict=True):
                own = sp.model.output(s)
                if system.ids is not None:
                    own["particle_id"] = system.ids.copy()
                if system.left.removes or system.right.removes:
                    own["outflow"] = np.array(system.outflow)
                fields.update({f"{sp.name}_{k}": v for k, v in own.items()})
            yield t, fields

    def restart_refusal(self) -> str | None:
        return integrator_refusal(self.integrator)

    def to_dataset(self, times: np.ndarray, states: list[dict[str, np.ndarray]]) -> Any:
        """Each species' Dataset (its model's), renamed ``<species>_...`` and merged; ``[exact]`` beside."""
        import xarray as xr

        times = np.asarray(times, dtype=float)
        parts = []
        for sp in self.species:
            prefix = f"{sp.name}_"
            own = [{k[len(prefix) :]: v for k, v in s.items() if k.startswith(prefix)} for s in states]
            ds = sp.model.to_dataset(times, own)
            if self.couplings or self.solution is not None:
                # a species' own exact solution ignores what the others do to it: only [exact] holds
                ds = ds.drop_vars([v for v in ds.data_vars if "_exact" in str(v)])
            if self.solution is not None:
                x = ds["x"].values
                found = [self.solution.exact(self, sp.name, x[k], float(t)) for k, t in enumerate(times)]
                _analysis.add_exact(ds, sp.model, found)
            parts.append(_analysis.prefixed(ds, sp.name))
        out = xr.merge(parts, combine_attrs="no_conflicts", compat="no_conflicts", join="outer")
        out.attrs["sph1d_model"] = "species"
        out.attrs["sph1d_species"] = ",".join(self.names)
        out.attrs["sph1d_initial_momentum"] = float(
            sum(parts[k].attrs[f"{sp.name}_sph1d_initial_momentum"] for k, sp in enumerate(self.species))
        )
        return out

    # -- results (the defaults read _analysis and PLOTTING) -----------------------------------
    PLOTTING: ClassVar[str | None] = "sph1d.moving.species.plotting"

    def check_study(self) -> None:
        """A study needs an exact solution to measure against: the case's ``[exact]``."""
        if self.solution is None:
            raise CaseError(
                f"{self.source}: a convergence study measures errors against the exact solution, and this"
                " species case names none ([exact] name = ...)"
            )
