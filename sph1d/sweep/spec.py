"""Sweep specs: a base case, the keys to vary and how, read from TOML and expanded into runs.

A spec is a TOML file::

    case = "channel_flow"            # a bundled case name, or a case file (relative to the spec)
    title = "..."                    # optional

    [sweep]                          # the Cartesian product of these lists: one dimension per key
    "domain.particles" = [25, 50, 100]
    "laplacian.correction" = ["none", "kernel_gradient"]

    [zip.kernel]                     # keys varied together: one dimension, named "kernel",
    "kernel.name" = ["cubic", "quintic"]          # labelled "cubic / 1.2", "quintic / 1.5"
    "domain.smoothing_ratio" = [1.2, 1.5]

    [set]                            # fixed overrides of every run (optional)
    "integrator.name" = "exponential"

Keys are dotted case keys in quotes and values are TOML values, exactly as
``--set KEY=VALUE`` takes them (:func:`sph1d.casefile.apply_overrides`): a
table value replaces the whole table. The runs are the product of the
``[sweep]`` axes and the ``[zip.NAME]`` groups, in the order they are written,
the last axis varying fastest (as :func:`itertools.product` and numpy's C
order). Each dimension of the combined result is named after its key with
dots as underscores (``domain_particles``), or after its zip group; a
[sweep] list holds each value once, a zip each combination of values once.

:func:`read_spec` checks the spec's own form; :func:`expand` loads every
run's case (so every combination is validated by its model before any runs)
and names the combination in any error.
"""

from __future__ import annotations

import itertools
import math
import re
import tomllib
from collections import Counter
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import attrs

from ..casefile import _literal, check_values
from ..errors import CaseError

#: the top-level keys of a spec
SPEC_KEYS = ("case", "title", "sweep", "zip", "set")

#: names the combined Dataset uses itself; a dimension may not take one
RESERVED = frozenset({"time", "t_star", "output", "particle", "status", "message", "run_key", "elapsed"})

#: more runs than this in one spec is refused (a typo such as a 10**6-long list, not a sweep)
MAX_RUNS = 100_000

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")


@attrs.frozen
class Axis:
    """One dimension of a sweep: its name, the dotted keys it sets, and one tuple of values per point."""

    name: str
    keys: tuple[str, ...]
    values: tuple[tuple[Any, ...], ...]
    zipped: bool = False

    @property
    def where(self) -> str:
        """Where the spec gives it: ``[sweep]`` or ``[zip.NAME]``."""
        return f"[zip.{self.name}]" if self.zipped else "[sweep]"

    def __len__(self) -> int:
        return len(self.values)

    def labels(self, k: int) -> list[Any]:
        """The coordinate labels of key ``k`` along this axis (see :func:`labels`)."""
        return labels([v[k] for v in self.values])

    def index_labels(self) -> list[Any]:
        """The labels of the dimension itself: its key's, or a zip's values joined (``"morris / none"``)."""
        if len(self.keys) == 1:
            return self.labels(0)
        columns = [[v if isinstance(v, str) else _show(v) for v in (p[k] for p in self.values)]
                   for k in range(len(self.keys))]  # fmt: skip
        return [" / ".join(point) for point in zip(*columns, strict=True)]


@attrs.frozen
class Spec:
    """A read sweep spec: the base case, the axes of the product, and the fixed overrides."""

    source: str
    text: str
    case: str
    title: str | None
    axes: tuple[Axis, ...]
    fixed: Mapping[str, Any]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a) for a in self.axes)

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    def points(self) -> Iterator[tuple[tuple[int, ...], dict[str, Any]]]:
        """Each run's index (one per axis) and overrides (the fixed ones, then the axes' values)."""
        for index in itertools.product(*(range(len(a)) for a in self.axes)):
            overrides = dict(self.fixed)
            for axis, k in zip(self.axes, index, strict=True):
                overrides.update(zip(axis.keys, axis.values[k], strict=True))
            yield index, overrides

    def describe(self, index: tuple[int, ...]) -> str:
        """The combination at ``index`` as ``key=value`` pairs (TOML literals), for messages."""
        parts = []
        for axis, k in zip(self.axes, index, strict=True):
            parts += [f"{key}={_show(v)}" for key, v in zip(axis.keys, axis.values[k], strict=True)]
        return ", ".join(parts) or "the base case"


def _show(value: Any) -> str:
    try:
        return _literal(value)
    except TypeError:  # pragma: no cover - TOML values are literals
        return repr(value)


def labels(values: list[Any]) -> list[Any]:
    """Coordinate labels for an axis' values: the numbers or strings themselves, else their TOML text.

    All numbers (not booleans) stay numbers and all strings stay strings; any
    other mix (booleans, lists, tables, numbers with strings) is labelled by
    each value's TOML literal, so every coordinate is a plain netCDF type.
    """
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
        return list(values)
    if all(isinstance(v, str) for v in values):
        return list(values)
    return [_show(v) for v in values]


def read_spec(path: str | Path) -> Spec:
    """Read and check a sweep spec file (its form; the runs' cases are checked by :func:`expand`)."""
    from ..files import probe

    p = Path(path)
    what, why = probe(p)
    if what == "bad":
        raise CaseError(f"sweep spec {str(p)[:80]!r}: cannot be read: {why}")
    if what == "dir":
        raise CaseError(f"sweep spec {str(p)!r} is a directory; give a TOML file")
    if what != "file":
        raise CaseError(f"sweep spec {str(p)!r} does not exist")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError(f"{p}: cannot be read: {exc}") from None
    return parse_spec(text, str(p), base=p.parent)


def parse_spec(text: str, source: str, base: Path | None = None) -> Spec:
    """A :class:`Spec` from TOML text; ``base`` is the folder a relative case path is taken from."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{source}: not a valid TOML sweep spec: {exc}") from None
    except RecursionError:
        raise CaseError(f"{source}: tables or lists nested too deep to read") from None
    check_values(doc, source)
    unknown = sorted(set(doc) - set(SPEC_KEYS))
    if unknown:
        raise CaseError(
            f"{source}: unknown key {', '.join(map(repr, unknown))}; a sweep spec has: {', '.join(SPEC_KEYS)}"
        )
    case = doc.get("case")
    if not isinstance(case, str) or not case:
        raise CaseError(f"{source}: case = {case!r}: expected a bundled case name or a case file (a string)")
    if (case.endswith(".toml") or "/" in case) and base is not None and not Path(case).is_absolute():
        case = str(base / case)
    title = doc.get("title")
    if title is not None and not isinstance(title, str):
        raise CaseError(f"{source}: title = {title!r}: expected a string")
    fixed = _table(doc, "set", source)
    for key in fixed:
        _check_key(key, "[set]", source)
    axes: list[Axis] = []
    for section in [k for k in doc if k in ("sweep", "zip")]:  # in the order the spec gives them
        (_sweep_axes if section == "sweep" else _zip_axes)(_table(doc, section, source), source, axes)
    _check_axes(axes, fixed, source)
    spec = Spec(source, text, case, title, tuple(axes), fixed)
    if spec.size > MAX_RUNS:
        raise CaseError(
            f"{source}: {spec.size} runs ({' x '.join(map(str, spec.shape))}); at most {MAX_RUNS}"
        )
    return spec


def _sweep_axes(table: dict[str, Any], source: str, axes: list[Axis]) -> None:
    """One axis per key of ``[sweep]``."""
    for key, values in table.items():
        _check_key(key, "[sweep]", source)
        where = f"[sweep] {_show_key(key)}"
        vals = _values(values, where, source)
        axes.append(Axis(key.replace(".", "_"), (key,), tuple((v,) for v in vals)))


def _zip_axes(table: dict[str, Any], source: str, axes: list[Axis]) -> None:
    """One axis per ``[zip.NAME]`` group, its keys varied together."""
    for name, group in table.items():
        where = f"[zip.{name}]"
        if not isinstance(group, dict) or not group:
            raise CaseError(
                f"{source}: {where}: expected a table of dotted keys to lists of values, varied together"
            )
        if not _NAME.match(name):
            raise CaseError(
                f"{source}: {where}: a zip group names a dimension: letters, digits and underscores,"
                " starting with a letter"
            )
        columns = []
        for key, values in group.items():
            _check_key(key, where, source)
            columns.append(_values(values, f"{where} {_show_key(key)}", source, unique=False))
        lengths = {len(c) for c in columns}
        if len(lengths) > 1:
            sizes = ", ".join(f"{_show_key(k)} has {len(c)}" for k, c in zip(group, columns, strict=True))
            raise CaseError(f"{source}: {where}: the lists of a zip must have one length; {sizes}")
        points = [tuple(_show(v) for v in p) for p in zip(*columns, strict=True)]
        counts = Counter(points)
        twice = next((p for p in points if counts[p] > 1), None)
        if twice is not None:
            raise CaseError(f"{source}: {where}: the values {', '.join(twice)} come twice; each point once")
        axes.append(Axis(name, tuple(group), tuple(zip(*columns, strict=True)), zipped=True))


def _show_key(key: str) -> str:
    return f'"{key}"' if "." in key else key


def _table(doc: Mapping[str, Any], key: str, source: str) -> dict[str, Any]:
    value = doc.get(key, {})
    if not isinstance(value, dict):
        raise CaseError(f"{source}: {key} = {value!r:.60}: expected a table [{key}]")
    return dict(value)


def _check_key(key: str, where: str, source: str) -> None:
    if not key or not all(key.split(".")):
        raise CaseError(
            f"{source}: {where} {key!r}: an empty key component; keys are like 'domain.particles'"
        )


def _values(values: Any, where: str, source: str, *, unique: bool = True) -> list[Any]:
    if isinstance(values, dict):
        raise CaseError(
            f"{source}: {where}: a table, not a list of values; write each dotted key in quotes"
            ' ("domain.particles" = [25, 50]), since an unquoted one makes nested tables'
        )
    if not isinstance(values, list):
        raise CaseError(f"{source}: {where} = {_show(values)}: expected a list of values, one per run")
    if not values:
        raise CaseError(f"{source}: {where} = []: an empty list (nothing to run); give at least one value")
    if len(values) > MAX_RUNS:  # refused before anything is done per value
        raise CaseError(
            f"{source}: {where}: {len(values)} values, more runs than the {MAX_RUNS} a sweep may have"
        )
    if unique:
        counts = Counter(_show(v) for v in values)  # linear: a list of 200,000 values took minutes
        repeated = sorted(s for s, n in counts.items() if n > 1)
        if repeated:
            raise CaseError(f"{source}: {where}: the value {repeated[0]} is repeated; each value once")
    return list(values)


def _check_axes(axes: list[Axis], fixed: Mapping[str, Any], source: str) -> None:
    """No key set twice (or one inside another), no two dimensions of one name, none reserved."""
    owners: dict[str, str] = {key: "[set]" for key in fixed}
    for axis in axes:
        for key in axis.keys:
            here = axis.where
            for other, where in owners.items():
                if key == other or key.startswith(other + ".") or other.startswith(key + "."):
                    raise CaseError(
                        f"{source}: {_show_key(key)} in {here} and {_show_key(other)} in {where}:"
                        " a key is varied or set in one place only"
                    )
            owners[key] = here
    names = [a.name for a in axes]
    for name in names:
        if names.count(name) > 1:
            raise CaseError(
                f"{source}: two dimensions are named {name!r} (a key's dots become underscores);"
                " rename the zip group"
            )
        if name in RESERVED:
            raise CaseError(
                f"{source}: a dimension named {name!r} clashes with a name of the sweep's result;"
                f" reserved: {', '.join(sorted(RESERVED))}"
            )
