"""Review of the species model: inputs a new user writes that went wrong silently or confusingly.

Each test is a finding of the review of the species and two-fluid dust feature (issue 17): the
input, and what the run must do instead of what it did.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

import sph1d
from sph1d.errors import CaseError
from sph1d.runner import RunStoppedError

CASES = Path(__file__).resolve().parents[1] / "cases"


def box_doc(gas: int = 16, dust: int = 16, time: float = 0.1) -> dict:
    """The bundled dustybox as a document, small and short."""
    with open(CASES / "dustybox.toml", "rb") as f:
        doc = tomllib.load(f)
    doc["species"]["gas"]["particles"] = gas
    doc["species"]["dust"]["particles"] = dust
    doc["output"]["time"] = [time]
    return doc


@pytest.mark.parametrize("dust", [32, 23])
def test_species_with_different_particle_counts_can_be_coupled_by_drag(dust):
    # was refused: "the gas and the dust must use the same [kernel]", because the kernels' h (the
    # species' own spacing) was compared along with their shape
    ds = sph1d.run(box_doc(16, dust))
    rel = ds["dust_velocity"].values - ds["dust_velocity_exact"].values
    assert np.abs(rel).max() < 1e-3
    assert ds["dust_x"].size == dust


def test_a_different_eta_for_one_species_is_not_called_a_different_kernel():
    doc = box_doc()
    doc["species"]["dust"]["density"] = {"name": "summation", "eta": 1.5}
    sph1d.run(doc)


def test_a_species_section_overlays_the_shared_one_key_by_key():
    # [species.dust.density] eta = 1.5 replaced the shared [density] whole: "missing key 'name'"
    doc = box_doc()
    doc["species"]["dust"]["density"] = {"eta": 1.5}
    case = sph1d.load_case(doc)
    dens = case.member("dust").density
    assert type(dens).registered_name == "summation" and dens.eta == 1.5
    assert dens.tolerance == case.member("gas").density.tolerance == 1e-12  # the shared one's
    assert case.member("gas").density.eta == 1.0
    # another component takes none of the shared one's parameters
    doc["species"]["dust"]["density"] = {"name": "continuity"}
    assert type(sph1d.load_case(doc).member("dust").density).registered_name == "continuity"
    # the ends side by side: one end given keeps the shared other (it was a missing [boundary.right])
    doc = box_doc()
    doc["species"]["dust"]["boundary"] = {"left": {"name": "periodic"}}
    dust = sph1d.load_case(doc).member("dust")
    assert type(dust.right).registered_name == "periodic"


def test_coupled_species_with_periodic_and_walled_ends_are_refused(monkeypatch):
    # the drag pairs across the periodic end acted on the periodic species only: momentum drifted.
    # No bundled problem takes both kinds of ends; a plugin's may, as this one does.
    from sph1d.moving.gas.states import Uniform

    monkeypatch.setattr(Uniform, "needs_periodic", False)
    doc = box_doc()
    doc["species"]["dust"]["boundary"] = {
        "left": {"name": "reflecting_wall"},
        "right": {"name": "reflecting_wall"},
    }
    with pytest.raises(CaseError, match=r"'gas' has periodic ends and 'dust' has non-periodic ends") as info:
        sph1d.load_case(doc)
    assert "\n" not in str(info.value)


def test_different_kernel_shapes_are_refused_naming_both():
    doc = box_doc()
    doc["species"]["dust"]["kernel"] = {"name": "quintic"}
    with pytest.raises(CaseError, match=r"'cubic'.*'quintic'") as info:
        sph1d.load_case(doc)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("k", [1e10, 1e300])
def test_a_drag_too_stiff_for_the_exact_step_stops_at_once_with_one_line(k):
    # K = 1e10 ran for hours (expm_multiply's work grows as ||dt M||); K = 1e300 ended in a bare
    # "ValueError: cannot convert float NaN to integer"
    doc = box_doc()
    doc["interaction"]["drag"]["coefficient"] = k
    with pytest.raises(RunStoppedError, match=r"'gas' and 'dust'.*coefficient = 1e\+\d+.*one-fluid") as info:
        sph1d.run(doc)
    assert "\n" not in str(info.value)


def test_an_unknown_drag_kernel_is_one_line_naming_the_choices():
    # was the repr of attrs' validator error: a tuple with the whole Attribute(...) in it
    doc = box_doc()
    doc["interaction"]["drag"]["kernel"] = "hump"
    with pytest.raises(CaseError) as info:
        sph1d.load_case(doc)
    message = str(info.value)
    assert "Attribute(" not in message and "\n" not in message
    assert "[interaction.drag]" in message and "'double_hump', 'standard'" in message and "'hump'" in message


def test_the_same_interaction_twice_on_one_pair_is_refused():
    # two linear_drag tables between gas and dust ran with the drag doubled, silently
    doc = box_doc()
    del doc["exact"]
    doc["interaction"]["again"] = dict(doc["interaction"]["drag"])
    with pytest.raises(CaseError, match=r"\[interaction\.again\].*\[interaction\.drag\] already") as info:
        sph1d.load_case(doc)
    assert "\n" not in str(info.value)


def time_errors(viscosity: str, k: float) -> list[float]:
    """Max gas-velocity error of the dustywave at fixed dt 4e-3, 2e-3, 1e-3 against dt = 2.5e-4."""
    out = {}
    for dt in (4e-3, 2e-3, 1e-3, 2.5e-4):
        ds = sph1d.run(
            "dustywave",
            [
                "species.gas.particles=32", "species.dust.particles=32", "output.time=[0.4]",
                f"interaction.drag.coefficient={k}", f"integrator.dt={dt}", "integrator.cfl=0.9",
                f"species.gas.viscosity.name='{viscosity}'",
            ],
        )  # fmt: skip
        out[dt] = ds["gas_velocity"].values[-1]
    return [float(np.abs(out[dt] - out[2.5e-4]).max()) for dt in (4e-3, 2e-3, 1e-3)]


# was first order (measured orders 1.25, 1.31; 2.02, 2.08 at K = 0 or inviscid): loop.py reused the
# evaluation of the species' last step after the drag's half steps had changed the velocities, so a
# viscous gas's first kick took a(v) at the pre-drag velocities
def test_the_split_stays_second_order_in_time_with_a_viscous_gas():
    e = time_errors("signal_velocity", 10.0)
    orders = np.log2(np.array(e[:-1]) / np.array(e[1:]))
    assert (orders > 1.8).all(), orders


@pytest.mark.parametrize("k", [0.0, 1e-3, 10.0])
def test_the_dustyshock_solution_refuses_a_weak_drag(k):
    # ran and printed "L1 errors" against the strong-drag mixture solution at K = 0.001 (0.166 in
    # the gas velocity): the two fluids then cross, and the difference is not the scheme's error
    doc = tomllib.loads((CASES / "dustyshock.toml").read_text())
    doc["interaction"]["drag"]["coefficient"] = k
    with pytest.raises(CaseError, match=r"\[exact\] name = 'dustyshock'.*strong-drag.*t_s") as info:
        sph1d.load_case(doc)
    assert "\n" not in str(info.value)


def test_the_bundled_dustyshock_is_strong_enough_for_its_solution():
    sph1d.load_case(tomllib.loads((CASES / "dustyshock.toml").read_text()))


@pytest.mark.parametrize(
    "override",
    ["interaction.drag.coefficient=true", "species.gas.eos.cs=false", "integrator.cfl=true"],
)
def test_a_boolean_is_not_a_number_for_any_component(override):
    """float(True) is 1.0 in Python; a case file's true is refused, not run as 1 (every component)."""
    with pytest.raises(sph1d.errors.CaseError, match=r"is not a number") as info:
        sph1d.load_case("dustybox", [override])
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("density", [1e-300, 1e200])
def test_a_density_whose_square_a_float_cannot_hold_is_refused_before_the_run(density):
    # 1e-300 ran to "the time-step limit is nan" at step 0: rho**2 underflowed, and 0 / 0 in the forces
    doc = box_doc()
    doc["species"]["dust"]["problem"]["density"] = density
    with pytest.raises(
        CaseError, match=r"\[species.dust\] the initial density ranges over .* \[1e-150, 1e\+150\]"
    ):
        sph1d.run(doc)
