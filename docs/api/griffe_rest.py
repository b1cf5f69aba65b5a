"""A griffe extension that renders the reST in sph1d's docstrings as the Markdown mkdocstrings reads.

The docstrings are numpy style with Sphinx markup in their prose; loaded by mkdocstrings-python
(``extensions`` in mkdocs.yml), this rewrites, before the docstrings are parsed:

* roles (``:class:`~sph1d.model.Model```, ``:mod:`.explicit```, ``:func:`text <target>```) into
  optional cross-references: a link where the target is on the site, inline code where it is not
  (no warning, so ``mkdocs build --strict`` does not fail on a reference to an undocumented name);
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


def _role(obj: griffe.Object, match: re.Match[str]) -> str:
    body = match["body"].strip()
    titled = _TITLED.match(body)
    if titled:
        title, target = titled["title"], titled["target"].strip()
    else:
        target = body
        short = target.startswith("~")
        target = target.lstrip("~")
        title = target.rsplit(".", 1)[-1] if short else target.lstrip(".")
        if match["role"] in _CALLABLE and not title.endswith(")"):
            title += "()"
    identifier = _resolve(obj, target.lstrip("~"))
    return (
        f'<autoref identifier="{html.escape(identifier)}" optional>'
        f"<code>{html.escape(title)}</code></autoref>"
    )


def _plain(cell: str) -> str:
    """A table cell's text without inline markup (the block it goes into is already monospace)."""
    cell = _ROLE.sub(lambda m: m["body"].lstrip("~").lstrip("."), cell)
    return re.sub(r"``(.+?)``", r"\1", cell)


def _table(lines: list[str]) -> list[str]:
    """A reST simple table (its rules included) as an aligned ``text`` block."""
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


def _blocks(text: str) -> str:
    lines = text.splitlines()
    out: list[str] = []
    i = 0
    fenced = False
    while i < len(lines):
        ln = lines[i]
        if ln.lstrip().startswith("```"):
            fenced = not fenced
        if fenced:
            out.append(ln)
            i += 1
            continue
        if _RULE.match(ln):  # a simple table: three rules, the last one closes it
            j, rules = i, 0
            while j < len(lines) and rules < 3 and (lines[j].strip() or rules == 0):
                rules += bool(_RULE.match(lines[j]))
                j += 1
            if rules == 3:
                out.extend(_table(lines[i:j]))
                i = j
                continue
        if ln.lstrip().startswith(">>>"):
            indent = ln[: len(ln) - len(ln.lstrip())]
            j = i
            while j < len(lines) and lines[j].strip():
                j += 1
            out.extend([f"{indent}```pycon", *lines[i:j], f"{indent}```"])
            i = j
            continue
        if ln.rstrip().endswith("::") and not ln.lstrip().startswith(("..", ":")):
            stripped = ln.rstrip()[:-2].rstrip()
            out.append(f"{stripped}:" if stripped else "")
            i += 1
            continue
        out.append(ln)
        i += 1
    return "\n".join(out)


def rest_to_markdown(obj: griffe.Object, text: str) -> str:
    """``text`` (a docstring of ``obj``) with its reST markup rewritten as Markdown."""
    return _ROLE.sub(lambda m: _role(obj, m), _blocks(text))


class RestMarkup(griffe.Extension):
    """Rewrite each docstring's reST markup once the object tree is complete (targets can be looked up)."""

    def on_object(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        if obj.is_alias or obj.docstring is None:
            return
        obj.docstring.value = rest_to_markdown(obj, obj.docstring.value)
