"""Declared needs, checks before the run, and the one time loop every integrator runs through."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp

from sph1d import integrators as I  # noqa: N812
from sph1d.case import load_case
from sph1d.errors import ParameterError, SimulationError
from sph1d.integrators import base, guard, loop
from sph1d.system import CAPABILITIES, LinearSystem, NonlinearSystem, System

FIXED = (
    "euler",
    "rk2",
    "ssprk3",
    "rk4",
    "backward_euler",
    "crank_nicolson",
    "exponential",
    "steady",
    "bdf",
    "radau",
)
NEEDS = {
    "euler": {"rhs"},
    "rk2": {"rhs"},
    "ssprk3": {"rhs"},
    "rk4": {"rhs"},
    "backward_euler": {"rhs", "jacobian"},
    "crank_nicolson": {"rhs", "jacobian"},
    "exponential": {"linear"},
    "steady": {"linear"},
    "bdf": {"rhs"},
    "radau": {"rhs"},
}


def film(n=25):
    case = load_case("channel_flow", [f"domain.particles={n}"])
    d = case.discretise()
    return case, d.system, case.physics.initial(d.y)


def test_every_integrator_declares_its_needs():
    assert I.Integrator.needs == frozenset({"rhs"})
    for name in I.names():
        cls = I.get(name)
        assert isinstance(cls.needs, frozenset) and cls.needs <= set(CAPABILITIES), name
        assert callable(cls.check)
    for name, needs in NEEDS.items():
        assert I.get(name).needs == needs, name


def test_the_base_check_only_checks_needs():
    class Bare(I.Integrator):
        needs = frozenset({"moving"})

    Bare().check(_MovingLike(), object(), [1.0])  # no state or times checks in the base
    with pytest.raises(ParameterError, match=r"'moving' .*which this system does not declare"):
        Bare().check(film()[1], np.zeros(25), [1.0])


class _MovingLike(System):  # a System declaring "moving"
    @property
    def capabilities(self):
        return frozenset({"moving"})


def test_a_refusal_comes_before_the_system_is_touched():
    calls = []

    def rhs(t, y):
        calls.append(t)
        return -y

    system = NonlinearSystem(rhs, None, None, n=4, h=1.0, diffusivity=1.0)
    for name in ("backward_euler", "crank_nicolson", "exponential", "steady"):
        with pytest.raises(ParameterError, match=f"integrator {name!r} cannot run this system"):
            I.create(name).check(system, np.ones(4), [1.0])
    # no rates: an explicit default step cannot be chosen, a given one can
    with pytest.raises(ParameterError, match="capability 'step_limit'"):
        I.create("rk4").check(system, np.ones(4), [1.0])
    assert calls == []  # nothing ran (the growth bound's source is not measured by check)
    I.create("rk4", dt=0.01).check(system, np.ones(4), [1.0])
    I.create("bdf").check(system, np.ones(4), [1.0])


def test_check_is_what_solve_runs_first_and_its_spectrum_estimate_is_computed_once(monkeypatch):
    from sph1d import spectrum

    calls = []
    original = spectrum.arnoldi_radius

    def counting(*args, **kwargs):
        calls.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(spectrum, "arnoldi_radius", counting)
    case, system, y0 = film(100)
    it = I.create("rk4")
    it.check(system, y0, case.times)
    it.check(system, y0, case.times)
    list(it.solve(system, y0, case.times[:1]))
    assert len(calls) == 1
    with pytest.raises(ParameterError, match="stability limit"):
        I.create("euler", dt_factor=0.45).check(system, y0, case.times)


def test_a_fixed_step_run_over_the_step_limit_is_refused_by_check():
    case, system, y0 = film()
    with pytest.raises(ParameterError, match=r"more than the 1e\+09 a run may take"):
        I.create("crank_nicolson", dt=1e-12).check(system, y0, case.times)


@pytest.mark.parametrize("name", FIXED)
def test_every_integrator_runs_through_the_one_loop(name, monkeypatch):
    checked = []
    original = loop.Guard.problem

    def spy(self, y, t):
        checked.append(t)
        return original(self, y, t)

    monkeypatch.setattr(loop.Guard, "problem", spy)
    _case, system, y0 = film()
    out = list(I.create(name).solve(system, y0, [0.0, 0.05, 0.1]))
    assert [t for t, _ in out] == [0.0, 0.05, 0.1]
    assert checked and checked[-1] <= 0.1 + 1e-12  # every chunk's state was checked


def two_field_system(omega: float | None = None) -> LinearSystem:
    """Fields ('u', 'w') of 3 particles each; particle 1 of 'w' has a growing mode (rate 5 s-1)."""
    d = np.array([-1.0, -2.0, -3.0, -1.0, 5.0, -2.0])
    forcing = () if omega is None else ((np.zeros(6), lambda t: math.sin(omega * t)),)
    return LinearSystem(sp.csr_matrix(np.diag(d)), np.zeros(6), 1.0, 1.0, forcing, fields=("u", "w"))


@pytest.mark.parametrize("path", ["fast", "general", "bdf"])
def test_growth_names_step_time_particle_and_field(path, monkeypatch):
    # y_w1 = e^(5 t) passes 1e6 at t = ln(1e6) / 5 = 2.763 s; euler with dt = 1e-3 multiplies
    # it by 1.005 per step: the first step past the bound is ceil(ln 1e6 / ln 1.005) = 2770.
    # Every integrator refuses this operator before the run; the loop's growth check behind that
    # refusal is reached with the check's tolerance raised above 5 / ||A|| (5 s-1 / 5 s-1)
    with pytest.raises(ParameterError, match=r"growing mode, an eigenvalue 5 s-1"):
        I.create("euler", dt=1e-3).check(two_field_system(), np.ones(6), [5.0])
    monkeypatch.setattr(guard, "TOL", 1.0)
    system = two_field_system(omega=1.0 if path == "general" else None)
    y0 = np.ones(6)
    if path == "bdf":
        with pytest.raises(SimulationError, match=r"particle 1 \(of 3\) of field 'w'") as info:
            list(I.create("bdf").solve(system, y0, [5.0]))
        t = float(str(info.value).split("(t = ")[1].split(" s)")[0])
        assert math.log(1e6) / 5 <= t < 3.5  # detected after the step that crossed the bound
        return
    with pytest.raises(SimulationError) as info:
        list(I.create("euler", dt=1e-3).solve(system, y0, [1.0, 5.0]))
    msg = str(info.value)
    k = math.ceil(math.log(1e6) / math.log(1.005))
    assert "at particle 1 (of 3) of field 'w'" in msg
    assert f"at step {k} (t = {k * 1e-3:.6g} s)" in msg


def test_a_keyboard_interrupt_propagates_and_the_earlier_outputs_are_kept():
    def rhs(t, y):
        if t > 0.25:
            raise KeyboardInterrupt
        return -y

    system = NonlinearSystem(rhs, None, None, n=3, h=1.0, diffusivity=1.0)
    kept = []
    with pytest.raises(KeyboardInterrupt):
        for t, _y in I.create("rk4", dt=0.01).solve(system, np.ones(3), [0.1, 0.2, 0.3]):
            kept.append(t)
    assert kept == [0.1, 0.2]


def test_the_runner_keeps_what_was_yielded_when_the_growth_check_stops_a_run(monkeypatch):
    import sph1d

    monkeypatch.setattr(guard, "TOL", 1.0)  # past the check before the run, which refuses this case
    from sph1d.runner import RunStoppedError

    overrides = [
        "laplacian.name='direct'", "kernel.name='quartic'", "domain.smoothing_ratio=1.5",
        "domain.particles=40", "boundary.bottom.name='antisymmetric_ghost'",
        "boundary.top.name='symmetric_ghost'",
    ]  # fmt: skip
    with pytest.raises(RunStoppedError, match=r"grew beyond .* at step \d+ \(t = 0\.3\d+ s\)") as info:
        sph1d.run("channel_flow", overrides)
    assert info.value.partial is not None and info.value.partial.sizes["time"] == 2


def test_progress_is_monotone_and_ends_on_the_last_output():
    _case, system, y0 = film()
    for name in FIXED:
        seen = []
        list(I.create(name).solve(system, y0, [0.02, 0.04], seen.append))
        assert seen == sorted(seen) and seen[-1] == 0.04, name


def test_the_growth_bound_follows_the_source():
    # a stable system with a strong source: y grows to b / 1 = 1e9 x its data without any
    # growing mode; the bound GROWTH x (data + t max|b|) lets it through
    system = LinearSystem(sp.csr_matrix(np.diag([-1.0, -1.0])), np.full(2, 1e9), 1.0, 1.0)
    assert loop.Guard(I.create("rk4"), system, np.zeros(2)).bound(10.0) == pytest.approx(1e6 * (1 + 1e10))
    for name in ("rk4", "bdf", "exponential"):
        y = list(I.create(name, **({"dt": 0.01} if name == "rk4" else {})).solve(system, np.zeros(2), [10.0]))
        assert y[-1][1] == pytest.approx(1e9 * (1 - math.exp(-10.0)), rel=1e-5), name


def test_fitting_lists_the_integrators_for_a_system():
    _case, system, _y0 = film()
    fits = base.fitting(system)
    assert set(FIXED) <= set(fits)
    assert not {"leapfrog_kdk", "predictor_corrector"} & set(fits)
