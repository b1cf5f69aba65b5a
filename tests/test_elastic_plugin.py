"""A moving-particle physics plugin: plugins/sph1d-elastic, a linear elastic solid, installed for real.

The plugin adds ``elastic`` (stress ``sigma = E (rho_0 / rho - 1)`` on moving particles)
through one entry point in the group ``sph1d.moving_physics``, and a case,
``elastic_wave.toml``, that sph1d's generic model runs (``[model] name = "moving"``,
``[physics] name = "elastic"``): no model class, no file of sph1d touched. The tests first
use the class from the source folder (registered for the test only), then pip-install the
plugin offline into a temporary folder (the helper of ``tests/test_plugins.py``) and run
the case through ``python -m sph1d``.

Accuracy (derived in the plugin's module docstring and its own tests): the SPH wave lags by
``(kh)**2 / 6`` of its phase (the cubic spline's Fourier transform, ``kh = 0.0754``), less
the leapfrog's ``(omega dt)**2 / 24``: 5.8e-3 rad after one period. The strain, at the
middle of its sine then, is wrong by ``A / c`` times that; the velocity, at the top of its
cosine, by the square: 2.8e-5 A, against the goal of 1e-2 A.
"""

from __future__ import annotations

import math
import re
import textwrap
import tomllib
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from test_plugins import _python, fake_dist, install_offline, uid  # noqa: F401  (fixtures)

import sph1d
from sph1d.moving import physics as moving_physics
from sph1d.registry import PluginWarning

ROOT = Path(__file__).resolve().parents[1]
PLUGIN = ROOT / "plugins" / "sph1d-elastic"
CASE = PLUGIN / "elastic_wave.toml"
A = 1e-3
#: the phase lag of the case's wave after one period (kh = 2 pi 0.012, omega dt = 2 pi 0.3 0.012)
LAG = 2 * math.pi * ((2 * math.pi * 0.012) ** 2 / 6 - (2 * math.pi * 0.0036) ** 2 / 24)


@pytest.fixture
def elastic(monkeypatch):
    """The plugin's class from its source folder, registered as ``elastic`` for one test."""
    monkeypatch.syspath_prepend(str(PLUGIN))
    from sph1d_elastic.physics import LinearElastic

    reg = moving_physics.registry
    reg.names()  # bundles and any installed plugin first, so that the copy below holds them
    monkeypatch.setattr(reg, "_entries", dict(reg._entries))
    reg.register("elastic", LinearElastic, replace=True)
    return LinearElastic


def test_the_plugin_declares_one_entry_point_in_the_moving_physics_group():
    project = tomllib.loads((PLUGIN / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert project["entry-points"] == {
        "sph1d.moving_physics": {"elastic": "sph1d_elastic.physics:LinearElastic"}
    }
    sources = sorted(p.relative_to(PLUGIN).as_posix() for p in PLUGIN.rglob("*.py") if "tests" not in p.parts)
    assert sources == ["sph1d_elastic/__init__.py", "sph1d_elastic/physics.py"]  # at most 3 files
    # public sph1d names only: no module or attribute of sph1d whose name starts with "_"
    for path in PLUGIN.rglob("*.py"):
        for line in path.read_text(encoding="utf-8").splitlines():
            if re.match(r"\s*(from|import) sph1d", line):
                assert "._" not in line and " _" not in line.split("import", 1)[1], (path, line)


def test_the_case_runs_in_the_generic_model_and_meets_its_goal(elastic):
    case = sph1d.load_case(CASE)
    assert type(case).registered_name == "moving" and isinstance(case.physics, elastic)
    ds = sph1d.run(case)
    assert ds.attrs["sph1d_physics"] == "elastic" and ds.attrs["physics_modulus"] == 1.0
    assert float(ds["time"][-1]) == 1.0 and ds.sizes["particle"] == 100
    v_err = np.abs(ds["velocity"].values[-1] - ds["velocity_exact"].values[-1]).max()
    assert v_err <= 1e-2 * A  # the goal
    assert 0.5 * LAG**2 * A < v_err < 2.0 * LAG**2 * A  # the square of the lag: measured 2.84e-5 A
    strain_err = np.abs(ds["strain"].values[-1] - ds["strain_exact"].values[-1]).max()
    assert strain_err == pytest.approx(A * LAG, rel=0.02)  # measured 5.84e-3 A against 5.82e-3 A
    # the exact solution is taken at the particles' initial positions, not where they are now
    x0 = (np.arange(100) + 0.5) / 100
    np.testing.assert_allclose(ds["velocity_exact"].values[-1], A * np.sin(2 * math.pi * x0), atol=1e-15)
    # where they are: displaced by u = (A / omega) sin(k X) sin(omega t), all of it at a quarter period
    u = A / (2 * math.pi) * np.sin(2 * math.pi * x0)
    np.testing.assert_allclose(ds["x"].values[0] - x0, u, rtol=0, atol=1e-2 * A / (2 * math.pi))


def test_the_phase_lag_falls_fourfold_when_the_particles_double(elastic):
    errs = []
    for n in (100, 200):
        ds = sph1d.run(CASE, [f"domain.particles={n}", "output.time=[1.0]"])
        errs.append(np.abs(ds["strain"].values[-1] - ds["strain_exact"].values[-1]).max())
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.02)  # (kh)**2 and (omega dt)**2 both


def test_a_plugin_class_that_is_not_a_moving_physics_is_refused_in_one_line(monkeypatch, fake_dist, uid):  # noqa: F811
    reg = moving_physics.registry
    reg.names()
    monkeypatch.setattr(reg, "_entries", dict(reg._entries))
    monkeypatch.setattr(reg, "_plugins_loaded", False)
    mod = f"fake_{uid}_solid"
    source = """
    import attrs
    from sph1d.fixed.physics import Physics
    from sph1d.moving.physics import MovingPhysics

    @attrs.frozen
    class FixedOne(Physics):
        '''A fixed-particle physics in the moving group.'''

    def wrong_declaration():
        class Wrong(MovingPhysics):
            EXACT_KEYWORDS = frozenset({"X"})
        return Wrong

    Wrong = None
    try:
        Wrong = wrong_declaration()
    except TypeError as exc:
        MESSAGE = str(exc)
    """
    bad = f"fake_{uid}_declared"
    bad_source = """
    from sph1d.moving.physics import MovingPhysics

    class Declared(MovingPhysics):
        '''exact() declared to take ids, but it does not.'''

        EXACT_KEYWORDS = frozenset({"ids"})

        def exact(self, x, t, left, right):
            return None
    """
    fake_dist(
        f"fake-{uid}",
        {"sph1d.moving_physics": {"fixed_one": f"{mod}:FixedOne", "declared": f"{bad}:Declared"}},
        {mod: source, bad: bad_source},
    )
    with pytest.warns(PluginWarning) as record:
        names = reg.names()
    messages = sorted(str(w.message) for w in record if issubclass(w.category, PluginWarning))
    assert len(messages) == 2 and all("\n" not in m for m in messages), messages
    assert messages[0].startswith(
        f"plugin fake-{uid} failed to load moving physics 'declared' from {bad}:Declared:"
    )
    assert "declares 'ids', but its exact() takes no such keyword" in messages[0]
    assert messages[1].startswith(
        f"plugin fake-{uid} failed to load moving physics 'fixed_one' from {mod}:FixedOne:"
    )
    assert f"{mod}.FixedOne is not a subclass of sph1d.moving.physics.MovingPhysics" in messages[1]
    assert "fixed_one" not in names and "declared" not in names


# -- installed for real, used through the command line -------------------------------------------


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> SimpleNamespace:
    return install_offline(PLUGIN, tmp_path_factory.mktemp("elastic_plugin"), "sph1d_elastic/physics.py")


def test_installed_physics_is_listed_with_its_origin(installed):
    out = _python(installed, "-m", "sph1d", "list", "moving_physics")
    assert out.returncode == 0, out.stderr
    assert "warning" not in out.stderr
    assert re.search(
        r"^  elastic +Linear elastic solid, stress sigma = E \(rho_0 / rho - 1\).*"
        r"\[plugin sph1d-elastic \(sph1d_elastic.physics:LinearElastic\)\]$",
        out.stdout,
        re.MULTILINE,
    ), out.stdout


def test_installed_plugin_runs_its_case_and_the_result_reads_back(installed):
    result = installed.root / "elastic_wave.nc"
    out = _python(installed, "-m", "sph1d", "run", str(CASE), "-q", "-o", str(result))
    assert out.returncode == 0, out.stderr
    rows = re.findall(r"^ +([\d.]+) +([\d.e+-]+) +([\d.e+-]+) +([\d.e+-]+) +([\d.e+-]+)", out.stdout, re.M)
    assert [float(r[0]) for r in rows] == [0.25, 0.5, 0.75, 1.0], out.stdout
    script = textwrap.dedent(
        f"""
        import numpy as np
        import sph1d
        ds = sph1d.open_result({str(result)!r})
        err = np.abs(ds["velocity"].values[-1] - ds["velocity_exact"].values[-1]).max()
        print(ds.attrs["sph1d_physics"], float(err / {A!r}), len(ds.sph1d.error_table().splitlines()))
        """
    )
    out = _python(installed, "-c", script)
    assert out.returncode == 0, out.stderr
    name, err, lines = out.stdout.split()
    assert name == "elastic" and float(err) <= 1e-2 and int(lines) == 2 + 4


def test_installed_plugin_is_imported_only_when_asked_for(installed):
    script = textwrap.dedent(
        """
        import sys
        import sph1d
        sph1d.load_case("acoustic_wave")                # a gas case: the moving physics group is not read
        assert "sph1d_elastic" not in sys.modules, "imported by a case that does not name it"
        import sph1d.moving.physics as physics
        assert physics.registry.get("elastic").__module__ == "sph1d_elastic.physics"
        print("lazy ok")
        """
    )
    out = _python(installed, "-c", script)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "lazy ok"


def test_bad_input_to_the_installed_plugin_exits_2_in_one_line(installed):
    out = _python(installed, "-m", "sph1d", "run", str(CASE), "--set", "physics.amplitude=2.0")
    assert out.returncode == 2
    err = out.stderr.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith(f"sph1d: error: {CASE}: [physics]: ") and "amplitude must be smaller" in err
