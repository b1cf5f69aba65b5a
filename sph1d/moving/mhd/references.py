"""The reference solutions of the MHD shock tubes, and the script that regenerates them.

``python -m sph1d.moving.mhd.references`` recomputes, with the HLLD
finite-volume solver of :mod:`~sph1d.moving.mhd.hlld`, the references the
shock-tube problems of :mod:`~sph1d.moving.mhd.problems` compare with, and
writes them to ``sph1d/moving/mhd/data/<name>.npz``: cell centres ``x``, the
time, and the seven primitive variables (float32). Each is also solved on half
and on a quarter of the cells; the L1 differences fine - half and half - quarter
(``l1_half``, ``l1_quarter``, per variable) give the self-convergence order and,
summing the differences still to come at that rate, the fine solve's own error
``l1_own`` (:func:`sph1d.moving.gas.references.own_error`, the same estimate as
the gas references').

============  ============  ======  =====  =========================
reference     domain        ends    t      cells
============  ============  ======  =====  =========================
brio_wu       [-0.5, 0.5]   copied  0.1    ``CELLS["brio_wu"]``
ryu_jones_1a  [0, 1]        copied  0.08   ``CELLS["ryu_jones_1a"]``
ryu_jones_2a  [0, 1]        copied  0.2    ``CELLS["ryu_jones_2a"]``
============  ============  ======  =====  =========================
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from ..gas.references import own_error
from .hlld import PRIMITIVE, MhdSolution, solve
from .problems import REFERENCE_FIELDS, BrioWu, ReferenceRiemann, RyuJones1a, RyuJones2a

CELLS = {"brio_wu": 4096, "ryu_jones_1a": 8192, "ryu_jones_2a": 4096}
PROBLEMS: dict[str, type[ReferenceRiemann]] = {
    "brio_wu": BrioWu,
    "ryu_jones_1a": RyuJones1a,
    "ryu_jones_2a": RyuJones2a,
}
OUT = Path(__file__).resolve().parent / "data"


def compute(name: str, cells: int) -> MhdSolution:
    """The finite-volume solution of one reference problem on ``cells`` cells."""
    if name not in PROBLEMS:
        raise ValueError(f"unknown reference {name!r}; known: {', '.join(CELLS)}")
    prob = PROBLEMS[name]()
    lo, hi = prob.EXTENT

    def initial(x: np.ndarray) -> np.ndarray:
        s = prob.state(x, lo, hi)
        return np.array([getattr(s, k) for k in REFERENCE_FIELDS])

    return solve(initial, lo, hi, cells, prob.TIME, prob.BX, prob.GAMMA)


def l1_difference(fine: MhdSolution, coarse: MhdSolution) -> np.ndarray:
    """``integral |q_fine - q_coarse| dx`` per primitive variable, the fine averaged on the coarse cells."""
    k = fine.x.size // coarse.x.size
    dx = coarse.x[1] - coarse.x[0]
    f = fine.w.reshape(len(PRIMITIVE), -1, k).mean(axis=2)
    out: np.ndarray = np.sum(np.abs(f - coarse.w), axis=1) * dx
    return out


def write(name: str, cells: int, out: Path = OUT) -> dict[str, np.ndarray]:
    """Compute the reference and its checks on half and a quarter of the cells, write ``<name>.npz``."""
    fine, half, quarter = (compute(name, cells // k) for k in (1, 2, 4))
    d_half, d_quarter = l1_difference(fine, half), l1_difference(half, quarter)
    with np.errstate(invalid="ignore"):
        own = np.where(d_half == 0.0, 0.0, own_error(d_half, d_quarter))  # v_z, B_z = 0 all along
    out.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(
        out / f"{name}.npz",
        x=fine.x.astype(np.float32),
        time=np.array([fine.t]),
        **{k: fine.w[i].astype(np.float32) for i, k in enumerate(REFERENCE_FIELDS)},
        l1_half=d_half,
        l1_quarter=d_quarter,
        l1_own=own,
        cells=np.array(cells),
    )
    return {"half": d_half, "quarter": d_quarter, "own": own}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "names", nargs="*", default=list(CELLS), help="references to compute (all by default)"
    )
    parser.add_argument("--cells", type=int, default=None, help="cells (default: CELLS of each)")
    args = parser.parse_args(argv)
    for name in args.names:
        cells = args.cells or CELLS[name]
        start = time.process_time()
        diff = write(name, cells)
        with np.errstate(invalid="ignore", divide="ignore"):
            orders = np.log2(diff["quarter"] / diff["half"])

        def show(a: np.ndarray) -> str:
            return ", ".join(f"{k} {v:.3e}" for k, v in zip(PRIMITIVE, a, strict=True))

        print(
            f"{name}: {cells} cells; L1 difference to {cells // 2} cells: {show(diff['half'])};"
            f" {cells // 2} to {cells // 4}: {show(diff['quarter'])}; orders"
            f" {', '.join(f'{v:.2f}' for v in orders)}; own error about {show(diff['own'])}"
            f" ({time.process_time() - start:.0f} s CPU)"
        )


if __name__ == "__main__":
    main()
