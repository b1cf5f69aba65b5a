"""The shipped, user-facing text cites what ships, and nothing private to the project's workshop.

Every user-facing file (the docs pages and the scripts that write them, the case files, the
README, CHANGELOG and CONTRIBUTING, the docstrings and comments of the package and of the
bundled plugins, the benchmark scripts, whose text goes into docs/performance.md) must name its
sources as a user can follow them: a docs page (docs/numerics.md, docs/validation.md, ...) or
the literature (author, journal, year). It must not point at files that do not ship (the design
notes, the paper's text kept beside the repository), at issue numbers or people, or at paths of
the machine a page was generated on. A failure names the file, the line and what matched.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: (pattern, why it is not for users)
FORBIDDEN = [
    (re.compile(r"NUMERICS_REFERENCE"), "a design note that does not ship"),
    (re.compile(r"\bNUMERICS\b"), "a design note that does not ship (cite docs/numerics.md)"),
    (re.compile(r"\b(ARCHITECTURE|FRAMEWORK|NEW_PHYSICS)\b"), "a design note that does not ship"),
    (re.compile(r"\b(CONVENTIONS|NUMERICS|ARCHITECTURE|FRAMEWORK)\.md\b"), "a design note, not shipped"),
    (re.compile(r"shared/"), "a folder that does not ship"),
    (re.compile(r"project card"), "a planning note that does not ship"),
    (re.compile(r"(?i)\bissue [0-9]"), "an issue number"),
    (re.compile(r"(?i)\b(the|project's) issue\b"), "an issue a user cannot read"),
    (re.compile(r"(?i)\bthe lead\b"), "a person, not a source"),
    (re.compile(r"TODO\(lead\)"), "a note to a person"),
    (re.compile(r"/root/"), "a path of the machine the text was written on"),
    (re.compile(r"/work/"), "a path of the machine the text was written on"),
]

#: the user-facing files: (folder or file, name patterns)
SHIPPED = [
    ("README.md", ()),
    ("CHANGELOG.md", ()),
    ("CONTRIBUTING.md", ()),
    ("mkdocs.yml", ()),
    ("pyproject.toml", ()),
    ("docs", ("*.md", "*.py", "*.ipynb")),
    ("cases", ("*.toml",)),
    ("sph1d", ("*.py",)),
    ("plugins", ("*.py", "*.md", "*.toml", "*.txt", "*.cfg")),
    ("benchmarks", ("*.py",)),
]

#: files whose text is being rewritten elsewhere and is cleaned with that rewrite; each must still
#: match (so that it leaves this list the moment it is clean)
PENDING: dict[str, str] = {
    "sph1d/integrators/exponential.py": "sph1d/integrators/ is being rewritten; cleaned with that rewrite",
    "sph1d/integrators/spectrum.py": "sph1d/integrators/ is being rewritten; cleaned with that rewrite",
}

_SKIP_DIRS = {"__pycache__", "build", "dist", ".pytest_cache", "site"}


def shipped_files() -> list[Path]:
    files: set[Path] = set()
    for where, patterns in SHIPPED:
        path = ROOT / where
        if path.is_file():
            files.add(path)
            continue
        for pattern in patterns:
            for found in path.rglob(pattern):
                parts = set(found.relative_to(ROOT).parts)
                if parts & _SKIP_DIRS or any(p.endswith(".egg-info") for p in parts):
                    continue
                files.add(found)
    return sorted(files)


def offences(path: Path) -> list[str]:
    out = []
    text = path.read_text(encoding="utf-8", errors="replace")
    for number, line in enumerate(text.splitlines(), start=1):
        for pattern, why in FORBIDDEN:
            m = pattern.search(line)
            if m:
                out.append(f"{path.relative_to(ROOT)}:{number}: {m.group(0)!r} ({why}): {line.strip()[:120]}")
    return out


def test_the_scan_sees_the_user_facing_files():
    names = {str(p.relative_to(ROOT)) for p in shipped_files()}
    for expected in (
        "README.md",
        "docs/numerics.md",
        "docs/validation.md",
        "docs/make_validation.py",
        "cases/sod.toml",
        "sph1d/fixed/laplacians.py",
        "benchmarks/bench_startup.py",
        "plugins/sph1d-example-plugin/README.md",
    ):
        assert expected in names, expected


def test_user_facing_files_cite_what_ships():
    found = []
    for path in shipped_files():
        rel = str(path.relative_to(ROOT))
        if rel in PENDING:
            continue
        found += offences(path)
    assert not found, "user-facing text that names what does not ship:\n" + "\n".join(found)


@pytest.mark.parametrize("rel", sorted(PENDING))
def test_pending_files_are_still_pending(rel):
    """A file on the PENDING list that is clean must leave the list (and be scanned again)."""
    assert offences(ROOT / rel), f"{rel} is clean now: remove it from PENDING in tests/test_docs.py"


def test_the_patterns_catch_what_they_are_for(tmp_path):
    sample = tmp_path / "sample.md"
    sample.write_text(
        "fine line\nsee NUMERICS_REFERENCE 2.4\nas in shared/paper\nissue 5 says\n"
        "TODO(lead): x\n`/root/.pyenv/bin/sph1d`\nNUMERICS erratum 2\n",
        encoding="utf-8",
    )
    global ROOT
    saved, ROOT = ROOT, tmp_path
    try:
        lines = offences(sample)
    finally:
        ROOT = saved
    assert [entry.split(":")[1] for entry in lines] == ["2", "3", "4", "5", "6", "7"]
    assert lines[0].startswith("sample.md:2: 'NUMERICS_REFERENCE'")
