"""Per-particle gradients on the engine's pairs, and the slope limiters of a reconstruction along a pair.

**Normalised SPH gradient** (Bonet & Lok 1999; Randles & Libersky 1996; in 1D
the correction is one number per particle):

    (dq/dx)_a = sum_b V_b (q_b - q_a) dW_ab(h_a)/dx_a  /  sum_b V_b (x_b - x_a) dW_ab(h_a)/dx_a,

with ``V_b = m_b / rho_b``, over the gather pairs of ``a`` (``r_ab < support
h_a``). It is exact for linear fields on any particle arrangement, so the
gradient of a uniform state is zero and that of a linear one is its slope
(tested). Used by GSPH's reconstruction (:mod:`~sph1d.moving.gas.gsph`) and by
the viscosity switches (:mod:`~sph1d.moving.gas.switches`) for ``div v``.

**Limiters** ``phi(a, b)`` of a particle's gradient ``a`` and the pair's
difference slope ``b = (q_a - q_b) / (x_a - x_b)`` (van Leer 1979; Roe 1986;
Toro 2009, section 13.8): zero when they differ in sign, otherwise

* ``minmod``: the one of smaller magnitude;
* ``van_leer``: the harmonic mean ``2 a b / (a + b)``.

Both keep the reconstructed value at the pair's midpoint between the two
particles' values (``|phi| <= 2 min(|a|, |b|)`` and ``phi`` has the sign of
``b``), so reconstructed densities and pressures stay positive.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..physics import Interactions, Particles


def normalised(pairs: Interactions, particles: Particles, q: np.ndarray) -> np.ndarray:
    """The normalised gradient of ``q`` (given over all particles) at the real particles.

    On the engine's compiled path (``pairs.backend``) the same sums in one compiled pass.
    """
    if pairs.backend == "compiled":
        from .gsph_compiled import normalised as compiled_normalised

        return compiled_normalised(pairs, particles, q)
    i, j = pairs.i, pairs.j
    w = pairs.mg / particles.rho[j]  # V_j dW_ij(h_i)/dx_i, times m_j / m_j
    num = pairs.onto_targets(w * (q[j] - q[i]))
    den = pairs.onto_targets(-w * pairs.x)  # sum V_j (x_j - x_i) dW/dx_i > 0
    return num / den


def minmod(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The argument of smaller magnitude where ``a`` and ``b`` agree in sign, else zero."""
    return np.where(a * b > 0.0, np.where(np.abs(a) < np.abs(b), a, b), 0.0)


def van_leer(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The harmonic mean ``2 a b / (a + b)`` where ``a`` and ``b`` agree in sign, else zero."""
    ab = a * b
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(ab > 0.0, 2.0 * ab / (a + b), 0.0)


def monotonized_central(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """van Leer's monotonized central limiter: ``minmod(2 a, 2 b, (a + b) / 2)``.

    The sharpest of the three at a contact (it keeps the central slope unless one side is
    less than a third of the other); van Leer 1977, J. Comput. Phys. 23:276.
    """
    central = 0.5 * (a + b)
    bound = 2.0 * np.minimum(np.abs(a), np.abs(b))
    return np.where(a * b > 0.0, np.sign(central) * np.minimum(np.abs(central), bound), 0.0)


#: the limiters of GSPH's reconstruction (the finite-volume references add ``monotonized_central``)
LIMITERS: dict[str, Callable[[np.ndarray, np.ndarray], np.ndarray]] = {"minmod": minmod, "van_leer": van_leer}
