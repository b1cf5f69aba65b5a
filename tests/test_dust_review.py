"""Review of the one-fluid dust model: inputs a new user writes that gave confusing answers."""

from __future__ import annotations

import pytest

import sph1d
from sph1d.errors import CaseError


def test_an_unknown_one_fluid_formulation_is_one_line_naming_the_choices():
    # was the repr of attrs' validator error: a tuple with the whole Attribute(...) in it
    with pytest.raises(CaseError) as info:
        sph1d.load_case("dustywave_one_fluid", ["drag.formulation='terminal'"])
    message = str(info.value)
    assert "Attribute(" not in message and "\n" not in message
    assert "[drag]" in message and "'full', 'terminal_velocity'" in message and "'terminal'" in message
