"""The linear acoustic wave: the exact solution of the linearised Euler equations.

A right-running sound wave of relative amplitude ``A`` on a uniform
background (density ``rho0``, pressure ``p0``, sound speed ``c0``, wavenumber
``k = 2 pi / wavelength``) is, to first order in ``A`` (Landau & Lifshitz,
Fluid Mechanics, section 64):

    rho = rho0 (1 + A sin(k (x - c0 t) + phase)),
    v   = c0 A sin(k (x - c0 t) + phase),
    p   = p0 + c0**2 rho0 A sin(k (x - c0 t) + phase),
    u   = u0 + (p0 / rho0) A sin(k (x - c0 t) + phase)      (du = p / rho**2 drho).

The neglected terms are O(A**2) (the wave steepens over a time of order
1 / (A k c0)), so with A = 1e-6 the linear solution is exact to well below
any discretisation error, and the SPH error converges cleanly.

For the shock tubes see :mod:`sph1d.moving.gas.riemann`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def acoustic_wave(
    x: Any,
    t: float,
    *,
    rho0: float,
    p0: float,
    u0: float,
    c0: float,
    amplitude: float,
    wavelength: float,
    phase: float = 0.0,
) -> dict[str, np.ndarray]:
    """Density, velocity, pressure and specific internal energy of the linear wave at ``(x, t)``."""
    x = np.asarray(x, dtype=float)
    k = 2.0 * math.pi / wavelength
    s = amplitude * np.sin(k * (x - c0 * t) + phase)
    return {
        "density": rho0 * (1.0 + s),
        "velocity": c0 * s,
        "pressure": p0 + c0**2 * rho0 * s,
        "internal_energy": u0 + p0 / rho0 * s,
    }
