"""Convergence studies: the Dataset, its file, the command line and their bad-input errors."""

from __future__ import annotations

import numpy as np
import pytest

import sph1d
from sph1d import cli
from sph1d.convergence import BoundaryMismatchWarning, convergence
from sph1d.errors import CaseError, ParameterError, ResultError
from sph1d.fixed import analysis, physics
from sph1d.registry import Entry

SHORT = {"output.t_star": [0.1, 0.5]}


@pytest.fixture(scope="module")
def study():
    return convergence("poiseuille", [10, 20, 40], SHORT)


def test_study_dataset(study):
    assert study.sizes == {"particles": 3, "time": 2}
    np.testing.assert_array_equal(study["particles"].values, [10, 20, 40])
    np.testing.assert_allclose(study["dy"].values, 1e-3 / np.array([10, 20, 40]), rtol=1e-15)
    np.testing.assert_allclose(study["h"].values, 1.2 * study["dy"].values, rtol=1e-15)
    np.testing.assert_array_equal(study["linf_final"].values, study["linf"].values[:, -1])
    # each resolution's norms are those of its own run
    ds = sph1d.run("poiseuille", {**SHORT, "domain.particles": 20})
    np.testing.assert_allclose(
        study["linf"].sel(particles=20).values, ds.sph1d.norms()["linf"].values, rtol=1e-12
    )
    # orders are the analysis' observed orders; second order for this case (mirror ghosts, FM)
    np.testing.assert_array_equal(
        study["order_linf"].values, analysis.observed_order(study["linf"].values, study["dy"].values)
    )
    assert np.isnan(study["order_linf_final"].values[0])
    assert np.all(np.abs(study["order_linf_final"].values[1:] - 2.0) < 0.15)
    assert abs(study.attrs["fitted_order_linf"] - 2.0) < 0.15
    assert analysis.is_convergence(study) and study.sph1d.is_convergence
    assert study.sph1d.observed_order("l2").dims == ("particles", "time")
    assert abs(study.sph1d.fitted_order() - study.attrs["fitted_order_linf"]) < 1e-12


def test_study_file_round_trip(study, tmp_path):
    path = sph1d.results.write(study, tmp_path / "study.nc")
    back = sph1d.open_result(path)
    assert analysis.is_convergence(back)
    np.testing.assert_array_equal(back["linf"].values, study["linf"].values)
    assert back.sph1d.case().physics.registered_name == "poiseuille"
    table = analysis.convergence_table(back)
    assert "fitted order" in table and "v_max" in table
    with pytest.raises(ResultError, match="convergence study holds error norms"):
        back.sph1d.profiles()


def test_fewer_than_two_resolutions():
    for bad in ([25], [], [25, 25]):
        with pytest.raises(ParameterError, match="resolution"):
            convergence("poiseuille", bad)
    with pytest.raises(ParameterError, match="whole number"):
        convergence("poiseuille", [10, 1.5])
    with pytest.raises(ParameterError, match="--particles"):
        convergence("poiseuille", [10, 20], ["domain.particles=30"])


def test_case_without_an_exact_solution(monkeypatch):
    """A physics without an exact solution: refused before anything runs."""
    import attrs

    @attrs.frozen
    class Quiet(physics.Physics):
        """A test physics with no exact solution."""

        def diffusivity(self) -> float:
            return 1.0

    Quiet.registered_name = "quiet_for_tests"
    # registered for this test only (monkeypatch removes it again)
    monkeypatch.setitem(
        physics.registry._entries, "quiet_for_tests", Entry("quiet_for_tests", Quiet, "tests")
    )
    doc = sph1d.load_case("heat_neumann").document()
    doc["physics"] = {"name": "quiet_for_tests"}
    with pytest.raises(CaseError, match="no exact solution"):
        convergence(doc, [10, 20])


def test_a_boundary_that_disagrees_with_the_exact_solution_warns():
    # a treatment of another kind (no ghosts at all) is a deliberate experiment: warned about;
    # a contradicting value is refused when the case is loaded (tests/test_cases.py)
    with pytest.warns(BoundaryMismatchWarning, match=r"\[boundary.top\]"):
        convergence("couette", [6, 12], {**SHORT, "boundary.top": {"name": "none"}})


def _cli(argv, capsys):
    code = cli.main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_convergence(tmp_path, capsys):
    out = tmp_path / "c.nc"
    code, text, _ = _cli(
        [
            "convergence",
            "heat_neumann",
            "--particles",
            "10,20,40",
            "--set",
            "output.t_star=[0.05]",
            "-o",
            str(out),
            "-q",
        ],
        capsys,
    )
    assert code == 0
    assert "order" in text and "fitted order" in text and "written to" in text
    lines = [ln.split() for ln in text.splitlines() if ln.strip().startswith(("10 ", "20 ", "40 "))]
    assert len(lines) == 6  # two blocks of three resolutions
    assert 1.85 < float(lines[2][3]) < 2.15  # second order between 20 and 40
    back = sph1d.open_result(out)
    assert analysis.is_convergence(back)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["convergence", "poiseuille", "--particles", "25"], "at least two resolutions"),
        (["convergence", "poiseuille", "--particles", "25,x"], "comma-separated whole numbers"),
        (["convergence", "no_such_case"], "unknown case"),
        (
            ["convergence", "poiseuille", "--particles", "8,16", "-o", "/nonexistent/dir/c.nc"],
            "does not exist",
        ),
    ],
)
def test_cli_convergence_bad_input(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:  # argparse's own errors exit through SystemExit(2)
        code = cli.main(argv)
        raise SystemExit(code)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_the_study_history_names_its_resolutions_and_overrides():
    # it said "sph1d convergence (bundled:poiseuille)": not which particle counts or --set made it
    study = convergence("poiseuille", [10, 20], ["kernel.name=quintic"])
    last = study.attrs["history"].splitlines()[-1]
    command = "sph1d convergence --particles 10,20 --set kernel.name=quintic"
    assert last.endswith(f": {command} (bundled:poiseuille)")


def test_a_species_study_below_the_minimum_count_is_refused_not_raised_to_it(capsys):
    # --particles 2,4 ran 8 and 8 particles per species and printed them as two resolutions
    assert cli.main(["convergence", "dustywave", "-q", "--particles", "2,4"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "sph1d: error: bundled:dustywave: [species.gas] [domain] particles = 2: must be at least 8"
    study = sph1d.load_case("dustywave").at_resolution(16)
    assert [sp.model.particles for sp in study.species] == [16, 16]
