"""The fixed-particle model and system interfaces, with physics written in this file as a plugin would.

Two physics a plugin author might add, registered here and removed afterwards:

* ``two_fields``: velocity and temperature, each with its own boundary treatments, decoupled heat
  equations ``u_t = nu u_xx`` (u = 0 at both walls) and ``T_t = kappa T_xx`` (insulated ends), with
  exact solutions ``e^{-nu pi^2 t} sin(pi x)`` and ``1 + e^{-kappa pi^2 t} cos(pi x)``;
* ``logistic``: the nonlinear ``u_t = nu u_xx + u (1 - u)`` from a uniform state between insulated
  ends, whose solution stays uniform: the logistic curve ``1 / (1 + 9 e^{-t})`` from ``u = 0.1``.
"""

from __future__ import annotations

import math
from typing import ClassVar

import attrs
import numpy as np
import pytest
import scipy.sparse as sp

import sph1d
from sph1d.errors import CaseError
from sph1d.fixed import physics
from sph1d.fixed.operators import Affine, block
from sph1d.system import LinearSystem, NonlinearSystem, Rates


@attrs.frozen
class TwoFields(physics.Physics):
    """Velocity and temperature, two decoupled heat equations with their own walls."""

    nu: float = 0.1
    kappa: float = 0.05

    fields: ClassVar[tuple[str, ...]] = ("velocity", "temperature")
    field_units: ClassVar[dict[str, str]] = {"velocity": "m s-1", "temperature": "K"}
    variable = "velocity"
    has_exact = True
    coordinate = "x"
    extent = "length"
    sides = ("left", "right")

    def diffusivity(self) -> float:
        return max(self.nu, self.kappa)

    def operator(self, d: physics.Discrete) -> Affine:
        return block(
            [
                [self.nu * d.ops["velocity"].laplacian(), None],
                [None, self.kappa * d.ops["temperature"].laplacian()],
            ]
        )

    def initial(self, x: np.ndarray) -> dict[str, np.ndarray]:
        return self.exact(x, 0.0)

    def exact(self, x: np.ndarray, t: float) -> dict[str, np.ndarray]:
        return {
            "velocity": math.exp(-self.nu * math.pi**2 * t) * np.sin(math.pi * x),
            "temperature": 1.0 + math.exp(-self.kappa * math.pi**2 * t) * np.cos(math.pi * x),
        }

    @property
    def time_scale(self) -> float:
        return 1.0 / self.kappa


@attrs.frozen
class Logistic(physics.Physics):
    """``u_t = nu u_xx + u (1 - u)``: a nonlinear physics with its Jacobian and rates."""

    nu: float = 0.01
    u0: float = 0.1

    variable = "u"
    linear: ClassVar[bool] = False
    PROVIDES: ClassVar[frozenset[str]] = frozenset({"jacobian", "rates"})
    has_exact = True
    coordinate = "x"
    extent = "length"
    sides = ("left", "right")

    def diffusivity(self) -> float:
        return self.nu

    def initial(self, x: np.ndarray) -> np.ndarray:
        return np.full_like(x, self.u0)

    def exact(self, x: np.ndarray, t: float) -> np.ndarray:
        return np.full_like(x, 1.0 / (1.0 + (1.0 / self.u0 - 1.0) * math.exp(-t)))

    def rhs(self, t: float, v: np.ndarray, d: physics.Discrete) -> np.ndarray:
        return self.nu * d.ops["u"].laplacian()(v, t) + v * (1.0 - v)

    def jacobian(self, t: float, v: np.ndarray, d: physics.Discrete) -> sp.csr_matrix:
        return sp.csr_matrix(self.nu * d.ops["u"].laplacian().M + sp.diags(1.0 - 2.0 * v))

    def rates(self, t: float, v: np.ndarray, d: physics.Discrete) -> Rates:
        from sph1d.spectrum import spectral_radius

        return Rates(
            diffusive=self.nu * spectral_radius(d.ops["u"].laplacian().M) + float(np.abs(1 - 2 * v).max())
        )

    @property
    def time_scale(self) -> float:
        return 1.0


@pytest.fixture(autouse=True)
def registered():
    physics.registry.register("two_fields", TwoFields)
    physics.registry.register("logistic", Logistic)
    yield
    physics.registry._entries.pop("two_fields")
    physics.registry._entries.pop("logistic")


def _doc(name: str, boundary: dict, n: int = 40, integrator: str = "rk4", **params) -> dict:
    return {
        "title": name,
        "domain": {"length": 1.0, "particles": n, "smoothing_ratio": 1.2},
        "physics": {"name": name, **params},
        "kernel": {"name": "cubic"},
        "laplacian": {"name": "brookshaw", "correction": "kernel_gradient"},
        "boundary": boundary,
        "integrator": {"name": integrator},
        "output": {"time": [0.5, 1.0, 2.0]},
    }


WALLS = {"name": "antisymmetric_ghost", "value": 0.0}
INSULATED = {"name": "symmetric_ghost", "gradient": 0.0}
TWO = {"velocity": {"left": WALLS, "right": WALLS}, "temperature": {"left": INSULATED, "right": INSULATED}}


def test_two_fields_with_their_own_boundaries_match_their_exact_solutions():
    errors = []
    for n in (20, 40, 80):
        ds = sph1d.run(_doc("two_fields", TWO, n))
        assert set(ds.data_vars) >= {"velocity", "velocity_exact", "temperature", "temperature_exact"}
        assert ds["temperature"].attrs["units"] == "K" and "x" in ds.coords
        errors.append([float(np.abs(ds[f] - ds[f"{f}_exact"]).max()) for f in ("velocity", "temperature")])
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # mirror ghosts and a renormalised Laplacian: second order for both fields
    assert np.all(np.abs(orders - 2.0) < 0.2), orders


def test_each_field_keeps_its_boundary_in_the_resolved_case():
    case = sph1d.load_case(_doc("two_fields", TWO))
    doc = case.document()
    assert doc["boundary"]["velocity"]["left"]["name"] == "antisymmetric_ghost"
    assert doc["boundary"]["temperature"]["right"]["name"] == "symmetric_ghost"
    again = sph1d.load_case(doc)
    assert again.boundaries_of("temperature")[0] == case.boundaries_of("temperature")[0]
    assert "boundary_temperature_left" in case.components()
    system = case.discretise().system
    assert isinstance(system, LinearSystem) and system.fields == ("velocity", "temperature")
    assert system.A.shape == (80, 80)


def test_a_field_without_boundaries_is_a_case_error():
    bad = {"velocity": {"left": WALLS, "right": WALLS}}
    with pytest.raises(CaseError, match=r"\[boundary.temperature\].*missing section"):
        sph1d.load_case(_doc("two_fields", bad))


def test_a_nonlinear_physics_gets_a_nonlinear_system_and_runs():
    case = sph1d.load_case(_doc("logistic", {"left": INSULATED, "right": INSULATED}))
    system = case.discretise().system
    assert isinstance(system, NonlinearSystem)
    assert {"rhs", "jacobian", "step_limit"} <= system.capabilities and "linear" not in system.capabilities
    ds = sph1d.run(case)
    # rk4 at its default step, far below the stability limit of the reaction: time error only
    assert float(np.abs(ds["u"] - ds["u_exact"]).max()) < 1e-6


def test_an_integrator_that_needs_a_linear_system_is_refused_for_a_nonlinear_physics():
    with pytest.raises(CaseError, match=r"\[integrator\] name = 'exponential'.*integrators that fit: .*rk4"):
        sph1d.load_case(_doc("logistic", {"left": INSULATED, "right": INSULATED}, integrator="exponential"))


@pytest.mark.parametrize(
    "provides, message",
    [
        (frozenset({"rates"}), "defines jacobian\\(\\) but does not declare it"),
        (frozenset({"jacobian", "rates", "spectrum"}), "'spectrum'\\] is not a hook"),
    ],
)
def test_a_wrong_declaration_of_what_a_physics_provides_is_refused_when_the_class_is_defined(
    provides, message
):
    with pytest.raises(TypeError, match=message) as info:

        @attrs.frozen
        class Wrong(Logistic):
            PROVIDES: ClassVar[frozenset[str]] = provides

    assert "\n" not in str(info.value) and "Wrong" in str(info.value)


def test_a_declared_hook_that_is_not_defined_is_refused():
    with pytest.raises(TypeError, match="declares 'jacobian' in PROVIDES but defines no jacobian"):

        @attrs.frozen
        class Claims(physics.Physics):
            linear: ClassVar[bool] = False
            PROVIDES: ClassVar[frozenset[str]] = frozenset({"jacobian"})


def test_a_nonlinear_physics_without_a_jacobian_is_refused_by_implicit_integrators():
    @attrs.frozen
    class NoJacobian(Logistic):
        jacobian = physics.Physics.jacobian  # none, and it says so:
        PROVIDES: ClassVar[frozenset[str]] = frozenset({"rates"})

    physics.registry.register("logistic_nojac", NoJacobian)
    try:
        with pytest.raises(CaseError, match="integrators that fit"):
            sph1d.load_case(
                _doc("logistic_nojac", {"left": INSULATED, "right": INSULATED}, integrator="crank_nicolson")
            )
    finally:
        physics.registry._entries.pop("logistic_nojac")
