"""The cost of a run in its result: steps taken, pair interactions evaluated (moving particles), CPU seconds.

A resumed run carries the counts of one never stopped: ``tests/test_restart.py`` compares every
attribute but the history and the CPU time along its chains of resumes.
"""

from __future__ import annotations

import pytest

import sph1d
from sph1d import cost

pytestmark = pytest.mark.filterwarnings("ignore::sph1d.case.DroppedParameterWarning")


@pytest.mark.parametrize("integrator", ["rk4", "backward_euler"])
def test_a_fixed_step_run_counts_t_end_over_dt_steps(integrator, tmp_path):
    overrides = [f"integrator.name='{integrator}'", "integrator.dt=0.001", "output.time=[0.1, 0.25]"]
    ds = sph1d.run("advection_diffusion", overrides, output=tmp_path / "r.nc")
    assert ds.attrs["sph1d_steps"] == 250
    assert "sph1d_pair_evaluations" not in ds.attrs  # no pairs on fixed particles: a matrix
    cpu = ds.attrs["sph1d_cpu_seconds"]
    assert isinstance(cpu, float) and 0 < cpu < 600
    back = sph1d.open_result(tmp_path / "r.nc")  # written with the result
    assert back.attrs["sph1d_steps"] == 250 and back.attrs["sph1d_cpu_seconds"] == cpu


def test_an_exact_in_time_run_counts_one_step_per_output_interval():
    ds = sph1d.run("channel_flow", ["integrator.name='exponential'", "output.t_star=[0.5, 1.0, 2.0]"])
    assert ds.attrs["sph1d_steps"] == 3


@pytest.mark.parametrize(("integrator", "per_step"), [("leapfrog_kdk", 1), ("predictor_corrector", 2)])
def test_a_moving_run_counts_its_steps_and_every_pair_it_evaluated(integrator, per_step, monkeypatch):
    from sph1d.moving.system import MovingSystem

    evaluations: list[int] = []
    original = MovingSystem.evaluate

    def counted(self, *args, **kwargs):
        ev = original(self, *args, **kwargs)
        evaluations.append(ev.pairs)
        return ev

    monkeypatch.setattr(MovingSystem, "evaluate", counted)
    n = 100
    overrides = [
        f"domain.particles={n}",
        f"integrator.name='{integrator}'",
        "integrator.dt=0.001",
        "output.time=[0.05, 0.1]",
    ]
    ds = sph1d.run("sod", overrides)
    steps = ds.attrs["sph1d_steps"]
    assert steps == 100
    # per_step a step, and a few in the set-up (the check before the run, the state at t = 0)
    assert per_step * steps < len(evaluations) <= per_step * steps + 4
    pairs = ds.attrs["sph1d_pair_evaluations"]
    assert pairs == sum(evaluations)
    # each particle meets a few neighbours on each side (h = 1.2 dx or so, support 2h)
    assert 2 * n * len(evaluations) < pairs < 12 * n * len(evaluations)
    assert ds.attrs["sph1d_cpu_seconds"] > 0


def test_record_outside_a_metered_run_does_nothing():
    cost.record(5, 7)  # no run metered: nothing to fill, no error
    with cost.metered() as spent:
        assert spent.steps is None  # nothing recorded: a result without sph1d_steps, not 0
        cost.record(3)
        cost.record(4, 10)
    assert (spent.steps, spent.pair_evaluations) == (4, 10)
    cost.record(9)
    assert spent.steps == 4
