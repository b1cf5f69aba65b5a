"""The command line: each subcommand, and bad input answered without a traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sph1d.cli import main

SHORT = ["--set", "output.t_star=[0.5, 1.0]"]
ROOT = Path(__file__).resolve().parents[1]


def sph1d_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sph1d", *args], capture_output=True, text=True, timeout=120)


def test_list_shows_every_kind_and_origin(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for word in (
        "kernels:",
        "laplacians:",
        "corrections:",
        "boundaries:",
        "integrators:",
        "cases (bundled):",
    ):
        assert word in out
    assert "cubic" in out and "[sph1d]" in out and "channel_flow" in out


def test_list_one_kind(capsys):
    assert main(["list", "kernel"]) == 0
    out = capsys.readouterr().out
    assert "wendland_c6" in out and "boundaries:" not in out


def test_run_prints_error_table_and_writes(tmp_path, capsys):
    out = tmp_path / "r.nc"
    assert main(["run", "channel_flow", *SHORT, "-o", str(out), "-q"]) == 0
    text = capsys.readouterr().out
    assert "max|err|/V_m" in text and "0.500" in text and "1.000" in text
    assert out.exists()
    assert main(["info", str(out)]) == 0
    info = capsys.readouterr().out
    assert "kernel: cubic" in info and "status: complete" in info
    # a result re-runs from the case it carries
    assert main(["run", str(out), "-q"]) == 0


def test_python_m_and_console_script_agree():
    r = sph1d_cli("run", "channel_flow_corrected", *SHORT, "-q")
    assert r.returncode == 0, r.stderr
    assert "kernel_gradient" in r.stdout
    assert r.stderr == ""


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["run", "channel_flow", "--set", "kernel.name=cubic_splin"], "did you mean 'cubic'"),
        (["run", "channel_flow", "--set", "domain.colour=1"], "unknown key 'colour'"),
        (["run", "channel_flow", "--set", "domain.particles=0"], "particles = 0: must be at least 2"),
        (["run", "channel_flow", "--set", "domain.depth=-1"], "depth = -1: must be positive"),
        (["run", "channel_flow", "--set", 'domain.particles="x"'], "expected a whole number"),
        (["run", "channel_flow", "--set", "domain.smoothing_ratio=0.4"], "reaches no neighbour"),
        (["run", "nope"], "unknown case 'nope'"),
        (["run", "channel_flow", "-o", "/no/such/dir/r.nc"], "does not exist"),
        (["info", "/no/such/r.nc"], "does not exist"),
        # once tracebacks: MemoryError, numpy's size limit, float overflow and division by zero
        (["run", "channel_flow", "--set", "domain.particles=100000000000"], "must be at most 100000000"),
        (["run", "channel_flow", "--set", "domain.particles=99999999999999999999"], "must be at most"),
        (["run", "channel_flow", "--set", "domain.depth=1e308"], "h must lie between"),
        (["run", "channel_flow", "--set", "domain.depth=1e-320"], "h must lie between"),
        # once a misleading 'missing section', and a run that failed only after assembling
        (["run", "channel_flow", "--set", "boundary.bottom=[1, 2]"], "expected a table [boundary.bottom]"),
        (["run", "channel_flow", "--set", "boundary.bottom.name=reflecting_wall"], "for moving particles"),
        (["run", "/"], "is a directory"),
    ],
)
def test_bad_input_exits_2_without_traceback(args, message):
    r = sph1d_cli(*args)
    assert r.returncode == 2
    assert message in r.stderr
    assert "Traceback" not in r.stderr
    assert r.stderr.startswith("sph1d: error: ")


def test_not_toml_case(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("title = \n")
    r = sph1d_cli("run", str(bad))
    assert r.returncode == 2 and "not a valid TOML case file" in r.stderr and "Traceback" not in r.stderr


def test_failed_run_leaves_existing_output(tmp_path):
    out = tmp_path / "r.nc"
    out.write_bytes(b"old")
    r = sph1d_cli("run", "channel_flow", "--set", "kernel.name=nope", "-o", str(out))
    assert r.returncode == 2
    assert out.read_bytes() == b"old"


def test_info_rejects_non_results(tmp_path):
    junk = tmp_path / "x.nc"
    junk.write_text("junk")
    r = sph1d_cli("info", str(junk))
    assert r.returncode == 2 and "not a netCDF file" in r.stderr


def test_usage_errors_exit_2():
    r = sph1d_cli("frobnicate")
    assert r.returncode == 2 and "invalid choice" in r.stderr


@pytest.mark.parametrize(
    ("seconds", "text"),
    [(51.2, "51 s"), (600.0, "10 min"), (8000.0, "2.2 h"), (2e5, "2 d"), (1e300, "3.2e+292 years")],
)
def test_progress_time_left_stays_short(seconds, text):
    # t_star = [1e300] once printed a 290-digit number of seconds on the progress line
    from sph1d.cli import _duration

    assert _duration(seconds) == text
    assert _duration(float("nan")) == "? s"


def test_output_cannot_overwrite_the_case_file(tmp_path):
    case = tmp_path / "c.toml"
    case.write_text((ROOT / "cases" / "channel_flow.toml").read_text())
    before = case.read_bytes()
    r = sph1d_cli("run", str(case), "-o", str(case), *SHORT)
    assert r.returncode == 2 and "is the case file itself" in r.stderr
    assert case.read_bytes() == before


def test_convergence_particle_list_with_an_empty_item_is_refused():
    r = sph1d_cli("convergence", "channel_flow", "--particles", "25,,50")
    assert r.returncode == 2 and "comma-separated whole numbers" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize(
    "argv",
    [
        ["frobnicate"],
        ["convergence", "channel_flow", "--particles="],
        ["run"],
        ["run", "channel_flow", "--set"],
        ["info", "a.nc", "b.nc"],
        ["check-kernel", "--bogus"],
    ],
)
def test_usage_errors_are_one_sph1d_line(argv, capsys):
    # argparse printed its usage block and then 'sph1d convergence: error: ...' (four lines)
    with pytest.raises(SystemExit) as exc:
        raise SystemExit(main(argv))
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("sph1d: error: "), err
    assert "--help'" in err


@pytest.mark.parametrize(("kind", "hint"), [("", None), ("kernal", "kernel"), ("\x1b[2J", None)])
def test_list_of_an_unknown_kind_is_one_error_line(kind, hint, capsys):
    # it raised argparse.ArgumentTypeError outside argparse: a traceback
    assert main(["list", kind]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("sph1d: error: list ") and "unknown kind" in err
    assert "\x1b" not in err
    if hint:
        assert f"did you mean {hint!r}" in err


def test_main_leaves_the_warning_machinery_as_it_found_it(capsys):
    # main() replaced warnings.formatwarning for good: a warning from any code that ran after it, in
    # the same process, was printed as 'sph1d: warning: ...'
    import warnings

    before = warnings.formatwarning, warnings.showwarning
    assert main(["list", "kernel"]) == 0
    assert (warnings.formatwarning, warnings.showwarning) == before


def test_warnings_are_printed_by_the_command_wherever_it_runs(capsys):
    # under a caller that records warnings (pytest, a notebook) the command's warnings went to the
    # recorder instead of its stderr
    import warnings

    with warnings.catch_warnings(record=True) as recorded:
        warnings.simplefilter("always")
        assert main(["run", "channel_flow", *SHORT, "--set=integrator.name=steady", "-q"]) == 0
    err = capsys.readouterr().err
    assert err.startswith("sph1d: warning: dropped the case file's integrator.dt_factor = 0.1")
    assert len(err.splitlines()) == 1 and not recorded


def test_error_messages_are_one_line_without_control_characters(monkeypatch, capsys):
    # a message quoting text from a file was printed as it came: a newline split it, an escape
    # sequence reached the terminal
    from sph1d import cli
    from sph1d.errors import CaseError

    def fail(args):
        raise CaseError("case.toml: title = 'two\nlines \x1b[31mred'")

    monkeypatch.setattr(cli, "cmd_list", fail)
    assert cli.main(["list"]) == 2
    assert capsys.readouterr().err == "sph1d: error: case.toml: title = 'two lines \\x1b[31mred'\n"


@pytest.fixture
def small_result(tmp_path):
    path = tmp_path / "r.nc"
    assert (
        main(
            [
                "run",
                "channel_flow",
                "--set=domain.particles=8",
                "--set=output.t_star=[0.05]",
                "-q",
                "-o",
                str(path),
            ]
        )
        == 0
    )
    return path


@pytest.mark.parametrize(("command", "method"), [("info", "error_table"), ("plot", "figure")])
def test_a_model_that_fails_on_a_result_it_accepted_is_one_error_line(
    small_result, command, method, monkeypatch, capsys
):
    # a gas result with a one-number sph1d_window passed the layout check, then its error table raised
    # IndexError: a traceback from 'sph1d info'
    from sph1d.fixed.model import FixedModel

    def broken(cls, ds, **kwargs):
        raise IndexError("list index out of range")

    monkeypatch.setattr(FixedModel, method, classmethod(broken))
    capsys.readouterr()
    figure = small_result.with_suffix(".png")
    argv = [command, str(small_result)] + (["-o", str(figure)] if command == "plot" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"sph1d: error: {small_result}: the 'fixed' model cannot read this result (its ")
    assert "IndexError: list index out of range" in err and len(err.splitlines()) == 1
    assert not figure.exists()


def test_a_model_reader_that_lets_a_value_through_is_one_error_line(monkeypatch, capsys):
    from sph1d.fixed.model import FixedModel

    def broken(cls, doc, source):
        raise TypeError("'<' not supported between instances of 'str' and 'int'")

    monkeypatch.setattr(FixedModel, "from_document", classmethod(broken))
    assert main(["run", "channel_flow", "-q"]) == 2
    err = capsys.readouterr().err
    assert err == (
        "sph1d: error: bundled:channel_flow: the 'fixed' model cannot read this case: TypeError: '<' not"
        " supported between instances of 'str' and 'int'\n"
    )


def test_a_numpy_attribute_is_shown_as_a_number(small_result, capsys):
    import xarray as xr

    with xr.open_dataset(small_result) as ds:
        ds = ds.load()
    ds.attrs["sph1d_depth"] = np.int64(0)
    ds.to_netcdf(small_result)
    assert main(["info", str(small_result)]) == 2
    assert "its sph1d_depth attribute is 0; expected a positive number" in capsys.readouterr().err


@pytest.mark.parametrize("word", ["\x08", "\x1b[2J", "a\u2028b", "a\x1cb"])
def test_usage_errors_escape_what_was_typed(word, capsys):
    # argparse quotes unrecognized arguments raw: a backspace or an escape sequence reached the
    # terminal, and a Unicode line separator split the one-line message
    with pytest.raises(SystemExit):
        main(["list", "kernel", word])
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and len(err.splitlines()) == 1 and err.startswith("sph1d: error: ")
    assert word not in err and word.encode("unicode_escape").decode() in err


def test_convergence_and_output_names_are_printed_escaped(tmp_path, capsys):
    # 'sph1d convergence' printed the case's title raw (an escape sequence reached the terminal),
    # and every command printed the -o name as typed
    case = tmp_path / "c.toml"
    text = (ROOT / "cases" / "heat_dirichlet.toml").read_text().replace('title = "', 'title = "\\u001b[2J')
    case.write_text(text)
    out = tmp_path / "study\x1b[1m.nc"
    argv = ["convergence", str(case), "--particles=6,12", "--set=output.t_star=[0.01]", "-q", "-o", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "\x1b" not in printed and "\\x1b[2J" in printed and "study\\x1b[1m.nc" in printed
    assert main(["plot", str(out), "-o", str(tmp_path / "f\x1b.png")]) == 0
    assert "\x1b" not in capsys.readouterr().out


LONG = "x" * 300


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["info", LONG + ".nc"], "cannot be read: File name too long"),
        (["plot", LONG + ".nc"], "cannot be read: File name too long"),
        (["run", LONG + ".nc"], "cannot be read: File name too long"),
        (["run", LONG + ".toml"], "cannot be read: File name too long"),
        (["run", LONG], "cannot be read: File name too long"),
        (["convergence", LONG + ".toml"], "cannot be read: File name too long"),
        (["run", "channel_flow", "-o", LONG + ".nc"], "is 303 bytes long"),
        (["run", "channel_flow", "-o", LONG + "/r.nc"], "File name too long"),
    ],
)
def test_names_too_long_to_look_up_are_one_error_line(argv, message, capsys):
    # Path.is_dir() raises OSError (ENAMETOOLONG) instead of answering False: a traceback from
    # every command given a file name longer than the file system allows
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("sph1d: error: ") and message in err and len(err.splitlines()) == 1


def _mutated(path, tmp_path, change):
    import xarray as xr

    with xr.open_dataset(path) as ds:
        ds = ds.load()
    ds = change(ds)
    out = tmp_path / "mutated.nc"
    ds.to_netcdf(out)
    return out


@pytest.mark.parametrize(
    ("change", "message"),
    [
        # strings where numbers are read: numpy's UFuncTypeError from the error table or the figure
        (lambda ds: ds.assign(velocity=ds["velocity"].astype(str)), "its variable 'velocity' is <U"),
        (lambda ds: ds.assign_coords(y=ds["y"].astype(str)), "its coordinate 'y' is <U"),
        (lambda ds: ds.assign_coords(t_star=ds["t_star"].astype(str)), "its coordinate 't_star' is <U"),
        # an attribute that is an array where text is read: 'truth value of an array is ambiguous'
        (lambda ds: ds.assign_attrs(sph1d_kind=np.array([1.0, 2.0])), "its sph1d_kind attribute is array"),
        (lambda ds: ds.assign_attrs(sph1d_value_scale_name=np.array([1.0])), "expected text"),
    ],
)
@pytest.mark.parametrize("command", ["info", "plot"])
def test_a_result_whose_layout_the_fixed_model_cannot_read_is_refused(
    small_result, tmp_path, change, message, command, capsys
):
    path = _mutated(small_result, tmp_path, change)
    assert main([command, str(path)]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.splitlines()) == 1 and "cannot read this result" not in err


def test_a_study_whose_variables_are_not_numbers_is_refused(tmp_path, capsys):
    study = tmp_path / "s.nc"
    assert (
        main(
            [
                "convergence",
                "heat_dirichlet",
                "--particles=6,12",
                "--set=output.t_star=[0.01]",
                "-q",
                "-o",
                str(study),
            ]
        )
        == 0
    )
    path = _mutated(study, tmp_path, lambda ds: ds.assign(linf=ds["linf"].astype(str)))
    assert main(["plot", str(path)]) == 2
    assert "its variable 'linf' is <U" in capsys.readouterr().err


def test_info_shows_a_component_origin_that_is_an_array(small_result, tmp_path, capsys):
    # 'origin != "sph1d"' on an array attribute raised 'truth value of an array is ambiguous'
    path = _mutated(small_result, tmp_path, lambda ds: ds.assign_attrs(kernel_origin=np.array([1.0, 2.0])))
    assert main(["info", str(path)]) == 0
    assert "kernel: cubic" in capsys.readouterr().out


# -- starting a case of one's own: show, list, and what --set says ------------------------------


def test_show_prints_a_bundled_case_that_runs_as_a_file(capsys, tmp_path):
    import sph1d
    from sph1d.casefile import bundled_cases

    assert main(["show", "channel_flow"]) == 0
    text = capsys.readouterr().out
    assert text == bundled_cases()["channel_flow"].read_text(encoding="utf-8")
    mine = tmp_path / "my.toml"
    mine.write_text(text)  # 'sph1d show channel_flow > my.toml' starts a new case
    assert sph1d.load_case(mine).document() == sph1d.load_case("channel_flow").document()


def test_show_of_an_unknown_case_names_the_closest_one(capsys):
    assert main(["show", "chanel_flow"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "did you mean 'channel_flow'?" in err


@pytest.mark.parametrize("argv", [["list"], ["list", "cases"]])
def test_list_gives_each_case_its_model_and_title(capsys, argv):
    import tomllib

    from sph1d.casefile import bundled_cases

    assert main(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    lines = lines[lines.index("cases (bundled):") + 1 :]  # (the components come first)
    for name, path in bundled_cases().items():
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
        model = doc.get("model", {}).get("name", "fixed")
        line = next(line for line in lines if line.split()[:1] == [name])
        assert line.split()[1] == model and line.rstrip().endswith(doc["title"]), line


def test_a_value_a_parameter_cannot_read_names_the_key_the_value_and_the_type(capsys):
    # before: "could not convert string to float: 'fast'"
    assert main(["run", "channel_flow", "--set", "integrator.dt_factor=fast"]) == 2
    err = capsys.readouterr().err
    assert "integrator 'rk4': dt_factor = 'fast' is not a number; dt_factor takes a number" in err
    assert main(["run", "channel_flow", "--set", "physics.gravity='x'"]) == 2
    err = capsys.readouterr().err
    assert "gravity = 'x' is not a number; gravity takes a number; its default is 9.81" in err


def test_the_title_says_which_components_set_changed():
    import sph1d

    base = sph1d.load_case("channel_flow").title
    assert base.endswith("(Brookshaw, no correction)")
    changed = sph1d.load_case("channel_flow", ["laplacian.correction='kernel_gradient'"]).title
    assert changed == f"{base} [--set laplacian.correction=kernel_gradient]"
    # the domain, the output times and the integrator are not what titles name
    assert sph1d.load_case("channel_flow", ["domain.particles=50", "integrator.name='bdf'"]).title == base
    mine = sph1d.load_case("channel_flow", ["laplacian.correction='kernel_gradient'", "title='mine'"]).title
    assert mine == "mine"


def test_a_case_the_default_convergence_resolutions_do_not_fit_is_told_which_to_give(capsys):
    assert main(["convergence", "noh_spherical"]) == 2
    err = capsys.readouterr().err
    assert "the window must lie inside" in err
    assert "(at the default --particles 25,50,100; give resolutions this case runs at," in err
    assert "e.g. --particles 100,200,400)" in err
