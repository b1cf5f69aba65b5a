"""Packaging: every subpackage ships, and bundled cases run from an installed wheel."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = ROOT / "pyproject.toml"


def test_every_subpackage_is_listed_in_pyproject():
    if not PYPROJECT.exists():
        pytest.fail(f"{PYPROJECT} not found: the tests run from a source checkout")
    listed = set(tomllib.loads(PYPROJECT.read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "sph1d").rglob("__init__.py")}
    assert found - listed == set(), f"subpackages a wheel would leave out: {sorted(found - listed)}"
    assert "sph1d._cases" in listed  # cases/ mapped into the package


def test_bundled_cases_are_package_data():
    from sph1d.casefile import bundled_cases

    names = set(bundled_cases())
    on_disk = {p.stem for p in (ROOT / "cases").glob("*.toml")}
    assert on_disk <= names
    assert {"channel_flow", "channel_flow_corrected"} <= names


def test_the_version_is_written_once():
    """pyproject.toml takes the version from sph1d.__version__, and the installed metadata agrees."""
    import importlib.metadata

    import sph1d

    if not PYPROJECT.exists():
        pytest.fail(f"{PYPROJECT} not found: the tests run from a source checkout")
    project = tomllib.loads(PYPROJECT.read_text())
    assert "version" not in project["project"] and "version" in project["project"]["dynamic"]
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "sph1d.__version__"}
    assert importlib.metadata.version("sph1d") == sph1d.__version__


def test_the_package_says_it_is_typed():
    """PEP 561: py.typed ships with the installed package, so type checkers read its annotations."""
    from importlib.resources import files

    assert files("sph1d").joinpath("py.typed").is_file()
    package_data = tomllib.loads(PYPROJECT.read_text())["tool"]["setuptools"]["package-data"]
    assert "py.typed" in package_data["sph1d"]
