"""One generic registry, instantiated once per component kind.

A registry maps names to component classes. Built-in components register with
the :meth:`Registry.register` decorator when their module is imported; third
party components are found through an entry-point group (``sph1d.kernels``,
``sph1d.boundaries``, ...) the first time a registry is asked for a name it
does not know or for its full list, the way xarray merges its backends:
a broken plugin becomes a warning, and a plugin that clashes with a built-in
name warns and loses.

A registry is typed: it accepts only subclasses of its kind's base class
(``Registry("kernel", "sph1d.kernels", base=Kernel)``), so a plugin that
registers the wrong thing is refused when it registers, not when it runs.

Bundles. The engines (``sph1d.fixed``, ``sph1d.moving``) register components
of several kinds when imported. They are named by the entry-point group
:data:`BUNDLES` (``sph1d.bundles``) in sph1d's own ``pyproject.toml``, and a
third-party package may add a bundle the same way. A lookup of a name no
registry holds yet imports the bundles one at a time, sph1d's own first, and
stops at the first that registers it (so a fixed-particle run never imports
the moving engine); a full list (:meth:`Registry.names`) or an unknown name
imports them all. The core never names an engine: imports point from the
engines to the core only.
"""

from __future__ import annotations

import difflib
import importlib
import importlib.metadata
import warnings
from collections.abc import Callable, Iterable
from typing import Any, Generic, TypeVar, cast, overload

import attrs

from .errors import ParameterError, UnknownComponentError

T = TypeVar("T")
C = TypeVar("C", bound=type)

#: Every registry, by kind, in the order they were created (the command line lists them so).
REGISTRIES: dict[str, Registry[Any]] = {}

#: Entry-point group of modules that register components of several kinds when imported.
BUNDLES = "sph1d.bundles"
#: every bundle imported (set back to False, the next :func:`load_bundles` scans the entry points again)
_bundles_loaded = False
#: the bundles imported so far, by entry-point value
_bundles_imported: set[str] = set()


class PluginWarning(UserWarning):
    """A plugin that failed to load or that clashes with a built-in name."""


@attrs.define
class Entry(Generic[T]):
    """A registered component class and where it came from."""

    name: str
    cls: type[T]
    origin: str  # "sph1d" for built-ins, else "plugin <dist> (<value>)" or the module


class Registry(Generic[T]):
    """Named component classes of one kind, with plugin discovery.

    Parameters
    ----------
    kind:
        Singular noun used in messages (``"kernel"``).
    group:
        Entry-point group scanned for plugins (``"sph1d.kernels"``).
    base:
        The class every component of this kind derives from (may be set after
        the base class is defined, as ``registry.base = Kernel``).
    key, plural:
        The registry's name on the command line (``sph1d list KEY``; default
        ``kind``) and the heading of its list (default ``kind + "s"``).
    """

    def __init__(
        self,
        kind: str,
        group: str,
        *,
        base: type[T] | None = None,
        key: str | None = None,
        plural: str | None = None,
    ) -> None:
        self.kind = kind
        self.group = group
        self.base = base
        self.key = key or kind
        self.plural = plural or (kind + "s")
        self._entries: dict[str, Entry[T]] = {}
        self._aliases: dict[str, str] = {}
        #: aliases that warn when used: old name -> the warning's category; and those that have warned
        self._deprecated: dict[str, type[Warning]] = {}
        self._warned: set[str] = set()
        self._plugins_loaded = False
        REGISTRIES[self.key] = self

    def alias(self, old: str, name: str, *, warn: type[Warning] | None = None) -> None:
        """Accept ``old`` as another name of ``name`` (kept for files written before a rename).

        ``warn``: a warning category (``FutureWarning``) emitted the first time ``old`` is
        looked up in a process, naming the new name; silent if None.
        """
        self._aliases[old] = name
        if warn is not None:
            self._deprecated[old] = warn

    def _resolve(self, name: str) -> str:
        """``name``, or the name it is an alias of (warning once for a deprecated alias)."""
        new = self._aliases.get(name)
        if new is None:
            return name
        category = self._deprecated.get(name)
        if category is not None and name not in self._warned:
            self._warned.add(name)
            warnings.warn(
                f"{self.kind} {name!r} is now called {new!r}; the old name will be removed in a later"
                " release",
                category,
                stacklevel=4,
            )
        return new

    # -- registration -------------------------------------------------------
    @overload
    def register(
        self, name: str, cls: None = None, *, replace: bool = False, origin: str | None = None
    ) -> Callable[[C], C]: ...

    @overload
    def register(self, name: str, cls: C, *, replace: bool = False, origin: str | None = None) -> C: ...

    def register(
        self, name: str, cls: C | None = None, *, replace: bool = False, origin: str | None = None
    ) -> Callable[[C], C] | C:
        """Register ``cls`` under ``name``; usable as ``@registry.register("name")``.

        Registering a taken name raises :class:`ValueError` unless ``replace``.
        """
        if not isinstance(name, str) or not name.isidentifier():
            raise ValueError(f"{self.kind} name must be an identifier, got {name!r}")

        def decorator(c: C) -> C:
            self._add(name, c, replace=replace, origin=origin or _origin_of(c))
            return c

        return decorator if cls is None else decorator(cls)

    def _add(self, name: str, cls: type, *, replace: bool, origin: str) -> None:
        if not isinstance(cls, type):
            raise TypeError(f"a {self.kind} must be a class, got {cls!r}")
        if self.base is not None and not issubclass(cls, self.base):
            raise TypeError(
                f"{self.kind} {name!r}: {cls.__module__}.{cls.__qualname__} is not a subclass of"
                f" {self.base.__module__}.{self.base.__qualname__}, the base class of every {self.kind}"
            )
        old = self._entries.get(name)
        if old is not None and old.cls is not cls and not replace:
            raise ValueError(
                f"{self.kind} name {name!r} is taken by {old.cls.__module__}.{old.cls.__qualname__}"
                " (pass replace=True to override)"
            )
        # component classes are plain classes: the registry stamps its name and origin on them
        # (a base class may declare ``registered_name: ClassVar[str]`` for its subclasses' users)
        cls.registered_name = name  # type: ignore[attr-defined]
        cls.registered_origin = origin  # type: ignore[attr-defined]
        # a registry with a base has just checked the subclass relation; one without (base=None)
        # accepts any class, and is then a Registry[Any]
        self._entries[name] = Entry(name, cast("type[T]", cls), origin)

    # -- plugins ------------------------------------------------------------
    def _load_plugins(self, name: str | None = None) -> None:
        """Import the bundles and this registry's plugins; given ``name``, only as far as needed to find it.

        Bundles come first (stopping at the first that registers ``name``), then this
        registry's own entry points, which are read whole.
        """
        if name is not None:
            load_bundles(until=lambda: name in self._entries)
            if name in self._entries:
                return
        load_bundles()
        if self._plugins_loaded:
            return
        self._plugins_loaded = True
        try:
            eps: Iterable[importlib.metadata.EntryPoint] = importlib.metadata.entry_points(group=self.group)
        except Exception as exc:  # pragma: no cover - broken metadata
            warnings.warn(f"cannot read entry points of {self.group}: {exc}", PluginWarning, stacklevel=3)
            return
        for ep in eps:
            dist = getattr(ep.dist, "name", None) or "?"
            origin = f"plugin {dist} ({ep.value})"
            old = self._entries.get(ep.name)
            if old is not None and old.origin == "sph1d":
                warnings.warn(
                    f"plugin {dist} registers {self.kind} {ep.name!r} ({ep.value}), a built-in name;"
                    " the built-in is kept",
                    PluginWarning,
                    stacklevel=3,
                )
                continue
            try:
                cls = ep.load()
                if old is not None and old.cls is not cls:
                    warnings.warn(
                        f"{origin} and {old.origin} both register {self.kind} {ep.name!r};"
                        f" the one from {old.origin} is kept",
                        PluginWarning,
                        stacklevel=3,
                    )
                    continue
                self._add(ep.name, cls, replace=True, origin=origin)
            except (Exception, SystemExit) as exc:  # a plugin that calls sys.exit at import too
                warnings.warn(
                    f"plugin {dist} failed to load {self.kind} {ep.name!r} from {ep.value}:"
                    f" {type(exc).__name__}: {exc}",
                    PluginWarning,
                    stacklevel=3,
                )

    # -- lookup -------------------------------------------------------------
    def names(self) -> list[str]:
        """Registered names, built-ins and plugins, sorted."""
        self._load_plugins()
        return sorted(self._entries)

    def entries(self) -> list[Entry[T]]:
        """Registered entries with their origin, sorted by name."""
        return [self._entries[n] for n in self.names()]

    def __contains__(self, name: object) -> bool:
        name = self._aliases.get(name, name) if isinstance(name, str) else name
        if name not in self._entries:
            self._load_plugins(name if isinstance(name, str) else None)
        return name in self._entries

    def get(self, name: str) -> type[T]:
        """The class registered as ``name``; unknown names list the known ones."""
        if not isinstance(name, str):
            raise UnknownComponentError(f"a {self.kind} name must be a string, got {name!r}")
        name = self._resolve(name)
        if name not in self._entries:
            self._load_plugins(name)
        try:
            return self._entries[name].cls
        except KeyError:
            raise UnknownComponentError(self.unknown_message(name)) from None

    def unknown_message(self, name: str) -> str:
        known = self.names()
        msg = f"unknown {self.kind} {name!r}; registered: {', '.join(known) or '(none)'}"
        close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
        if close:
            msg += f"; did you mean {close[0]!r}?"
        return msg

    def create(self, spec: Any, /, **params: Any) -> T:
        """Build a component from a name, a class or an instance.

        ``params`` are the component's fields; an unknown one raises
        :class:`ParameterError` naming it and the allowed ones. An instance is
        returned as is (or evolved with ``params``).
        """
        instance = None
        if isinstance(spec, str):
            cls = self.get(spec)
        elif isinstance(spec, type):
            cls = spec
            if self.base is not None and not issubclass(cls, self.base):
                raise ParameterError(
                    f"{cls.__qualname__} is not a {self.kind} (a subclass of {self.base.__qualname__})"
                )
        elif self.base is not None and not isinstance(spec, self.base):
            raise ParameterError(
                f"a {self.kind} is given by its name, its class or an instance; got {type(spec).__name__}"
                f" {spec!r:.60}; registered: {', '.join(self.names()) or '(none)'}"
            )
        elif not params:
            given: T = spec  # an instance of the registry's kind (checked above when it has a base)
            return given
        else:
            instance, cls = spec, type(spec)
        allowed = parameter_names(cls)
        required = [
            f.alias or f.name
            for f in (attrs.fields(cls) if attrs.has(cls) else ())
            if f.init and f.default is attrs.NOTHING
        ]
        missing = [p for p in required if p not in params]
        if instance is None and missing:
            raise ParameterError(
                f"{self.kind} {_name_of(cls)!r} needs {', '.join(map(repr, missing))}; its parameters are:"
                f" {', '.join(allowed)} ('sph1d list {self.key}' shows their defaults)"
            )
        unknown = sorted(set(params) - set(allowed))
        if unknown:
            raise ParameterError(
                f"{self.kind} {_name_of(cls)!r} has no parameter {', '.join(map(repr, unknown))};"
                f" its parameters are: {', '.join(allowed) or '(none)'}"
            )
        _check_conversions(self.kind, cls, params)
        try:
            return cls(**params) if instance is None else attrs.evolve(instance, **params)
        except (TypeError, ValueError, ArithmeticError) as exc:
            raise ParameterError(f"{self.kind} {_name_of(cls)!r}: {exc}") from None
        except Exception as exc:  # a plugin's constructor failing in its own way
            raise ParameterError(
                f"{self.kind} {_name_of(cls)!r} could not be created: {type(exc).__name__}: {exc}"
            ) from None


#: what a parameter's converter reads, for the message when it cannot read a value
_EXPECTS = {float: "a number", int: "a whole number", str: "text", "optional_float": "a number"}


def _check_conversions(kind: str, cls: type, params: dict[str, Any]) -> None:
    """Refuse a parameter value its field's converter cannot read, naming the key, the value and the type.

    ``--set integrator.dt_factor=fast`` came back as "could not convert string to float:
    'fast'", which names neither the parameter nor what it takes. Only the plain converters
    (``float``, ``int``, ``optional_float``) are tried here; the others are left to the
    constructor, whose message is then its own. A boolean is not a number here, although
    Python's ``float(True)`` is 1.0: ``coefficient = true`` ran as a drag of 1.
    """
    if not attrs.has(cls):
        return
    fields = {f.alias or f.name: f for f in attrs.fields(cls)}
    for key, value in params.items():
        f = fields.get(key)
        conv = getattr(f, "converter", None)
        expects = _EXPECTS.get(conv) or _EXPECTS.get(getattr(conv, "__name__", ""))
        if expects is None or conv is str:
            continue
        try:
            if isinstance(value, bool):
                raise TypeError("a boolean")
            conv(value)  # type: ignore[misc]
        except (TypeError, ValueError, ArithmeticError):
            default = getattr(f, "default", attrs.NOTHING)
            given = f"; its default is {default!r}" if default not in (attrs.NOTHING, None) else ""
            optional = " (or leave it out)" if conv is not int and conv is not float else ""
            raise ParameterError(
                f"{kind} {_name_of(cls)!r}: {key} = {value!r} is not {expects}; {key} takes"
                f" {expects}{optional}{given}"
            ) from None


def load_bundles(until: Callable[[], bool] | None = None) -> None:
    """Import the modules of the :data:`BUNDLES` entry-point group, each once, sph1d's own first.

    With ``until``, stop as soon as it returns True (checked before each import): a
    lookup imports only the bundles it needs. A bundle that fails to import becomes a
    :class:`PluginWarning` naming it; the built-in ones (sph1d's own) are expected to
    import, so their failure is raised.
    """
    global _bundles_loaded
    if _bundles_loaded or (until is not None and until()):
        return
    try:
        eps = importlib.metadata.entry_points(group=BUNDLES)
    except Exception as exc:  # pragma: no cover - broken metadata
        _bundles_loaded = True
        warnings.warn(f"cannot read entry points of {BUNDLES}: {exc}", PluginWarning, stacklevel=3)
        return
    for ep in sorted(eps, key=lambda e: (getattr(e.dist, "name", "") != "sph1d", e.name)):
        if ep.value in _bundles_imported:
            continue
        if until is not None and until():
            return
        _bundles_imported.add(ep.value)
        dist = getattr(ep.dist, "name", None) or "?"
        if dist == "sph1d":
            importlib.import_module(ep.value)
            continue
        try:
            importlib.import_module(ep.value)
        except (Exception, SystemExit) as exc:  # a plugin that calls sys.exit at import too
            warnings.warn(
                f"plugin {dist} failed to load its bundle {ep.name!r} ({ep.value}):"
                f" {type(exc).__name__}: {exc}",
                PluginWarning,
                stacklevel=3,
            )
    _bundles_loaded = True


def parameter_names(cls: type) -> list[str]:
    """The initialisable parameters of a component class (its attrs fields)."""
    if attrs.has(cls):
        return [f.alias or f.name for f in attrs.fields(cls) if f.init]
    return []


def parameters(component: Any) -> dict[str, Any]:
    """A component's parameters as a plain dict (for provenance)."""
    if attrs.has(type(component)):
        return {
            (f.alias or f.name): getattr(component, f.name) for f in attrs.fields(type(component)) if f.init
        }
    return {}


def _name_of(cls: type) -> str:
    return getattr(cls, "registered_name", cls.__name__)


def _origin_of(cls: type) -> str:
    mod = cls.__module__
    return "sph1d" if mod == "sph1d" or mod.startswith("sph1d.") else mod


def describe(entry: Entry[Any]) -> str:
    """First line of a component's docstring."""
    doc = (entry.cls.__doc__ or "").strip().splitlines()
    return doc[0] if doc else ""
