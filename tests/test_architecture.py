"""The architecture, checked on the installed package's source: who imports whom.

Every module of the installed ``sph1d`` is parsed with :mod:`ast` (imports at
module level and inside functions, relative imports resolved) into a module
import graph, as Python runs it: importing ``a.b.c`` runs ``a/__init__.py``
and ``a/b/__init__.py`` first, so an import of ``sph1d.fixed.x`` is also an
edge to ``sph1d.fixed``. A module's own parent packages are left out of its
edges: Python has imported them before the module itself runs.

The rules (docs in ``sph1d/__init__.py``): no import cycle between modules;
the core (``sph1d/*.py`` and ``sph1d.integrators``) never imports an engine, nor
switches on an engine's name (``"fixed"``, ``"moving"``: it asks ``sph1d.engine``);
neither engine imports the other.
"""

from __future__ import annotations

import ast
import importlib.util
import itertools
import json
import pkgutil
import re
import subprocess
import sys
import textwrap
from collections.abc import Iterable, Mapping
from functools import cache
from pathlib import Path

import attrs
import pytest

PACKAGE = "sph1d"
ENGINES = ("sph1d.fixed", "sph1d.moving")


@attrs.frozen
class Import:
    """One import statement's target module, where it is, and whether it runs."""

    target: str
    line: int
    runs: bool  # False under ``if TYPE_CHECKING:``
    statement: str  # the module the statement names (``target`` may be a parent package it runs)


@cache
def modules() -> dict[str, Path]:
    """Every module of the installed package, by dotted name, and its source file."""
    found: dict[str, Path] = {}
    todo = [PACKAGE]
    while todo:
        package = todo.pop()
        spec = importlib.util.find_spec(package)
        assert spec is not None and spec.origin is not None, f"cannot find package {package}"
        found[package] = Path(spec.origin)
        for location in spec.submodule_search_locations or ():
            for info in pkgutil.iter_modules([location]):
                name = f"{package}.{info.name}"
                if info.ispkg:
                    todo.append(name)
                else:
                    found[name] = Path(location) / f"{info.name}.py"
    return found


def _is_package(name: str) -> bool:
    return modules()[name].name == "__init__.py"


def _with_parents(name: str) -> list[str]:
    """``a.b.c`` -> ``[a, a.b, a.b.c]``: what importing ``a.b.c`` runs."""
    parts = name.split(".")
    return [".".join(parts[: k + 1]) for k in range(len(parts))]


def _type_checking_lines(tree: ast.Module) -> set[int]:
    """The lines of ``if TYPE_CHECKING:`` blocks (their imports do not run)."""
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If):
            test = node.test
            name = test.attr if isinstance(test, ast.Attribute) else getattr(test, "id", None)
            if name == "TYPE_CHECKING":
                for child in node.body:
                    lines.update(range(child.lineno, (child.end_lineno or child.lineno) + 1))
    return lines


def imports_of(name: str) -> list[Import]:
    """The sph1d modules that importing ``name`` (or calling its functions) imports."""
    known = modules()
    tree = ast.parse(known[name].read_text(encoding="utf-8"), str(known[name]))
    skipped = _type_checking_lines(tree)
    # the package a relative import starts from: a package's own name, a module's parent
    here = name if _is_package(name) else name.rpartition(".")[0]
    out: list[Import] = []

    def add(target: str, node: ast.stmt, statement: str) -> None:
        out.append(Import(target, node.lineno, node.lineno not in skipped, statement))

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                for target in _with_parents(alias.name):
                    add(target, node, alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here.split(".")
                base = base[: len(base) - (node.level - 1)]
                assert base, f"{name}:{node.lineno}: relative import beyond the top-level package"
                origin = ".".join(base + ([node.module] if node.module else []))
            else:
                origin = node.module or ""
            for target in _with_parents(origin):
                add(target, node, origin)
            for alias in node.names:  # `from pkg import mod` imports the submodule pkg.mod
                if f"{origin}.{alias.name}" in known:
                    add(f"{origin}.{alias.name}", node, f"{origin}.{alias.name}")
    own = set(_with_parents(name))  # already imported before this module runs
    return [i for i in out if i.target in known and i.target not in own]


def graph(*, running_only: bool) -> dict[str, dict[str, Import]]:
    """``{module: {imported module: its first import}}``."""
    edges: dict[str, dict[str, Import]] = {}
    for name in sorted(modules()):
        edges[name] = {}
        for imp in imports_of(name):
            if imp.runs or not running_only:
                edges[name].setdefault(imp.target, imp)
    return edges


def find_cycle(edges: Mapping[str, Iterable[str]]) -> list[str] | None:
    """One import cycle ``[a, b, ..., a]``, or None."""
    state: dict[str, int] = {}  # 1 on the current path, 2 done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return [*path[path.index(nxt) :], nxt]
            if nxt not in state and (cycle := visit(nxt)) is not None:
                return cycle
        path.pop()
        state[node] = 2
        return None

    for node in sorted(edges):
        if node not in state and (cycle := visit(node)) is not None:
            return cycle
    return None


def all_cycles(edges: Mapping[str, Iterable[str]]) -> list[list[str]]:
    """One cycle through each group of modules that import each other (strongly connected)."""
    reach = {a: _reachable(edges, a) for a in edges}
    groups: list[set[str]] = []
    for a in sorted(edges):
        if a in reach[a] and not any(a in g for g in groups):
            groups.append({b for b in reach[a] if a in reach[b]})
    out = []
    for g in groups:
        cycle = find_cycle({a: [b for b in edges[a] if b in g] for a in g})
        assert cycle is not None
        out.append(cycle)
    return out


def _reachable(edges: Mapping[str, Iterable[str]], start: str) -> set[str]:
    seen: set[str] = set()
    todo = list(edges.get(start, ()))
    while todo:
        node = todo.pop()
        if node not in seen:
            seen.add(node)
            todo.extend(edges.get(node, ()))
    return seen


def _describe(a: str, imp: Import) -> str:
    via = "" if imp.statement == imp.target else f" (importing {imp.statement} runs it)"
    return f"{a} imports {imp.target}{via}  [{modules()[a]}:{imp.line}]"


def _in(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


def _violations(importers: list[str], forbidden: tuple[str, ...]) -> list[str]:
    """Every import of a module of ``forbidden`` by one of ``importers`` (``TYPE_CHECKING`` ones too)."""
    edges = graph(running_only=False)
    return [
        _describe(a, imp)
        for a in importers
        for b, imp in sorted(edges[a].items())
        if any(_in(b, f) for f in forbidden)
    ]


# -- the graph builder itself -------------------------------------------------------------


def test_every_module_is_found():
    names = set(modules())
    assert {"sph1d", "sph1d.cli", "sph1d.integrators", "sph1d.integrators.base"} <= names
    assert {"sph1d.fixed", "sph1d.fixed.model", "sph1d.moving", "sph1d.moving.model"} <= names


def test_imports_are_resolved_as_python_runs_them():
    # sph1d/fixed/model.py: `from .. import integrators` at module level, `from .assembly import
    # assemble` inside a method, `from . import analysis as _analysis`
    targets = {i.target for i in imports_of("sph1d.fixed.model")}
    assert {"sph1d.integrators", "sph1d.fixed.assembly", "sph1d.fixed.analysis", "sph1d.case"} <= targets
    assert "sph1d.fixed" not in targets and "sph1d" not in targets  # its own parents ran before it
    # an import of a submodule of another package runs that package's __init__ too
    # (sph1d/integrators/spectrum.py imports sph1d.spectrum; sph1d/fixed/assembly.py imports
    # sph1d.fixed.operators, its own package's module, whose __init__ already ran)
    assert {"sph1d.spectrum", "sph1d.system"} <= {i.target for i in imports_of("sph1d.integrators.spectrum")}
    assert "sph1d.fixed.operators" in {i.target for i in imports_of("sph1d.fixed.assembly")}


def test_find_cycle_finds_a_cycle_and_only_a_cycle():
    assert find_cycle({"a": ["b"], "b": ["c"], "c": []}) is None
    assert find_cycle({"a": ["b", "c"], "b": ["c"], "c": []}) is None  # a diamond is no cycle
    assert find_cycle({"a": ["b"], "b": ["c"], "c": ["a"]}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": ["b"], "b": ["b"]}) == ["b", "b"]
    two = {"a": ["b"], "b": ["a"], "c": ["d"], "d": ["e"], "e": ["c"], "f": ["a"]}
    assert all_cycles(two) == [["a", "b", "a"], ["c", "d", "e", "c"]]
    assert all_cycles({"a": ["b"], "b": []}) == []


# -- the rules -----------------------------------------------------------------------------


def test_no_import_cycles():
    """Imports that run (at module level or in a function; not under TYPE_CHECKING) form no cycle."""
    edges = graph(running_only=True)
    cycles = all_cycles(edges)
    report = [
        "import cycle "
        + " -> ".join(c)
        + ":\n"
        + "\n".join(f"  {_describe(a, edges[a][b])}" for a, b in itertools.pairwise(c))
        for c in cycles
    ]
    assert not cycles, "\n".join(report)


def test_the_core_never_imports_an_engine():
    core = [n for n in modules() if not any(_in(n, e) for e in ENGINES)]
    assert "sph1d.cli" in core and "sph1d.integrators.base" in core
    bad = _violations(core, ENGINES)
    assert not bad, "core modules import an engine (they must find it through sph1d.bundles):\n" + "\n".join(
        bad
    )


@pytest.mark.parametrize(("engine", "other"), [ENGINES, ENGINES[::-1]])
def test_an_engine_never_imports_the_other(engine, other):
    bad = _violations([n for n in modules() if _in(n, engine)], (other,))
    assert not bad, f"{engine} imports {other}:\n" + "\n".join(bad)


# -- the registries the command line lists ---------------------------------------------------

_LIST_SCRIPT = textwrap.dedent(
    """
    import contextlib, io, json
    from sph1d import registry
    registry.load_bundles()
    before = list(registry.REGISTRIES)
    from sph1d.cli import main
    def listing(*args):
        out = io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
            try:
                status = main(["list", *args])
            except (SystemExit, Exception) as exc:
                status = f"{type(exc).__name__}: {exc}"
        return out.getvalue() if status == 0 else f"sph1d list {' '.join(args)}: status {status}"
    print(json.dumps({
        "before": before,
        "listing": listing(),
        "by_key": {key: listing(key) for key in registry.REGISTRIES},
        "registries": {
            key: {
                "plural": reg.plural,
                "names": reg.names(),
                "base": None if reg.base is None else f"{reg.base.__module__}.{reg.base.__qualname__}",
            }
            for key, reg in registry.REGISTRIES.items()
        },
    }))
    """
)


def _sections(text: str) -> dict[str, list[str]]:
    """``sph1d list`` output as ``{heading: [names]}``, in order."""
    out: dict[str, list[str]] = {}
    for line in text.splitlines():
        if line and not line.startswith(" "):
            assert line.endswith(":"), line
            heading = out.setdefault(line[:-1], [])
        elif line.startswith("  ") and not line.startswith("   "):  # a name (deeper: its parameters)
            heading.append(line.split()[0])
    return out


@pytest.fixture(scope="module")
def listed() -> dict:
    """What `sph1d list` prints and what sph1d.registry holds, in a fresh interpreter."""
    proc = subprocess.run(
        [sys.executable, "-c", _LIST_SCRIPT], capture_output=True, text=True, timeout=120, check=False
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_sph1d_list_shows_exactly_the_registries(listed):
    regs = listed["registries"]
    # the command line imports no registry that load_bundles() does not already bring in
    assert list(regs) == listed["before"]
    sections = _sections(listed["listing"])
    assert list(sections) == [r["plural"] for r in regs.values()] + ["cases (bundled)"]
    for reg in regs.values():
        assert sections[reg["plural"]] == reg["names"], reg["plural"]
    for key, text in listed["by_key"].items():
        assert _sections(text) == {regs[key]["plural"]: regs[key]["names"]}, key


def test_every_registry_has_a_base_class(listed):
    unset = [key for key, reg in listed["registries"].items() if reg["base"] is None]
    assert not unset, f"registries without a base class (they accept any class): {unset}"
    assert listed["registries"]["kernel"]["base"] == "sph1d.kernels.Kernel"
    assert listed["registries"]["model"]["base"] == "sph1d.model.Model"


#: string constants naming an engine the core may keep: lazy submodule names, and the default
#: model's name (a model, not an engine: cases without [model] are fixed-particle cases)
ALLOWED = {("sph1d", "fixed"), ("sph1d", "moving"), ("sph1d.model", "fixed")}
ENGINE_WORD = re.compile(r"\b(fixed|moving)[- ]particle|^(fixed|moving)$")


def test_the_core_switches_on_no_engine_name():
    """No string constant "fixed", "moving" or "fixed-particle ..." in the core's code (docstrings aside)."""
    found = []
    for name, path in modules().items():
        if any(name == e or name.startswith(e + ".") for e in ENGINES):
            continue
        tree = ast.parse(path.read_text())
        docstrings = {
            id(node.body[0].value)
            for node in ast.walk(tree)
            if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
            and node.body
            and isinstance(node.body[0], ast.Expr)
            and isinstance(node.body[0].value, ast.Constant)
        }
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Constant)
                and isinstance(node.value, str)
                and id(node) not in docstrings
                and ENGINE_WORD.search(node.value)
                and (name, node.value) not in ALLOWED
            ):
                found.append(f"{name}:{node.lineno}: {node.value!r}")
    assert not found, "the core names an engine (ask sph1d.engine instead):\n" + "\n".join(found)
