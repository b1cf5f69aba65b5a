"""Declarative case schemas: which section of a case names which component, declared once.

A model or a physics lists its component sections as :class:`Section` objects
(``Section("kernel", kernels.registry, skip=("h",))``) in a :class:`Schema`,
and three things are derived from that one declaration instead of being
written three times by hand:

- reading: :meth:`Schema.read` builds the component of a section (its default
  name when the section is absent, the parameters other sections set injected),
  every error naming the file, the section and what is allowed;
- writing: :meth:`Schema.document` gives the resolved sections of the case
  (``{"name": ..., **parameters}``, nested for dotted keys such as
  ``boundary.left``), so a re-run of the document builds the same components;
- provenance and overrides: :meth:`Schema.components` (each component by its
  role) and :meth:`Schema.registries` (section -> registry, which
  ``--set SECTION.name=OTHER`` reads to drop the parameters OTHER does not take).

Plain sections that hold numbers rather than a component (``[domain]``,
``[output]``) are :class:`Table` objects, which write the holder's attributes
under their case keys. What a schema cannot say (a check across sections, a
value read from two places) stays in the reader that uses it: the schema
declares the shape of a case, its reader its meaning.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import attrs
import numpy as np

from .casefile import lookup
from .errors import CaseError
from .registry import Registry, parameters

if TYPE_CHECKING:
    from .case import Reader
    from .engine import Engine

__all__ = ["Derived", "Schema", "Section", "Table", "plain", "section_table"]


def plain(value: Any) -> Any:
    """A value as TOML holds it: arrays and tuples as lists, numpy scalars as Python numbers."""
    if isinstance(value, np.ndarray):
        return [plain(v) for v in value.tolist()]
    if isinstance(value, tuple | list):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def section_table(component: Any, *, skip: tuple[str, ...] = ()) -> dict[str, Any]:
    """``{"name": ..., **parameters}`` of a component, leaving out ``skip`` and parameters that are None.

    A parameter that is a Python callable (a wall value given from Python) has no TOML form; it
    is written as a marker string, so that re-running the document fails on it with a message
    instead of silently falling back to the parameter's default.
    """
    out: dict[str, Any] = {"name": type(component).registered_name}
    for k, v in parameters(component).items():
        if k in skip or v is None:
            continue
        if callable(v):
            what = getattr(v, "__qualname__", type(v).__name__)
            v = f"<not re-runnable from a file: Python callable {what}>"
        out[k] = v
    return out


def _put(doc: dict[str, Any], dotted: str, value: Any) -> None:
    *parents, last = dotted.split(".")
    node = doc
    for part in parents:
        node = node.setdefault(part, {})
    node[last] = value


@attrs.frozen
class Section:
    """A case section that names one component of ``registry``.

    ``key`` is its place in the document (``"kernel"``, ``"boundary.left"``);
    ``attribute`` the holder's attribute that keeps the component (default:
    ``key`` with dots as underscores); ``default`` the component's name when
    the section is absent (None: the section is required); ``skip`` the
    parameters set from other sections (the kernel's ``h``), neither read
    from nor written to this one; ``extra`` the keys of the section that are
    not parameters of its component; ``include`` whether the holder's
    document has the section (default: always; its component is still among
    the holder's components, for provenance). With an ``engine``, a name
    that serves another engine is refused with the names that fit
    (:func:`sph1d.case.for_engine`; ``kind`` is the role it names, default
    the registry's kind). A ``short`` section may be given as its name alone
    (``correction = "none"``), and is written so when it has no parameters.
    """

    key: str
    registry: Registry[Any]
    attribute: str | None = None
    default: str | None = None
    skip: tuple[str, ...] = ()
    extra: tuple[str, ...] = ()
    include: Callable[[Any], bool] | None = None
    engine: Engine | None = None
    kind: str | None = None
    short: bool = False

    @property
    def where(self) -> str:
        """The section as messages name it: ``[boundary.left]``, or ``[laplacian] correction`` for a
        short one (a key of its parent's table, often a bare name)."""
        parent, _, own = self.key.rpartition(".")
        return f"[{parent}] {own}" if self.short and parent else f"[{self.key}]"

    @property
    def role(self) -> str:
        """Its provenance role and, by default, the holder's attribute: ``boundary_left``."""
        return self.key.replace(".", "_")

    def table(self, rd: Reader, doc: Mapping[str, Any], default: str | None = None) -> dict[str, Any]:
        """The section's table in ``doc``, ``{"name": default}`` when it is absent and has one."""
        value = lookup(doc, self.key)
        name = default if default is not None else self.default
        if value is None or (value == {} and name is not None):
            if name is None:
                if "." in self.key:
                    raise rd.fail(self.where, "missing section (a table with a 'name')")
                raise CaseError(f"{rd.source}: missing section {self.where}")
            return {"name": name}
        if self.short and isinstance(value, str):
            return {"name": value}
        if not isinstance(value, dict):
            what = "a name or a table with a 'name'" if self.short else "a table with a 'name'"
            raise rd.fail(self.where, f"expected {what}, got {value!r}")
        return dict(value)

    def read(self, rd: Reader, doc: Mapping[str, Any], *, default: str | None = None, **injected: Any) -> Any:
        """The section's component from ``doc`` (``injected``: parameters other sections set)."""
        table = self.table(rd, doc, default)
        if self.engine is not None and not injected:
            from .case import for_engine

            return for_engine(rd, self.where, table, self.registry, self.engine, role=self.kind)
        return rd.component(self.where, table, self.registry, **injected)

    def write(self, holder: Any) -> Any:
        """The resolved section of ``holder``'s component (its name alone if ``short`` and parameterless)."""
        table = section_table(getattr(holder, self.attribute or self.role), skip=self.skip)
        return table["name"] if self.short and len(table) == 1 else table


@attrs.frozen
class Table:
    """A plain case section: its keys and the holder's attributes that hold their values.

    ``fields`` maps each key to an attribute name; ``optional`` lists the keys
    left out of the document when their attribute is None, ``defaults`` those left out when
    their value is the default a reader assumes (``geometry = "planar"``).
    """

    key: str
    fields: Mapping[str, str]
    optional: tuple[str, ...] = ()
    defaults: Mapping[str, Any] = attrs.field(factory=dict)

    def write(self, holder: Any) -> dict[str, Any]:
        out = {}
        for key, attribute in self.fields.items():
            value = getattr(holder, attribute)
            if value is None and key in self.optional:
                continue
            if key in self.defaults and value == self.defaults[key]:
                continue
            out[key] = plain(value)
        return out


@attrs.frozen
class Derived:
    """A section the holder writes itself, by its method ``method`` (None: left out of the document).

    For the sections whose form depends on the case (a fixed-particle case's boundaries per
    field, its output times in seconds or dimensionless): the schema still fixes where they
    sit in the document.
    """

    key: str
    method: str

    def write(self, holder: Any) -> Any:
        return getattr(holder, self.method)()


@attrs.frozen
class Schema:
    """The sections of a case (or of a physics' part of it), in the order of the resolved document."""

    items: tuple[Section | Table | Derived, ...] = ()

    def __add__(self, other: Schema) -> Schema:
        return Schema((*self.items, *other.items))

    @property
    def sections(self) -> tuple[Section, ...]:
        """The component sections."""
        return tuple(s for s in self.items if isinstance(s, Section))

    def section(self, key: str) -> Section:
        """The component section at ``key``."""
        for s in self.sections:
            if s.key == key:
                return s
        raise KeyError(key)

    def read(
        self, rd: Reader, doc: Mapping[str, Any], key: str, *, default: str | None = None, **injected: Any
    ) -> Any:
        """The component of section ``key`` (see :meth:`Section.read`)."""
        return self.section(key).read(rd, doc, default=default, **injected)

    def registries(self) -> dict[str, tuple[Registry[Any], tuple[str, ...]]]:
        """Section -> (registry, keys that are not parameters), for ``--set SECTION.name=OTHER``."""
        return {s.key: (s.registry, s.extra) for s in self.sections}

    def document(self, holder: Any) -> dict[str, Any]:
        """The resolved sections of ``holder``, nested by dotted key, in the declared order."""
        doc: dict[str, Any] = {}
        for item in self.items:
            if isinstance(item, Section) and item.include is not None and not item.include(holder):
                continue
            value = item.write(holder)
            if value is not None:
                _put(doc, item.key, value)
        return doc

    def components(self, holder: Any) -> dict[str, Any]:
        """Each component of ``holder`` by its role (``boundary_left``), in the declared order."""
        return {s.role: getattr(holder, s.attribute or s.role) for s in self.sections}
