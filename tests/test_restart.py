"""Restarts, bit for bit: a run stopped after any output time and resumed, again and again, ends where
a run never stopped ends (``numpy.array_equal`` on every variable); what cannot be resumed is refused.

The chains here stop a run just after its k-th output time (the progress callback raises
KeyboardInterrupt at its first call beyond it, as Ctrl-C would), resume the partial result and stop
that after output k + 1, and so on; the last resume runs to the end. Every integrator is covered,
each in the situation where its saved state matters: rk4's step operator (reused for a step a few
ulps away, so rebuilding it for the next interval would change the last bits), the implicit
integrators' factor caches, scipy's BDF and Radau (order, step and difference history, the matrices
of their LU factors), the moving engine's leapfrog (its half kick and the predicted state the next
step's evaluation comes from), and a two-field system.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import netCDF4
import numpy as np
import pytest

import sph1d
from sph1d import restart, results, signals
from sph1d.errors import RestartError, ResultError
from sph1d.runner import RunStoppedError

# the chains switch integrators with --set, which drops the case file's parameters of the old one
pytestmark = pytest.mark.filterwarnings("ignore::sph1d.case.DroppedParameterWarning")

MANY = "output.t_star=[0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0]"
SOD = ["domain.particles=200", "output.time=[0.03, 0.06, 0.09, 0.12, 0.15]"]

CHAINS = {
    "channel_flow rk4, 12 output times": ("channel_flow", ["integrator.name='rk4'", MANY]),
    "channel_flow euler": ("channel_flow", ["integrator.name='euler'", "output.t_star=[0.5, 1, 2, 4]"]),
    "stokes_film rk4 (moving wall: the stage formulas)": ("stokes_film", ["integrator.name='rk4'"]),
    "channel_flow backward_euler": ("channel_flow", ["integrator.name='backward_euler'", MANY]),
    "stokes_film crank_nicolson": ("stokes_film", ["integrator.name='crank_nicolson'"]),
    "channel_flow exponential": ("channel_flow", ["integrator.name='exponential'", MANY]),
    "channel_flow steady": ("channel_flow", ["integrator.name='steady'"]),
    "stokes_film radau": ("stokes_film", []),
    "channel_flow bdf": ("channel_flow", ["integrator.name='bdf'", MANY]),
    "burgers bdf (a Jacobian that follows the state)": ("burgers", ["integrator.name='bdf'"]),
    "burgers crank_nicolson (Newton)": ("burgers", ["integrator.name='crank_nicolson'"]),
    "burgers rk4 (step measured at every step)": ("burgers", ["integrator.name='rk4'"]),
    "sod leapfrog_kdk": ("sod", SOD),
    "sod predictor_corrector": ("sod", [*SOD, "integrator.name='predictor_corrector'"]),
    "acoustic_wave leapfrog (periodic)": ("acoustic_wave", []),
    "dam_break_wet (shallow water)": ("dam_break_wet", ["domain.particles=120", "output.time=[2, 4, 6]"]),
    "alfven_wave (mhd: B / rho and the energy evolved)": (
        "alfven_wave",
        ["domain.particles=32", "output.time=[0.1, 0.2, 0.3]"],
    ),
    # particles leave between the output times: the particle set and the outflow are saved
    "dam_break_dry, open end": (
        "dam_break_dry",
        ["domain.particles=150", "boundary.right.name='open'", "output.time=[8.0, 12.0, 16.0, 20.0]"],
    ),
}


def stop_after(times: np.ndarray, k: int):
    """A progress callback that interrupts the run at its first call past output time ``k``."""

    def progress(t: float) -> None:
        if t > times[k - 1]:
            raise KeyboardInterrupt

    return progress


def assert_identical_values(ds, ref) -> None:
    """Every variable and coordinate of ``ref`` in ``ds``, bit for bit; and the attributes but history."""
    assert set(ds.variables) == set(ref.variables)
    for name in ref.variables:
        a, b = ds[name].values, ref[name].values
        nan = np.issubdtype(a.dtype, np.floating)  # NaN: a particle that has left through an open end
        assert a.dtype == b.dtype and np.array_equal(a, b, equal_nan=nan), f"{name} differs"
    skip = {"history", "sph1d_cpu_seconds"}  # the CPU time differs from run to run
    assert {k: v for k, v in ds.attrs.items() if k not in skip}.keys() == {
        k for k in ref.attrs if k not in skip
    }
    for k, v in ref.attrs.items():
        if k not in skip:
            assert np.array_equal(ds.attrs[k], v), k


def chain(case, overrides, tmp_path: Path, doc=None):
    """Run to the end in one go, then stopped after each output time and resumed; both results."""
    spec = doc if doc is not None else case
    ref = sph1d.run(spec, overrides)
    times = ref.time.values
    out = tmp_path / "r.nc"
    partial = results.partial_path(out)
    with pytest.raises(RunStoppedError, match="sph1d run --resume"):
        sph1d.run(spec, overrides, output=out, progress=stop_after(times, 1))
    for k in range(2, times.size):
        assert sph1d.open_result(partial).sizes["time"] == k - 1
        saved = rf"interrupted \({k} of {times.size} output times computed; they are in"
        with pytest.raises(RunStoppedError, match=saved):
            sph1d.run(resume=partial, output=out, progress=stop_after(times, k))
    assert sph1d.open_result(partial).sizes["time"] == times.size - 1  # the last stop was saved too
    done = sph1d.run(resume=partial, output=out)
    assert not partial.exists(), "the partial result outlived the complete one"
    return ref, done, sph1d.open_result(out)


@pytest.fixture
def progress_every_step(monkeypatch):
    """The moving integrators report progress at every step (not every 64th): a stop in every interval."""
    from sph1d.moving.integrators import MovingIntegrator

    monkeypatch.setattr(MovingIntegrator, "progress_every", 1)


@pytest.mark.parametrize("label", list(CHAINS))
def test_a_chain_of_resumes_ends_bit_for_bit_where_an_uninterrupted_run_ends(
    label, tmp_path, progress_every_step
):
    case, overrides = CHAINS[label]
    ref, done, written = chain(case, overrides, tmp_path)
    assert_identical_values(done, ref)
    assert_identical_values(written, ref)
    assert "--resume" in written.attrs["history"]  # the history says it was resumed


def test_two_fields_resume_bit_for_bit(tmp_path):
    import test_fixed_interface as fi

    from sph1d.fixed import physics

    physics.registry.register("two_fields", fi.TwoFields)
    try:
        for integrator in ("rk4", "crank_nicolson"):
            doc = fi._doc("two_fields", fi.TWO, 30, integrator)
            doc["output"]["time"] = [0.25, 0.5, 1.0, 2.0]
            ref, done, _ = chain(None, None, tmp_path, doc=doc)
            assert {"velocity", "temperature"} <= set(ref.data_vars)
            assert_identical_values(done, ref)
    finally:
        physics.registry._entries.pop("two_fields")


def test_the_saved_step_operator_is_what_makes_rk4_bit_for_bit(tmp_path, monkeypatch):
    """Without the step size rk4's operator was built for, the resumed run differs: the test can fail."""
    from sph1d.integrators import explicit

    resume = explicit._FastSteps.resume

    def forgetful(self, state):
        resume(self, state)
        self.op = None  # rebuilt for the next interval's step, a few ulps from the saved one

    ref, done, _ = chain("channel_flow", ["integrator.name='rk4'", MANY], tmp_path)
    assert_identical_values(done, ref)
    monkeypatch.setattr(explicit._FastSteps, "resume", forgetful)
    _, wrong, _ = chain("channel_flow", ["integrator.name='rk4'", MANY], tmp_path)
    assert not np.array_equal(wrong.velocity.values, ref.velocity.values)


def test_resuming_a_partial_that_reached_every_output_time_only_writes_the_result(tmp_path):
    out = tmp_path / "r.nc"
    ref = sph1d.run("channel_flow")
    state = {}

    def write_interrupted(ds, path, **kwargs):  # the final write interrupted, the partial kept
        if Path(path) == out:
            raise KeyboardInterrupt
        state["partial"] = original(ds, path, **kwargs)
        return state["partial"]

    original = results.write
    results.write = write_interrupted
    try:
        with pytest.raises(RunStoppedError, match=r"7 of 7 output times computed"):
            sph1d.run("channel_flow", output=out)
    finally:
        results.write = original
    assert not out.exists() and state["partial"].exists()
    assert_identical_values(sph1d.run(resume=state["partial"], output=out), ref)


def test_a_run_checkpoints_as_it_goes_and_a_copy_of_a_checkpoint_resumes(tmp_path):
    """With checkpoint_every=0 the partial is rewritten at each output time: a run killed outright resumes."""
    out = tmp_path / "r.nc"
    partial = results.partial_path(out)
    copies = []

    def progress(t):  # a copy of the checkpoint, as a SIGKILL would leave it
        if partial.exists():
            copy = tmp_path / f"kill{len(copies)}.partial.nc"
            copy.write_bytes(partial.read_bytes())
            copies.append(copy)

    overrides = ["integrator.name='exponential'", MANY]
    ref = sph1d.run("channel_flow", overrides, output=out, progress=progress, checkpoint_every=0.0)
    assert not partial.exists()
    assert len(copies) >= 5
    for copy in copies[:: max(1, len(copies) // 4)]:
        saved = restart.read(copy)
        assert sph1d.open_result(copy).attrs["sph1d_status"] == "running"
        assert 1 <= saved.times.size < ref.sizes["time"]
        assert_identical_values(sph1d.run(resume=copy, output=tmp_path / "again.nc"), ref)


def test_a_complete_run_removes_a_stale_partial_of_its_output(tmp_path):
    out = tmp_path / "r.nc"
    with pytest.raises(RunStoppedError):
        sph1d.run("channel_flow", output=out, progress=stop_after(np.array([0.2]), 1))
    assert results.partial_path(out).exists()
    sph1d.run("channel_flow", output=out)
    assert out.exists() and not results.partial_path(out).exists()


# -- what is refused ----------------------------------------------------------------------------


@pytest.fixture
def stopped(tmp_path):
    """A partial result of channel_flow stopped after its second output time."""
    out = tmp_path / "r.nc"
    with pytest.raises(RunStoppedError):
        sph1d.run("channel_flow", output=out, progress=stop_after(sph1d.load_case("channel_flow").times, 2))
    return results.partial_path(out)


def _set_group_attr(path: Path, name: str, value: str) -> None:
    with netCDF4.Dataset(path, "a") as nc:
        nc.groups[restart.GROUP].setncattr(name, value)


def test_another_sph1d_version_is_refused(stopped):
    _set_group_attr(stopped, "sph1d_version", "0.0.1")
    with pytest.raises(RestartError, match=r"written by sph1d 0\.0\.1, and this is sph1d .*bit for bit"):
        sph1d.run(resume=stopped)


def test_another_scipy_is_refused_for_its_solvers_and_a_warning_otherwise(tmp_path, stopped):
    _set_group_attr(stopped, "scipy_version", "0.1")
    with pytest.warns(UserWarning, match=r"scipy 0\.1 .*may differ .* in the last bits"):
        sph1d.run(resume=stopped)
    out = tmp_path / "b.nc"
    with pytest.raises(RunStoppedError):
        sph1d.run("stokes_film", output=out, progress=stop_after(sph1d.load_case("stokes_film").times, 1))
    _set_group_attr(results.partial_path(out), "scipy_version", "0.1")
    with pytest.raises(RestartError, match=r"holds the state of a scipy 0\.1 solver"):
        sph1d.run(resume=results.partial_path(out))


@pytest.mark.parametrize(
    ("case", "overrides", "where"),
    [
        ("channel_flow_corrected", [], "laplacian.correction"),
        ("channel_flow", ["domain.particles=30"], "domain.particles"),
        ("sod", [], "model"),
    ],
)
def test_another_case_is_refused_naming_where_it_differs(stopped, case, overrides, where):
    with pytest.raises(RestartError, match=rf"written by another case than .*differ at [^)]*{where}"):
        sph1d.run(case, overrides, resume=stopped)


def test_the_same_case_given_again_is_accepted(stopped):
    ref = sph1d.run("channel_flow")
    assert_identical_values(sph1d.run("channel_flow", resume=stopped), ref)


def test_files_that_hold_no_state_are_refused_with_one_line(tmp_path, monkeypatch):
    junk = tmp_path / "junk.partial.nc"
    junk.write_bytes(b"\x89HDF\r\n\x1a\n not really")
    with pytest.raises(ResultError, match=r"not a partial result sph1d can resume"):
        sph1d.run(resume=junk)
    other = tmp_path / "other.nc"
    import xarray as xr

    xr.Dataset({"a": ("x", np.arange(3.0))}).to_netcdf(other)
    with pytest.raises(RestartError, match="not an sph1d result"):
        sph1d.run(resume=other)
    complete = sph1d.results.write(sph1d.run("channel_flow"), tmp_path / "done.nc")
    with pytest.raises(RestartError, match=r"holds no saved state .*status 'complete'"):
        sph1d.run(resume=complete)
    with pytest.raises(ResultError, match="does not exist"):
        sph1d.run(resume=tmp_path / "none.partial.nc")
    # an integrator that does not save its state: the partial is kept, without one
    from sph1d.integrators import RK4

    monkeypatch.setattr(RK4, "restartable", False)
    out = tmp_path / "p.nc"
    with pytest.raises(RunStoppedError) as info:
        sph1d.run("channel_flow", output=out, progress=stop_after(np.array([0.2]), 1))
    assert "--resume" not in str(info.value)
    with pytest.raises(RestartError, match="cannot be resumed: integrator 'rk4' does not save its state"):
        sph1d.run(resume=results.partial_path(out))


def test_a_plugin_integrator_that_overrides_solve_is_not_resumed(tmp_path):
    """A subclass of rk4 inherits ``restartable``: what decides is whether its solve takes ``restart``."""
    import attrs

    from sph1d import integrators

    @attrs.frozen
    class Plain(integrators.RK4):
        def solve(self, system, v0, times, progress=None):
            return super().solve(system, v0, times, progress)

    @attrs.frozen
    class Forgetful(integrators.RK4):  # takes restart= and records, but starts from t = 0 all the same
        def solve(self, system, v0, times, progress=None, *, restart=None):
            if restart is not None:
                restart.start = None
            return super().solve(system, v0, times, progress, restart=restart)

    times = sph1d.load_case("channel_flow").times
    for name, cls in (("plain_for_tests", Plain), ("forgetful_for_tests", Forgetful)):
        integrators.register(name)(cls)
        try:
            out = tmp_path / f"{name}.nc"
            overrides = [f'integrator={{name="{name}"}}']
            with pytest.raises(RunStoppedError):
                sph1d.run("channel_flow", overrides, output=out, progress=stop_after(times, 2))
            partial = results.partial_path(out)
            if cls is Plain:
                with pytest.raises(RestartError, match=r"cannot be resumed: .* does not save its state"):
                    sph1d.run(resume=partial)
            else:  # it recorded states, but does not start from one: stopped before a repeated output
                with pytest.raises(RunStoppedError, match="did not continue from the saved state"):
                    sph1d.run(resume=partial, output=out)
                assert sph1d.open_result(partial).sizes["time"] == 2
        finally:
            integrators.registry._entries.pop(name)


def test_saved_values_round_trip_exactly(tmp_path):
    path = tmp_path / "s.nc"
    import xarray as xr

    xr.Dataset().to_netcdf(path, engine="netcdf4", format="NETCDF4")
    nan_payload = np.array([1.0, np.nan, -0.0, 5e-324]).view(np.uint64)
    nan_payload[1] |= 12345  # a NaN with a payload: the bits, not only the value, survive
    state = {
        "float": 0.1 + 0.2, "int": 2**40, "bool": True, "none": None, "text": "running",
        "np.float64": np.float64(1 / 3), "np.int64": np.int64(-7), "empty": np.zeros((0, 3)),
        "complex": np.array([1 + 2j, -0.5j]), "flags": np.array([True, False]),
        "bits": nan_payload.view(float), "matrix": np.arange(12.0).reshape(3, 4),
    }  # fmt: skip
    saved = restart.Saved(
        "title = 'x'", "src", "fixed", restart.versions(), np.array([0.5]), [{"u": np.ones(2)}], state
    )
    restart.write(path, saved)
    back = restart.read(path)
    assert back.case == saved.case and back.outputs[0]["u"].tolist() == [1.0, 1.0]
    for k, v in state.items():
        w = back.state[k]
        assert type(w) is type(v), k
        if isinstance(v, np.ndarray):
            assert w.dtype == v.dtype and w.shape == v.shape
            assert np.ascontiguousarray(w).tobytes() == np.ascontiguousarray(v).tobytes(), k
        else:
            assert w == v, k


# -- signals -------------------------------------------------------------------------------------


def test_deferred_holds_a_signal_until_the_block_ends():
    reached = []
    with pytest.raises(KeyboardInterrupt), signals.deferred() as pending:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
        reached.append(pending())
    assert reached == [True]


def test_one_stop_lets_the_first_signal_act_and_holds_the_next():
    with signals.one_stop() as stop:
        assert not signals.stopping()
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
        assert signals.stopping()
        os.kill(os.getpid(), signal.SIGINT)  # held: the stop is under way
        time.sleep(0.05)
        assert stop.held == [signal.SIGINT]
    assert not signals.stopping()
    with pytest.raises(KeyboardInterrupt):  # Python's own handler is back
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
    with signals.one_stop() as stop:  # a failure begins the stop: the first signal is held too
        stop.begin()
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
        assert stop.held == [signal.SIGINT]


def _sph1d(*args: str, env: dict | None = None, cwd: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "sph1d", *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, env={**os.environ, **(env or {})},
    )  # fmt: skip


def _wait_for(predicate, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < end, "timed out"
        time.sleep(0.02)


def test_sigterm_keeps_the_partial_says_how_to_resume_and_exits_143(tmp_path):
    # rk4 at a third of the case's step: some 6 s, well past the progress line's first 2 s
    overrides = ["--set", "domain.particles=100", "--set", "integrator.dt_factor=0.03"]
    proc = _sph1d("run", "channel_flow", *overrides, "-o", "r.nc", cwd=tmp_path)
    # the progress line (ended by a carriage return) appears once the run has gone for two seconds
    seen = ""
    while "t = " not in seen:
        char = proc.stderr.read(1)
        assert char, f"the run ended before its progress line: {seen!r}"
        seen += char
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    err = seen + err
    assert proc.returncode == 143, err
    assert "interrupted by SIGTERM" in err and "sph1d run --resume r.partial.nc" in err, err
    assert "Traceback" not in err and not (tmp_path / "r.nc").exists()
    resumed = _sph1d("run", "--resume", "r.partial.nc", "-q", cwd=tmp_path)
    out, err = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, err
    assert "(resumed from r.partial.nc); written to r.nc" in out
    assert not (tmp_path / "r.partial.nc").exists()
    ref = sph1d.run("channel_flow", ["domain.particles=100", "integrator.dt_factor=0.03"])
    assert_identical_values(sph1d.open_result(tmp_path / "r.nc"), ref)


@pytest.mark.parametrize(("sig", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_during_the_final_write_neither_hangs_nor_damages_anything(tmp_path, sig, status):
    previous = sph1d.results.write(sph1d.run("channel_flow"), tmp_path / "r.nc")
    before = previous.read_bytes()
    proc = _sph1d("run", "channel_flow", "-o", "r.nc", "-q", env={results.PAUSE_HOOK: "2"}, cwd=tmp_path)
    _wait_for(lambda: any(p.name.startswith(".r.nc.") for p in tmp_path.iterdir()), proc)
    proc.send_signal(sig)
    start = time.monotonic()
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == status, err
    assert time.monotonic() - start < 10  # the write it held ends, then the signal acts
    assert previous.read_bytes() == before, "the existing result was changed"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.nc", "r.partial.nc"]  # no temporary file
    assert "7 of 7 output times computed" in err and "--resume r.partial.nc" in err
    assert_identical_values(sph1d.run(resume=tmp_path / "r.partial.nc"), sph1d.run("channel_flow"))


def test_cli_resume_refusals_are_one_line_and_exit_2(tmp_path, stopped):
    import shutil

    import xarray as xr

    shutil.copy(stopped, tmp_path / "x.nc")  # a partial, under a name with no default output
    complete = sph1d.results.write(sph1d.run("channel_flow"), tmp_path / "done.nc")
    sweep = tmp_path / "sweep.nc"
    xr.Dataset(attrs={"sph1d_case": "title = 'a'", "sph1d_kind": "sweep"}).to_netcdf(sweep)
    cases = [
        (["run", "channel_flow_corrected", "--resume", str(stopped)], "written by another case"),
        (["run", "--resume", str(tmp_path / "none.partial.nc")], "does not exist"),
        (["run", "--resume", str(tmp_path / "x.nc")], "-o NAME.nc"),
        # the reason a complete result cannot resume comes first, not its name
        (["run", "--resume", str(complete)], "holds no saved state"),
        # --set without a case was ignored: the saved case ran unchanged
        (["run", "--resume", str(stopped), "--set", "domain.particles=50"], "--set goes with a case"),
        # it suggested 'sph1d run SWEEP.nc', which run refuses
        (["run", "--resume", str(sweep), "-o", str(tmp_path / "y.nc")], "a sweep's result"),
    ]
    for argv, message in cases:
        proc = _sph1d(*argv, cwd=tmp_path)
        _, err = proc.communicate(timeout=60)
        assert proc.returncode == 2, err
        assert len(err.splitlines()) == 1 and err.startswith("sph1d: error: ") and message in err, err


def test_sigterm_during_a_convergence_study_exits_143(tmp_path):
    proc = _sph1d("convergence", "channel_flow", "--particles", "25,50,100,200", "-o", "s.nc", cwd=tmp_path)
    first = proc.stderr.readline()  # "N = 25 done"
    assert "N =" in first, first
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert "interrupted by SIGTERM" in err and "Traceback" not in err
    assert sph1d.open_result(tmp_path / "s.partial.nc").attrs["sph1d_status"] == "interrupted"


def test_the_open_end_chain_is_stopped_and_resumed_after_particles_have_left():
    """The premise of its chain above: particles leave between its output times, not only at the end."""
    case, overrides = CHAINS["dam_break_dry, open end"]
    ref = sph1d.run(case, overrides)
    outflow = ref["outflow"].values
    assert outflow[1] == 0.0 and outflow[2] > 0.0 and outflow[-1] > outflow[2]  # stops after 1, 2, 3
    assert np.isnan(ref["x"].values[-1]).any() and not np.isnan(ref["x"].values[1]).any()


_BUILD_SIGNAL = """
import os, signal, sys
import sph1d
from sph1d.fixed.model import FixedModel
from sph1d.runner import RunStoppedError

build = FixedModel.to_dataset

def interrupted_build(self, times, states):
    first = not getattr(interrupted_build, "sent", False)
    if first:  # once: the signal arrives while the result is built
        interrupted_build.sent = True
        os.kill(os.getpid(), signal.SIGINT)
    ds = build(self, times, states)
    if first:
        interrupted_build.built = True  # reached only if the signal waited for the build
    return ds

FixedModel.to_dataset = interrupted_build
try:
    sph1d.run("channel_flow", output=sys.argv[1])
except RunStoppedError as exc:
    print(exc)
print("built in one go:", getattr(interrupted_build, "built", False))
"""


def test_a_signal_while_the_result_is_built_waits_for_it(tmp_path):
    """Building the result imports xarray's back-ends on first use: a signal cutting an import short
    left them half-loaded and the outputs unsavable. It is held until the result is built, and the
    run then stops with every output kept in its partial result."""
    out = tmp_path / "r.nc"
    done = subprocess.run(
        [sys.executable, "-c", _BUILD_SIGNAL, str(out)], capture_output=True, text=True, timeout=120
    )
    assert "built in one go: True" in done.stdout, done.stdout + done.stderr
    assert "interrupted (7 of 7 output times computed; they are in" in done.stdout, done.stderr
    assert not out.exists()
    assert_identical_values(
        sph1d.run(resume=results.partial_path(out), output=out), sph1d.run("channel_flow")
    )


@pytest.mark.parametrize("which", ["state", "output"])
def test_a_partial_whose_saved_numbers_were_damaged_is_refused(stopped, which):
    """netCDF checks no data: the saved state carries a checksum, so damaged numbers are refused."""
    with netCDF4.Dataset(stopped, "a") as nc:
        g = nc.groups[restart.GROUP]
        name = next(n for n in sorted(g.variables) if n.startswith(f"{which}.") and g.variables[n].size > 1)
        var = g.variables[name]
        var.set_auto_maskandscale(False)
        data = np.array(var[...])
        data.flat[0] = data.flat[0] + 1  # one number changed
        var[...] = data
    with pytest.raises(sph1d.errors.RestartError, match="saved state is damaged"):
        sph1d.run(resume=stopped)


# -- edited partial results: the checksum covers the case, and what it cannot catch is refused too --


def _edit(path: Path, change, rehash: bool = False) -> None:
    """Apply ``change(group)`` to the saved state; ``rehash``: recompute the checksum as sph1d would."""
    with netCDF4.Dataset(path, "a") as nc:
        g = nc.groups[restart.GROUP]
        change(g)
        if rehash:
            g.checksum = restart._digest(g, str(nc.getncattr("history")))


def _replace_in_case(old: str, new: str):
    def change(g) -> None:
        assert old in g.case
        g.case = g.case.replace(old, new)

    return change


@pytest.mark.parametrize(
    ("attribute", "change"),
    [
        ("case", _replace_in_case("dt_factor = 0.1", "dt_factor = 0.0505")),  # resumed to a mix before
        ("case", _replace_in_case("particles = 25", "particles = 32")),
        ("source", lambda g: g.setncattr("source", "elsewhere.toml")),
        ("fields", lambda g: g.setncattr("fields", "")),
        ("model", lambda g: g.setncattr("model", "gas")),
    ],
)
def test_an_edited_attribute_of_the_saved_state_is_refused(stopped, attribute, change):
    _edit(stopped, change)
    with pytest.raises(RestartError, match=r"its saved state is damaged or was edited \(its checksum"):
        sph1d.run(resume=stopped)


def test_an_edited_history_is_refused(stopped):
    with netCDF4.Dataset(stopped, "a") as nc:
        nc.setncattr("history", nc.getncattr("history") + "\nanother run")
    with pytest.raises(RestartError, match="damaged or was edited"):
        sph1d.run(resume=stopped)


def test_a_saved_state_without_its_checksum_is_refused(tmp_path):
    # a bdf state: with its checksum deleted, a NaN newton_tol hung and an rtol x 1.001 resumed
    out = tmp_path / "b.nc"
    overrides = ["integrator.name='bdf'"]
    with pytest.raises(RunStoppedError):
        sph1d.run(
            "channel_flow",
            overrides,
            output=out,
            progress=stop_after(sph1d.load_case("channel_flow").times, 2),
        )
    partial = results.partial_path(out)

    def nan_newton_tol(g) -> None:
        g.delncattr("checksum")
        g.variables["state.stepper.scipy.newton_tol"][...] = np.nan

    _edit(partial, nan_newton_tol)
    with pytest.raises(RestartError, match=r"has no checksum .* run it again from the start"):
        sph1d.run(resume=partial)


def test_a_nan_scalar_of_the_state_is_refused_even_with_a_recomputed_checksum(tmp_path):
    out = tmp_path / "b.nc"
    with pytest.raises(RunStoppedError):
        sph1d.run(
            "channel_flow", ["integrator.name='bdf'"], output=out,
            progress=stop_after(sph1d.load_case("channel_flow").times, 2),
        )  # fmt: skip
    partial = results.partial_path(out)
    _edit(
        partial, lambda g: g.variables["state.stepper.scipy.newton_tol"].__setitem__(..., np.nan), rehash=True
    )
    start = time.monotonic()
    with pytest.raises(RestartError, match=r"damaged: the state entry 'stepper.scipy.newton_tol'"):
        sph1d.run(resume=partial)
    assert time.monotonic() - start < 30  # refused, not hung


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            _replace_in_case("particles = 25", "particles = 32"),
            r"saved outputs do not fit its case .*velocity \(25",
        ),
        (lambda g: g.setncattr("fields", ""), r"saved outputs do not fit its case .*they hold no fields"),
        (
            _replace_in_case("dt_factor = 0.1", "dt_factor = nan"),
            r"saved case does not validate: .*dt_factor",
        ),
        (
            lambda g: g.variables["state.stepper.y"].__setitem__(0, np.nan),
            r"saved state holds non-finite values",
        ),
        (
            lambda g: g.variables["output.velocity"].__setitem__((0, 3), np.inf),
            r"damaged: the output 'velocity'",
        ),
    ],
)
def test_a_state_that_does_not_fit_its_case_is_refused_even_with_a_recomputed_checksum(
    stopped, change, message
):
    # before: a raw ValueError (matmul: dimension mismatch) or KeyError: 'velocity' from the first step
    before = stopped.read_bytes()
    _edit(stopped, change, rehash=True)
    edited = stopped.read_bytes()
    assert edited != before
    with pytest.raises(RestartError, match=message):
        sph1d.run(resume=stopped, output=stopped.parent / "r.nc")
    assert stopped.read_bytes() == edited  # left as it was: no partial rewritten
    proc = _sph1d("run", "--resume", str(stopped), "-q", cwd=stopped.parent)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2, err
    assert len(err.splitlines()) == 1 and err.startswith("sph1d: error: ") and "Traceback" not in err, err


def test_a_saved_vector_of_another_size_is_refused_by_the_time_loop(stopped):
    from sph1d.restart import Restart

    saved = restart.read(stopped)
    case = sph1d.load_case("channel_flow")
    disc, v0 = case.prepare()
    start = {**saved.state, "stepper.y": saved.state["stepper.y"][:-1]}
    # rk4's fast path holds the state as its difference from the steady state: the sizes clash there
    with pytest.raises(RestartError, match=r"does not fit integrator 'rk4' .*ValueError: operands could not"):
        list(case.integrator.solve(disc.system, v0, case.times, restart=Restart(start)))
    # a stepper that takes the vector as it is (rk4's stage formulas, for a moving wall): the loop
    # compares its size with the system's
    out = stopped.parent / "s.nc"
    stokes = sph1d.load_case("stokes_film", ["integrator.name='rk4'"])
    with pytest.raises(RunStoppedError):
        sph1d.run(stokes, output=out, progress=stop_after(stokes.times, 1))
    state = restart.read(results.partial_path(out)).state
    disc_s, v0_s = stokes.prepare()
    n = v0_s.size
    short = {**state, "stepper.y": state["stepper.y"][:-1]}
    with pytest.raises(RestartError, match=rf"the saved state holds {n - 1} values, and this system {n}"):
        list(stokes.integrator.solve(disc_s.system, v0_s, stokes.times, restart=Restart(short)))
    lacking = {k: v for k, v in saved.state.items() if k != "stepper.t0"}  # another layout
    with pytest.raises(RestartError, match=r"does not fit integrator 'rk4' on this case \(KeyError"):
        list(case.integrator.solve(disc.system, v0, case.times, restart=Restart(lacking)))


def test_a_moving_state_of_another_particle_count_is_refused(tmp_path):
    from sph1d.restart import Restart

    out = tmp_path / "sod.nc"
    sod = sph1d.load_case("sod", SOD)
    with pytest.raises(RunStoppedError):
        sph1d.run(sod, output=out, progress=stop_after(sod.times, 1))
    state = restart.read(results.partial_path(out)).state
    short = {**state, "moving.v": state["moving.v"][:-1]}
    with pytest.raises(RestartError, match=r"not one of this case's 200 particles: moving.v \(199\)"):
        next(iter(sod.simulate(None, None, restart=Restart(short))))
    bad = {**state, "moving.ids": np.array([3, 2, 1])}
    with pytest.raises(RestartError, match=r"moving.ids\) are not ascending indices of this case's 200"):
        next(iter(sod.simulate(None, None, restart=Restart(bad))))
    damaged = {**state, "moving.x": np.where(np.arange(200) == 7, np.nan, state["moving.x"])}
    with pytest.raises(RestartError, match=r"non-finite values, which no run saves, in moving.x"):
        next(iter(sod.simulate(None, None, restart=Restart(damaged))))
    # finite but no run's: a re-signed file resumed into negative densities with exit status 0
    for key in ("moving.rho", "moving.h", "moving.eval.h"):
        negative = {**state, key: -np.abs(state[key])}
        with pytest.raises(RestartError, match=rf"non-positive values in {key}, a density or smoothing"):
            next(iter(sod.simulate(None, None, restart=Restart(negative))))


def _run_until_progress(tmp_path: Path, env: dict | None = None) -> tuple[subprocess.Popen, str]:
    """``sph1d run`` of a run of some 6 s, returned once its progress line shows (2 s into the run)."""
    overrides = ["--set", "domain.particles=100", "--set", "integrator.dt_factor=0.03"]
    proc = _sph1d("run", "channel_flow", *overrides, "-o", "r.nc", env=env, cwd=tmp_path)
    seen = ""
    while "t = " not in seen:
        char = proc.stderr.read(1)
        assert char, f"the run ended before its progress line: {seen!r}"
        seen += char
    return proc, seen


@pytest.mark.parametrize(("sig", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_second_signal_while_the_partial_is_written_still_leaves_it(tmp_path, sig, status):
    # the partial's write pauses 2 s (the tests' hook): the second signal arrives inside it, which
    # before cancelled the write and lost every output computed
    proc, seen = _run_until_progress(tmp_path, env={results.PAUSE_HOOK: "2"})
    proc.send_signal(sig)
    _wait_for(lambda: any(p.name.startswith(".r.partial.nc.") for p in tmp_path.iterdir()), proc)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    err = seen + err
    assert proc.returncode == status, err
    assert "Traceback" not in err and "sph1d run --resume r.partial.nc" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.partial.nc"]  # whole, no temporary file
    kept = sph1d.open_result(tmp_path / "r.partial.nc")
    assert kept.attrs["sph1d_status"] == "interrupted" and kept.sizes["time"] >= 1
    restart.read(tmp_path / "r.partial.nc")  # its saved state passes the checksum


def test_two_signals_back_to_back_leave_the_partial(tmp_path):
    proc, seen = _run_until_progress(tmp_path)
    proc.send_signal(signal.SIGINT)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, seen + err
    assert "sph1d run --resume r.partial.nc" in err and "Traceback" not in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.partial.nc"]


@pytest.mark.parametrize("resume", [0, 1.5, [], {}, True, b"r.partial.nc", ("r.partial.nc",)])
def test_resume_given_what_is_not_a_path_is_refused_in_sph1ds_words(resume):
    # a TypeError from os.fspath or pathlib ("expected str, bytes or os.PathLike object, not int")
    with pytest.raises(ResultError, match=r"a partial result is given by its path, a str or a Path \(got"):
        sph1d.run(resume=resume)
