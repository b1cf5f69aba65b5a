"""The documentation site: maths typeset on every page, the gallery covering every bundled case.

``mkdocs build --strict`` (the docs extra) builds the site; these checks need none of it but
``pymdownx`` where it is installed.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from sph1d.casefile import bundled_cases

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _config() -> dict:
    """mkdocs.yml (PyYAML comes with the docs extra; without it the test is skipped)."""
    yaml = pytest.importorskip("yaml")

    class Loader(yaml.SafeLoader):
        """A tag (``!!python/name``) a safe load refuses is read as None; none is checked here."""

    Loader.add_multi_constructor("", lambda loader, suffix, node: None)
    return yaml.load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"), Loader=Loader)


def _pages() -> list[Path]:
    return sorted(DOCS.glob("*.md"))


def test_maths_is_typeset_by_arithmatex_and_mathjax():
    config = _config()
    ext = [e for e in config["markdown_extensions"] if isinstance(e, dict) and "pymdownx.arithmatex" in e]
    assert ext and ext[0]["pymdownx.arithmatex"]["generic"] is True
    scripts = config["extra_javascript"]
    assert "javascripts/mathjax.js" in scripts and any("mathjax@3" in s for s in scripts)
    assert "processHtmlClass" in (DOCS / "javascripts" / "mathjax.js").read_text(encoding="utf-8")


def _outside_code(text: str) -> list[str]:
    """The page's lines outside fenced code blocks."""
    lines, fenced = [], False
    for line in text.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if not fenced:
            lines.append(line)
    return lines


@pytest.mark.parametrize("page", _pages(), ids=lambda p: p.name)
def test_display_maths_stands_on_its_own_lines(page):
    """``$$`` opens and closes a block on lines of their own, in pairs (arithmatex reads no other)."""
    lines = _outside_code(page.read_text(encoding="utf-8"))
    fences = [k for k, line in enumerate(lines) if "$$" in line]
    assert len(fences) % 2 == 0, f"{page.name}: an unclosed $$ block"
    for k in fences:
        assert lines[k].strip() == "$$", f"{page.name}: '$$' shares its line: {lines[k].strip()[:80]}"
    for start in fences[::2]:
        assert start == 0 or not lines[start - 1].strip(), f"{page.name}: no blank line before $$"


def test_the_gallery_shows_every_bundled_case():
    page = (DOCS / "gallery.md").read_text(encoding="utf-8")
    shown = set(re.findall(r"^## (\S+)$", page, flags=re.M))
    missing = sorted(set(bundled_cases()) - shown)
    assert not missing, f"docs/gallery.md lacks {missing}: run python3 docs/make_gallery.py"
    for name in shown:
        assert (DOCS / "figures" / "gallery" / f"{name}.png").is_file(), name
    assert "**Failed**" not in page


def test_the_landing_page_shows_a_figure_and_three_steps():
    page = (DOCS / "index.md").read_text(encoding="utf-8")
    figures = re.findall(r"!\[[^\]]+\]\(([^)]+)\)", page)
    assert figures and all((DOCS / f).is_file() for f in figures)
    assert re.search(r"^## Three steps$", page, flags=re.M)
    assert [int(n) for n in re.findall(r"^(\d)\. \*\*", page, flags=re.M)] == [1, 2, 3]
    nav = str(_config()["nav"])
    for target in re.findall(r"\]\(([\w/-]+\.(?:md|ipynb))\)", page):
        assert target in nav, f"index.md links {target}, which is not in the site's nav"


def test_the_gallery_script_writes_a_case_section(tmp_path):
    """docs/make_gallery.py on one case: its section, figure and error table, and no other case."""
    pytest.importorskip("matplotlib")
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_gallery", DOCS / "make_gallery.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.main(["heat_dirichlet", "--out", str(tmp_path)]) == 0
    page = (tmp_path / "gallery.md").read_text(encoding="utf-8")
    assert re.findall(r"^## (\S+)$", page, flags=re.M) == ["heat_dirichlet"]
    assert "max|err|/dT" in page and "![heat_dirichlet" in page
    assert (tmp_path / "figures" / "gallery" / "heat_dirichlet.png").stat().st_size > 10_000
    with pytest.raises(SystemExit):
        module.main(["no_such_case", "--out", str(tmp_path)])
