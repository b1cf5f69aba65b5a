"""The model interface: what every model (fixed particles, moving particles, a plugin's) provides.

A *model* is an engine plus a physics, read from a case document. The runner,
the command line, convergence studies, results and figures talk to a model
only through :class:`Model`, the way xarray's backends implement one
``BackendEntrypoint``; nothing outside a model branches on its name.

Reading and writing a case:
    :meth:`Model.from_document` (validate a TOML document, every error naming
    the file, the key and what is allowed), :meth:`Model.document` (the
    resolved case, re-runnable), :meth:`Model.components` (provenance),
    :meth:`Model.at_resolution` (the same case with another particle count).
Running:
    :meth:`Model.simulate` yields ``(t, {field: values})`` at each output time;
    :meth:`Model.to_dataset` turns those into an xarray Dataset;
    :meth:`Model.restart_refusal` says whether a run can save its state and
    continue from it (``simulate(..., restart=)``, :mod:`sph1d.restart`).
Results (class methods, so a result file needs only its model's name, the
``sph1d_model`` attribute):
    :meth:`Model.error_table`, :meth:`Model.norms`, :meth:`Model.figure`,
    :meth:`Model.study` (a convergence study from runs at several
    resolutions), :meth:`Model.study_table` and :meth:`Model.study_figure`.
    Their defaults call the functions of the same names in the model's
    ``analysis`` namespace and its :attr:`Model.PLOTTING` module, so a model
    names those two and overrides only what differs.

Models are registered in :data:`registry` like any component (entry-point
group ``sph1d.models`` for a plugin's).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar, Generic, TypeVar, cast

import numpy as np

from .errors import ResultError
from .registry import Registry

if TYPE_CHECKING:  # both are imported only by what needs them (import sph1d stays cheap)
    import xarray as xr
    from matplotlib.figure import Figure

Progress = Callable[[float], None]

#: what a model's :meth:`Model.prepare` builds and its :meth:`Model.simulate` runs from (the
#: moving engine's system and initial state, say): each model names its own
Prepared = TypeVar("Prepared")


class Model(Generic[Prepared]):
    """Base class of models; see the module docstring for the contract.

    Subclasses are attrs classes with (at least) the fields ``source`` (where
    the case came from), ``title`` and ``times`` (the output times in s). A
    subclass names what it prepares, ``class MyModel(Model[tuple[System, State]])``;
    a bare ``Model`` subclass prepares an unchecked value.
    """

    source: str
    title: str
    times: np.ndarray
    particles: int

    #: set on each registered model class by :data:`registry` (its ``[model] name``)
    registered_name: ClassVar[str]
    registered_origin: ClassVar[str]

    #: the model's analysis namespace (a module or object of functions of a result Dataset),
    #: offered by the ``ds.sph1d`` accessor and read by the result defaults below; None if it
    #: has none
    analysis: ClassVar[Any] = None

    #: component sections: registry, and keys of the section that are not parameters of its
    #: component (``--set SECTION.name=OTHER`` drops the file's parameters OTHER does not take)
    COMPONENTS: ClassVar[Mapping[str, tuple[Registry[Any], tuple[str, ...]]]] = {}

    @classmethod
    def component_sections(
        cls, doc: Mapping[str, Any]
    ) -> Mapping[str, tuple[Registry[Any], tuple[str, ...]]]:
        """The component sections of the case document ``doc``, for ``--set``: :attr:`COMPONENTS`.

        A model whose sections depend on the case (the generic moving model's on the physics its
        ``[physics] name`` chooses) adds them here.
        """
        return cls.COMPONENTS

    # -- reading and writing a case ---------------------------------------------
    @classmethod
    def from_document(cls, doc: Mapping[str, Any], source: str) -> Model[Any]:
        """A validated model from a case document; a bad one raises :class:`~sph1d.errors.CaseError`."""
        raise NotImplementedError

    def document(self) -> dict[str, Any]:
        """The fully resolved case (every component parameter), re-runnable as is."""
        raise NotImplementedError

    def components(self) -> dict[str, Any]:
        """Each component by its role (``kernel``, ``boundary_bottom``, ...), for provenance."""
        raise NotImplementedError

    #: what the model's own equations cite (CF ``references``), before those of its components
    REFERENCES: ClassVar[str] = ""

    def references(self) -> str:
        """What a result of this case cites: the model's :data:`REFERENCES`, then its components'.

        A component (physics, problem, operator, scheme, ...) cites its own source in a
        ``references`` attribute (text, ``"; "`` between works; a property when it depends on the
        parameters, as a dam break on a dry or a wet bed). Each work is listed once, in order.
        """
        works: list[str] = []
        cited = (getattr(c, "references", "") for c in self.components().values())
        for text in (type(self).REFERENCES, *cited):
            if isinstance(text, str):
                works += [w.strip() for w in text.split(";") if w.strip() and w.strip() not in works]
        return "; ".join(works)

    def at_resolution(self, particles: int) -> Model[Any]:
        """The same case with ``particles`` particles (``[domain] particles``), re-validated."""
        import attrs

        doc = self.document()
        doc.setdefault("domain", {})["particles"] = int(particles)
        case = type(self).from_document(doc, self.source)
        cls = type(case)
        if attrs.has(cls) and "source" in attrs.fields_dict(cls):
            # attrs.has() narrows the class, not the instance: mypy's attrs plugin cannot see that
            # this Model is an attrs instance
            case = attrs.evolve(case, source=self.source)  # type: ignore[misc]
        return case

    # -- running -------------------------------------------------------------------
    def prepare(self) -> Prepared | None:
        """Build the system and let the integrator check it, before the run starts.

        What it raises is an input error (the command line exits 2) and nothing
        has run yet; what it returns is handed to :meth:`simulate`. The default
        builds nothing (None).
        """
        return None

    def simulate(
        self, progress: Progress | None = None, prepared: Prepared | None = None
    ) -> Iterator[tuple[float, dict[str, np.ndarray]]]:
        """Yield ``(t, {field: values})`` at each output time (from :meth:`prepare`'s result if given)."""
        raise NotImplementedError

    def to_dataset(self, times: np.ndarray, states: list[dict[str, np.ndarray]]) -> xr.Dataset:
        """The states on ``(time, particle)`` as a Dataset, exact solution beside them where known."""
        raise NotImplementedError

    # -- restarting ------------------------------------------------------------------
    def restart_refusal(self) -> str | None:
        """Why a run of this case cannot save its state and resume bit for bit (None if it can).

        A model that can restart returns None, and its :meth:`simulate` then takes a keyword
        ``restart`` (a :class:`sph1d.restart.Restart`, passed only when this is None): it hands
        it to its integrator (whose time loop records the complete state at each output time
        and, given ``restart.start``, continues from it, yielding only the output times after
        it), and records any state of its own with the integrator's. The default refuses, so
        a model that does neither is never resumed wrongly: its partial results hold the
        output times reached, and ``--resume`` says why it cannot continue them.
        """
        return f"model {type(self).registered_name!r} does not save its state for a restart"

    # -- results ---------------------------------------------------------------------
    # The defaults read the model's ``analysis`` namespace (check_result, error_table, norms,
    # study, study_table) and its ``PLOTTING`` module (profile_figure, convergence_figure): a
    # model names where its result functions live and overrides only what differs.

    #: the module of the model's figures, ``"package.module"``, imported only when a figure is
    #: drawn (a run never imports matplotlib); None: the model draws none
    PLOTTING: ClassVar[str | None] = None

    @classmethod
    def _analysis_function(cls, name: str) -> Callable[..., Any] | None:
        """``name`` from the nearest class's :attr:`analysis` namespace that has it (a subclass
        whose namespace adds functions keeps its parent's error table, norms and study)."""
        for klass in cls.__mro__:
            fn = getattr(vars(klass).get("analysis"), name, None)
            if callable(fn):
                return cast("Callable[..., Any]", fn)
        return None

    @classmethod
    def _plotting_function(cls, name: str, what: str) -> Callable[..., Figure]:
        """``name`` from the nearest class's :attr:`PLOTTING` module that has it (a subclass that
        draws its own profiles keeps its parent's study figure)."""
        import importlib

        for klass in cls.__mro__:
            module = vars(klass).get("PLOTTING")
            if isinstance(module, str):
                fn = getattr(importlib.import_module(module), name, None)
                if callable(fn):
                    return cast("Callable[..., Figure]", fn)
        raise ResultError(f"model {cls.registered_name!r} draws no {what}")

    @classmethod
    def check_result(cls, ds: xr.Dataset) -> None:
        """Refuse (:class:`~sph1d.errors.ResultError`) a result of this model that it cannot read.

        The default is the analysis namespace's ``check_result(ds)`` (nothing if it has none).
        """
        fn = cls._analysis_function("check_result")
        if fn is not None:
            fn(ds)

    @classmethod
    def error_table(cls, ds: xr.Dataset) -> str:
        """The errors against the exact solution at each output time, as printed by ``sph1d run``."""
        fn = cls._analysis_function("error_table")
        return "" if fn is None else str(fn(ds))

    @classmethod
    def norms(cls, ds: xr.Dataset) -> xr.Dataset:
        """Error norms of a result at each output time (a Dataset on ``time``)."""
        fn = cls._analysis_function("norms")
        if fn is None:
            raise ResultError(f"model {cls.registered_name!r} defines no error norms")
        return cast("xr.Dataset", fn(ds))

    @classmethod
    def figure(cls, ds: xr.Dataset, **kwargs: Any) -> Figure:
        """A matplotlib Figure of a result (``sph1d plot``): :attr:`PLOTTING`'s ``profile_figure``."""
        return cls._plotting_function("profile_figure", "figures")(ds, **kwargs)

    def check_study(self) -> None:
        """Refuse (with :class:`~sph1d.errors.CaseError`) a case a convergence study cannot measure."""

    @classmethod
    def study(cls, runs: Sequence[tuple[Model[Any], xr.Dataset]]) -> xr.Dataset:
        """A convergence study (a Dataset on ``particles``) from runs at several resolutions."""
        fn = cls._analysis_function("study")
        if fn is None:
            raise ResultError(f"model {cls.registered_name!r} defines no convergence study")
        return cast("xr.Dataset", fn(runs))

    @classmethod
    def study_table(cls, study: xr.Dataset) -> str:
        """A convergence study's errors and observed orders, as printed by ``sph1d convergence``."""
        fn = cls._analysis_function("study_table")
        return "" if fn is None else str(fn(study))

    @classmethod
    def study_figure(cls, study: xr.Dataset, **kwargs: Any) -> Figure:
        """A matplotlib Figure of a convergence study: :attr:`PLOTTING`'s ``convergence_figure``."""
        return cls._plotting_function("convergence_figure", "study figures")(study, **kwargs)


registry: Registry[Model[Any]] = Registry("model", "sph1d.models", base=Model)
register = registry.register

#: the model of a case file without a ``[model]`` section, and of results written before
#: results named their model
DEFAULT = "fixed"
registry.alias("diffusion", "fixed")  # the fixed-particle model's name before it solved any PDE

#: the ``sph1d_kind`` attribute of convergence studies
STUDY = "convergence"


def integrator_refusal(integrator: Any) -> str | None:
    """Why an integrator cannot save its state and resume (None if it can).

    It can when its class declares ``restartable`` and its ``solve`` takes ``restart``: a
    plugin that subclasses a built-in integrator inherits the flag, but not the keyword if
    it overrides ``solve``.
    """
    import inspect

    cls = type(integrator)
    name = getattr(cls, "registered_name", cls.__name__)
    try:
        takes = "restart" in inspect.signature(integrator.solve).parameters
    except (TypeError, ValueError):  # no signature to read: judged by the flag alone
        takes = True
    if getattr(cls, "restartable", False) and takes:
        return None
    return (
        f"integrator {name!r} does not save its state for a restart (it does not declare"
        " restartable = True and take solve(..., restart=))"
    )


def model_of(ds: xr.Dataset) -> type[Model[Any]]:
    """The model class that wrote a result (its ``sph1d_model`` attribute)."""
    name = ds.attrs.get("sph1d_model", DEFAULT)
    if not isinstance(name, str):
        raise ResultError(f"the result's sph1d_model attribute is {name!r}, not a model name")
    try:
        return registry.get(name)
    except Exception as exc:
        raise ResultError(
            f"the result was written by model {name!r}, which is not available: {exc}"
        ) from None


def is_study(ds: xr.Dataset) -> bool:
    """True for a convergence study (rather than a single run)."""
    return str(ds.attrs.get("sph1d_kind", "")).endswith(STUDY)
