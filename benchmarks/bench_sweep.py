"""A sweep on a LocalCluster of 2 worker processes against the serial loop; the default against --workers 0.

The runs: the worked sweep of docs/sweeps.md (four Laplacian operators x two
sets of ghost rules x four particle counts on the reference channel flow, 32
runs) with the rk4 integrator to t* = 8 (so that the runs, not the set-up,
take the time: 50 to 60 000 steps each). Three timings, in this process:

* serial loop: ``sph1d.run`` of each validated case, one after another (what a
  user's own ``for`` loop does, and the baseline);
* ``sph1d.sweep.sweep(..., workers=0)``: the same through the sweep (validation
  with set-up, store writes, the combined Dataset), in this process;
* ``sph1d.sweep.sweep(..., workers=2)``: a LocalCluster of two processes, one
  thread each, started and closed inside the timing, into a fresh store;
* ``sph1d.sweep.sweep(...)`` with the default workers: this process until the
  runs timed say that workers pay (:func:`sph1d.sweep.cluster_pays`), then a
  LocalCluster of one worker per core.

Then the worked sweep as the docs give it (exponential, runs of milliseconds)
from the command line, each as a fresh process into a fresh store, interleaved,
best of 3: ``sph1d sweep`` with default options against ``--workers 0``. Target:
the default within 1.2 x ``--workers 0``. ``--example`` runs only that (best of 5).

The speed-up is serial loop / 2 workers. On 2 cores it cannot exceed 2; what it
falls short by is the cluster's start (two Python processes importing
distributed, then sph1d, xarray and scipy on their first task), the validation
the sweep does before any run (each case set up once more), writing each run to
the store, and whatever else shares the cores (the load average is printed).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import _common

SPEC = _common.ROOT / "docs" / "examples" / "channel_sweep.toml"
#: rk4 to t* = 8: runs long enough (20 s in all) that the cluster's start-up is not all that is timed
T_STAR = [1.0, 8.0]
#: the default's wall time within this factor of --workers 0's on the docs' example
TARGET = 1.2


def cli_wall(args: list[str], tmp: str) -> float:
    """Wall time of ``python -m sph1d sweep SPEC -o OUT -q ARGS`` in a fresh process and store."""
    out = Path(tempfile.mkdtemp(dir=tmp)) / "o.nc"
    cmd = [sys.executable, "-m", "sph1d", "sweep", str(SPEC), "-o", str(out), "-q", *args]
    t0 = time.perf_counter()
    # in the temporary folder: python -m puts the working folder first on sys.path
    done = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=tmp)
    elapsed = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stderr}")
    return elapsed


def default_against_serial(repeats: int) -> tuple[float, float]:
    """Best wall times of the docs' example with default options and with --workers 0."""
    best = {"default": float("inf"), "zero": float("inf")}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeats):
            best["zero"] = min(best["zero"], cli_wall(["--workers", "0"], tmp))
            best["default"] = min(best["default"], cli_wall([], tmp))
    return best["default"], best["zero"]


def spec_text(quick: bool) -> str:
    """The worked sweep's spec with rk4 to t* = 8 (and, with --quick, two particle counts)."""
    text = SPEC.read_text(encoding="utf-8")
    text = text.replace(
        '"integrator.name" = "exponential"', f'"integrator.name" = "rk4"\n"output.t_star" = {T_STAR}'
    )
    if quick:
        text = text.replace('"domain.particles" = [25, 50, 100, 200]', '"domain.particles" = [25, 50]')
    return text


def example_only(repeats: int) -> None:
    """``--example``: only the docs' example, default options against --workers 0 (a minute, not ten)."""
    t_default, t_zero = default_against_serial(repeats)
    ratio = t_default / t_zero
    text = (
        "The worked sweep as the docs give it (exponential, 32 runs of milliseconds), `sph1d sweep` as"
        f" fresh processes into fresh stores, interleaved, best of {repeats}:\n\n"
        + _common.table(
            ["how", "wall time [s]", "ratio to --workers 0"],
            [
                ["sph1d sweep ... --workers 0", f"{t_zero:.2f}", "1.00"],
                ["sph1d sweep ... (default options)", f"{t_default:.2f}", f"{ratio:.2f}"],
            ],
        )
        + f"\n\nDefault / --workers 0: **{ratio:.2f}** (target <= {TARGET})."
    )
    results = {"cli_default_s": t_default, "cli_workers0_s": t_zero, "cli_ratio": ratio}
    _common.emit("bench_sweep", "Sweeps: the default against --workers 0", text, results, write_docs=False)


def main() -> None:
    p = _common.parser(__doc__.splitlines()[0])
    p.add_argument(
        "--example", action="store_true", help="only the docs' example: default against --workers 0"
    )
    args = p.parse_args()
    if args.example:
        example_only(2 if args.quick else 5)
        return
    import sph1d
    from sph1d.sweep import expand, parse_spec, sweep

    with tempfile.TemporaryDirectory() as tmp:
        spec_path = Path(tmp) / "bench_sweep.toml"
        spec_path.write_text(spec_text(args.quick), encoding="utf-8")
        spec = parse_spec(spec_path.read_text(encoding="utf-8"), str(spec_path))
        _, runs = expand(spec)
        sph1d.run(runs[0].case)  # warm this process (imports, first calls) as the workers are not

        t0 = time.perf_counter()
        serial = [sph1d.run(r.case) for r in runs]
        t_serial = time.perf_counter() - t0

        t0 = time.perf_counter()
        in_process = sweep(spec, Path(tmp) / "zero.nc", workers=0)
        t_zero = time.perf_counter() - t0

        t0 = time.perf_counter()
        two = sweep(spec, Path(tmp) / "two.nc", workers=2)
        t_two = time.perf_counter() - t0

        notes: list[str] = []
        t0 = time.perf_counter()
        default = sweep(spec, Path(tmp) / "default.nc", note=notes.append)
        t_default = time.perf_counter() - t0

    t_cli_default, t_cli_zero = default_against_serial(2 if args.quick else 3)
    ratio = t_cli_default / t_cli_zero

    for ds in (in_process, two, default):
        assert int(ds.attrs["sph1d_runs_failed"]) == 0, ds["message"].values
    # the same numbers whichever way the runs went
    last = [float(ds.sph1d.norms()["linf"].values[-1]) for ds in serial]
    assert all(
        abs(a - b) <= 1e-13 * abs(a) for a, b in zip(last, two.linf.isel(time=-1).values.ravel(), strict=True)
    )

    speedup = t_serial / t_two
    rows = [
        ["serial loop (sph1d.run of each case)", f"{t_serial:.2f}", "1.00"],
        ["sweep, workers=0 (this process)", f"{t_zero:.2f}", f"{t_serial / t_zero:.2f}"],
        ["sweep, workers=2 (LocalCluster, started in the timing)", f"{t_two:.2f}", f"{speedup:.2f}"],
        [
            "sweep, default workers (here until workers pay)",
            f"{t_default:.2f}",
            f"{t_serial / t_default:.2f}",
        ],
    ]
    went = "; ".join(notes) if notes else "every run in this process"
    text = (
        f"{len(runs)} runs of the worked sweep (docs/examples/channel_sweep.toml) with rk4 to t* = 8.\n\n"
        + _common.table(["how", "wall time [s]", "speed-up over the serial loop"], rows)
        + f"\n\nSpeed-up with 2 workers on these cores: **{speedup:.2f}**. The default: {went}."
        + "\n\nThe worked sweep as the docs give it (exponential, 32 runs of milliseconds), `sph1d sweep` as"
        " fresh processes, best of 3:\n\n"
        + _common.table(
            ["how", "wall time [s]", "ratio to --workers 0"],
            [
                ["sph1d sweep ... --workers 0", f"{t_cli_zero:.2f}", "1.00"],
                ["sph1d sweep ... (default options)", f"{t_cli_default:.2f}", f"{ratio:.2f}"],
            ],
        )
        + f"\n\nDefault / --workers 0: **{ratio:.2f}** (target <= {TARGET})."
    )
    results = {
        "runs": len(runs),
        "serial_s": t_serial,
        "workers0_s": t_zero,
        "workers2_s": t_two,
        "default_s": t_default,
        "default_notes": notes,
        "speedup": speedup,
        "cli_default_s": t_cli_default,
        "cli_workers0_s": t_cli_zero,
        "cli_ratio": ratio,
    }
    _common.emit("bench_sweep", "Sweeps on dask.distributed", text, results, write_docs=False)


if __name__ == "__main__":
    main()
