"""Case files: validation against the registries before anything runs, with clear messages."""

from __future__ import annotations

import numpy as np
import pytest

from sph1d.case import load_case
from sph1d.casefile import apply_overrides, dumps, parse_case, parse_value, read_case
from sph1d.errors import CaseError
from sph1d.fixed.model import FixedModel


def test_bundled_case_loads(channel_doc):
    case = load_case("channel_flow")
    assert isinstance(case, FixedModel)
    assert case.particles == 25
    assert case.kernel.h == pytest.approx(1.2 * 0.6 / 25)
    assert type(case.correction).registered_name == "none"
    np.testing.assert_allclose(case.t_star, channel_doc["output"]["t_star"])


def test_path_and_document_load_the_same(tmp_path, channel_doc):
    p = tmp_path / "c.toml"
    p.write_text(dumps(channel_doc))
    a, b = load_case(p), load_case(channel_doc)
    assert a.document() == b.document()


def test_resolved_document_round_trips():
    case = load_case("channel_flow_corrected")
    doc = case.document()
    again = load_case(parse_case(dumps(doc), "resolved"))
    assert again.document() == doc
    assert doc["laplacian"]["correction"] == "kernel_gradient"
    assert doc["integrator"]["dt_factor"] == 0.1


def test_overrides_are_toml_literals():
    case = load_case("channel_flow", ["domain.particles=50", "kernel.name=quintic", "output.t_star=[1, 2]"])
    assert case.particles == 50
    assert type(case.kernel).registered_name == "quintic"
    np.testing.assert_allclose(case.t_star, [1.0, 2.0])


def test_parse_value():
    assert parse_value("0.5") == 0.5
    assert parse_value("[1, 2]") == [1, 2]
    assert parse_value('"cubic"') == "cubic"
    assert parse_value("cubic") == "cubic"  # a bare word is taken as a string


@pytest.mark.parametrize(
    ("overrides", "pattern"),
    [
        (
            ["kernel.name=cubic_splin"],
            r"\[kernel\]: unknown kernel 'cubic_splin'; registered: .*cubic.*did you mean 'cubic'",
        ),
        (["laplacian.name=brooks"], r"unknown laplacian 'brooks'; registered: .*brookshaw"),
        (["laplacian.correction=kernel_grad"], r"\[laplacian\] correction: unknown correction 'kernel_grad'"),
        (["boundary.top.name=gradient"], r"\[boundary.top\]: unknown boundary 'gradient'.*gradient_ghost"),
        (["integrator.name=rk5"], r"unknown integrator 'rk5'"),
        (["physics.name=film"], r"unknown physics 'film'.*film_flow"),
        (
            ["domain.width=1.0"],
            r"\[domain\]: unknown key 'width'; allowed: depth, particles, smoothing_ratio",
        ),
        (["kernel.size=2"], r"\[kernel\]: kernel 'cubic' has no parameter 'size'"),
        (["kernel.h=0.1"], r"\[kernel\]: h is set from \[domain\]"),
        (["domain.particles=0"], r"\[domain\] particles = 0: must be at least 2"),
        (["domain.particles=-3"], r"\[domain\] particles = -3: must be at least 2"),
        (["domain.particles=2.5"], r"\[domain\] particles = 2.5: expected a whole number"),
        (['domain.particles="many"'], r"\[domain\] particles = 'many': expected a whole number"),
        (["domain.depth=0"], r"\[domain\] depth = 0: must be positive"),
        (["domain.depth=-0.6"], r"\[domain\] depth = -0.6: must be positive"),
        (['domain.depth="deep"'], r"\[domain\] depth = 'deep': expected a finite number"),
        (
            ["domain.smoothing_ratio=0.5"],
            r"smoothing_ratio = 0.5: the cubic kernel's support .* reaches no neighbour",
        ),
        (["physics.reynolds=-1"], r"\[physics\]: physics 'film_flow': reynolds must be a positive"),
        (["physics.viscosity=0.1"], r"give exactly one of reynolds"),
        (['physics.gravity="g"'], r"\[physics\]: physics 'film_flow'"),
        (["boundary.bottom.value=nan"], r"value must be a finite number"),
        (["integrator.dt_factor=-1"], r"dt_factor must be a positive"),
        (["output.t_star=[2, 1]"], r"t_star = \[2, 1\]: times must be strictly increasing"),
        (["output.t_star=[-1]"], r"non-negative"),
        (["output.t_star=[]"], r"non-empty list"),
        (["output.time=[1.0]"], r"give exactly one of t_star"),
        (["extra=1"], r"top level: unknown key 'extra'"),
        (["model.name=plasma"], r"\[model\] name = 'plasma': unknown model 'plasma'"),
        (
            ["boundary.bottom={name='periodic'}"],
            r"\[boundary\]: boundary.bottom is 'periodic' but boundary.top is",
        ),
    ],
)
def test_bad_input_is_named(overrides, pattern):
    with pytest.raises(CaseError, match=pattern) as exc:
        load_case("channel_flow", overrides)
    assert str(exc.value).startswith("bundled:channel_flow: ")


def test_missing_sections(channel_doc):
    del channel_doc["boundary"]["top"]
    with pytest.raises(CaseError, match=r"\[boundary.top\]: missing section"):
        load_case(channel_doc)
    del channel_doc["kernel"]
    with pytest.raises(CaseError, match=r"missing section \[kernel\]"):
        load_case(channel_doc)


def test_missing_component_name_lists_choices(channel_doc):
    del channel_doc["kernel"]["name"]
    with pytest.raises(CaseError, match=r"\[kernel\]: missing key 'name'; registered: .*cubic"):
        load_case(channel_doc)


def test_not_toml(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text("[domain\ndepth = 0.6\n")
    with pytest.raises(CaseError, match=r"broken.toml: not a valid TOML case file: .*line 1"):
        load_case(p)


def test_binary_file_is_reported(tmp_path):
    p = tmp_path / "binary.toml"
    p.write_bytes(b"\x89PNG\r\n\x1a\n\x00\xff")
    with pytest.raises(CaseError, match=r"binary\.toml"):
        load_case(p)


def test_missing_file_and_unknown_bundled_name():
    with pytest.raises(CaseError, match="does not exist"):
        read_case("no/such/case.toml")
    with pytest.raises(CaseError, match=r"unknown case 'chanel_flow'.*did you mean 'channel_flow'"):
        read_case("chanel_flow")


def test_override_syntax_errors(channel_doc):
    with pytest.raises(CaseError, match="expected KEY=VALUE"):
        apply_overrides(channel_doc, ["domain.particles"])
    with pytest.raises(CaseError, match="is a value, not a table"):
        apply_overrides(channel_doc, ["title.sub=1"])


def test_dumps_round_trip():
    doc = {"title": 'a "quoted" title', "a": {"x": 1, "y": [1.5, 2.0], "s": "t", "b": True, "n": None},
           "boundary": {"bottom": {"name": "x", "value": 0.0}, "top": {"name": "y"}}}  # fmt: skip
    back = parse_case(dumps(doc), "test")
    doc["a"].pop("n")
    assert back == doc


def test_changing_a_component_drops_the_files_parameters_for_the_old_one():
    case = load_case(
        "channel_flow", ["boundary.top.name=symmetric_ghost", "boundary.bottom.name=antisymmetric_ghost"]
    )
    assert type(case.top).registered_name == "symmetric_ghost"
    # the file's value for shepard_ghost is a parameter of antisymmetric_ghost too, so it stays
    assert case.bottom.value == 0.0
    case = load_case("channel_flow", ["physics.name=film_flow", "integrator.name=euler"])
    assert case.integrator.dt_factor == 0.1  # euler takes dt_factor: kept


def test_parameters_given_with_set_are_still_validated():
    with pytest.raises(CaseError, match="has no parameter 'nonsense'"):
        load_case("channel_flow", ["integrator.name=euler", "integrator.nonsense=1"])


def test_switching_to_an_integrator_without_dt_factor():
    case = load_case("channel_flow", ["integrator.name=steady"])
    assert type(case.integrator).registered_name == "steady"


@pytest.mark.parametrize(
    ("overrides", "pattern"),
    [
        # numpy could not even allocate these: refused with the limit instead of a MemoryError
        (["domain.particles=100000000000"], r"particles = 100000000000: must be at most 100000000"),
        (["domain.particles=99999999999999999999"], r"must be at most 100000000"),
        # W'' divides by h**3: an h whose cube overflows or underflows is refused, not a traceback
        (["domain.depth=1e308"], r"depth = 1e\+308, particles = 25.*h must lie between 1e-100 and 1e\+100 m"),
        (["domain.depth=1e-320"], r"depth = 1e-320.*h must lie between"),
        (["boundary.bottom=[1, 2]"], r"boundary.bottom = \[1, 2\]: expected a table \[boundary.bottom\]"),
        (['boundary.top="gradient_ghost"'], r"boundary.top = 'gradient_ghost': expected a table"),
        (["description=3"], r"description = 3: expected a string"),
    ],
)
def test_more_bad_input_is_named(overrides, pattern):
    with pytest.raises(CaseError, match=pattern):
        load_case("channel_flow", overrides)


@pytest.mark.parametrize(
    ("key", "name"),
    [("boundary.bottom.name", "reflecting_wall"), ("integrator.name", "leapfrog_kdk")],
)
def test_moving_particle_components_are_refused_before_the_run(key, name):
    # a gas-model component in a fixed-particle case is a case error that lists the usable names
    with pytest.raises(CaseError, match=rf"name = '{name}': this .* is for moving particles") as exc:
        load_case("channel_flow", [f"{key}={name}"])
    msg = str(exc.value)
    assert name not in msg.split("takes:")[1]
    assert ("shepard_ghost" if key.startswith("boundary") else "rk4") in msg.split("takes:")[1]


def test_resolved_document_keeps_description_and_output_in_seconds(channel_doc):
    channel_doc["description"] = "a film"
    channel_doc["output"] = {"time": [0.1, 0.3]}
    doc = load_case(channel_doc).document()
    assert doc["description"] == "a film"
    assert doc["output"] == {"time": [0.1, 0.3]}  # not t / time_scale, which would round
    again = load_case(parse_case(dumps(doc), "resolved"))
    np.testing.assert_array_equal(again.times, [0.1, 0.3])


def test_directory_and_bundled_file_name(tmp_path, monkeypatch):
    with pytest.raises(CaseError, match="is a directory"):
        read_case(tmp_path)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(
        CaseError, match=r"does not exist; the bundled case is run by its name alone: 'channel_flow'"
    ):
        read_case("channel_flow.toml")


def test_a_callable_wall_value_is_not_silently_dropped_from_the_resolved_case():
    # a wall value given from Python has no TOML form; leaving it out made a re-run use value = 0
    import attrs

    from sph1d.fixed import boundaries

    case = load_case("channel_flow")
    case = attrs.evolve(case, bottom=boundaries.create("shepard_ghost", value=lambda t: 0.1))
    doc = case.document()
    assert doc["boundary"]["bottom"]["value"].startswith("<not re-runnable from a file: Python callable ")
    with pytest.raises(
        CaseError, match=r"\[boundary.bottom\]: .*value = '<not re-runnable from a file: Python callable"
    ):
        load_case(parse_case(dumps(doc), "resolved"))


def test_a_periodic_column_shorter_than_the_support_is_refused_at_load():
    both = ["boundary.bottom={name='periodic'}", "boundary.top={name='periodic'}"]
    with pytest.raises(CaseError, match=r"a periodic column must be longer than the kernel's support radius"):
        load_case("heat_neumann", [*both, "domain.particles=2", "domain.smoothing_ratio=1.5"])
    load_case("heat_neumann", [*both, "domain.particles=20"])  # long enough: accepted


@pytest.mark.parametrize(
    ("case", "override", "message"),
    [
        # passed validation, then crashed: nu = inf once the run started (LinAlgError), nu = 0 ...
        ("channel_flow", "physics.reynolds=5e-324", "a diffusivity of inf"),
        ("channel_flow", "physics.gravity=5e-324", "a time scale of inf"),
        ("couette", "physics.viscosity=1e-320", "a time scale of inf"),
        # ... and a value scale whose squares overflow an integrator's error norm (radau's first step)
        ("stokes_film", "physics.amplitude=1e150", "a value scale of 1e+150"),
        ("heat_dirichlet", "physics.initial_temperature=1e200", "a value scale of 1e+200"),
        ("couette", "physics.plate_velocity=1e-200", "a value scale of 1e-200"),
    ],
)
def test_parameters_that_combine_to_an_unusable_scale_are_refused(case, override, message):
    with pytest.raises(CaseError, match="must be") as exc:
        load_case(case, [override])
    text = str(exc.value)
    assert message in text and override.split("=")[0].split(".")[1] in text and "[physics]" in text


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["output.t_star=[1e306]"], "not finite"),  # x 1000 s overflows
        (["physics.thermal_diffusivity=1e12", "output.t_star=[1e-300, 2e-300]"], "strictly increasing"),
        (["physics.thermal_diffusivity=1e12", "output.t_star=[1e-300]"], "at least 2.225e-308 s"),
    ],
)
def test_t_star_that_is_no_time_in_seconds_is_refused(overrides, message):
    with pytest.raises(CaseError, match=r"\[output\] t_star = .*" + message):
        load_case("heat_dirichlet", overrides)


def test_output_times_where_the_exact_solution_cannot_be_evaluated_are_refused_before_the_run():
    # sin(q (x - c t)) at t = 1e308 s is NaN: the result compared the run with NaN
    import sph1d

    with pytest.raises(CaseError, match=r"\[output\] time = 1e\+308 s: the exact solution .* cannot be eval"):
        sph1d.run("advection_diffusion", ["domain.particles=8", "output.time=[1e308]"])


@pytest.mark.parametrize("case", ["channel_flow", "heat_dirichlet", "stokes_film", "sod"])
@pytest.mark.parametrize("t", ["1e-310", "5e-324"])
def test_a_subnormal_output_time_is_refused(case, t):
    # --set 'output.t_star=[1e-310]' passed validation, then the exact solution raised OverflowError
    # (channel_flow) or radau's first step a singular matrix (stokes_film)
    key = "time" if case == "sod" else "t_star"
    with pytest.raises(
        CaseError, match=rf"\[output\] {key} = \[{t}\]: a positive time must be at least 2.225e-308"
    ):
        load_case(case, [f"output.{key}=[{t}]"])


@pytest.mark.parametrize(("case", "key"), [("channel_flow", "t_star"), ("heat_dirichlet", "t_star")])
def test_a_vanishing_output_time_runs(case, key):
    # the smallest normal time: the exact solution is the initial state (it raised OverflowError)
    import sph1d

    ds = sph1d.run(case, ["domain.particles=8", f"output.{key}=[1e-307]"])
    variable = ds.attrs["sph1d_variable"]
    np.testing.assert_allclose(
        ds[f"{variable}_exact"], ds[variable], atol=1e-9 * ds.attrs["sph1d_value_scale"]
    )


@pytest.mark.parametrize(
    ("case", "override", "message"),
    [
        # kappa / h**2 = inf: the first step made the whole state non-finite
        ("heat_dirichlet", "physics.thermal_diffusivity=1.7e308", "a diffusion rate kappa / h**2 of inf"),
        (
            "heat_dirichlet",
            "physics.thermal_diffusivity=1e300",
            "a diffusion rate kappa / h**2 of 4.34028e+304",
        ),
        ("advection_diffusion", "physics.velocity=1e250", "an advection rate c / h of 8.33333e+251"),
    ],
)
def test_rates_beyond_any_step_are_refused(case, override, message):
    with pytest.raises(CaseError, match="at most 1e\\+200 s-1") as exc:
        load_case(case, [override])
    assert message in str(exc.value) and "(h = " in str(exc.value)


def test_a_burgers_case_whose_exact_solution_needs_too_many_points_is_refused_before_the_run():
    import sph1d

    with pytest.raises(
        CaseError, match=r"\[output\] time = 0.05 s: the exact solution of 'burgers' cannot be"
    ):
        sph1d.run("burgers", ["domain.particles=8", "physics.amplitude=1e10"])


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        # a treatment of another kind than the exact solution's is not compared with it: radau's first
        # step overflowed ('Factor is exactly singular') once the run had started
        (
            ["boundary.bottom.name=symmetric_ghost", "boundary.bottom.gradient=1e150"],
            "gradient = 1e+150: it is 1e+150 at t = 0 s",
        ),
        (
            ["boundary.top.name=antisymmetric_ghost", "boundary.top.value=1e150"],
            "value = 1e+150: it is 1e+150 at t = 0 s",
        ),
        (
            ["boundary.top.name=antisymmetric_ghost", "boundary.top.value='1e150*t'"],
            "value = '1e150*t': it is 5e+148 at t = 0.05 s",
        ),
    ],
)
def test_wall_values_beyond_any_float_field_are_refused(overrides, message):
    with pytest.raises(CaseError, match=r"must stay within \+-1e\+100") as exc:
        load_case("stokes_film", ["domain.particles=8", "output.t_star=[0.05]", *overrides])
    assert message in str(exc.value)


def test_dumps_writes_toml_that_reads_back_for_any_text():
    """Every string, control characters included, is escaped so that tomllib reads back what was written.

    A title with an escape character (``\\x1b``) used to be written raw into a result's sph1d_case,
    which tomllib then refused, so the result could not be re-run.
    """
    import tomllib

    from hypothesis import given, settings
    from hypothesis import strategies as st

    text = st.text(st.characters(blacklist_categories=("Cs",)), max_size=40)

    @settings(max_examples=200, deadline=None)
    @given(title=text, key=text.filter(bool), value=text)
    def check(title, key, value):
        doc = {"title": title, "problem": {key: value, "list": [value, title]}}
        assert tomllib.loads(dumps(doc)) == doc

    check()


@pytest.mark.parametrize("overrides", [np.zeros(3), 0, "", "domain.particles=50"])
def test_overrides_of_another_type_are_refused_not_taken_for_none(overrides):
    # an array raised numpy's "truth value ... is ambiguous"; 0 and "" were taken for no overrides
    with pytest.raises(CaseError, match="overrides must be a list of 'KEY=VALUE' strings or a mapping"):
        load_case("channel_flow", overrides)
    assert load_case("channel_flow", ()).particles == load_case("channel_flow", {}).particles == 25
