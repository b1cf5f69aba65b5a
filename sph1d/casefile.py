"""Case files: finding, reading and overriding TOML documents, and writing them back.

A case is a TOML file (``cases/*.toml`` ships inside the package as
``sph1d._cases``, so bundled cases run by name after a plain install). This
module only deals with documents (nested dicts); :mod:`sph1d.case` turns a
document into validated components.
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from .errors import CaseError


def bundled_cases() -> dict[str, Any]:
    """Bundled case names mapped to their resources.

    Installed, the cases are the package data ``sph1d._cases``; in a source
    checkout that was not installed they are the ``cases/`` folder beside the
    package.
    """
    try:
        root: Any = resources.files("sph1d._cases")
    except ModuleNotFoundError:
        root = Path(__file__).resolve().parent.parent / "cases"
    return {p.name[:-5]: p for p in root.iterdir() if p.name.endswith(".toml")}


def read_case(spec: str | Path) -> tuple[dict[str, Any], str]:
    """The TOML document of a case, and where it came from.

    ``spec`` is a bundled name (``"channel_flow"``) or a path to a TOML file.
    """
    from .files import is_file, probe

    path = Path(spec)
    what, why = probe(path)
    if what == "bad":  # a name too long to look up, a folder that cannot be searched
        shown = str(path) if len(str(path)) <= 80 else str(path)[:77] + "..."
        raise CaseError(f"case file {shown!r}: cannot be read: {why}")
    if path.suffix == ".toml" or what != "missing" or "/" in str(spec) or "\\" in str(spec):
        if what == "dir":
            raise CaseError(
                f"case file {str(path)!r} is a directory; give a TOML file or a bundled case name"
            )
        if what != "file":
            msg = f"case file {str(path)!r} does not exist"
            if path.suffix == ".toml" and path.parent == Path() and path.stem in bundled_cases():
                msg += f"; the bundled case is run by its name alone: {path.stem!r}"
            raise CaseError(msg)
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise CaseError(f"{path}: cannot be read: {exc}") from None
        return parse_case(text, str(path)), str(path)
    cases = bundled_cases()
    if str(spec) not in cases and is_file(f"{spec}.toml"):
        raise CaseError(
            f"unknown case {str(spec)!r}: no bundled case has that name; did you mean the file"
            f" {f'{spec}.toml'!r} here? (give the file name, with .toml)"
        )
    if str(spec) not in cases:
        msg = f"unknown case {str(spec)!r}: not a file, and no bundled case has that name; bundled: "
        msg += ", ".join(sorted(cases))
        close = difflib.get_close_matches(str(spec), list(cases), n=1)
        if close:
            msg += f"; did you mean {close[0]!r}?"
        raise CaseError(msg)
    return parse_case(cases[str(spec)].read_text(encoding="utf-8"), f"bundled:{spec}"), f"bundled:{spec}"


#: Deepest nesting of tables and lists a case document may have (the bundled ones need 3).
MAX_DEPTH = 16


def parse_case(text: str, source: str) -> dict[str, Any]:
    """Parse TOML text; a syntax error names the file, line and column; :func:`check_values` checks it."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{source}: not a valid TOML case file: {exc}") from None
    except RecursionError:
        raise CaseError(f"{source}: tables or lists nested too deep to read") from None
    check_values(doc, source)
    return doc


def check_values(value: Any, source: str, where: str = "", depth: int = 0) -> None:
    """Refuse what TOML allows but no number field can hold, wherever it stands in a document.

    An integer beyond the range of a float (TOML integers are unbounded in
    Python: ``1`` followed by 400 zeros) would overflow the moment a
    component converts it, and nesting deeper than :data:`MAX_DEPTH` would
    exhaust the recursion of every later walk of the document; both are
    answered here, naming the key.
    """
    if depth > MAX_DEPTH:
        raise CaseError(f"{source}: {where or 'the document'}: nested more than {MAX_DEPTH} levels deep")
    if isinstance(value, bool):
        return
    if isinstance(value, int):
        if abs(value) > _FLOAT_MAX:
            raise CaseError(
                f"{source}: {where} = {str(value)[:12]}... ({len(str(abs(value)))} digits): a number must lie"
                " within +-1.8e308 (the largest float)"
            )
        return
    if isinstance(value, dict):
        for k, v in value.items():
            check_values(v, source, f"{where}.{k}" if where else str(k), depth + 1)
    elif isinstance(value, list):
        for k, v in enumerate(value):
            check_values(v, source, f"{where}[{k}]", depth + 1)


_FLOAT_MAX = int(__import__("sys").float_info.max)


def parse_value(text: str) -> Any:
    """A ``--set`` value: a TOML literal (``0.1``, ``[1, 2]``, ``"cubic"``), else the bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text
    except RecursionError:
        raise CaseError(f"--set value {text[:40]!r}...: nested too deep to read") from None


def apply_overrides(document: dict[str, Any], overrides: list[str] | dict[str, Any] | None) -> dict[str, Any]:
    """A copy of ``document`` with ``key.sub=value`` overrides applied.

    ``overrides`` is a list of ``"key.sub=value"`` strings (values are TOML
    literals) or a mapping ``{"key.sub": value}``. Intermediate tables are
    created as needed; a key that runs through a non-table is an error.
    """
    doc = _deepcopy(document)
    if overrides is None or (isinstance(overrides, dict | list | tuple) and not overrides):
        return doc  # (an array's truth value is no answer: any other type is refused below)
    items: list[tuple[str, Any]]
    if isinstance(overrides, dict):
        items = list(overrides.items())
    elif isinstance(overrides, list | tuple):
        items = []
        for item in overrides:
            if not isinstance(item, str):
                raise CaseError(f"--set {item!r}: each override is a 'KEY=VALUE' string")
            key, sep, raw = item.partition("=")
            if not sep or not key.strip():
                raise CaseError(f"--set {item!r}: expected KEY=VALUE, e.g. --set domain.particles=50")
            items.append((key.strip(), parse_value(raw.strip())))
    else:
        raise CaseError(
            "overrides must be a list of 'KEY=VALUE' strings or a mapping {'KEY': value},"
            f" got {overrides!r:.60}"
        )
    for key, value in items:
        if not isinstance(key, str):
            raise CaseError(f"--set key {key!r}: keys are dotted strings such as 'domain.particles'")
        check_values(value, "--set", key)
        parts = key.split(".")
        if not all(parts):
            raise CaseError(f"--set {key!r}: empty key component")
        node = doc
        for depth, part in enumerate(parts[:-1]):
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise CaseError(f"--set {key!r}: {'.'.join(parts[: depth + 1])} is a value, not a table")
        node[parts[-1]] = value
    return doc


def _deepcopy(d: Any) -> Any:
    if isinstance(d, dict):
        return {k: _deepcopy(v) for k, v in d.items()}
    if isinstance(d, list):
        return [_deepcopy(v) for v in d]
    return d


# -- writing ------------------------------------------------------------------


def dumps(document: dict[str, Any]) -> str:
    """Serialise a case document (tables of scalars, strings and lists) as TOML.

    Keys whose value is ``None`` are left out (TOML has no null; a missing key
    means "the default"). Round-trips through :func:`tomllib.loads`.
    """
    lines: list[str] = []
    scalars = {k: v for k, v in document.items() if not isinstance(v, dict)}
    for k, v in scalars.items():
        if v is not None:
            lines.append(f"{_key(k)} = {_literal(v)}")
    _tables(document, [], lines)
    return "\n".join(lines).strip() + "\n"


def _tables(node: dict[str, Any], path: list[str], lines: list[str]) -> None:
    for k, v in node.items():
        if not isinstance(v, dict):
            continue
        sub = [*path, k]
        values = {kk: vv for kk, vv in v.items() if not isinstance(vv, dict) and vv is not None}
        if values or not any(isinstance(vv, dict) for vv in v.values()):
            lines.append("")
            lines.append(f"[{'.'.join(_key(p) for p in sub)}]")
            lines.extend(f"{_key(kk)} = {_literal(vv)}" for kk, vv in values.items())
        _tables(v, sub, lines)


def _key(k: str) -> str:
    return k if _BARE.fullmatch(k) else _string(k)


#: TOML's bare keys: ASCII letters, digits, '_' and '-' (str.isalnum also admits '²', 'é', ...)
_BARE = re.compile(r"[A-Za-z0-9_-]+")


def _string(s: str) -> str:
    """A TOML basic string: backslash, quote and every control character (raw ones TOML forbids) escaped."""
    out = []
    for ch in s:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ch == "\n":
            out.append("\\n")
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _literal(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_literal(x) for x in v) + "]"
    if hasattr(v, "tolist"):  # numpy scalars and arrays
        return _literal(v.tolist())
    raise TypeError(f"cannot write {v!r} ({type(v).__name__}) to TOML")


def lookup(doc: Mapping[str, Any], dotted: str) -> Any:
    """The value at a dotted key of a nested document (None where a part is missing)."""
    node: Any = doc
    for part in dotted.split("."):
        if not isinstance(node, Mapping):
            return None
        node = node.get(part)
    return node
