"""Exact solutions of coupled cases (``[exact] name``), and their registry.

A species' problem alone has no exact solution when what it does depends on
the other species (a gas dragged by dust). A coupled exact solution reads
what it needs from the whole case (the species' problems, equations of
state, the interactions' coefficients), refuses a case it does not describe
(:meth:`Solution.refusal`, before anything runs), and gives each species'
fields at its particles' positions. The dust-gas solutions are registered by
:mod:`sph1d.moving.dust`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import attrs
import numpy as np

from ...registry import Registry

if TYPE_CHECKING:
    from .model import SpeciesModel

registry: Registry[Solution] = Registry(
    "exact solution", "sph1d.solutions", key="exact", plural="exact solutions (species model)"
)
register = registry.register


@attrs.frozen
class Solution:
    """Base class: the exact fields of each species of a coupled case."""

    def refusal(self, model: SpeciesModel) -> str | None:
        """Why this solution does not describe ``model`` (None if it does)."""
        return None

    def exact(self, model: SpeciesModel, name: str, x: np.ndarray, t: float) -> dict[str, np.ndarray] | None:
        """Species ``name``'s exact fields at positions ``x`` and time ``t`` (None: none for it)."""
        raise NotImplementedError


registry.base = Solution
