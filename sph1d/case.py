"""Validated cases: a TOML document turned into components, checked before anything runs.

:func:`load_case` reads a case (a bundled name, a path, or a document),
applies ``--set`` overrides and dispatches on ``[model] name`` (default
``"fixed"``) to the registered :class:`~sph1d.model.Model`, which validates
every section against the registries. Every error names the file, the key, the value and
what is allowed.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import attrs
import numpy as np

from .casefile import apply_overrides, check_values, lookup, read_case
from .errors import CaseError, SPH1DError
from .model import DEFAULT, Model
from .model import registry as models
from .registry import Registry, parameter_names

if TYPE_CHECKING:
    import xarray as xr

    from .engine import Engine


def load_case(
    spec: str | Path | Mapping[str, Any],
    overrides: list[str] | dict[str, Any] | None = None,
    *,
    source: str | None = None,
) -> Model:
    """A validated case from a bundled name, a TOML path or a document (dict).

    ``overrides`` are ``"key.sub=value"`` strings (TOML literals) or a mapping;
    ``source`` names where a document came from, for messages and provenance.
    """
    if isinstance(spec, Mapping):
        document, source = dict(spec), source or "<document>"
        check_values(document, source)
    elif isinstance(spec, str | Path):
        document, source = read_case(spec)
    else:
        raise CaseError(
            f"a case is a bundled case name, a TOML path or a document (dict), got {type(spec).__name__}"
            f" {spec!r:.60}"
        )
    original = document
    document = apply_overrides(document, overrides)
    model = document.get("model", {"name": DEFAULT})
    if not isinstance(model, dict) or not isinstance(model.get("name", DEFAULT), str):
        raise CaseError(f"{source}: [model] must be a table with a string 'name', got {model!r}")
    name = model.get("name", DEFAULT)
    try:
        cls = models.get(name)
    except SPH1DError as exc:
        raise CaseError(f"{source}: [model] name = {name!r}: {exc}") from None
    sections = cls.component_sections(document)
    dropped = _drop_stale_parameters(original, document, overrides, sections)
    if overrides:
        _mark_title(original, document, sections)
    try:
        case = cls.from_document(document, source)
    except (SPH1DError, KeyboardInterrupt):
        raise
    except Exception as exc:  # a model's reader that let a value through to Python: one line, exit 2
        raise CaseError(
            f"{source}: the {name!r} model cannot read this case: {type(exc).__name__}: {exc}"
        ) from exc
    if dropped:  # said once the case is valid, so that an error is the only line a bad case prints
        import warnings

        warnings.warn(
            f"dropped the case file's {', '.join(dropped)}: not a parameter of the component chosen"
            " with --set (set it again with --set if it should apply)",
            DroppedParameterWarning,
            stacklevel=2,
        )
    return case


#: the longest note :func:`_mark_title` adds to a title
TITLE_NOTE = 100


def _leaves(table: Any, prefix: str) -> dict[str, Any]:
    """The dotted keys under ``prefix`` of a (nested) table, and their values."""
    if not isinstance(table, Mapping):
        return {prefix: table}
    out: dict[str, Any] = {}
    for k, v in table.items():
        out.update(_leaves(v, f"{prefix}.{k}"))
    return out


def _mark_title(original: Mapping[str, Any], document: dict[str, Any], sections: Mapping[str, Any]) -> None:
    """Say in the title which components ``--set`` changed: a title names the file's components.

    ``channel_flow --set laplacian.correction=kernel_gradient`` kept the title "... (Brookshaw,
    no correction)". The title is the file's, so it is kept, followed by
    ``[--set laplacian.correction=kernel_gradient]``: the component parameters that differ from
    the file's (the integrator, the domain and the output times are not in titles). A title
    set with ``--set title=...`` is left as given.
    """
    title = document.get("title")
    if not isinstance(title, str) or title != original.get("title"):
        return

    def at(doc: Mapping[str, Any], dotted: str) -> Any:
        node: Any = doc
        for part in dotted.split("."):
            node = node.get(part) if isinstance(node, Mapping) else None
        return node

    changed = []
    # a pattern ("interaction.*", "species.*.eos") stands for the sections it matches
    named = [s for pattern in sections for s in _matching(pattern, document) if s != "integrator"]
    for section in named:
        before, after = _leaves(at(original, section), section), _leaves(at(document, section), section)
        for key, value in after.items():
            if key not in before or before[key] != value:
                changed.append(f"{key}={value}")
    if changed:
        note = ", ".join(dict.fromkeys(changed))  # a nested section's key is also its parent's
        if len(note) > TITLE_NOTE:
            note = note[: TITLE_NOTE - 3] + "..."
        document["title"] = f"{title} [--set {note}]"


def _drop_stale_parameters(
    original: Mapping[str, Any],
    document: dict[str, Any],
    overrides: list[str] | dict[str, Any] | None,
    sections: Mapping[str, tuple[Registry[Any], tuple[str, ...]]],
) -> list[str]:
    """After ``--set SECTION.name=OTHER``, drop the file's parameters OTHER does not take (and list them).

    ``--set integrator.name=euler`` on a case written for ``rk4`` should not
    fail on a parameter the file gave ``rk4``; parameters given with ``--set``
    are kept (and validated), as are a section's non-parameter keys.
    """
    if not overrides:
        return []
    keys = (
        list(overrides) if isinstance(overrides, dict) else [o.partition("=")[0].strip() for o in overrides]
    )
    dropped = []
    for pattern, (registry, keep) in sections.items():
        for section in _matching(pattern, document):
            if f"{section}.name" not in keys:
                continue
            old, new = lookup(original, section), lookup(document, section)
            if not isinstance(old, dict) or not isinstance(new, dict) or old.get("name") == new.get("name"):
                continue
            name = new.get("name")
            if not isinstance(name, str) or name not in registry:
                continue  # validation reports it
            allowed = set(parameter_names(registry.get(name))) | {"name", *keep}
            for key in list(new):
                if key not in allowed and f"{section}.{key}" not in keys:
                    dropped.append(f"{section}.{key} = {new.pop(key)!r}")
    return dropped


def _matching(pattern: str, doc: Mapping[str, Any]) -> list[str]:
    """The sections of ``doc`` a dotted ``pattern`` names; ``*`` stands for any key at its level.

    ``"species.*.eos"`` gives ``["species.gas.eos", "species.dust.eos"]`` for a case with those
    species (a model whose sections are named by the case file declares them so).
    """
    head, star, rest = pattern.partition("*")
    if not star:
        return [pattern]
    parent = lookup(doc, head.rstrip(".")) if head else doc
    if not isinstance(parent, Mapping):
        return []
    out = []
    for key in parent:
        if isinstance(key, str):
            out.extend(_matching(f"{head}{key}{rest}", doc))
    return out


class DroppedParameterWarning(UserWarning):
    """A case file's parameter dropped because ``--set SECTION.name=OTHER`` chose a component without it."""


# -- validation helpers ------------------------------------------------------


#: The smallest positive time a case may ask for: below it floats are subnormal, too imprecise
#: for a step or a ratio of times (radau's first step at t = 5e-324 s was a singular matrix).
TINY = sys.float_info.min
TINY_MESSAGE = (
    f"a positive time must be at least {TINY:.4g} (the smallest normal float; smaller ones are too"
    " imprecise for any time step); give 0 or a later time"
)


@attrs.frozen
class Reader:
    """Checks the keys of a case document and names the file in every error."""

    source: str

    def fail(self, where: str, message: str) -> CaseError:
        return CaseError(f"{self.source}: {where}: {message}")

    def heading(self, doc: Mapping[str, Any], sections: list[str]) -> tuple[str, str | None]:
        """Check the top-level keys against ``sections``; the case's title and description."""
        self.only("top level", doc, sections)
        title = doc.get("title", Path(self.source).stem)
        if not isinstance(title, str):
            raise self.fail(f"title = {title!r}", "expected a string")
        description = doc.get("description")
        if description is not None and not isinstance(description, str):
            raise self.fail(f"description = {description!r}", "expected a string")
        self.only("[model]", self.table(doc, "model", required=False), ["name"])
        return title, description

    def table(self, doc: Mapping[str, Any], key: str, *, required: bool = True) -> dict[str, Any]:
        value = doc.get(key)
        if value is None:
            if required:
                raise CaseError(f"{self.source}: missing section [{key}]")
            return {}
        if not isinstance(value, dict):
            raise self.fail(key, f"expected a table [{key}], got {value!r}")
        return dict(value)

    def only(self, where: str, table: Mapping[str, Any], allowed: list[str]) -> None:
        import difflib

        unknown = sorted(set(table) - set(allowed), key=str)
        if unknown:
            hints = [
                f"{k!r} -> {close[0]!r}"
                for k in unknown
                if isinstance(k, str) and (close := difflib.get_close_matches(k, allowed, n=1, cutoff=0.6))
            ]
            raise self.fail(
                where,
                f"unknown key {', '.join(map(repr, unknown))}; allowed: {', '.join(sorted(allowed))}"
                + (f"; did you mean {', '.join(hints)}?" if hints else ""),
            )

    def number(
        self, where: str, table: Mapping[str, Any], key: str, *, default: Any = None, positive: bool = True
    ) -> float:
        value = table.get(key, default)
        if value is None:
            raise self.fail(where, f"missing key {key!r}")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.fail(f"{where} {key} = {value!r}", "expected a finite number")
        if positive and value <= 0:
            raise self.fail(f"{where} {key} = {value!r}", "must be positive")
        return float(value)

    def integer(
        self, where: str, table: Mapping[str, Any], key: str, *, minimum: int = 1, maximum: int | None = None
    ) -> int:
        value = table.get(key)
        if value is None:
            raise self.fail(where, f"missing key {key!r}")
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(f"{where} {key} = {value!r}", "expected a whole number")
        if value < minimum:
            raise self.fail(f"{where} {key} = {value!r}", f"must be at least {minimum}")
        if maximum is not None and value > maximum:
            raise self.fail(f"{where} {key} = {value!r}", f"must be at most {maximum}")
        return value

    def times(self, where: str, table: Mapping[str, Any], key: str) -> np.ndarray:
        value = table.get(key)
        if not isinstance(value, list) or not value:
            raise self.fail(f"{where} {key} = {value!r}", "expected a non-empty list of times")
        bad = [v for v in value if isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= 0]
        if bad or not all(math.isfinite(v) for v in value):
            raise self.fail(f"{where} {key} = {value!r}", "times must be finite non-negative numbers")
        if any(0 < v < TINY for v in value):
            raise self.fail(f"{where} {key} = {value!r}", TINY_MESSAGE)
        arr = np.asarray(value, dtype=float)
        if np.any(np.diff(arr) <= 0):
            raise self.fail(f"{where} {key} = {value!r}", "times must be strictly increasing")
        return arr

    def component(
        self, where: str, table: Mapping[str, Any], registry: Registry[Any], **injected: Any
    ) -> Any:
        """Create a component from a ``name`` plus parameters; ``injected`` come from other sections."""
        params = dict(table)
        name = params.pop("name", None)
        if name is None:
            known = ", ".join(registry.names())
            raise self.fail(where, f"missing key 'name'; registered: {known}")
        if not isinstance(name, str):
            raise self.fail(f"{where} name = {name!r}", f"expected a string naming a {registry.kind}")
        clash = sorted(set(params) & set(injected))
        if clash:
            raise self.fail(where, f"{', '.join(clash)} is set from [domain], not here")
        try:
            return registry.create(name, **params, **injected)
        except SPH1DError as exc:
            raise self.fail(where, str(exc)) from None


def for_engine(
    rd: Reader,
    where: str,
    table: Mapping[str, Any],
    registry: Registry[Any],
    engine: Engine,
    *,
    role: str | None = None,
) -> Any:
    """A component of ``registry`` that serves ``engine``; another is refused with those that do.

    Which engine a component serves is the engines' answer (:meth:`Engine.serves
    <sph1d.engine.Engine.serves>`: an integrator by its declared needs, a boundary by its
    declared ``engine``). ``role`` (default ``registry.kind``) names the kind in messages and
    the registries of the same role the engines own (``"boundary"``): a name ``registry``
    does not know but another engine's registry of that role does is judged as that
    engine's component (a moving-particle wall in a fixed-particle case), and taken from
    there if it serves ``engine`` after all (a moving end registered in the fixed-particle
    group before the moving engine had its own).
    """
    from .engine import engines

    role = role or registry.kind
    name = table.get("name")
    source = registry
    if isinstance(name, str) and name not in registry:
        for other in engines():
            held = other.registry(role)
            if held is not None and held is not registry and name in held:
                source = held
                break
    # a class of another registry is judged before it is built: its parameters are not this engine's
    comp = rd.component(where, table, registry) if source is registry else None
    cls: Any = type(comp) if source is registry else source.get(str(name))
    if not engine.serves(cls):
        fits = [n for n in registry.names() if engine.serves(registry.get(n))]
        others = [e for e in engines() if e is not engine and e.serves(cls)]
        what = (
            f"this is a {' or '.join(e.label for e in others)} {role} (it is for"
            f" {' or '.join(e.particles for e in others)})"
            if others
            else f"this {role} serves no registered engine"
        )
        raise rd.fail(
            f"{where} name = {cls.registered_name!r}",
            f"{what}; a {engine.label} case takes: {', '.join(fits)}",
        )
    return comp if source is registry else rd.component(where, table, source)


def case_of(ds: xr.Dataset) -> Model:
    """The case a result was run from, rebuilt from its ``sph1d_case`` attribute."""
    from .casefile import parse_case
    from .errors import ResultError

    text = ds.attrs.get("sph1d_case")
    if not isinstance(text, str):
        raise ResultError("not an sph1d result: it has no 'sph1d_case' attribute")
    return load_case(parse_case(text, "sph1d_case attribute"))
