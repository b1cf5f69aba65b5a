"""Runs that would not end are refused before they start, on moving particles as on fixed ones."""

from __future__ import annotations

import pytest

import sph1d
from sph1d.errors import ParameterError
from sph1d.moving.integrators import MAX_PARTICLE_STEPS


@pytest.mark.parametrize(
    ("name", "overrides", "what"),
    [
        ("sod", ["integrator.dt=1e-300"], "the given dt"),
        ("acoustic_wave", ["output.time=[1e308]"], "stable step at t = 0"),
        ("acoustic_wave", ["problem.pressure=1e15"], "stable step at t = 0"),
        ("strong_shock", ["integrator.force=1e-300"], "stable step at t = 0"),
    ],
)
def test_a_gas_run_that_would_not_end_is_refused(name, overrides, what):
    with pytest.raises(ParameterError, match=rf"particle-steps a run may take.*|{what}") as exc:
        sph1d.run(name, overrides)
    assert f"{MAX_PARTICLE_STEPS:.0e}" in str(exc.value) and what in str(exc.value)


def test_the_bundled_gas_cases_are_far_below_the_work_limit():
    """Sod at its own resolution: about 400 steps of 720 particles, 3e5 particle-steps."""
    ds = sph1d.run("sod", ["output.time=[0.05]"])
    assert ds.attrs["sph1d_status"] == "complete"
