"""The ``mhd`` model of the case files: the SPMHD physics on the moving-particle engine.

Registered as ``[model] name = "mhd"``. The engine's sections are those of
:class:`~sph1d.moving.model.MovingModel`; the physics adds

``[problem]``      alfven_wave, mhd_fast_wave, brio_wu, ryu_jones_1a, ryu_jones_2a
                   (:mod:`sph1d.moving.mhd.problems`)
``[eos]``          ideal_gas (gamma)
``[viscosity]``    the gas's: signal_velocity (alpha, beta) or none; from the fast speed
``[switch]``       the gas's viscosity switches: none, morris_monaghan, cullen_dehnen
``[conductivity]`` the gas's: price (alpha_u) or none
``[resistivity]``  signal_velocity (alpha_b, beta), tricco_price (alpha_max, beta),
                   velocity_jump (alpha_b) or none
``[lorentz]``      correction = "borve" (default) or "none"

Two things differ from the engine's defaults. The evolved ``B / rho`` and
energy are set from the *summed* density at ``t = 0`` (the problem gives
``B`` and ``p``; near a jump the summed density is not the nominal one), and
the result carries ``sph1d_energy_error``, the relative change of the total
energy from that initial state to the last output.
"""

from __future__ import annotations

from typing import Any, ClassVar, cast

import attrs
import numpy as np

from ...model import register
from ..model import MovingModel
from ..state import MovingState
from ..system import MovingSystem
from .physics import MhdPhysics


@register("mhd")
@attrs.frozen
class MhdModel(MovingModel):
    """A Lagrangian SPMHD case: moving particles carrying v_perp, B_perp / rho and the energy."""

    PHYSICS: ClassVar[type[MhdPhysics]] = MhdPhysics
    REFERENCES: ClassVar[str] = (
        "Price D.J. & Monaghan J.J. 2005, MNRAS 364:384; Price D.J. 2012, J. Comput. Phys. 231:759;"
        " Borve S., Omang M. & Trulsen J. 2001, ApJ 561:82"
    )
    ORDER: ClassVar[tuple[str, ...]] = (
        "title", "description", "model", "domain", "problem", "eos", "density", "kernel", "viscosity",
        "switch", "conductivity", "resistivity", "lorentz", "boundary", "integrator", "output",
    )  # fmt: skip

    @property
    def mhd(self) -> MhdPhysics:
        return cast(MhdPhysics, self.physics)

    def setup(self) -> tuple[MovingSystem, MovingState]:
        """The engine's set-up, with ``B / rho`` and ``w`` of the problem's state at the summed density."""
        system, state = super().setup()
        prim = self.mhd.problem.state(state.x, self.x_left, self.x_right, self.mhd.eos.gamma)
        state.evolved = self.mhd.evolved_at(state.rho, prim)
        return system, state

    def to_dataset(self, times: np.ndarray, states: list[dict[str, np.ndarray]]) -> Any:
        """The engine's result; the initial totals from the summed initial state, ``sph1d_energy_error``."""
        ds = super().to_dataset(times, states)
        _, s0 = self.setup()
        m = ds["mass"].values
        fields0 = self.physics.output(s0.rho, s0.v, s0.evolved)
        e0 = float(np.sum(self.physics.totals(m, fields0)["energy"]))
        ds.attrs["sph1d_initial_energy"] = e0
        if ds.sizes["time"]:
            last = {k: ds[k].values[-1] for k in self.physics.FIELDS}
            e1 = float(np.nansum(self.physics.totals(m, last)["energy"]))
            ds.attrs["sph1d_energy_error"] = (e1 - e0) / abs(e0)
        return ds
