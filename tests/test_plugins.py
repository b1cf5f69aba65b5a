"""Plugins: entry-point discovery in the registries, and the example plugin installed for real.

Registry behaviour (CONVENTIONS, "Registries and plugins"): one entry-point
group per kind, plugins imported only when a registry is asked for a name it
does not know or for its whole list, a broken plugin reported as a
:class:`PluginWarning` naming it while the rest keeps working, and a plugin
that reuses a built-in name warned about and ignored.

The fake plugins here are real distributions as far as
:mod:`importlib.metadata` is concerned: a ``*.dist-info`` folder with
``METADATA`` and ``entry_points.txt`` on ``sys.path``. The example plugin in
``plugins/sph1d-example-plugin`` is built and installed with pip into a
temporary folder, then used through ``python -m sph1d``.

pyproject's pytest configuration turns PluginWarning into an error, so a test
that does not expect one fails if one appears.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import textwrap
import tomllib
import uuid
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path
from types import SimpleNamespace

import attrs
import numpy as np
import pytest
import scipy.sparse.linalg as spla

import sph1d
from sph1d import integrators, kernels, registry
from sph1d.case import load_case, models
from sph1d.errors import CaseError, ParameterError, UnknownComponentError
from sph1d.fixed import boundaries, corrections, laplacians, physics
from sph1d.fixed.assembly import assemble, uniform_particles
from sph1d.moving import boundaries as moving_boundaries
from sph1d.moving import physics as moving_physics
from sph1d.registry import PluginWarning, Registry

ROOT = Path(__file__).resolve().parents[1]
PLUGIN = ROOT / "plugins" / "sph1d-example-plugin"
PLUGIN_CASE = PLUGIN / "cases" / "channel_flow_lucy.toml"
#: The folder holding the sph1d package this suite imports, for the subprocesses.
SPH1D_PATH = Path(sph1d.__file__).resolve().parents[1]
GROUPS = {
    "kernel": "sph1d.kernels",
    "boundary": "sph1d.boundaries",
    "laplacian": "sph1d.laplacians",
    "correction": "sph1d.corrections",
    "integrator": "sph1d.integrators",
    "physics": "sph1d.physics",
    "model": "sph1d.models",
    "moving physics": "sph1d.moving_physics",
    "moving boundary": "sph1d.moving_boundaries",
}


# -- fake installed distributions -------------------------------------------------------


@pytest.fixture
def uid() -> str:
    """A suffix that keeps module, group and distribution names unique to one test."""
    return uuid.uuid4().hex[:8]


@pytest.fixture
def fake_dist(tmp_path, monkeypatch) -> Callable[..., Path]:
    """``make(dist, {group: {name: "module:attr"}}, {module: source})`` -> the site folder.

    Writes ``<dist>-1.0.dist-info/{METADATA,entry_points.txt}`` and the modules
    into a folder put first on ``sys.path``; the modules are dropped from
    ``sys.modules`` afterwards.
    """
    site = tmp_path / "site"
    site.mkdir()
    monkeypatch.syspath_prepend(str(site))
    modules: list[str] = []

    def make(dist: str, entry_points: dict[str, dict[str, str]], sources: dict[str, str]) -> Path:
        info = site / f"{dist.replace('-', '_')}-1.0.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 1.0\n")
        lines = []
        for group, eps in entry_points.items():
            lines.append(f"[{group}]")
            lines += [f"{name} = {value}" for name, value in eps.items()]
        (info / "entry_points.txt").write_text("\n".join(lines) + "\n")
        for module, source in sources.items():
            (site / f"{module}.py").write_text(textwrap.dedent(source))
            modules.append(module)
        importlib.invalidate_caches()
        return site

    yield make
    for module in modules:
        sys.modules.pop(module, None)


@pytest.fixture
def widgets(uid, monkeypatch) -> Registry:
    """A registry of its own (kind "widget", a group no one else uses) with one built-in."""
    monkeypatch.setattr(registry, "REGISTRIES", dict(registry.REGISTRIES))
    reg: Registry = Registry("widget", f"sph1d_test_{uid}.widgets")

    @reg.register("plain", origin="sph1d")
    @attrs.frozen
    class Plain:
        """A built-in widget."""

    return reg


@pytest.fixture
def fresh_kernels(monkeypatch) -> Registry:
    """sph1d's kernel registry, restored after the test, ready to scan its entry points again."""
    reg = kernels.registry
    reg.names()  # built-ins (and anything really installed) in first
    monkeypatch.setattr(reg, "_entries", dict(reg._entries))
    monkeypatch.setattr(reg, "_plugins_loaded", False)
    return reg


#: a kernel plugin: a kernel registry takes only subclasses of sph1d.kernels.Kernel
GOOD_KERNEL_SRC = '''
    import attrs
    from sph1d.kernels import CubicSpline

    @attrs.frozen
    class Good(CubicSpline):
        """A plugin kernel."""
'''

GOOD_SRC = '''
    import attrs

    @attrs.frozen
    class Good:
        """A plugin widget."""

        size: float = 1.0

    def not_a_class():
        return None
'''


# -- registry behaviour ------------------------------------------------------------------


def test_one_entry_point_group_per_kind():
    regs = [
        kernels.registry,
        boundaries.registry,
        laplacians.registry,
        corrections.registry,
        integrators.registry,
        physics.registry,
        models,
        moving_physics.registry,
        moving_boundaries.registry,
    ]
    assert {r.kind: r.group for r in regs} == GROUPS


def test_docs_and_example_declare_the_groups_sph1d_reads():
    docs = (ROOT / "docs" / "plugins.md").read_text(encoding="utf-8")
    for group in GROUPS.values():
        assert f"| `{group}` |" in docs, group
    project = tomllib.loads((PLUGIN / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert project["entry-points"] == {
        "sph1d.kernels": {"lucy": "sph1d_example.kernels:Lucy"},
        "sph1d.boundaries": {"dummy_wall": "sph1d_example.boundaries:DummyWall"},
    }


def test_plugin_is_imported_only_when_its_name_is_asked_for(widgets, fake_dist, uid):
    mod = f"fake_{uid}_lazy"
    fake_dist(f"fake-{uid}", {widgets.group: {"lazy_widget": f"{mod}:Good"}}, {mod: GOOD_SRC})
    # known names need no scan of the entry points
    assert widgets.get("plain").__name__ == "Plain"
    widgets.create("plain")
    assert "plain" in widgets
    assert mod not in sys.modules
    cls = widgets.get("lazy_widget")
    assert mod in sys.modules
    assert cls.__module__ == mod
    assert cls.registered_name == "lazy_widget"
    assert widgets.create("lazy_widget", size=2.0).size == 2.0
    origin = {e.name: e.origin for e in widgets.entries()}
    assert origin == {"plain": "sph1d", "lazy_widget": f"plugin fake-{uid} ({mod}:Good)"}


def test_listing_loads_the_plugins(widgets, fake_dist, uid):
    mod = f"fake_{uid}_listed"
    fake_dist(f"fake-{uid}", {widgets.group: {"listed_widget": f"{mod}:Good"}}, {mod: GOOD_SRC})
    assert mod not in sys.modules
    assert widgets.names() == ["listed_widget", "plain"]
    assert mod in sys.modules


def test_plugin_of_another_kind_is_not_imported(widgets, fake_dist, uid):
    mod = f"fake_{uid}_other"
    fake_dist(f"fake-{uid}", {f"sph1d_test_{uid}.gadgets": {"gadget": f"{mod}:Good"}}, {mod: GOOD_SRC})
    assert widgets.names() == ["plain"]
    assert mod not in sys.modules


def test_broken_plugins_warn_and_the_rest_load(widgets, fake_dist, uid):
    dist, broken, good = f"fake-{uid}", f"fake_{uid}_broken", f"fake_{uid}_good"
    eps = {
        "broken_widget": f"{broken}:Anything",
        "missing_widget": f"{good}:Missing",
        "function_widget": f"{good}:not_a_class",
        "good_widget": f"{good}:Good",
    }
    fake_dist(
        dist,
        {widgets.group: eps},
        {broken: 'raise RuntimeError("this plugin is broken")\n', good: GOOD_SRC},
    )
    with pytest.warns(PluginWarning) as record:
        names = widgets.names()
    messages = [str(w.message) for w in record if issubclass(w.category, PluginWarning)]
    assert len(messages) == 3, messages
    for name, detail in (
        ("broken_widget", "RuntimeError: this plugin is broken"),
        ("missing_widget", "AttributeError"),
        ("function_widget", "TypeError: a widget must be a class"),
    ):
        head = f"plugin {dist} failed to load widget {name!r} from {eps[name]}: "
        assert any(m.startswith(head) and detail in m for m in messages), (name, messages)
    assert names == ["good_widget", "plain"]
    assert widgets.create("good_widget", size=3.0).size == 3.0
    # reported once: listing again is silent (a second PluginWarning would be an error here)
    assert widgets.names() == names
    with pytest.raises(
        UnknownComponentError, match=r"unknown widget 'broken_widget'; registered: good_widget"
    ):
        widgets.get("broken_widget")


def test_plugin_clashing_with_a_builtin_warns_and_the_builtin_wins(widgets, fake_dist, uid):
    mod = f"fake_{uid}_clash"
    fake_dist(
        f"fake-{uid}",
        {widgets.group: {"plain": f"{mod}:Good", "extra_widget": f"{mod}:Good"}},
        {mod: GOOD_SRC},
    )
    with pytest.warns(
        PluginWarning, match=rf"plugin fake-{uid} registers widget 'plain' .*the built-in is kept"
    ):
        assert widgets.names() == ["extra_widget", "plain"]
    assert widgets.get("plain").__name__ == "Plain"
    assert {e.name: e.origin for e in widgets.entries()}["plain"] == "sph1d"


def test_plugin_reusing_a_builtin_kernel_name_is_not_even_imported(fresh_kernels, fake_dist, uid):
    mod = f"fake_{uid}_impostor"
    fake_dist(
        f"fake-{uid}",
        {"sph1d.kernels": {"cubic": f"{mod}:Impostor"}},
        {mod: "raise AssertionError('a plugin that loses a name clash must not be imported')\n"},
    )
    message = rf"plugin fake-{uid} registers kernel 'cubic' \({mod}:Impostor\), a built-in name;"
    message += " the built-in is kept"
    with pytest.warns(PluginWarning, match=message):
        fresh_kernels.names()
    assert kernels.get("cubic") is kernels.CubicSpline
    assert {e.name: e.origin for e in fresh_kernels.entries()}["cubic"] == "sph1d"
    assert mod not in sys.modules


def _registered(message: str) -> list[str]:
    """The names an UnknownComponentError lists after "registered: " (up to "; did you mean")."""
    listed = message.split("registered: ", 1)[1].split("; did you mean", 1)[0]
    return [name.strip() for name in listed.split(",")]


def _assert_unknown_kernel_message(msg: str, plugin: str) -> None:
    """The unknown-kernel message names the built-ins and the plugin, sorted, and suggests 'cubic'.

    Only the names this test is about are asserted: any other kernel installed in the environment
    (whatever its name sorts as) may appear in the list too.
    """
    assert msg.startswith("unknown kernel 'cubic_splin'; registered: ")
    names = _registered(msg)
    assert names == sorted(names)
    assert {"cubic", "gaussian", "quintic", "wendland_c2", plugin} <= set(names)
    assert msg.endswith("did you mean 'cubic'?")


@pytest.mark.parametrize("also_installed", [None, "aaa_first"])
def test_unknown_kernel_lists_builtins_and_plugins_and_suggests(
    fresh_kernels, fake_dist, uid, also_installed
):
    """With ``also_installed``, another plugin's kernel whose name sorts before every built-in."""
    mod = f"fake_{uid}_spiky"
    spiky = f"spiky_{uid}"
    fake_dist(f"fake-{uid}", {"sph1d.kernels": {spiky: f"{mod}:Good"}}, {mod: GOOD_KERNEL_SRC})
    if also_installed:
        other = f"fake_{uid}_first"
        entry_points = {"sph1d.kernels": {also_installed: f"{other}:Good"}}
        fake_dist(f"first-{uid}", entry_points, {other: GOOD_KERNEL_SRC})
    with pytest.raises(UnknownComponentError) as exc:
        kernels.get("cubic_splin")
    msg = str(exc.value)
    _assert_unknown_kernel_message(msg, spiky)
    if also_installed:
        names = _registered(msg)  # it sorts before the built-ins, and the assertions above still hold
        assert names.index(also_installed) < names.index("cubic")
    with pytest.raises(UnknownComponentError, match=rf"did you mean '{spiky}'\?$"):
        kernels.get(spiky[:-2])


def test_a_bundle_registers_components_of_several_kinds_on_first_lookup(fake_dist, uid, monkeypatch):
    """A third-party bundle (group sph1d.bundles) is imported before a registry's first unknown lookup."""
    from sph1d import registry as reg_mod

    mod = f"fake_{uid}_bundle"
    src = f"""
    import attrs
    from sph1d.kernels import CubicSpline, register
    from sph1d.integrators import RK4
    from sph1d.integrators import register as register_integrator

    @register("bundled_{uid}")
    @attrs.frozen
    class BundledKernel(CubicSpline):
        \"\"\"A kernel from a bundle.\"\"\"

    @register_integrator("bundled_rk4_{uid}")
    @attrs.frozen
    class BundledRK4(RK4):
        \"\"\"An integrator from the same bundle.\"\"\"
    """
    fake_dist(f"fake-{uid}", {"sph1d.bundles": {"extra": mod}}, {mod: src})
    monkeypatch.setattr(reg_mod, "_bundles_loaded", False)
    assert mod not in sys.modules
    assert f"bundled_{uid}" in kernels.names()
    assert mod in sys.modules
    assert integrators.get(f"bundled_rk4_{uid}").__module__ == mod
    kernels.registry._entries.pop(f"bundled_{uid}")
    integrators.registry._entries.pop(f"bundled_rk4_{uid}")


def test_unknown_kernel_in_a_case_names_the_section(channel_doc):
    channel_doc["kernel"]["name"] = "cubic_splin"
    with pytest.raises(CaseError, match=r"\[kernel\]: unknown kernel 'cubic_splin'.*did you mean 'cubic'\?"):
        load_case(channel_doc)


# -- the example plugin, imported from its source folder ---------------------------------


@pytest.fixture
def example(monkeypatch) -> SimpleNamespace:
    """The example plugin's classes, imported from plugins/ (not registered: no entry points)."""
    monkeypatch.syspath_prepend(str(PLUGIN))
    from sph1d_example.boundaries import DummyWall
    from sph1d_example.kernels import Lucy

    return SimpleNamespace(Lucy=Lucy, DummyWall=DummyWall)


def _steady_error(kernel_cls, ratio, bottom, top, n, correction="kernel_gradient"):
    """max |v - v_exact| / V_m of the steady film flow (A v = -b solved directly; no time error)."""
    ph = physics.create("film_flow", depth=0.6, reynolds=1.0)
    y, volume = uniform_particles(0.6, n)
    kernel = kernels.create(kernel_cls, h=ratio * 0.6 / n)
    d = assemble(
        ph, kernel, laplacians.create("brookshaw"), corrections.create(correction), bottom, top, y, volume
    )
    v = spla.spsolve(d.system.A.tocsc(), -d.system.b)
    return float(np.abs(v - ph.exact(y, 1e6)).max() / ph.value_scale), v


def test_lucy_is_exactly_normalised(example):
    Lucy = example.Lucy
    ((end, w),) = Lucy.pieces
    assert (end, Lucy.support, Lucy.sigma, Lucy.continuity) == (1, 1.0, Fraction(5, 4), 2)
    # 2 sigma integral_0^1 w dq, in exact arithmetic from the piece's coefficients
    assert 2 * Lucy.sigma * sum(c / (k + 1) for k, c in enumerate(w.coeffs)) == 1
    assert w(Fraction(1)) == 0 and w.deriv()(Fraction(0)) == 0


def test_lucy_is_wendland_c2_at_half_the_smoothing_length(example):
    # the same function, so only rounding differs: a few ulps of the largest value
    h = 0.037
    lucy, wendland = example.Lucy(h=h), kernels.create("wendland_c2", h=h / 2)
    r = np.linspace(0.0, 1.2 * h, 1201)
    for f in ("W", "dW", "d2W"):
        a, b = getattr(lucy, f)(r), getattr(wendland, f)(r)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-14 * np.abs(b).max(), err_msg=f)
    assert lucy.radius == wendland.radius == h


def test_lucy_passes_the_kernel_checks(example):
    from sph1d import kernel_checks

    report = kernel_checks.check_kernel(example.Lucy)
    assert report.ok, report.format()


def test_dummy_wall_ghosts_are_mirror_images_held_at_the_wall_value(example):
    n, dy = 12, 0.05
    y, volume = uniform_particles(n * dy, n)
    kernel = example.Lucy(h=2.4 * dy)  # radius 2.4 dy: the two particles within it at each end
    for side, position in (("bottom", 0.0), ("top", n * dy)):
        wall = boundaries.Wall(side, position, y, volume, kernel)
        g = example.DummyWall(value=0.25).ghosts(wall)
        near = wall.near()
        assert near.size == 2
        np.testing.assert_allclose(g.y, 2 * position - y[near], rtol=0, atol=1e-15)
        np.testing.assert_array_equal(g.volume, volume[near])
        assert g.G.shape == (2, n) and g.G.nnz == 0
        np.testing.assert_array_equal(g.offset, 1.0)
        assert g.value == 0.25


def test_dummy_wall_value_is_added_to_the_solution(example):
    # a constant is in the null space of the operator, so the wall value shifts
    # the whole steady solution by itself (up to the solve's rounding)
    top = boundaries.create("gradient_ghost")
    _, v0 = _steady_error(example.Lucy, 2.4, example.DummyWall(), top, 25)
    _, v1 = _steady_error(example.Lucy, 2.4, example.DummyWall(value=0.3), top, 25)
    np.testing.assert_allclose(v1 - v0, 0.3, rtol=1e-10)


def test_dummy_wall_converges_at_first_order_and_mirrors_at_second(example):
    # NUMERICS_REFERENCE 2.4: dummy0 wall particles give order 1, mirroring order 2
    # (renormalised Brookshaw, so the operator adds no order-0 bias; even mirror at the surface)
    top = boundaries.create("symmetric_ghost")
    sizes = (20, 40, 80)
    dummy = [_steady_error(example.Lucy, 2.4, example.DummyWall(), top, n)[0] for n in sizes]
    mirror = [
        _steady_error(example.Lucy, 2.4, boundaries.create("antisymmetric_ghost"), top, n)[0] for n in sizes
    ]
    dummy_order = np.log2(np.array(dummy[:-1]) / dummy[1:])
    mirror_order = np.log2(np.array(mirror[:-1]) / mirror[1:])
    assert np.all((dummy_order > 0.9) & (dummy_order < 1.1)), dummy_order
    assert np.all((mirror_order > 1.9) & (mirror_order < 2.1)), mirror_order


def test_dummy_wall_rejects_a_non_finite_value(example):
    with pytest.raises(ParameterError, match="value must be a finite number"):
        boundaries.create(example.DummyWall, value=float("nan"))


# -- the example plugin, installed with pip ------------------------------------------------


def _offline_build_problem() -> str | None:
    """Why pip cannot build the plugin here without downloading anything, or None if it can."""
    if importlib.util.find_spec("pip") is None:
        return "pip is not installed"
    try:  # not imported: importing setuptools here would swap distutils under the running tests
        setuptools = importlib.metadata.version("setuptools")
    except importlib.metadata.PackageNotFoundError:
        return "setuptools is not installed, and --no-build-isolation needs it installed"
    version = tuple(int(p) for p in re.findall(r"\d+", setuptools)[:2])
    if version < (70, 1) and importlib.util.find_spec("wheel") is None:
        return (
            f"setuptools {setuptools} builds wheels only with the 'wheel' package, which is not"
            " installed (setuptools >= 70.1 needs none), so pip cannot build the plugin offline"
        )
    return None


def install_offline(plugin: Path, root: Path, module: str) -> SimpleNamespace:
    """pip-install the plugin folder ``plugin`` into ``root/site`` offline; the environment that sees it.

    Fails in CI (skips elsewhere) if pip cannot build offline here; fails
    everywhere if pip runs and the install does not give ``module``
    (a path relative to the site folder, such as ``sph1d_example/kernels.py``).
    """
    problem = _offline_build_problem()
    if problem:
        if os.environ.get("CI"):  # CI installs the test extra, which brings what the build needs
            pytest.fail(problem)
        pytest.skip(problem)
    src = root / "src"
    shutil.copytree(plugin, src, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    target = root / "site"
    cmd = [sys.executable, "-m", "pip", "install", "--no-deps", "--no-build-isolation", "--no-index"]
    cmd += ["--disable-pip-version-check", "--quiet", "--target", str(target), str(src)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=root)
    assert proc.returncode == 0, f"pip failed:\n{proc.stdout}\n{proc.stderr}"
    assert (target / module).is_file(), f"pip installed no {module} into {target}"
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(target), str(SPH1D_PATH), *([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])]
    )
    return SimpleNamespace(root=root, env=env)


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> SimpleNamespace:
    """The example plugin pip-installed into a temporary folder, and the environment that sees it."""
    return install_offline(PLUGIN, tmp_path_factory.mktemp("example_plugin"), "sph1d_example/kernels.py")


def _python(installed: SimpleNamespace, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=installed.root,
        env=installed.env,
    )


def test_installed_plugin_is_listed_with_its_origin(installed):
    out = _python(installed, "-m", "sph1d", "list", "kernel")
    assert out.returncode == 0, out.stderr
    assert "warning" not in out.stderr
    assert re.search(
        r"^  lucy +Lucy's \(1977\) quartic kernel.*"
        r"\[plugin sph1d-example-plugin \(sph1d_example\.kernels:Lucy\)\]$",
        out.stdout,
        re.MULTILINE,
    ), out.stdout
    assert re.search(r"^  cubic .*\[sph1d\]$", out.stdout, re.MULTILINE)
    out = _python(installed, "-m", "sph1d", "list", "boundary")
    assert out.returncode == 0, out.stderr
    assert re.search(
        r"^  dummy_wall +.*\[plugin sph1d-example-plugin \(sph1d_example\.boundaries:DummyWall\)\]$",
        out.stdout,
        re.MULTILINE,
    ), out.stdout


def test_installed_plugin_runs_its_case(installed, example):
    out = _python(installed, "-m", "sph1d", "run", str(PLUGIN_CASE), "-q")
    assert out.returncode == 0, out.stderr
    assert "warning" not in out.stderr
    assert "kernel=lucy(h=0.0576)" in out.stdout
    assert "boundary_bottom=dummy_wall(value=0)" in out.stdout
    assert "max|err|/V_m" in out.stdout
    row = re.search(r"^ +32\.000 +[\d.]+ +([\d.e+-]+) ", out.stdout, re.MULTILINE)
    assert row, out.stdout
    # at t* = 32 the film is steady to exp(-19); the table prints 4 digits (relative rounding <= 7.4e-5)
    steady, _ = _steady_error(example.Lucy, 2.4, example.DummyWall(), boundaries.create("gradient_ghost"), 25)
    assert float(row.group(1)) == pytest.approx(steady, rel=1e-4)


def test_installed_kernel_passes_check_kernel(installed):
    out = _python(installed, "-m", "sph1d", "check-kernel", "lucy")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "kernel lucy (plugin sph1d-example-plugin (sph1d_example.kernels:Lucy))" in out.stdout
    assert "all checks passed" in out.stdout


def test_installed_plugin_is_imported_lazily(installed):
    script = textwrap.dedent(
        """
        import sys
        import sph1d.fixed.boundaries, sph1d.kernels
        sph1d.kernels.create("cubic", h=0.1)          # a built-in name: no scan
        assert "sph1d_example" not in sys.modules, "imported by a built-in lookup"
        assert "lucy" in sph1d.kernels.names()       # listing the kernels loads the kernel group only
        assert "sph1d_example.kernels" in sys.modules
        assert "sph1d_example.boundaries" not in sys.modules, "another group was imported"
        assert sph1d.fixed.boundaries.get("dummy_wall").__module__ == "sph1d_example.boundaries"
        print("lazy ok")
        """
    )
    out = _python(installed, "-c", script)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "lazy ok"


def test_installed_plugin_passes_its_own_tests(installed):
    out = _python(installed, "-m", "pytest", str(PLUGIN / "tests"), "-q", "-p", "no:cacheprovider")
    assert out.returncode == 0, out.stdout + out.stderr
    assert re.search(r"\b\d+ passed\b", out.stdout)
    if importlib.util.find_spec("sph1d.kernel_checks") is not None:
        assert "skipped" not in out.stdout


@pytest.mark.parametrize("also_installed", [None, "aaa_first"])
def test_broken_and_clashing_plugins_on_the_command_line(tmp_path, also_installed):
    """With ``also_installed``, a working plugin kernel whose name sorts before every built-in."""
    # no pip needed: a dist-info folder on PYTHONPATH is an installed distribution
    site = tmp_path / "site"
    info = site / "sph1d_broken_plugin-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: sph1d-broken-plugin\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(
        "[sph1d.kernels]\nbroken_kernel = sph1d_broken_mod:Kernel\ncubic = sph1d_broken_mod:Cubic\n"
    )
    (site / "sph1d_broken_mod.py").write_text("raise ImportError('needs a library that is not installed')\n")
    if also_installed:
        first = site / "sph1d_first_plugin-1.0.dist-info"
        first.mkdir()
        (first / "METADATA").write_text("Metadata-Version: 2.1\nName: sph1d-first-plugin\nVersion: 1.0\n")
        (first / "entry_points.txt").write_text(f"[sph1d.kernels]\n{also_installed} = sph1d_first_mod:Good\n")
        (site / "sph1d_first_mod.py").write_text(textwrap.dedent(GOOD_KERNEL_SRC))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(site), str(SPH1D_PATH)])
    fake = SimpleNamespace(root=tmp_path, env=env)

    out = _python(fake, "-m", "sph1d", "list", "kernel")
    assert out.returncode == 0, out.stderr
    assert re.search(r"^  cubic .*\[sph1d\]$", out.stdout, re.MULTILINE)
    assert "broken_kernel" not in out.stdout
    assert (
        "sph1d: warning: plugin sph1d-broken-plugin failed to load kernel 'broken_kernel' from"
        " sph1d_broken_mod:Kernel: ImportError: needs a library that is not installed"
    ) in out.stderr
    assert "plugin sph1d-broken-plugin registers kernel 'cubic'" in out.stderr
    assert "the built-in is kept" in out.stderr
    if also_installed:
        assert re.search(rf"^  {also_installed} .*\[plugin sph1d-first-plugin ", out.stdout, re.MULTILINE)

    out = _python(fake, "-m", "sph1d", "run", "channel_flow", "-q", "--set", 'kernel.name="broken_kernel"')
    assert out.returncode == 2
    assert "[kernel]: unknown kernel 'broken_kernel'; registered: " in out.stderr
    listed = _registered(out.stderr.splitlines()[-1])
    assert "cubic" in listed and "broken_kernel" not in listed and listed == sorted(listed)
    if also_installed:
        assert listed.index(also_installed) < listed.index("cubic")  # the assertions above still hold
