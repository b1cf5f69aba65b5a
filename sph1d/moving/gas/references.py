"""The reference solutions of the shock suite without a closed form, and the script that regenerates them.

``python -m sph1d.moving.gas.references`` recomputes, with the Godunov
finite-volume solver of :mod:`~sph1d.moving.gas.godunov` (its compiled loop,
:mod:`~sph1d.moving.gas.godunov_compiled`; MUSCL-Hancock, the
exact Riemann solver at every face, the slope limiter ``LIMITER`` of each unless
``--limiter`` says otherwise), the references the ``woodward_colella``
and ``shu_osher`` problems (:mod:`~sph1d.moving.gas.suite`) compare with, and
writes them to ``sph1d/moving/gas/data/<name>.npz`` (cell centres ``x``, the
times, and density, velocity and pressure per time, all as float32: 7 digits, far
more than the references' own accuracy; the ``cells`` and ``limiter`` they were
computed with). Each reference is also solved on half and on a quarter of the
cells: the L1 differences fine - half and half - quarter (``l1_half``,
``l1_quarter``) give its self-convergence order ``p`` and, summing the differences
still to come at that rate, its own error ``l1_own`` (:func:`own_error`). At
discontinuities the order is about 1 or below (a contact under MUSCL with minmod:
about 0.7 in density; with the monotonized central limiter of van Leer 1977,
J. Comput. Phys. 23:276, steeper at a contact: about 1), so the own error is then
about ``l1_half`` or larger, not bounded by it.

=================  ===========  =========  ==========  ======================
reference          domain       ends       t           cells
=================  ===========  =========  ==========  ======================
woodward_colella   [0, 1]       walls      0.038       ``CELLS["woodward_colella"]``
shu_osher          [-5, 5]      in / out   1.8         ``CELLS["shu_osher"]``
=================  ===========  =========  ==========  ======================
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from .godunov import LIMITERS, FiniteVolumeSolution, solve
from .suite import ShuOsher, WoodwardColella

CELLS = {"woodward_colella": 16384, "shu_osher": 32768}
#: the slope limiter of each reference: the monotonized central ("mc", the sharpest at a contact)
#: where its self-convergence shows in every quantity, else minmod (Woodward-Colella: with mc on
#: 32768 cells the velocity's L1 differences to 16384 and 16384 to 8192 cells were 4.6e-3 and
#: 4.7e-3, order 0.02: no own error can be given; docs/gas_dynamics.md)
LIMITER = {"woodward_colella": "minmod", "shu_osher": "mc"}
OUT = Path(__file__).resolve().parent / "data"


def compute(name: str, cells: int, limiter: str) -> FiniteVolumeSolution:
    """The finite-volume solution of one reference problem on ``cells`` cells."""
    if name == "woodward_colella":
        wc = WoodwardColella()
        return solve(
            wc.state, 0.0, 1.0, cells, wc.TIMES[0], wc.GAMMA, ("wall", "wall"), limiter=limiter, compiled=True
        )
    if name == "shu_osher":
        so = ShuOsher()
        # the post-shock state flows in through the left end (supersonic inflow: a copied ghost cell
        # keeps it), the gas at rest is uniform in pressure at the right end
        return solve(
            so.state,
            -5.0,
            5.0,
            cells,
            so.TIMES[0],
            so.GAMMA,
            ("transmissive", "transmissive"),
            limiter=limiter,
            compiled=True,
        )
    raise ValueError(f"unknown reference {name!r}; known: {', '.join(CELLS)}")


def l1_difference(fine: FiniteVolumeSolution, coarse: FiniteVolumeSolution) -> dict[str, float]:
    """``integral |q_fine - q_coarse| dx`` with the coarse cells' averages of the fine solution."""
    k = fine.x.size // coarse.x.size
    dx = coarse.x[1] - coarse.x[0]
    out = {}
    for q in ("density", "velocity", "pressure"):
        f = getattr(fine, q).reshape(-1, k).mean(axis=1)
        out[q] = float(np.sum(np.abs(f - getattr(coarse, q))) * dx)
    return out


def own_error(d_half: np.ndarray, d_quarter: np.ndarray) -> np.ndarray:
    """The fine solve's own L1 error from its self-convergence, per quantity.

    With ``d_half`` = L1(fine - half) and ``d_quarter`` = L1(half - quarter), the ratio
    ``r = d_half / d_quarter = 2**-p`` gives the observed order ``p``; if the differences keep
    shrinking by ``r`` the fine solve's error is their remaining sum,
    ``d_half (r + r**2 + ...) = d_half r / (1 - r)``. At ``r >= 1`` (no convergence seen) it is
    infinite.
    """
    r = np.asarray(d_half, dtype=float) / np.asarray(d_quarter, dtype=float)
    with np.errstate(divide="ignore"):
        return np.where(r < 1.0, d_half * r / (1.0 - r), np.inf)


def write(name: str, cells: int, limiter: str, out: Path = OUT) -> dict[str, np.ndarray]:
    """Compute the reference and its checks on half and a quarter of the cells, write ``<name>.npz``.

    Stored beside the solution: ``l1_half`` and ``l1_quarter`` (density, velocity, pressure:
    L1 differences fine - half and half - quarter) and ``l1_own``, the fine solve's error
    estimated from them (:func:`own_error`).
    """
    fine = compute(name, cells, limiter)
    half = compute(name, cells // 2, limiter)
    quarter = compute(name, cells // 4, limiter)
    return save(name, fine, half, quarter, limiter, out)


def save(
    name: str,
    fine: FiniteVolumeSolution,
    half: FiniteVolumeSolution,
    quarter: FiniteVolumeSolution,
    limiter: str,
    out: Path = OUT,
) -> dict[str, np.ndarray]:
    """Write ``<name>.npz`` from the three solves :func:`write` makes (on ``n``, ``n/2``, ``n/4`` cells)."""
    cells = fine.x.size
    if half.x.size * 2 != cells or quarter.x.size * 4 != cells:
        raise ValueError(
            f"the solves have {cells}, {half.x.size} and {quarter.x.size} cells, not n, n/2, n/4"
        )
    fields = ("density", "velocity", "pressure")
    d_half = np.array([l1_difference(fine, half)[q] for q in fields])
    d_quarter = np.array([l1_difference(half, quarter)[q] for q in fields])
    own = own_error(d_half, d_quarter)
    out.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(
        out / f"{name}.npz",
        x=fine.x.astype(np.float32),  # 6e-8 in [0, 1] or 5e-7 in [-5, 5]: far below a cell
        time=np.array([fine.t]),
        density=fine.density[None].astype(np.float32),
        velocity=fine.velocity[None].astype(np.float32),
        pressure=fine.pressure[None].astype(np.float32),
        l1_half=d_half,
        l1_quarter=d_quarter,
        l1_own=own,
        cells=np.array(cells),
        limiter=np.array(limiter),
    )
    return {"half": d_half, "quarter": d_quarter, "own": own}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "names", nargs="*", default=list(CELLS), help="references to compute (all by default)"
    )
    parser.add_argument("--cells", type=int, default=None, help="cells (default: CELLS of each)")
    parser.add_argument(
        "--limiter", choices=sorted(LIMITERS), default=None, help="slope limiter (default: LIMITER of each)"
    )
    parser.add_argument(
        "--out", type=Path, default=OUT, help="folder of the .npz files (default: the package data)"
    )
    args = parser.parse_args(argv)
    for name in args.names:
        cells = args.cells or CELLS[name]
        limiter = args.limiter or LIMITER[name]
        start = time.process_time()
        diff = write(name, cells, limiter, args.out)
        orders = np.log2(diff["quarter"] / diff["half"])
        print(
            f"{name}: {cells} cells, {limiter};"
            f" L1 difference to {cells // 2} cells (density, velocity, pressure):"
            f" {', '.join(f'{v:.3e}' for v in diff['half'])}; {cells // 2} to {cells // 4}:"
            f" {', '.join(f'{v:.3e}' for v in diff['quarter'])}; self-convergence orders"
            f" {', '.join(f'{v:.2f}' for v in orders)}; own error about"
            f" {', '.join(f'{v:.3e}' for v in diff['own'])} ({time.process_time() - start:.0f} s CPU)",
            flush=True,
        )


if __name__ == "__main__":
    main()
