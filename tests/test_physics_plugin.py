"""A physics plugin: plugins/sph1d-reaction-diffusion, a third PDE with an exact solution, installed for real.

The plugin adds ``reaction_diffusion`` (``u_t = nu u_xx - k u``, ``u = 0`` at
both ends, sine modes) through one entry point in the ``sph1d.physics``
group, and touches no file of sph1d. Its case file sits beside its
``pyproject.toml``. The tests first use the class from the source folder
(not registered), then pip-install the plugin offline into a temporary
folder (the helper of ``tests/test_plugins.py``: it fails in CI if the build
cannot run offline, and everywhere if pip fails) and run the case through
``python -m sph1d``.

Accuracy. Odd-mirror ghosts continue each sine mode exactly, so every mode
is an eigenvector of the discrete ``A = nu L - k I``, with eigenvalue
``-nu q**2 (1 - c (q dx)**2) - k``: the SPH modes decay too slowly by
``nu c q**4 dx**2``. The continuum limit of the renormalised Brookshaw
Laplacian gives ``c = (h/dx)**2 / 12`` (its ``f''''`` coefficient is
``M2 / 4``, the cubic's second moment ``M2 = h**2 / 3``); the lattice gives
0.121 at ``h = 1.2 dx`` (0.9 % more). The error at each output time is then
predicted mode by mode, and the constant of ``max error / U_0 = C dx**2``
(largest over the case's output times) measures 1.186, 1.194, 1.193, 1.194
at N = 25, 50, 100, 200.
"""

from __future__ import annotations

import math
import os
import re
import textwrap
import tomllib
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.sparse as sp
from test_plugins import _python, install_offline

from sph1d import kernels
from sph1d.errors import ParameterError
from sph1d.fixed import boundaries, corrections, laplacians, physics
from sph1d.fixed.assembly import assemble, uniform_particles

ROOT = Path(__file__).resolve().parents[1]
PLUGIN = ROOT / "plugins" / "sph1d-reaction-diffusion"
CASE = PLUGIN / "reaction_diffusion.toml"
DOC = tomllib.loads(CASE.read_text())
#: max error / U_0 over the output times is C dx**2 with C = 1.186 to 1.194 (N = 25 to 200): bound 1.25
C_BOUND = 1.25
#: a table row: t*, time [s], max|err|/U_0, rms err/U_0, at x/L
ROW = re.compile(r"^ +([\d.]+) +([\d.e+-]+) +([\d.e+-]+) +([\d.e+-]+) +([\d.]+)$", re.MULTILINE)


@pytest.fixture
def plugin(monkeypatch) -> SimpleNamespace:
    """The plugin's class, imported from its source folder (not registered: no entry point read)."""
    monkeypatch.syspath_prepend(str(PLUGIN))
    from sph1d_reaction.physics import ReactionDiffusion

    return SimpleNamespace(ReactionDiffusion=ReactionDiffusion)


def _case_physics(cls: type) -> physics.Physics:
    params = {k: v for k, v in DOC["physics"].items() if k != "name"}
    return physics.create(cls, depth=DOC["domain"]["length"], **params)


def predicted_error(ph: physics.Physics, n: int, t: float, ratio: float) -> float:
    """max_i |u_i - u_exact(x_i)| / U_0 at time t, from each mode's eigenvalue shift ``nu c q**4 dx**2``."""
    x, _ = uniform_particles(ph.length, n)
    dx = ph.length / n
    c = ratio**2 / 12.0
    err = np.zeros_like(x)
    for j, a in ph.modes():
        q = j * math.pi / ph.length
        shift = ph.nu * c * q**4 * dx**2
        err += a * math.exp(-ph.decay_rate(j) * t) * math.expm1(shift * t) * np.sin(q * x)
    return float(np.abs(err).max() / ph.value_scale)


# -- the class, from the source folder ----------------------------------------------------------


def test_exact_solution_solves_the_equation_and_vanishes_at_the_ends(plugin):
    ph = _case_physics(plugin.ReactionDiffusion)
    L = ph.length
    x = np.linspace(0.05, 0.95, 19) * L
    t, dt, dx = 0.3, 1e-5, 1e-4
    u_t = (ph.exact(x, t + dt) - ph.exact(x, t - dt)) / (2 * dt)
    u_xx = (ph.exact(x + dx, t) - 2 * ph.exact(x, t) + ph.exact(x - dx, t)) / dx**2
    residual = u_t - (ph.nu * u_xx - ph.k * ph.exact(x, t))
    assert np.abs(residual).max() < 1e-5 * ph.value_scale * ph.decay_rate(ph.second_mode)
    np.testing.assert_allclose(ph.exact(np.array([0.0, L]), t), 0.0, atol=1e-15)
    np.testing.assert_array_equal(ph.initial(x), ph.exact(x, 0.0))
    assert ph.time_scale == pytest.approx(1.0 / (ph.nu * math.pi**2 / L**2 + ph.k), rel=1e-15)
    assert ph.value_scale == abs(ph.amplitude) + abs(ph.second_amplitude)
    assert (ph.coordinate, ph.extent, ph.sides) == ("x", "length", ("left", "right"))
    assert [ph.expected_boundary(s) for s in ph.sides] == [("value", 0.0), ("value", 0.0)]
    with pytest.raises(ValueError, match="side must be 'left' or 'right'"):
        ph.expected_boundary("bottom")


def test_operator_is_nu_laplacian_minus_k_and_the_modes_are_its_eigenvectors(plugin):
    ph = _case_physics(plugin.ReactionDiffusion)
    n, ratio = 50, DOC["domain"]["smoothing_ratio"]
    x, volume = uniform_particles(ph.length, n)
    wall = boundaries.create("antisymmetric_ghost", value=0.0)
    d = assemble(
        ph, kernels.create("cubic", h=ratio * ph.length / n), laplacians.create("brookshaw"),
        corrections.create("kernel_gradient"), wall, wall, x, volume,
    )  # fmt: skip
    A, b = d.system.A, d.system.b
    np.testing.assert_array_equal(b, 0.0)  # u = 0 at the walls: no offset
    # nu L - k I, L the corrected Laplacian over real and ghost points with the odd mirror composed
    L_real, L_ghost = d.laplacian_matrix[:, :n], d.laplacian_matrix[:, n:]
    G = sp.vstack([g.G for g in d.ghosts.values()]).toarray()
    assert set(np.unique(G)) == {-1.0, 0.0} and np.all(np.abs(G).sum(axis=1) == 1)  # odd mirror: v_g = -v_i
    nu_L_minus_k = ph.nu * (L_real.toarray() + L_ghost.toarray() @ G) - ph.k * np.eye(n)
    np.testing.assert_allclose(A.toarray(), nu_L_minus_k, rtol=0, atol=1e-12 * np.abs(nu_L_minus_k).max())
    for j, _ in ph.modes():
        q = j * math.pi / ph.length
        s = np.sin(q * x)
        lam = s @ (A @ s) / (s @ s)
        assert np.abs(A @ s - lam * s).max() < 1e-11 * abs(lam)  # an eigenvector to round-off
        c = (lam + ph.decay_rate(j)) / (ph.nu * q**2 * (q * ph.length / n) ** 2)
        assert c == pytest.approx(ratio**2 / 12, rel=0.015)  # 0.1207 (j = 3), 0.1210 (j = 1) vs 0.12


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"k": -1.0}, "k must be a finite non-negative number"),
        ({"nu": 0.0}, "nu must be a positive finite number"),
        ({"amplitude": 0.0}, "give a non-zero amplitude or second_amplitude"),
        ({"second_mode": 1}, "second_mode must be a whole number >= 2"),
        ({"amplitude": float("inf")}, "amplitude must be a finite number"),
    ],
)
def test_bad_parameters_are_refused_naming_them(plugin, params, message):
    with pytest.raises(ParameterError, match=message):
        physics.create(plugin.ReactionDiffusion, depth=1.0, **params)


# -- the plugin, installed with pip ---------------------------------------------------------------


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> SimpleNamespace:
    """The plugin pip-installed offline into a temporary folder, and the environment that sees it."""
    return install_offline(PLUGIN, tmp_path_factory.mktemp("reaction_plugin"), "sph1d_reaction/physics.py")


def _rows(stdout: str) -> list[tuple[float, float]]:
    """(t*, max|err|/U_0) of each row of a printed error table."""
    return [(float(m.group(1)), float(m.group(3))) for m in ROW.finditer(stdout)]


def _check_errors(stdout: str, n: int, plugin: SimpleNamespace) -> list[float]:
    """Every row within C_BOUND dx**2 and within 3 % of the mode-by-mode prediction."""
    ph = _case_physics(plugin.ReactionDiffusion)
    rows = _rows(stdout)
    assert [t for t, _ in rows] == DOC["output"]["t_star"], stdout
    dx = ph.length / n
    for t_star, err in rows:
        assert err <= C_BOUND * dx**2, (n, t_star, err)
        want = predicted_error(ph, n, t_star * ph.time_scale, DOC["domain"]["smoothing_ratio"])
        assert err == pytest.approx(want, rel=0.03), (n, t_star)
    return [err for _, err in rows]


def test_installed_physics_is_listed_with_its_origin(installed):
    out = _python(installed, "-m", "sph1d", "list", "physics")
    assert out.returncode == 0, out.stderr
    assert "warning" not in out.stderr
    assert re.search(
        r"^  reaction_diffusion +Linear reaction-diffusion u_t = nu u_xx - k u.*"
        r"\[plugin sph1d-reaction-diffusion \(sph1d_reaction\.physics:ReactionDiffusion\)\]$",
        out.stdout,
        re.MULTILINE,
    ), out.stdout
    assert re.search(r"^  burgers .*\[sph1d\]$", out.stdout, re.MULTILINE)


def test_installed_plugin_runs_its_case_within_the_second_order_bound(installed, plugin):
    out = _python(installed, "-m", "sph1d", "run", str(CASE), "-q")
    assert out.returncode == 0, out.stderr
    assert "warning" not in out.stderr
    assert (
        "physics=reaction_diffusion(nu=0.1, k=1, amplitude=1, second_amplitude=0.5, second_mode=3)"
        in out.stdout
    )
    assert "kernel=cubic(h=0.024)" in out.stdout
    assert "boundary_left=antisymmetric_ghost(value=0)" in out.stdout
    assert "boundary_right=antisymmetric_ghost(value=0)" in out.stdout
    assert re.search(r"^ +t\* +time \[s\] +max\|err\|/U_0 +rms err/U_0 +at x/L$", out.stdout, re.MULTILINE)
    errors = _check_errors(out.stdout, DOC["domain"]["particles"], plugin)
    assert max(errors) == pytest.approx(4.775e-4, rel=1e-3)  # the measured value (C = 1.194 at N = 50)


def test_set_changes_the_resolution_and_the_error_falls_fourfold(installed, plugin):
    base = _rows(_python(installed, "-m", "sph1d", "run", str(CASE), "-q").stdout)
    out = _python(installed, "-m", "sph1d", "run", str(CASE), "-q", "--set", "domain.particles=100")
    assert out.returncode == 0, out.stderr
    assert "kernel=cubic(h=0.012)" in out.stdout
    fine = _check_errors(out.stdout, 100, plugin)
    ratios = np.array([e for _, e in base]) / np.array(fine)
    assert np.all((ratios > 3.9) & (ratios < 4.1)), ratios


def test_convergence_study_reports_second_order(installed):
    out = _python(installed, "-m", "sph1d", "convergence", str(CASE), "--particles", "25,50,100", "-q")
    assert out.returncode == 0, out.stderr
    assert "warning" not in out.stderr
    rows = re.findall(r"^ +(\d+) +[\d.]+ +([\d.e+-]+) +([\d.]+|-) +[\d.e+-]+ +([\d.]+|-)$", out.stdout, re.M)
    assert [int(r[0]) for r in rows] == [25, 50, 100] * 2, out.stdout
    orders = [float(o) for r in rows for o in r[2:] if o != "-"]
    assert len(orders) == 8 and all(1.95 < p < 2.05 for p in orders), orders
    fitted = re.findall(r"fitted order +([\d.]+) +([\d.]+)$", out.stdout, re.M)
    assert len(fitted) == 2 and all(1.95 < float(p) < 2.05 for pair in fitted for p in pair), fitted
    # largest error over the output times / dx**2: the constant the bound is taken from
    largest = [float(r[1]) / (1.0 / int(r[0])) ** 2 for r in rows[3:]]
    assert all(1.15 < c < C_BOUND for c in largest), largest


@pytest.fixture(scope="module")
def both_installed(installed, tmp_path_factory) -> SimpleNamespace:
    """The three plugins of the guide, each installed offline, seen together; run from the repository."""
    example = install_offline(
        ROOT / "plugins" / "sph1d-example-plugin",
        tmp_path_factory.mktemp("example_plugin_too"),
        "sph1d_example/kernels.py",
    )
    elastic = install_offline(
        ROOT / "plugins" / "sph1d-elastic",
        tmp_path_factory.mktemp("elastic_plugin_too"),
        "sph1d_elastic/physics.py",
    )
    env = dict(installed.env)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(example.root / "site"), str(elastic.root / "site"), env["PYTHONPATH"]]
    )
    return SimpleNamespace(root=ROOT, env=env)


def test_every_python_snippet_of_the_plugin_guide_runs(both_installed):
    """docs/plugins.md's Python blocks, each on its own; test functions a block defines are called."""
    text = (ROOT / "docs" / "plugins.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```python\n(.*?)^```", text, re.MULTILINE | re.DOTALL)
    assert len(blocks) >= 9, len(blocks)
    call_tests = textwrap.dedent(
        """
        for _name, _f in list(globals().items()):
            if _name.startswith("test_") and callable(_f):
                _f()
        """
    )
    for block in blocks:
        # -P: the repository's folder (the working directory, for the blocks' relative paths) is not
        # put on sys.path, so the blocks import the sph1d under test, as the other subprocesses do
        out = _python(both_installed, "-P", "-c", block + call_tests)
        assert out.returncode == 0, f"{block}\n{out.stdout}\n{out.stderr}"


def test_installed_physics_is_imported_only_when_asked_for(installed):
    script = textwrap.dedent(
        """
        import sys
        import sph1d.fixed.physics as physics
        physics.create("burgers", depth=1.0)          # a built-in name: no entry point read
        assert "sph1d_reaction" not in sys.modules, "imported by a built-in lookup"
        assert physics.get("reaction_diffusion").__module__ == "sph1d_reaction.physics"
        print("lazy ok")
        """
    )
    out = _python(installed, "-c", script)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "lazy ok"
