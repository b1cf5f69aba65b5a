"""Tests of the installed plugin (``pip install -e plugins/sph1d-elastic``; ``pytest plugins/sph1d-elastic``).

The tolerances come from the numerics of the case (100 particles, cubic spline, ``h = 1.2 dx``,
leapfrog at ``cfl = 0.3``):

* the SPH wave lags: its frequency is ``c k (1 - (kh)**2 / 6)``, the cubic spline's Fourier
  transform ``sinc(kh / 2)**4 = 1 - (kh)**2 / 6 + ...`` on the pressure gradient, and the
  leapfrog adds ``(omega dt)**2 / 24``: after one period the strain, ``(A / c) cos(kX)
  sin(omega t)``, is wrong by ``(A / c)`` times that phase lag, 5.8e-3 (measured within 1 %),
  while the velocity, at the top of its cosine, is wrong by its square: 2.8e-5 A against the
  goal of 1e-2 A;
* the leapfrog keeps a modified energy: the true one dips by ``(omega dt)**2 / 4`` when all of
  it is stored (a quarter period) and returns when it is all kinetic (a whole period).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from sph1d_elastic.physics import LinearElastic

import sph1d
from sph1d.errors import CaseError
from sph1d.moving import physics

CASE = Path(__file__).resolve().parents[1] / "elastic_wave.toml"
A = 1e-3
#: the case's k h and the leapfrog's omega dt (dt = cfl h / c; c = 1, h = 1.2 dx, dx = 0.01)
KH = 2 * math.pi * 0.012
OMEGA_DT = 2 * math.pi * 0.3 * 0.012


@pytest.fixture(scope="module")
def result():
    return sph1d.run(CASE)


def test_the_entry_point_registers_the_physics():
    assert physics.registry.get("elastic") is LinearElastic
    origin = {e.name: e.origin for e in physics.registry.entries()}["elastic"]
    assert origin == "plugin sph1d-elastic (sph1d_elastic.physics:LinearElastic)"


def test_the_exact_solution_solves_the_wave_equation_in_the_initial_positions():
    ph = LinearElastic(modulus=4.0, density=1.0, amplitude=1e-3, waves=2)
    X, t, d = np.linspace(0.0, 1.0, 9), 0.3, 1e-5

    def ex(X: np.ndarray, t: float) -> dict[str, np.ndarray]:
        return ph.exact(X, t, 0.0, 1.0, x0=X)

    dv_dt = (ex(X, t + d)["velocity"] - ex(X, t - d)["velocity"]) / (2 * d)
    dsigma_dX = (ex(X + d, t)["stress"] - ex(X - d, t)["stress"]) / (2 * d)
    deps_dt = (ex(X, t + d)["strain"] - ex(X, t - d)["strain"]) / (2 * d)
    dv_dX = (ex(X + d, t)["velocity"] - ex(X - d, t)["velocity"]) / (2 * d)
    scale = ph.amplitude * 2 * math.pi * 2 * ph.wave_speed  # A k c, the size of each derivative
    np.testing.assert_allclose(dv_dt, dsigma_dX / ph.density, rtol=0, atol=1e-8 * scale)
    np.testing.assert_allclose(deps_dt, dv_dX, rtol=0, atol=1e-8 * scale)
    start, period = ex(X, 0.0), ex(X, 1.0 / (2 * ph.wave_speed))  # two waves: the period is 1 / (2 c)
    np.testing.assert_allclose(start["velocity"], ph.amplitude * np.sin(4 * math.pi * X), atol=1e-18)
    np.testing.assert_allclose(start["strain"], 0.0, atol=1e-18)
    np.testing.assert_allclose(period["velocity"], start["velocity"], atol=1e-15)


def test_the_case_meets_its_goal_after_one_period(result):
    assert result.attrs["sph1d_model"] == "moving" and result.attrs["sph1d_physics"] == "elastic"
    t = result["time"].values
    assert t[-1] == 1.0
    err = np.abs(result["velocity"].values[-1] - result["velocity_exact"].values[-1]).max()
    assert err <= 1e-2 * A  # the goal; measured 2.8e-5 A


def test_the_wave_lags_by_the_cubic_kernels_dispersion(result):
    lag = 2 * math.pi * (KH**2 / 6 - OMEGA_DT**2 / 24)  # the phase lag after one period, 5.8e-3
    strain_error = np.abs(result["strain"].values[-1] - result["strain_exact"].values[-1]).max()
    assert strain_error == pytest.approx(A * lag, rel=0.02)
    # the velocity at t = 1 is wrong by the square of the lag (and the small amplitude error)
    v_err = np.abs(result["velocity"].values[-1] - result["velocity_exact"].values[-1]).max()
    assert 0.5 * lag**2 * A < v_err < 2.0 * lag**2 * A


def test_momentum_and_energy(result):
    m, v = result["mass"].values, result["velocity"].values
    assert np.abs((m * v).sum(axis=1)).max() < 1e-15  # antisymmetric pair sums
    tot = sph1d.moving.analysis.totals(result)["energy"].values
    change = (tot - result.attrs["sph1d_initial_energy"]) / result.attrs["sph1d_initial_energy"]
    quarter = OMEGA_DT**2 / 4  # the leapfrog's energy dip when the energy is all stored
    assert change[0] == pytest.approx(-quarter, rel=0.15) or change[0] == pytest.approx(quarter, rel=0.15)
    assert abs(change[-1]) < 1e-3 * quarter  # all kinetic again after a period


def test_the_resolved_case_runs_again_as_it_is(result):
    again = sph1d.load_case(sph1d.load_case(CASE).document())
    assert again.document() == sph1d.load_case(CASE).document()
    assert again.document()["physics"]["name"] == "elastic"


@pytest.mark.parametrize(
    ("setting", "words"),
    [
        (
            "physics.amplitude=1.5",
            "amplitude must be smaller than the wave speed c = sqrt(modulus / density) = 1",
        ),
        ("physics.waves=0", "waves must be a whole number >= 1, got 0"),
        ("physics.modulus=-1.0", "modulus must be a positive finite number, got -1.0"),
        (
            "physics.stiffness=2.0",
            "no parameter 'stiffness'; its parameters are: modulus, density, amplitude",
        ),
        ('boundary.left.name="reflecting_wall"', "periodic must be used at both ends"),
    ],
)
def test_bad_input_is_refused_in_one_line_naming_the_key(setting, words):
    with pytest.raises(CaseError) as exc:
        sph1d.load_case(CASE, [setting])
    text = str(exc.value)
    assert text.startswith(f"{CASE}: ") and words in text and "\n" not in text
