"""The moving engine's contract for a physics from elsewhere: its registry, the generic model, ends.

* :data:`sph1d.moving.physics.registry` (entry-point group ``sph1d.moving_physics``) takes
  subclasses of :class:`~sph1d.moving.physics.MovingPhysics` only;
* ``[model] name = "moving"`` runs the physics named in ``[physics] name``, whose attrs
  fields are the keys of ``[physics]``: no model class of its own;
* :attr:`MovingPhysics.EXACT_KEYWORDS` declares that ``exact`` takes the particles'
  identities (``ids``) and initial positions (``x0``); a wrong declaration is refused when
  the class is defined;
* the periodic end is ``periodic`` (the engine's own boundary registry); ``gas_periodic`` is
  an alias that warns once with a :class:`FutureWarning`.

The toy physics is a Lagrangian sound wave of an isothermal gas, ``v = A c sin(k X) cos(k c
t)`` at the initial positions ``X`` (the standing wave of the linearised equations, exact to
O(A**2)); its tolerances follow from the discretisation, as in ``tests/test_lagrangian_engine.py``.
"""

from __future__ import annotations

import math
import warnings
from typing import Any, ClassVar

import attrs
import numpy as np
import pytest

import sph1d
from sph1d.errors import CaseError, ResultError
from sph1d.moving import boundaries as moving_boundaries
from sph1d.moving import physics as moving_physics
from sph1d.moving.model import GenericMovingModel
from sph1d.moving.physics import Field, Forces, Initial, MovingPhysics, Placement

#: what the toy's exact() was given, per call: {"ids": ..., "x0": ...}
SEEN: list[dict[str, np.ndarray]] = []


@attrs.frozen
class StandingSound(MovingPhysics):
    """Isothermal gas ``p = cs**2 rho``: a standing sound wave, exact in the initial positions."""

    sound_speed: float = attrs.field(default=1.0, converter=float)
    amplitude: float = attrs.field(default=1e-6, converter=float)

    FIELDS: ClassVar[dict[str, Field]] = {
        "density": Field("kg m-3", "density"),
        "velocity": Field("m s-1", "velocity"),
    }
    EXACT_KEYWORDS: ClassVar[frozenset[str]] = frozenset({"ids", "x0"})

    def place(self, left, right, n):
        dx = (right - left) / n
        return Placement(left + (np.arange(n) + 0.5) * dx, np.full(n, dx))

    def initial(self, x, left, right):
        k = 2 * math.pi / (right - left)
        return Initial(self.amplitude * self.sound_speed * np.sin(k * (x - left)), {}, np.ones(x.size))

    def exact(self, x, t, left, right, *, ids, x0):
        SEEN.append({"ids": ids, "x0": x0})
        k = 2 * math.pi / (right - left)
        w = k * self.sound_speed * t
        # linear: strain (A) cos(k X) sin(w t), so rho = 1 / (1 + strain) to O(A**2)
        return {
            "density": 1.0 - self.amplitude * np.cos(k * (x0 - left)) * math.sin(w),
            "velocity": self.amplitude * self.sound_speed * np.sin(k * (x0 - left)) * math.cos(w),
        }

    def derive(self, rho, evolved):
        return {"p": self.sound_speed**2 * rho, "c": np.full(rho.shape, self.sound_speed)}

    def forces(self, pairs, particles):
        coef = particles.derived["p"] / (particles.omega * particles.rho**2)
        return Forces(pairs.antisymmetric(pairs.mg * coef[pairs.i]))

    def output(self, rho, v, evolved):
        return {"density": rho, "velocity": v}


NAME = "standing_sound_toy"


@pytest.fixture
def toy(monkeypatch):
    """The toy registered as a moving physics for one test (the registry is restored afterwards)."""
    reg = moving_physics.registry
    reg.names()  # the bundles and installed plugins first, so that the copy below holds them
    monkeypatch.setattr(reg, "_entries", dict(reg._entries))
    reg.register(NAME, StandingSound)
    SEEN.clear()
    return StandingSound


def toy_case(n: int = 64, **physics: Any) -> dict[str, Any]:
    return {
        "title": "a standing sound wave (a moving physics registered in a test)",
        "model": {"name": "moving"},
        "domain": {"left": 0.0, "right": 1.0, "particles": n},
        "physics": {"name": NAME, "amplitude": 1e-6, **physics},
        "density": {"name": "summation", "tolerance": 1e-12},
        "kernel": {"name": "cubic"},
        "boundary": {"left": {"name": "periodic"}, "right": {"name": "periodic"}},
        "integrator": {"name": "leapfrog_kdk", "cfl": 0.3},
        "output": {"time": [0.25, 1.0]},
    }


# -- the registry ----------------------------------------------------------------------------


def test_the_moving_physics_registry_is_typed_and_has_its_own_group():
    reg = moving_physics.registry
    assert (reg.kind, reg.group, reg.key, reg.base) == (
        "moving physics", "sph1d.moving_physics", "moving_physics", MovingPhysics,
    )  # fmt: skip

    @attrs.frozen
    class NotAPhysics:
        pass

    with pytest.raises(TypeError, match=r"is not a subclass of sph1d.moving.physics.MovingPhysics"):
        reg.register("not_a_physics", NotAPhysics)
    assert "not_a_physics" not in reg


# -- the generic model -----------------------------------------------------------------------


def test_the_generic_model_runs_a_physics_named_in_its_physics_section(toy):
    case = sph1d.load_case(toy_case())
    assert isinstance(case, GenericMovingModel) and isinstance(case.physics, StandingSound)
    doc = case.document()
    assert list(doc) == [
        "title", "model", "domain", "physics", "density", "kernel", "boundary", "integrator", "output",
    ]  # fmt: skip
    assert doc["model"] == {"name": "moving"}
    assert doc["physics"] == {"name": NAME, "sound_speed": 1.0, "amplitude": 1e-6}
    assert sph1d.load_case(doc).document() == doc  # re-runnable as is
    assert list(case.components())[:2] == ["physics", "density"]
    ds = sph1d.run(case)
    assert ds.attrs["sph1d_model"] == "moving" and ds.attrs["sph1d_physics"] == NAME
    assert ds.attrs["physics_name"] == NAME and ds.attrs["physics_amplitude"] == 1e-6
    assert {"density_exact", "velocity_exact"} <= set(ds.data_vars)
    # exact() got the identities and the initial positions of the result's columns
    n = ds.sizes["particle"]
    assert len(SEEN) == ds.sizes["time"]
    for seen in SEEN:
        np.testing.assert_array_equal(seen["ids"], np.arange(n))
        np.testing.assert_array_equal(seen["x0"], (np.arange(n) + 0.5) / n)
    # the analysis finds the physics' fields through sph1d_physics
    GenericMovingModel.check_result(ds)
    assert set(GenericMovingModel.norms(ds).data_vars) == {"l1_density", "l1_velocity"}
    # the cubic spline's dispersion: the wave lags by (kh)**2 / 6 of its phase (the same analysis as
    # the elastic wave's in tests/test_elastic_plugin.py); at t = 1 the velocity is back to its start,
    # wrong by the square of that lag and by O(A**2), far below 1e-2 A
    err = np.abs(ds["velocity"].values[-1] - ds["velocity_exact"].values[-1]).max()
    assert err < 1e-2 * 1e-6


def test_set_physics_name_drops_the_parameters_the_other_physics_does_not_take(toy, monkeypatch):
    from sph1d.case import DroppedParameterWarning

    @attrs.frozen
    class Slower(StandingSound):
        """The toy with a slower default sound speed."""

        sound_speed: float = attrs.field(default=0.5, converter=float)
        amplitude: float = attrs.field(default=1e-6, converter=float, init=False)

    moving_physics.registry.register("slower_toy", Slower)
    with pytest.warns(DroppedParameterWarning, match=r"physics.amplitude = 1e-06"):
        case = sph1d.load_case(toy_case(), ['physics.name="slower_toy"'])
    assert type(case.physics) is Slower and case.document()["physics"] == {
        "name": "slower_toy",
        "sound_speed": 0.5,
    }


def test_a_result_whose_physics_is_not_registered_is_refused_in_one_line(toy):
    ds = sph1d.run(toy_case(n=32))
    ds.attrs["sph1d_physics"] = "no_such_physics"
    with pytest.raises(ResultError, match=r"sph1d_physics = 'no_such_physics' is not a registered moving"):
        GenericMovingModel.check_result(ds)


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"physics": {}}, r"\[physics\]: missing key 'name'; registered: .*standing_sound_toy"),
        ({"physics": {"name": 3}}, r"\[physics\] name = 3: expected a string naming a moving physics"),
        ({"physics": {"name": "standing_sound"}}, r"unknown moving physics 'standing_sound'.*did you mean"),
        ({"physics": {"name": NAME, "speed": 2.0}}, r"\[physics\]: .*no parameter 'speed'.*amplitude"),
        ({"physics": {"name": NAME, "amplitude": "big"}},
         r"\[physics\]: moving physics '\w+': amplitude = 'big' is not a number"),
        ({"boundary": {"left": {"name": "periodic"}, "right": {"name": "reflecting_wall"}}}, "both ends"),
        ({"boundary": {"left": {"name": "periodic"}, "right": {"name": "shepard_ghost"}}},
         r"\[boundary.right\] name = 'shepard_ghost': this is a fixed-particle boundary.*periodic"),
        ({"boundary": {"left": {"name": "periodc"}, "right": {"name": "periodic"}}},
         r"unknown moving boundary 'periodc'.*did you mean 'periodic'"),
        ({"problem": {"name": "riemann"}}, r"top level: unknown key 'problem'"),
    ],
)  # fmt: skip
def test_bad_input_to_the_generic_model_is_one_line_naming_the_key(toy, change, words):
    doc = {**toy_case(), **change}
    with pytest.raises(CaseError, match=words) as exc:
        sph1d.load_case(doc, source="toy.toml")
    assert str(exc.value).startswith("toy.toml: ") and "\n" not in str(exc.value)


def test_the_command_line_exits_2_on_an_unknown_physics(tmp_path, capsys):
    from sph1d.casefile import dumps
    from sph1d.cli import main

    path = tmp_path / "bad.toml"
    path.write_text(dumps({**toy_case(), "physics": {"name": "no_such_physics"}}))
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "[physics] name = 'no_such_physics'" in err


# -- exact() declares what it takes -----------------------------------------------------------


def test_a_declaration_naming_another_argument_is_refused_when_the_class_is_defined():
    with pytest.raises(TypeError, match=r"EXACT_KEYWORDS = frozenset\(\{'X'\}\); expected a frozenset of"):

        class Wrong(MovingPhysics):
            EXACT_KEYWORDS = frozenset({"X"})

    with pytest.raises(TypeError, match="expected a frozenset"):

        class NotASet(MovingPhysics):
            EXACT_KEYWORDS = ("x0",)  # type: ignore[assignment]


def test_a_declared_keyword_that_exact_does_not_take_is_refused():
    with pytest.raises(TypeError, match=r"declares 'ids', but its exact\(\) takes no such keyword"):

        class Forgot(MovingPhysics):
            EXACT_KEYWORDS = frozenset({"ids"})

            def exact(self, x, t, left, right):
                return None

    class TakesAny(MovingPhysics):  # **kwargs accepts every declared keyword
        EXACT_KEYWORDS = frozenset({"ids", "x0"})

        def exact(self, x, t, left, right, **given):
            return None

    assert frozenset({"ids", "x0"}) == TakesAny.EXACT_KEYWORDS


def test_the_bundled_physics_declare_no_exact_keywords():
    from sph1d.moving.gas.physics import GasPhysics
    from sph1d.moving.shallow_water.physics import ShallowWaterPhysics

    assert GasPhysics.EXACT_KEYWORDS == ShallowWaterPhysics.EXACT_KEYWORDS == frozenset()
    assert set(moving_physics.EXACT_ARGUMENTS) == {"ids", "x0"}


# -- the periodic end --------------------------------------------------------------------------


def test_the_periodic_end_is_called_periodic_and_the_old_name_warns_once(monkeypatch):
    reg = moving_boundaries.registry
    monkeypatch.setattr(reg, "_warned", set())
    assert reg.get("periodic") is moving_boundaries.MovingPeriodic
    old = {"boundary": {"left": {"name": "gas_periodic"}, "right": {"name": "gas_periodic"}}}
    with pytest.warns(FutureWarning, match=r"moving boundary 'gas_periodic' is now called 'periodic'") as rec:
        case = sph1d.load_case("acoustic_wave", old)
    assert len([w for w in rec if issubclass(w.category, FutureWarning)]) == 1  # two ends, one warning
    assert case.document()["boundary"] == {"left": {"name": "periodic"}, "right": {"name": "periodic"}}
    # the same case (its title notes the components changed by the override)
    new = sph1d.load_case("acoustic_wave").document()
    assert {k: v for k, v in case.document().items() if k != "title"} == {
        k: v for k, v in new.items() if k != "title"
    }
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # once per process: a second use is silent
        sph1d.load_case("acoustic_wave", old)


def test_the_bundled_cases_use_the_new_name():
    from sph1d.casefile import bundled_cases, read_case

    for name in bundled_cases():
        text = str(read_case(name)[0])
        assert "gas_periodic" not in text, name


def test_periodic_in_a_fixed_case_is_still_the_fixed_engines():
    from sph1d.fixed import boundaries as fixed_boundaries

    assert sph1d.boundaries.get("periodic") is fixed_boundaries.registry.get("periodic")
    assert sph1d.boundaries.get("periodic").engine == "fixed"
    assert "periodic" in moving_boundaries.registry and "reflecting_wall" not in sph1d.boundaries.registry
