"""Each class of defect found by attacking sph1d's inputs, with the input that showed it.

Every test here failed before the fix it names (output files, values that crash after
validation, broken plugins, result files, exit codes and the Python API).
"""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
from pathlib import Path

import attrs
import numpy as np
import pytest
import xarray as xr

import sph1d
from sph1d import cli, integrators
from sph1d.errors import CaseError, ParameterError, ResultError, SPH1DError
from sph1d.runner import RunStoppedError

SMALL = ["domain.particles=10", "output.t_star=[0.5]"]


def _cli(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "sph1d", *argv], capture_output=True, text=True, timeout=300, check=False
    )


def _one_line_error(r: subprocess.CompletedProcess[str], code: int = 2) -> str:
    assert r.returncode == code, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr
    lines = [line for line in r.stderr.splitlines() if not line.startswith("sph1d: warning:")]
    assert len(lines) == 1 and lines[0].startswith("sph1d:"), r.stderr
    return lines[0]


@pytest.fixture(scope="module")
def result(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("r") / "r.nc"
    sph1d.run("channel_flow", SMALL, output=path)
    return path


# -- output files -------------------------------------------------------------------------------


def test_output_onto_a_fifo_or_device_is_refused(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for target in (fifo, Path("/dev/null")):
        with pytest.raises(ResultError, match="not a regular file"):
            sph1d.run("channel_flow", SMALL, output=target)
    assert stat.S_ISFIFO(fifo.stat().st_mode) and stat.S_ISCHR(Path("/dev/null").stat().st_mode)


def test_an_output_name_longer_than_the_file_system_allows_is_refused(tmp_path):
    with pytest.raises(ResultError, match="bytes long"):
        sph1d.run("channel_flow", SMALL, output=tmp_path / ("x" * 300 + ".nc"))


def test_a_command_never_writes_over_its_input(tmp_path, result):
    case = tmp_path / "case.toml"
    case.write_text(sph1d.casefile.bundled_cases()["couette"].read_text())
    before = case.read_bytes()
    r = _cli("convergence", str(case), "--particles", "6,12", "-o", str(case), "-q")
    assert "which this command reads" in _one_line_error(r) and case.read_bytes() == before
    png = tmp_path / "data.png"
    png.write_bytes(result.read_bytes())  # a result file that happens to be named .png
    r = _cli("plot", str(png), "-o", str(png))
    assert "which this command reads" in _one_line_error(r) and png.read_bytes() == result.read_bytes()


def test_figures_get_the_mode_a_plain_open_gives(tmp_path, result):
    out = tmp_path / "fig.png"
    cli.plot_file(result, out)
    umask = os.umask(0o022)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask


# -- values that pass validation and then crash ----------------------------------------------------


@pytest.mark.parametrize(
    "override",
    [
        "physics.gravity=1" + "0" * 400,
        "output.t_star=[1" + "0" * 400 + "]",
        "domain.depth=1" + "0" * 400,
        "physics.gravity=" + "[" * 5000 + "]" * 5000,
    ],
)
def test_values_toml_allows_but_no_number_holds_are_refused_up_front(override):
    with pytest.raises(CaseError) as exc:
        sph1d.load_case("channel_flow", [override])
    assert "1.8e308" in str(exc.value) or "nested" in str(exc.value)


def test_a_case_file_with_a_huge_integer_or_deep_nesting_is_refused(tmp_path):
    case = tmp_path / "c.toml"
    text = sph1d.casefile.bundled_cases()["couette"].read_text()
    case.write_text(text.replace("particles = ", "particles = 1" + "0" * 400 + " # ", 1))
    assert "1.8e308" in _one_line_error(_cli("run", str(case)))
    case.write_text(text + "\n[deep]\nx = " + "[" * 3000 + "]" * 3000 + "\n")
    assert "nested" in _one_line_error(_cli("run", str(case)))


def test_kernels_create_with_an_overflowing_h_is_a_parameter_error():
    with pytest.raises(ParameterError, match="kernel 'cubic'"):
        sph1d.kernels.create("cubic", h=10**400)


# -- integrator plugins, registration, states ----------------------------------------------------


@attrs.frozen
class NaNIntegrator(integrators.RK4):
    """An integrator plugin that returns NaN and says nothing."""

    def solve(self, system, v0, times, progress=None):
        for t in times:
            yield float(t), np.full_like(np.asarray(v0, dtype=float), np.nan)


def test_a_state_with_nan_is_never_a_complete_result(tmp_path):
    integrators.register("nan_for_tests")(NaNIntegrator)
    try:
        out = tmp_path / "r.nc"
        with pytest.raises(RunStoppedError, match="non-finite velocity"):
            sph1d.run("channel_flow", [*SMALL, 'integrator={name="nan_for_tests"}'], output=out)
        assert not out.exists()
    finally:
        integrators.registry._entries.pop("nan_for_tests")


def test_an_unregistered_component_is_refused_before_running():
    @attrs.frozen
    class MyIntegrator(integrators.RK4):
        pass

    case = attrs.evolve(sph1d.load_case("channel_flow", SMALL), integrator=MyIntegrator())
    with pytest.raises(ParameterError, match="not registered"):
        sph1d.run(case)


def test_a_constructor_failing_in_its_own_way_is_a_parameter_error():
    @attrs.frozen
    class Fragile(integrators.RK4):
        def __attrs_post_init__(self):
            raise RuntimeError("boom")

    integrators.register("fragile_for_tests")(Fragile)
    try:
        with pytest.raises(CaseError, match="could not be created: RuntimeError: boom"):
            sph1d.load_case("channel_flow", ['integrator={name="fragile_for_tests"}'])
    finally:
        integrators.registry._entries.pop("fragile_for_tests")


def test_a_model_whose_reading_fails_in_its_own_way_is_a_case_error():
    from sph1d.model import Model, registry

    class Broken(Model):
        @classmethod
        def from_document(cls, doc, source):
            raise KeyError("oops")

    registry.register("broken_for_tests", Broken)
    try:
        with pytest.raises(CaseError, match="the 'broken_for_tests' model cannot read this case: KeyError"):
            sph1d.load_case({"model": {"name": "broken_for_tests"}})
    finally:
        registry._entries.pop("broken_for_tests")


# -- result files ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda ds: ds.drop_vars("y"), "no coordinate 'y'"),
        (lambda ds: ds.assign_attrs(sph1d_depth=0.0), "sph1d_depth"),
        (lambda ds: ds.assign_attrs(sph1d_value_scale="big"), "sph1d_value_scale"),
        (lambda ds: ds.assign_attrs(sph1d_case=5), "sph1d_case attribute is a"),
        (lambda ds: ds.assign(velocity=ds.velocity * np.nan), "no finite numbers"),
        (lambda ds: ds.isel(time=slice(0, 0)), "no output times"),
    ],
)
def test_a_result_is_checked_when_opened(tmp_path, result, mutate, message):
    with xr.open_dataset(result) as ds:
        bad = mutate(ds.load())
    for v in bad.variables.values():
        v.encoding = {}  # the original file's chunk sizes do not fit an emptied dimension
    path = tmp_path / "bad.nc"
    bad.to_netcdf(path)
    with pytest.raises(ResultError, match=message):
        sph1d.open_result(path)
    assert message in _one_line_error(_cli("info", str(path)))


def test_info_prints_file_text_escaped(tmp_path, result):
    with xr.open_dataset(result) as ds:
        odd = ds.load().assign_attrs(title="\x1b[31mred\x1b[0m title", history="line\x07bell")
    path = tmp_path / "odd.nc"
    odd.to_netcdf(path)
    r = _cli("info", str(path))
    assert r.returncode == 0, r.stderr
    assert "\x1b" not in r.stdout and "\x07" not in r.stdout and "\\x1b[31mred" in r.stdout


def test_run_on_a_convergence_study_is_refused_and_info_prints_its_table(tmp_path):
    study = tmp_path / "study.nc"
    sph1d.convergence.convergence("couette", [6, 12], {"output.t_star": [0.05]}, output=study)
    assert "convergence study, not a run" in _one_line_error(_cli("run", str(study)))
    r = _cli("info", str(study))
    assert r.returncode == 0 and "fitted order" in r.stdout and "0 particles" not in r.stdout


# -- exit codes and the API -----------------------------------------------------------------------


def test_a_dt_above_the_stability_limit_is_an_input_error():
    assert "stability limit" in _one_line_error(_cli("run", "channel_flow", "--set", "integrator.dt=1"))


def test_ctrl_c_during_a_study_exits_130_and_keeps_what_is_done(tmp_path):
    out = tmp_path / "study.nc"
    proc = subprocess.Popen(
        [sys.executable, "-m", "sph1d", "convergence", "channel_flow", "--particles", "10,20,40,80,160,320",
         "--set", 'integrator={name="rk4", dt_factor=0.02}', "-o", str(out)],
        stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    lines = []
    for line in proc.stderr:  # wait for the first resolution to finish
        lines.append(line)
        if "done" in line:
            break
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, "".join(lines) + err
    assert "interrupted" in err and "Traceback" not in err
    partial = sph1d.open_result(tmp_path / "study.partial.nc")
    assert partial.sizes["particles"] >= 1 and partial.attrs["sph1d_status"] == "interrupted"
    assert not out.exists()


@pytest.mark.parametrize(
    "call",
    [
        lambda: sph1d.run(None),
        lambda: sph1d.run(123),
        lambda: sph1d.run("channel_flow", 5),
        lambda: sph1d.run("channel_flow", [5]),
        lambda: sph1d.run("channel_flow", {5: 1}),
        lambda: sph1d.run("channel_flow", SMALL, output=5),
        lambda: sph1d.load_case(None),
        lambda: sph1d.open_result(None),
        lambda: sph1d.kernels.create(None),
    ],
)
def test_bad_arguments_to_the_api_raise_sph1d_errors(call):
    with pytest.raises(SPH1DError):
        call()


def test_exact_profile_refuses_a_bad_point_count():
    ds = sph1d.run("channel_flow", SMALL)
    with pytest.raises(ResultError, match="points = -1"):
        ds.sph1d.exact_profile(points=-1)


def test_plot_without_matplotlib_says_how_to_install_it(tmp_path, result):
    code = (
        "import sys, importlib.util as u\n"
        "real = u.find_spec\n"
        "u.find_spec = lambda name, *a: None if name == 'matplotlib' else real(name, *a)\n"
        "from sph1d.cli import main\n"
        f"sys.exit(main(['plot', {str(result)!r}, '-o', {str(tmp_path / 'f.png')!r}]))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert "pip install 'sph1d[plot]'" in _one_line_error(r)


def test_list_takes_plural_kinds_and_lists_cases_with_titles():
    r = _cli("list", "laplacians")
    assert r.returncode == 0 and "brookshaw" in r.stdout
    r = _cli("list", "cases")
    assert r.returncode == 0 and "burgers" in r.stdout and "Viscous Burgers" in r.stdout


@pytest.mark.parametrize(
    ("case", "override", "message"),
    [
        # dt = 5e-324 x h^2 / kappa underflowed to 0: the step count divided by zero once running
        ("channel_flow", "integrator.dt_factor=5e-324", "rounds to zero"),
        # an atol in the subnormals made the scaled error overflow: radau's Newton matrix was singular
        ("stokes_film", "integrator.atol=1e-312", "atol must be at least"),
        # scipy would quietly raise this rtol to 100 eps
        ("stokes_film", "integrator.rtol=1e-17", "rtol must be at least"),
    ],
)
def test_steps_and_tolerances_no_float_can_take_are_refused_before_running(tmp_path, case, override, message):
    out = tmp_path / "never.nc"
    line = _one_line_error(_cli("run", case, "--set", override, "-o", str(out)))
    assert not out.exists()
    assert message in line


def test_a_signal_inside_compiled_code_is_an_interruption_not_a_failure(monkeypatch):
    """Ctrl-C while a numba function returned gave 'run failed: SystemError: CPUDispatcher(...)
    returned a result with an exception set' (exit 1): the KeyboardInterrupt is its cause."""
    from sph1d import signals
    from sph1d.moving import integrators as moving_integrators

    def interrupted_in_compiled_code(*args, **kwargs):
        try:
            raise signals.Interrupted(signal.SIGTERM)
        except KeyboardInterrupt as exc:
            raise SystemError("CPUDispatcher(gather) returned a result with an exception set") from exc

    monkeypatch.setattr(moving_integrators.LeapfrogKDK, "advance", interrupted_in_compiled_code)
    with pytest.raises(RunStoppedError, match="interrupted by SIGTERM") as info:
        sph1d.run("sod", ["domain.particles=100"])
    assert isinstance(info.value.__cause__, KeyboardInterrupt)
    plain = SystemError("not a signal")
    assert signals.unwrap(plain) is plain


# -- damaged result files -----------------------------------------------------------------------


def _damage(path: Path, out: Path, data: bytes, at: int = 0) -> None:
    """A copy of ``path`` with ``data`` written over the velocity's stored values, ``at`` bytes in."""
    with xr.open_dataset(path) as ds:
        values = ds.velocity.values.tobytes()
    raw = bytearray(path.read_bytes())
    start = raw.find(values[:32])
    assert start > 0 and raw.find(values[:32], start + 1) < 0  # the one place the values are stored
    raw[start + at : start + at + len(data)] = data
    out.write_bytes(bytes(raw))


def test_info_on_a_result_with_random_bytes_in_a_variable_says_it_is_damaged(tmp_path):
    # before: a table of nan/inf (5.6e275, inf) and exit 0
    path = tmp_path / "r.nc"
    sph1d.run("channel_flow", output=path)
    assert _cli("info", str(path)).returncode == 0
    bad = tmp_path / "bad.nc"
    _damage(path, bad, np.random.default_rng(21).integers(0, 256, 200, dtype=np.uint8).tobytes(), at=300)
    # (these bytes read as values beyond 1e154, which the layout check finds before the checksum)
    message = _one_line_error(_cli("info", str(bad)))
    assert f"{bad}: the file is damaged: its variable 'velocity' holds" in message
    with pytest.raises(ResultError, match="the file is damaged"):
        sph1d.open_result(bad)
    # one changed number, an ordinary one, is caught as well
    one = tmp_path / "one.nc"
    _damage(path, one, np.float64(0.25).tobytes(), at=8 * 30)
    message = _one_line_error(_cli("info", str(one)))
    assert f"{one}: the file is damaged: its numbers do not match the checksum sph1d wrote" in message


@pytest.mark.parametrize("value", [np.nan, np.inf, 1e300])
def test_a_damaged_result_without_its_checksum_is_refused_by_its_values(tmp_path, result, value):
    # an older sph1d wrote no checksum: a value no run keeps still says damaged
    import netCDF4

    bad = tmp_path / "bad.nc"
    _damage(result, bad, np.float64(value).tobytes(), at=8 * 3)
    with netCDF4.Dataset(bad, "a") as nc:
        nc.delncattr(sph1d.results.CHECKSUM)
    message = _one_line_error(_cli("info", str(bad)))
    assert "the file is damaged: its variable 'velocity' holds 1 value(s) no run keeps" in message
    assert "at output time 1, particle 3" in message


def test_the_checksum_is_the_files_not_the_datasets(tmp_path, result):
    ds = sph1d.open_result(result)
    assert sph1d.results.CHECKSUM not in ds.attrs  # a Dataset changed and saved again does not carry it
    with xr.open_dataset(result) as raw:
        assert len(raw.attrs[sph1d.results.CHECKSUM]) == 64
        changed = raw.load()
    # the numbers changed and saved with xarray, the checksum kept: refused, saying what to do
    changed["velocity"] = changed.velocity * 2
    path = tmp_path / "changed.nc"
    changed.to_netcdf(path)
    with pytest.raises(ResultError, match="if you changed the numbers yourself, delete the sph1d_checksum"):
        sph1d.open_result(path)
    # a new title, the numbers as they were: still sph1d's result
    with xr.open_dataset(result) as raw:
        retitled = raw.load().assign_attrs(title="mine")
    path = tmp_path / "retitled.nc"
    retitled.to_netcdf(path)
    assert sph1d.open_result(path).attrs["title"] == "mine"


# -- the API: sph1d's own errors, in one line, instead of raw exceptions -----------------------


def _api_cases():
    from sph1d import expressions, kernels

    cubic = kernels.create("cubic", h=1)
    return [
        # (call, error type, message)
        (lambda: kernels.create(kernels.Kernel, h=1).W(0.5), ParameterError, "not a complete kernel class"),
        (lambda: cubic.W("a"), ParameterError, "a distance r is a number or an array of numbers"),
        (lambda: cubic.dW(None), ParameterError, "a distance r is a number"),
        (lambda: cubic.d2W(b"x"), ParameterError, "a distance r is a number"),
        (lambda: expressions.parse("9" * 400), ParameterError, r"400 digits\) is beyond the largest float"),
        (lambda: expressions.parse("t")("abc"), ParameterError, "at a number or an array of numbers"),
        (lambda: expressions.parse("sin(t)")(None), ParameterError, "at a number or an array of numbers"),
        (
            lambda: sph1d.run("channel_flow", SMALL).sph1d.exact_profile(points=10**9),
            ResultError,
            "from 2 to 1,000,000",
        ),
        (
            lambda: sph1d.load_case("channel_flow").discretise().system.rhs(0, None),
            ParameterError,
            r"a state of this system is a float array of shape \(25,\)",
        ),
        (
            lambda: sph1d.load_case("burgers").discretise().system.rhs(0, np.zeros(3)),
            ParameterError,
            r"shape \(100,\) .*got an array of shape \(3,\)",
        ),
    ]


@pytest.mark.parametrize("index", range(10))
def test_api_misuse_raises_sph1ds_errors_in_one_line(index):
    call, kind, message = _api_cases()[index]
    with pytest.raises(kind, match=message) as info:
        call()
    assert isinstance(info.value, SPH1DError) and "\n" not in str(info.value)


def test_the_api_still_takes_what_it_took():
    from sph1d import expressions, kernels

    cubic = kernels.create("cubic", h=1)
    assert cubic.W([0.0, 0.5]).shape == (2,) and float(cubic.W(0.5)) == pytest.approx(0.47916666666666663)
    assert expressions.parse("t")([1, 2]).tolist() == [1.0, 2.0]
    assert expressions.parse("2*t")(np.float64(0.5)) == 1.0
    system = sph1d.load_case("channel_flow").discretise().system
    assert system.rhs(0, np.zeros(25)).shape == (25,)
