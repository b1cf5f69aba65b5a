"""A sweep with default options is never slower than a loop: it starts workers only when they pay.

The decision (:func:`sph1d.sweep.cluster_pays`) is tested on given run times, and the engine's
use of it with the cluster replaced by a stand-in: no timing is measured here
(``benchmarks/bench_sweep.py`` measures the worked sweep both ways).
"""

from __future__ import annotations

import time

import pytest

import sph1d
from sph1d import cli
from sph1d.sweep import Tally, cluster_pays, engine, execute, plan, usable_workers

pytestmark = pytest.mark.filterwarnings("ignore::sph1d.case.DroppedParameterWarning")


@pytest.mark.parametrize(
    ("elapsed", "remaining", "workers", "pays"),
    [
        ([0.6, 0.01, 0.01], 29, 2, False),  # runs of milliseconds: the workers' start is all it would cost
        ([1.5, 1.0], 30, 2, True),  # runs of a second: 6 s to start, 15 s on two workers, 30 s here
        ([1.0], 100, 2, False),  # the first run alone may be this process's imports: time another
        ([100.0], 3, 2, True),  # a first run longer than starting the workers is no import
        ([1.5, 1.0, 1.0], 12, 2, False),  # break-even (6 + 6 = 12 s either way): stay here
        ([1.5, 1.0, 1.0], 30, 1, False),  # one worker is no faster than this process
        ([9.0, 9.0], 1, 2, False),  # one run left: nothing to share
        ([], 10, 2, False),
        ([0.5, float("nan")], 10, 2, False),
    ],
)
def test_cluster_pays_when_the_timed_runs_say_the_workers_finish_sooner(elapsed, remaining, workers, pays):
    assert cluster_pays(elapsed, remaining, workers) is pays


def test_the_first_run_is_left_out_of_the_estimate():
    # a slow first run (imports) and fast ones after it: the fast ones decide
    assert not cluster_pays([5.0, 0.01, 0.01, 0.01], 100, 2)
    # the median, not the mean: one slow run among fast ones does not start a cluster
    assert not cluster_pays([0.5, 0.01, 30.0, 0.01], 100, 2)


@pytest.mark.parametrize(
    ("workers", "cpus", "load", "usable"),
    [
        (2, 2, 1.0, 2),  # this process alone on two cores: both for workers
        (2, 2, 0.2, 2),
        (4, 2, 1.0, 2),  # never more than the cores
        (2, 2, 2.0, 1),  # one other busy process: one core left
        (8, 8, 3.0, 6),
        (2, 2, 7.0, 1),  # a machine busy with other work: no worker would have a core
    ],
)
def test_only_the_idle_cores_count_as_workers(workers, cpus, load, usable):
    assert usable_workers(workers, cpus, load) == usable


def test_the_time_left_leaves_out_the_workers_start():
    tally = Tally(total=4, computed=1, start=time.monotonic() - 10.0, startup=8.0)
    assert tally.eta() == pytest.approx(6.0, abs=0.5)  # (10 - 8) s for one run, three left


def test_the_time_left_is_set_by_the_runs_after_the_first():
    # a sweep of 0.1 s runs whose first took 2 s (the workers' first imports) said "~68 s left"
    now = time.monotonic()
    tally = Tally(total=32, computed=5, start=now - 2.4, first=now - 0.4, first_count=1)
    assert tally.eta() == pytest.approx(0.4 / 4 * 27, rel=0.05)  # 0.1 s a run, 27 left
    # before a second run has finished, the first alone sets it
    tally = Tally(total=32, computed=1, start=now - 2.0, first=now, first_count=1)
    assert tally.eta() == pytest.approx(2.0 * 31, rel=0.05)


@pytest.fixture
def runs():
    cases = [
        sph1d.load_case("channel_flow", [f"domain.particles={n}", "integrator.name='exponential'"])
        for n in (10, 11, 12, 13, 14)
    ]
    return plan(cases, [f"N = {c.particles}" for c in cases], [(k,) for k in range(len(cases))])


@pytest.fixture
def stand_in(monkeypatch):
    """The cluster replaced: what it was given, and the runs computed here in its place."""
    calls: list[dict] = []

    def distributed(pending, store, workers, scheduler, tally=None, note=None):
        calls.append({"runs": [r.label for r in pending], "workers": workers, "scheduler": scheduler})
        if tally is not None:
            tally.startup += 3.0
        if note is not None:
            note(f"{workers} workers started in 3.0 s")
        yield from engine._serial(pending, store)

    monkeypatch.setattr(engine, "_distributed", distributed)
    monkeypatch.setattr(engine, "default_workers", lambda: 2)
    monkeypatch.setattr(engine, "usable_workers", lambda workers: workers)  # as on an idle machine
    return calls


def test_by_default_cheap_runs_all_run_here(runs, stand_in, monkeypatch):
    asked = []

    def never(elapsed, remaining, workers):
        asked.append((len(elapsed), remaining, workers))
        return False

    monkeypatch.setattr(engine, "cluster_pays", never)
    outcomes = list(execute(runs))
    assert [o.status for o in outcomes] == ["complete"] * 5
    assert stand_in == []  # no cluster
    # asked after each run but the last, with what is left and the workers it would start
    assert asked == [(1, 4, 2), (2, 3, 2), (3, 2, 2), (4, 1, 1)]


def test_by_default_the_rest_go_to_workers_once_they_pay(runs, stand_in, monkeypatch):
    monkeypatch.setattr(engine, "cluster_pays", lambda elapsed, remaining, workers: len(elapsed) == 2)
    notes: list[str] = []
    tally: list[Tally] = []
    outcomes = list(execute(runs, note=notes.append, report=lambda out, t: tally.append(t)))
    assert sorted(o.run.label for o in outcomes) == [r.label for r in runs]
    assert stand_in == [{"runs": ["N = 12", "N = 13", "N = 14"], "workers": 2, "scheduler": None}]
    assert notes[0].startswith("2 runs here took") and notes[0].endswith("starting 2 workers for the 3 left")
    assert notes[1] == "2 workers started in 3.0 s"
    assert tally[-1].startup == 3.0  # the workers' start, apart from the runs' time


def test_explicit_workers_start_at_once_and_zero_never(runs, stand_in, monkeypatch):
    monkeypatch.setattr(engine, "cluster_pays", lambda *a: pytest.fail("asked with workers given"))
    list(execute(runs, workers=0))
    assert stand_in == []
    list(execute(runs, workers=3))
    assert stand_in == [{"runs": [r.label for r in runs], "workers": 3, "scheduler": None}]


def test_the_progress_says_when_workers_start_apart_from_the_runs(tmp_path, capsys, monkeypatch, stand_in):
    monkeypatch.setattr(engine, "cluster_pays", lambda elapsed, remaining, workers: len(elapsed) == 1)
    spec = tmp_path / "s.toml"
    spec.write_text(
        'case = "channel_flow"\n[sweep]\n"domain.particles" = [10, 11, 12]\n'
        '[set]\n"integrator.name" = "exponential"\n',
        encoding="utf-8",
    )
    assert cli.main(["sweep", str(spec), "-o", str(tmp_path / "o.nc")]) == 0
    err = capsys.readouterr().err
    lines = [line.strip() for line in err.splitlines()]
    assert any(
        line.startswith("1 runs here took") and "starting 2 workers for the 2 left" in line for line in lines
    )
    assert "2 workers started in 3.0 s" in lines
    assert sum(line.startswith("done ") for line in lines) == 3
