"""A griffe extension that renders the reST in sph1d's docstrings as the Markdown mkdocstrings reads.

The docstrings are numpy style with Sphinx markup in their prose; loaded by mkdocstrings-python
(``extensions`` in mkdocs.yml), this rewrites, before the docstrings are parsed:

* roles (``:class:`~sph1d.model.Model```, ``:mod:`.explicit```, ``:func:`text <target>```) into
  optional cross-references: a link where the target is on the site, inline code where it is not
  (no warning, so ``mkdocs build --strict`` does not fail on a reference to an undocumented name);
  inside code (fenced or indented blocks, doctests, tables) a role becomes its plain text;
* simple tables (``====  ====`` rules) into aligned preformatted blocks, the header underlined;
* doctest lines (``>>>``) into ``pycon`` code blocks (Markdown would read ``>`` as a quote);
* a paragraph ending in ``::`` into one ending in ``:`` (its indented block is already code).

The source files are not changed; only what the site shows.
"""

from __future__ import annotations

import html
import re
from typing import Any

import griffe

_ROLE = re.compile(r":(?:py:)?(?P<role>func|meth|class|mod|attr|data|exc|obj|const):`(?P<body>[^`]+)`")
_TITLED = re.compile(r"^(?P<title>.*?)\s*<(?P<target>[^<>]+)>$")
_RULE = re.compile(r"^\s*=+(?:\s+=+)+\s*$")
_CALLABLE = {"func", "meth"}


def _title_target(match: re.Match[str]) -> tuple[str, str]:
    """What a role shows and what it points at, as Sphinx reads ``~``, ``.`` and ``title <target>``."""
    body = match["body"].strip()
    titled = _TITLED.match(body)
    if titled:
        return titled["title"], titled["target"].strip().lstrip("~")
    target = body.lstrip("~")
    title = target.rsplit(".", 1)[-1] if body.startswith("~") else target.lstrip(".")
    if match["role"] in _CALLABLE and not title.endswith(")"):
        title += "()"
    return title, target


def _context(obj: griffe.Object) -> tuple[str, str | None]:
    """The module path and (for a class or its members) the class path a relative target is read in."""
    module = obj if obj.is_module else obj.module
    cls = obj if obj.is_class else (obj.parent if obj.parent is not None and obj.parent.is_class else None)
    return module.path, cls.path if cls is not None else None


def _exists(obj: griffe.Object, path: str) -> bool:
    try:
        obj.modules_collection[path]
    except (KeyError, ValueError, AttributeError, griffe.AliasResolutionError, griffe.CyclicAliasError):
        return False
    return True


def _resolve(obj: griffe.Object, target: str) -> str:
    """An absolute dotted path for ``target`` as Sphinx would look it up from ``obj``."""
    module, cls = _context(obj)
    if target.startswith("."):
        candidates = [f"{module}{target}"] + ([f"{cls}{target}"] if cls else [])
    elif "." not in target:
        candidates = ([f"{cls}.{target}"] if cls else []) + [f"{module}.{target}", target]
    else:
        candidates = [target, f"{module}.{target}"]
    return next((c for c in candidates if _exists(obj, c)), candidates[0].lstrip("."))


def _roles(obj: griffe.Object, line: str) -> str:
    """``line`` with each role an optional cross-reference (a link if autorefs knows the target)."""

    def link(match: re.Match[str]) -> str:
        title, target = _title_target(match)
        identifier = html.escape(_resolve(obj, target))
        return f'<autoref identifier="{identifier}" optional><code>{html.escape(title)}</code></autoref>'

    return _ROLE.sub(link, line)


def _plain_roles(line: str) -> str:
    """``line`` with each role as the text it shows (for code, where a link cannot go)."""
    return _ROLE.sub(lambda m: _title_target(m)[0], line)


def _plain(cell: str) -> str:
    """A table cell's text without inline markup (the block it goes into is already monospace)."""
    return re.sub(r"``(.+?)``", r"\1", _plain_roles(cell))


def _table_end(lines: list[str], i: int) -> int | None:
    """The end (exclusive) of the simple table whose top rule is ``lines[i]``, or None."""
    j, rules = i, 0
    while j < len(lines) and rules < 3 and (lines[j].strip() or rules == 0):
        rules += bool(_RULE.match(lines[j]))
        j += 1
    return j if rules == 3 else None


def _table(lines: list[str]) -> list[str]:
    """A reST simple table (its three rules included) as an aligned ``text`` block."""
    rule = next(ln for ln in lines if _RULE.match(ln))
    spans = [(m.start(), m.end()) for m in re.finditer(r"=+", rule)]
    rows: list[list[str] | None] = []
    for ln in lines:
        if _RULE.match(ln):
            rows.append(None)
            continue
        starts = [s for s, _ in spans] + [max(len(ln), spans[-1][1]) + 1]
        rows.append([_plain(ln[starts[k] : starts[k + 1]].strip()) for k in range(len(spans))])
    widths = [max((len(r[k]) for r in rows if r is not None), default=1) for k in range(len(spans))]
    out = ["```text"]
    for k, r in enumerate(rows):
        if r is not None:
            out.append("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip())
        elif 0 < k < len(rows) - 1:  # the rule under the header; the outer two are left out
            out.append("  ".join("-" * w for w in widths))
    out.append("```")
    return out


def rest_to_markdown(obj: griffe.Object, text: str) -> str:
    """``text`` (a docstring of ``obj``) with its reST markup rewritten as Markdown."""
    lines = text.splitlines()
    out: list[str] = []
    fenced = False
    indented = False  # in an indented (literal) block: a blank line, then lines indented 4 or more
    previous = ""
    i = 0
    while i < len(lines):
        ln = lines[i]
        if ln.lstrip().startswith("```"):
            fenced = not fenced
        if ln.strip():
            indented = ln.startswith("    ") and (indented or not previous.strip())
        end = None
        if fenced or indented:
            out.append(_plain_roles(ln))
        elif _RULE.match(ln) and (end := _table_end(lines, i)) is not None:
            out.extend(_table(lines[i:end]))
        elif ln.lstrip().startswith(">>>"):
            end = i
            while end < len(lines) and lines[end].strip():
                end += 1
            indent = ln[: len(ln) - len(ln.lstrip())]
            out.extend([f"{indent}```pycon", *map(_plain_roles, lines[i:end]), f"{indent}```"])
        elif ln.rstrip().endswith("::") and not ln.lstrip().startswith(("..", ":")):
            stripped = ln.rstrip()[:-2].rstrip()
            out.append(_roles(obj, f"{stripped}:" if stripped else ""))
        else:
            out.append(_roles(obj, ln))
        i = end if end is not None else i + 1
        previous = lines[i - 1]
    return "\n".join(out)


class RestMarkup(griffe.Extension):
    """Rewrite each docstring's reST markup once the object tree is complete (targets can be looked up)."""

    def on_object(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        if obj.is_alias or obj.docstring is None:
            return
        obj.docstring.value = rest_to_markdown(obj, obj.docstring.value)
