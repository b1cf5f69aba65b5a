"""Parameter sweeps: the spec, the store, dask.distributed (a LocalCluster and a cluster of
`dask scheduler` / `dask worker` processes), interruption and resumption, the combined Dataset,
and bad specs.

Each case is tiny (10 to 40 fixed particles, two output times; a 16- and 32-particle gas run),
so a run takes milliseconds and a test's time is the cluster's start.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import sph1d
from sph1d import cli
from sph1d.casefile import parse_case
from sph1d.sweep import Store, expand, key_of, parse_spec
from sph1d.sweep.combine import is_sweep

BAD = "373.15 + 0*sqrt((t-10)*(t-20))"  # finite at t = 0 and at the outputs, NaN in between
HEAT = f"""\
case = "heat_dirichlet"
[sweep]
"laplacian.name" = ["brookshaw", "morris"]
"boundary.bottom.value" = [373.15, "{BAD}"]
[set]
"domain.particles" = 10
"integrator.name" = "rk4"
"output.t_star" = [0.05, 0.1]
"""


def _cli(argv, capsys):
    code = cli.main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def _write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def _files(store: Path, suffix: str) -> dict[str, tuple[int, int]]:
    """The store's files ending in ``suffix``, with (inode, mtime_ns): a rewrite changes them."""
    return {
        p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in store.iterdir() if p.name.endswith(suffix)
    }


# -- the spec --------------------------------------------------------------------------------------


def test_spec_points_are_the_product_with_zips_varied_together():
    spec = parse_spec(
        """
        case = "heat_neumann"
        [sweep]
        "laplacian.name" = ["brookshaw", "morris"]
        [zip.res]
        "domain.particles" = [10, 20, 40]
        "domain.smoothing_ratio" = [1.2, 1.3, 1.4]
        [set]
        "output.t_star" = [0.05]
        """,
        "spec.toml",
    )
    assert spec.shape == (2, 3) and [a.name for a in spec.axes] == ["laplacian_name", "res"]
    points = list(spec.points())
    assert [i for i, _ in points] == [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]  # last fastest
    assert points[4][1] == {
        "output.t_star": [0.05],
        "laplacian.name": "morris",
        "domain.particles": 20,
        "domain.smoothing_ratio": 1.3,
    }
    assert spec.describe((1, 2)) == 'laplacian.name="morris", domain.particles=40, domain.smoothing_ratio=1.4'
    assert spec.axes[1].index_labels() == ["10 / 1.2", "20 / 1.3", "40 / 1.4"]
    base, runs = expand(spec)
    assert runs[4].case.particles == 20 and runs[4].document["laplacian"]["name"] == "morris"
    assert len({r.key for r in runs}) == 6
    assert "laplacian" in base.document() and base.particles == sph1d.load_case("heat_neumann").particles


def test_store_keys_follow_the_resolved_case():
    doc = sph1d.load_case("channel_flow").document()
    assert key_of(doc) == key_of(parse_case(sph1d.casefile.dumps(doc), "again"))  # as a result keeps it
    other = sph1d.load_case("channel_flow", ["domain.particles=26"]).document()
    assert key_of(other) != key_of(doc)
    # the same case reached by another spelling (a value equal to the file's) is the same run
    same = sph1d.load_case("channel_flow", ["kernel.name='cubic'"]).document()
    assert key_of(same) == key_of(doc)


# -- a LocalCluster --------------------------------------------------------------------------------


def test_a_sweep_on_a_local_cluster_marks_its_failed_runs(tmp_path, capsys):
    spec = _write(tmp_path / "heat.toml", HEAT)
    out = tmp_path / "heat.nc"
    code, text, err = _cli(["sweep", spec, "-o", out, "--workers", "2"], capsys)
    assert code == 1, err  # two runs failed; the others are in the result all the same
    assert "2 of 4 runs failed" in err and "Traceback" not in err
    assert "4 runs (0 from the store, 2 computed, 2 failed)" in text
    ds = sph1d.open_result(out)
    assert is_sweep(ds) and ds.attrs["sph1d_sweep"] == HEAT and ds.attrs["Conventions"].startswith("CF-")
    assert ds["status"].dims == ("laplacian_name", "boundary_bottom_value")
    assert ds["laplacian_name"].values.tolist() == ["brookshaw", "morris"]
    assert ds["boundary_bottom_value"].values.tolist() == ["373.15", f'"{BAD}"']  # mixed: TOML labels
    assert ds["boundary_bottom_value"].attrs["sph1d_key"] == "boundary.bottom.value"
    np.testing.assert_array_equal(ds["status"].values, [[0, 1], [0, 1]])
    assert all("not finite" in m for m in ds["message"].values[:, 1]) and not any(ds["message"].values[:, 0])
    # the resolved base case is the spec's case with its [set]
    base = parse_case(ds.attrs["sph1d_case"], "attr")
    assert base["domain"]["particles"] == 10 and base["integrator"]["name"] == "rk4"
    # each complete run's norms and field are those of the same run in this process; NaN where failed
    for lap in ("brookshaw", "morris"):
        one = sph1d.run("heat_dirichlet", {**parse_spec(HEAT, "s").fixed, "laplacian.name": lap})
        cell = ds.sel(laplacian_name=lap, boundary_bottom_value="373.15")
        for name in ("linf", "l2"):
            np.testing.assert_allclose(cell[name].values, one.sph1d.norms()[name].values, rtol=1e-13)
        np.testing.assert_allclose(cell["temperature"].values, one["temperature"].values, rtol=1e-13)
        bad = ds.sel(laplacian_name=lap).isel(boundary_bottom_value=1)
        assert np.isnan(bad["linf"].values).all() and np.isnan(bad["temperature"].values).all()
    assert ds["temperature"].dims == ("laplacian_name", "boundary_bottom_value", "time", "particle")
    store = tmp_path / "heat.store"  # the default store, beside OUT.nc
    complete, failed = _files(store, ".nc"), _files(store, ".failed.txt")
    assert len(complete) == 2 and len(failed) == 2
    assert sorted(complete) == sorted(f"{k}.nc" for k in ds["run_key"].values[:, 0])
    # the same command again: the complete runs are read back, untouched; the failed ones rerun
    code, text, err = _cli(["sweep", spec, "-o", out, "--workers", "0"], capsys)
    assert code == 1 and "4 runs: 2 complete in the store, 2 to compute" in err
    assert "4 runs (2 from the store, 0 computed, 2 failed)" in text
    assert _files(store, ".nc") == complete
    assert all(failed[name] != again for name, again in _files(store, ".failed.txt").items())


def test_a_convergence_study_is_a_sweep_over_particles(tmp_path, capsys):
    store = tmp_path / "runs"
    argv = ["convergence", "heat_neumann", "--particles", "10,20,40", "--set", "output.t_star=[0.05]"]
    code, first, _ = _cli([*argv, "--store", store, "-q"], capsys)
    assert code == 0 and "fitted order" in first
    kept = _files(store, ".nc")
    assert len(kept) == 3
    # in this process, from the same store: nothing recomputed, the same table
    code, again, _ = _cli([*argv, "--store", store, "-q"], capsys)
    assert code == 0 and _files(store, ".nc") == kept
    table = [line for line in first.splitlines() if "resolutions in" not in line]
    assert table == [line for line in again.splitlines() if "resolutions in" not in line]
    # the observed order as one xarray expression on a sweep over domain.particles (docs/sweeps.md)
    spec = _write(
        tmp_path / "conv.toml",
        'case = "heat_neumann"\n[sweep]\n"domain.particles" = [10, 20, 40]\n'
        '[set]\n"output.t_star" = [0.05]\n',
    )
    code, _, err = _cli(
        ["sweep", spec, "-o", tmp_path / "conv.nc", "--store", store, "--workers", "0"], capsys
    )
    assert code == 0 and "3 runs: 3 complete in the store, 0 to compute" in err
    ds = sph1d.open_result(tmp_path / "conv.nc")
    d = "domain_particles"
    order = -np.log(ds.linf).diff(d) / np.log(ds[d]).diff(d)
    study = sph1d.convergence.convergence("heat_neumann", [10, 20, 40], {"output.t_star": [0.05]})
    np.testing.assert_allclose(order.values, study["order_linf"].values[1:], rtol=1e-12)
    assert np.all(np.abs(order.values - 2.0) < 0.15)  # second order (heat_neumann: mirror ghosts)


# -- an existing cluster: dask scheduler and two dask workers ----------------------------------------


@pytest.fixture
def cluster(tmp_path):
    """A `dask scheduler` and two `dask worker` processes on 127.0.0.1; its address."""
    with _cluster(tmp_path, 2) as address:
        yield address


@contextlib.contextmanager
def _cluster(tmp_path, workers):
    """A `dask scheduler` with ``workers`` `dask worker` processes on 127.0.0.1; its address."""
    info = tmp_path / "scheduler.json"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--scheduler-file", str(info)],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
        )
    ]  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        while not info.exists() or not info.read_text():
            assert procs[0].poll() is None and time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.1)
        address = json.loads(info.read_text())["address"]
        for _ in range(workers):
            procs.append(
                subprocess.Popen(
                    [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                     "--no-nanny", "--no-dashboard", "--host", "127.0.0.1"],
                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                )
            )  # fmt: skip
        from distributed import Client

        if workers:
            with Client(address, timeout="30s") as client:
                client.wait_for_workers(workers, timeout=60)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_a_sweep_on_an_existing_cluster_of_a_moving_particle_case(tmp_path, capsys, cluster):
    spec = _write(
        tmp_path / "wave.toml",
        'case = "acoustic_wave"\n[sweep]\n"domain.particles" = [16, 32]\n'
        '[set]\n"output.time" = [0.05, 0.1]\n',
    )
    out = tmp_path / "wave.nc"
    code, _, err = _cli(["sweep", spec, "-o", out, "--scheduler", cluster], capsys)
    assert code == 0, err
    ds = sph1d.open_result(out)
    assert ds["status"].values.tolist() == [0, 0]
    # the L1 norms of moving particles, as the run's own
    one = sph1d.run("acoustic_wave", {"domain.particles": 32, "output.time": [0.05, 0.1]})
    np.testing.assert_allclose(
        ds["l1_density"].sel(domain_particles=32).values, one.sph1d.norms()["l1_density"].values, rtol=1e-12
    )
    assert "l1_velocity" in ds and ds.attrs["sph1d_model"] == "gas"


def test_an_unreachable_scheduler_is_an_input_error(tmp_path, capsys):
    spec = _write(tmp_path / "s.toml", 'case = "heat_neumann"\n[sweep]\n"domain.particles" = [10, 20]\n')
    import socket

    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    code, _, err = _cli(
        ["sweep", spec, "-o", tmp_path / "o.nc", "--scheduler", f"tcp://127.0.0.1:{port}"], capsys
    )
    assert code == 2 and err.count("\n") == 1 and "cannot reach a dask scheduler" in err
    assert not (tmp_path / "o.nc").exists()


def test_a_scheduler_without_workers_is_refused_after_a_stated_wait(tmp_path, capsys, monkeypatch):
    # the sweep waited silently for ever: the tasks were taken and never run
    from sph1d.sweep import engine

    monkeypatch.setattr(engine, "WORKER_WAIT_SECONDS", 1.0)
    spec = _write(tmp_path / "s.toml", 'case = "heat_neumann"\n[sweep]\n"domain.particles" = [10, 20]\n')
    with _cluster(tmp_path, 0) as address:
        code, _, err = _cli(["sweep", spec, "-o", tmp_path / "o.nc", "--scheduler", address], capsys)
    last = err.strip().splitlines()[-1]  # after the sweep's progress lines, one line of error
    assert code == 2 and "Traceback" not in err and last.startswith("sph1d: error: --scheduler"), err
    assert "has no workers (none joined within 1 s); start some with 'dask worker" in last
    assert "waiting up to 1 s" in err
    assert not (tmp_path / "o.nc").exists()


@contextlib.contextmanager
def _listener(greeting: bytes | None):
    """A TCP service on 127.0.0.1 that accepts, then says ``greeting`` (None: nothing, b"": hangs up)."""
    import socket
    import threading

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()
    held = []

    def serve():
        with contextlib.suppress(OSError):
            conn, _ = server.accept()
            if greeting == b"":
                conn.close()
                return
            held.append(conn)
            if greeting is not None:
                conn.sendall(greeting)

    threading.Thread(target=serve, daemon=True).start()
    try:
        yield server.getsockname()[1]
    finally:
        for conn in held:
            conn.close()
        server.close()


@pytest.mark.parametrize(
    ("greeting", "message"),
    [
        (None, "said nothing within 0.5 s of connecting"),  # a silent listener: hung past 120 s
        (b"SSH-2.0-OpenSSH_9.6\r\n", "greets with b'SSH-2.0-', not a dask handshake"),  # 7.21 EiB
        (b"", "closed the connection without a greeting"),
    ],
)
def test_a_service_that_is_not_a_dask_scheduler_is_refused_in_one_line(
    tmp_path, capsys, monkeypatch, greeting, message
):
    from sph1d.sweep import engine

    monkeypatch.setattr(engine, "GREETING_SECONDS", 0.5)
    spec = _write(tmp_path / "s.toml", 'case = "heat_neumann"\n[sweep]\n"domain.particles" = [10, 20]\n')
    with _listener(greeting) as port:
        code, _, err = _cli(
            ["sweep", spec, "-o", tmp_path / "o.nc", "--scheduler", f"tcp://127.0.0.1:{port}"], capsys
        )
    assert code == 2 and err.count("\n") == 1, err
    assert message in err and "not a dask scheduler" in err
    assert not (tmp_path / "o.nc").exists()


def test_a_host_name_the_resolver_cannot_encode_is_refused_in_one_line(tmp_path, capsys):
    spec = _write(tmp_path / "s.toml", 'case = "heat_neumann"\n[sweep]\n"domain.particles" = [10, 20]\n')
    code, _, err = _cli(
        ["sweep", spec, "-o", tmp_path / "o.nc", "--scheduler", f"tcp://{'a' * 300}:8786"], capsys
    )
    assert code == 2 and err.count("\n") == 1 and "not a host name" in err, err


# -- interrupted, then resumed ------------------------------------------------------------------------


@pytest.mark.parametrize(("sig", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_sweep_repeats_no_completed_run(tmp_path, sig, status):
    spec = _write(
        tmp_path / "slow.toml",
        'case = "channel_flow"\n[sweep]\n"domain.particles" = [10, 12, 14, 16, 18, 20]\n'
        '[set]\n"output.t_star" = [0.5, 2.0]\n"integrator.dt_factor" = 0.02\n',
    )
    out, store = tmp_path / "slow.nc", tmp_path / "slow.store"
    argv = [sys.executable, "-m", "sph1d", "sweep", str(spec), "-o", str(out), "--workers", "2"]
    proc = subprocess.Popen(argv, stderr=subprocess.PIPE, text=True)
    assert proc.stderr is not None
    lines = []
    for line in proc.stderr:  # wait for the first run to finish
        lines.append(line)
        if line.strip().startswith("done"):
            break
    proc.send_signal(sig)  # SIGTERM: what a batch scheduler or `timeout` sends
    stop = time.monotonic()
    _, err = proc.communicate(timeout=60)
    assert time.monotonic() - stop < 30, "the interrupted sweep took too long to stop"
    assert proc.returncode == status, "".join(lines) + err
    assert f"sweep interrupted by {signal.Signals(sig).name}" in err and "run the same command again" in err
    assert "Traceback" not in err
    assert not out.exists()
    kept = _files(store, ".nc")
    assert 1 <= len(kept) < 6, kept
    # again (in this process: what is reused is the store's business, not the engine's)
    again = subprocess.run([*argv[:-1], "0"], capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr
    assert f"6 runs: {len(kept)} complete in the store, {6 - len(kept)} to compute" in again.stderr
    assert f"({len(kept)} from the store, {6 - len(kept)} computed, 0 failed)" in again.stdout
    after = _files(store, ".nc")
    assert len(after) == 6 and all(after[name] == kept[name] for name in kept)  # none rewritten
    assert sph1d.open_result(out)["status"].values.tolist() == [0] * 6


# -- bad specs: one line, exit 2, nothing run ------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('case = "channel_flow"\n[sweep]\n"domian.particles" = [10, 20]\n',
         'run 1 of 2 (domian.particles=10): bundled:channel_flow: top level: unknown key \'domian\''),
        ('case = "channel_flow"\n[sweep]\n"kernel.name" = ["cubic", "cubik"]\n',
         "run 2 of 2 (kernel.name=\"cubik\")"),
        ('case = "channel_flow"\n[sweep]\n"domain.particles" = []\n', "an empty list"),
        ('case = "channel_flow"\n[zip.k]\n"kernel.name" = ["cubic", "quintic"]\n'
         '"domain.smoothing_ratio" = [1.2]\n',
         '[zip.k]: the lists of a zip must have one length; "kernel.name" has 2,'
         ' "domain.smoothing_ratio" has 1'),
        ('case = "channel_flow"\n[sweep\n', "not a valid TOML sweep spec"),
        ('case = "channel_flow"\n[sweep]\ndomain.particles = [10, 20]\n', "write each dotted key in quotes"),
        ('case = "channel_flow"\n[sweep]\n"domain.particles" = 10\n', "expected a list of values"),
        ('case = "channel_flow"\n[sweep]\n"domain.particles" = [10, 10]\n', "the value 10 is repeated"),
        ('case = "channel_flow"\nsweeps = 1\n', "unknown key 'sweeps'"),
        ('case = "no_such_case"\n', "the base case ([set] applied): unknown case 'no_such_case'"),
        ('case = "channel_flow"\n[sweep]\n"domain.particles" = [10]\n[set]\n"domain.particles" = 20\n',
         "a key is varied or set in one place only"),
        ('case = "channel_flow"\n[sweep]\n"integrator.dt" = [1e-4, 1.0]\n', "run 2 of 2 (integrator.dt=1.0)"),
    ],
)  # fmt: skip
def test_a_bad_spec_is_one_line_and_runs_nothing(tmp_path, capsys, text, message):
    spec = _write(tmp_path / "bad.toml", text)
    code, out, err = _cli(["sweep", spec, "-o", tmp_path / "o.nc", "--workers", "0"], capsys)
    assert code == 2 and out == ""
    assert err.startswith("sph1d: error: ") and err.count("\n") == 1, err
    assert message in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]  # no result, no store


def test_bad_arguments_of_the_sweep_command(tmp_path, capsys):
    spec = _write(tmp_path / "s.toml", 'case = "heat_neumann"\n[sweep]\n"domain.particles" = [10, 20]\n')
    for argv, message in (
        (["sweep", tmp_path / "none.toml", "-o", tmp_path / "o.nc"], "does not exist"),
        (["sweep", tmp_path, "-o", tmp_path / "o.nc"], "is a directory"),
        (["sweep", spec, "-o", tmp_path / "o.nc", "--workers", "-1"], "whole number of worker processes"),
        (["sweep", spec, "-o", tmp_path / "o.nc", "--workers", "2", "--scheduler", "tcp://x:1"], "give one"),
        (["sweep", spec, "-o", spec], "which this command reads"),
        (["sweep", spec, "-o", tmp_path / "o.nc", "--store", spec], "not a directory"),
    ):
        with pytest.raises(SystemExit) as exc:  # argparse's own errors exit through SystemExit(2)
            raise SystemExit(cli.main([str(a) for a in argv]))
        err = capsys.readouterr().err
        assert exc.value.code == 2 and err.count("\n") == 1 and message in err, (argv, err)
    assert not (tmp_path / "o.nc").exists()


def test_a_sweep_result_is_not_a_run(tmp_path, capsys):
    spec = _write(tmp_path / "s.toml", 'case = "heat_neumann"\n[sweep]\n"domain.particles" = [10, 20]\n'
                  '[set]\n"output.t_star" = [0.05]\n')  # fmt: skip
    out = tmp_path / "s.nc"
    assert _cli(["sweep", spec, "-o", out, "--workers", "0", "-q"], capsys)[0] == 0
    code, text, _ = _cli(["info", out], capsys)
    assert code == 0 and "a sweep of 2 runs, 2 complete, 0 failed" in text
    assert "domain_particles (domain.particles): 10, 20" in text
    code, _, err = _cli(["run", out], capsys)
    assert code == 2 and "is a sweep, not a run" in err
    code, _, err = _cli(["plot", out], capsys)
    assert code == 2 and "is a sweep" in err
    # a run of the store is an ordinary result
    ds = sph1d.open_result(out)
    run = sph1d.open_result(Store(tmp_path / "s.store").path(str(ds["run_key"].values[1])))
    assert run.attrs["sph1d_status"] == "complete" and run.sizes["particle"] == 20


def test_a_warning_of_the_case_is_said_once_per_command(tmp_path, capsys):
    """Each run's case is read when the sweep is validated and again when it runs: the warning about
    the case file's parameter the [set] integrator drops was printed twice."""
    spec = _write(
        tmp_path / "w.toml",
        'case = "channel_flow"\n[sweep]\n"domain.particles" = [10, 12]\n'
        '[set]\n"integrator.name" = "exponential"\n',
    )
    assert cli.main(["sweep", str(spec), "-o", str(tmp_path / "w.nc"), "--workers", "0"]) == 0
    err = capsys.readouterr().err
    assert err.count("sph1d: warning: dropped the case file's integrator.dt_factor") == 1, err


# -- a store that could not keep a run: refused before any run is computed ----------------------

SMALL_SWEEP = """\
case = "channel_flow"
[sweep]
"domain.particles" = [10, 12]
[set]
"output.t_star" = [0.5]
"integrator.name" = "exponential"
"""


@pytest.fixture
def computed(monkeypatch):
    """The runs computed in this process (a refusal must come before the first)."""
    from sph1d.sweep import engine

    seen = []
    original = engine._serial

    def counting(pending, store):
        seen.extend(r.key for r in pending)
        return original(pending, store)

    monkeypatch.setattr(engine, "_serial", counting)
    return seen


def _refused(tmp_path, capsys, store, message, computed):
    spec = _write(tmp_path / "s.toml", SMALL_SWEEP)
    code, out, err = _cli(
        ["sweep", spec, "-o", tmp_path / "X.nc", "--store", store, "--workers", "0", "-q"], capsys
    )
    lines = [line for line in err.splitlines() if not line.startswith("sph1d: warning:")]
    assert code == 2 and out == "" and len(lines) == 1 and lines[0].startswith("sph1d: error: "), err
    assert message in lines[0], err
    assert computed == [] and not (tmp_path / "X.nc").exists()


def test_the_output_as_store_and_an_empty_store_name_are_refused(tmp_path, capsys, computed):
    # before: every run computed, then a failure; and "" used the current folder
    _refused(tmp_path, capsys, tmp_path / "X.nc", "is the output file", computed)
    _refused(tmp_path, capsys, "", "store '': a store is a folder name", computed)
    with pytest.raises(sph1d.errors.ResultError, match="a store is a folder name"):
        Store("")


def test_a_store_that_is_a_link_to_nothing_is_refused(tmp_path, capsys, computed):
    (tmp_path / "dangling").symlink_to(tmp_path / "no" / "such" / "folder")
    _refused(tmp_path, capsys, tmp_path / "dangling", "is a link to nothing", computed)


def test_an_unwritable_store_is_refused_before_computing(tmp_path, capsys, computed, monkeypatch):
    # os.access stands in for a read-only folder (the tests may run as root, who writes anyway)
    store = tmp_path / "ro"
    store.mkdir()
    real = os.access
    monkeypatch.setattr(
        os, "access", lambda p, mode, **kw: False if Path(p) == store else real(p, mode, **kw)
    )
    _refused(tmp_path, capsys, store, "is not writable, and 2 run(s) are to be computed", computed)


def _entry_of_first_run(tmp_path) -> tuple[Path, Path]:
    store = tmp_path / "s.store"
    spec = parse_spec(SMALL_SWEEP, "s.toml")
    _, runs = expand(spec)
    return store, store / f"{runs[0].key}.nc"


@pytest.mark.parametrize("kind", ["a directory", "a FIFO", "a device", "a link to nothing", "a link loop"])
def test_a_store_entry_that_is_not_a_regular_file_is_refused_before_computing(
    tmp_path, capsys, computed, kind
):
    # before: the run was computed, then the sweep exited 2 and threw it away, on every rerun
    store, entry = _entry_of_first_run(tmp_path)
    store.mkdir()
    if kind == "a directory":
        entry.mkdir()
    elif kind == "a FIFO":
        os.mkfifo(entry)
    elif kind == "a device":
        entry.symlink_to("/dev/null")
    elif kind == "a link to nothing":
        entry.symlink_to(store / "nowhere.nc")
    else:
        entry.symlink_to(entry.name)
    _refused(tmp_path, capsys, store, f"store entry {str(entry)!r} is {kind}, not a regular file", computed)


def test_a_store_whose_runs_are_all_complete_is_read_even_if_read_only(tmp_path, capsys, monkeypatch):
    spec = _write(tmp_path / "s.toml", SMALL_SWEEP)
    store = tmp_path / "s.store"
    argv = ["sweep", spec, "-o", tmp_path / "X.nc", "--store", store, "--workers", "0", "-q"]
    assert _cli(argv, capsys)[0] == 0
    real = os.access
    monkeypatch.setattr(
        os, "access", lambda p, mode, **kw: False if Path(p) == store else real(p, mode, **kw)
    )
    code, out, err = _cli(argv, capsys)
    assert code == 0 and "2 from the store, 0 computed" in out, err


def test_a_200000_value_sweep_list_is_refused_quickly(tmp_path, capsys):
    # before: minutes in a quadratic duplicate check, then the run-count refusal
    values = ", ".join(str(v) for v in range(200_000))
    spec = _write(tmp_path / "big.toml", f'case = "channel_flow"\n[sweep]\n"domain.particles" = [{values}]\n')
    start = time.monotonic()
    code, _, err = _cli(["sweep", spec, "-o", tmp_path / "o.nc", "--workers", "0"], capsys)
    assert code == 2 and "200000 values, more runs than the 100000 a sweep may have" in err, err
    assert time.monotonic() - start < 30  # reading the TOML itself takes a second or two
    # and a long list with one repeat is found in linear time
    values = ", ".join(str(v) for v in range(50_000)) + ", 7"
    with pytest.raises(sph1d.errors.CaseError, match="the value 7 is repeated"):
        parse_spec(f'case = "channel_flow"\n[sweep]\n"domain.particles" = [{values}]\n', "big.toml")


def test_the_workers_get_the_largest_runs_first_and_the_result_keeps_the_sweeps_order():
    from types import SimpleNamespace

    from sph1d.sweep.engine import largest_first

    runs = [
        SimpleNamespace(case=SimpleNamespace(particles=n), label=str(k))
        for k, n in enumerate([25, 400, 50, 400])
    ]
    runs.append(SimpleNamespace(case=SimpleNamespace(), label="no count"))
    assert [r.label for r in largest_first(runs)] == ["1", "3", "2", "0", "no count"]


def test_a_local_cluster_never_gets_more_workers_than_there_are_runs(tmp_path, capsys, monkeypatch):
    # --workers 99999999999999999999 on a sweep of two runs asked LocalCluster for that many processes
    from sph1d.sweep import engine

    asked = []

    def connect(workers, scheduler):
        asked.append(workers)
        raise engine.SweepError("no cluster in this test")

    monkeypatch.setattr(engine, "connect", connect)
    spec = _write(tmp_path / "s.toml", 'case = "heat_neumann"\n[sweep]\n"domain.particles" = [10, 20]\n')
    code, _, err = _cli(["sweep", spec, "-o", tmp_path / "o.nc", "--workers", "99999999999999999999"], capsys)
    assert code == 2 and "no cluster in this test" in err and asked == [2], (asked, err)


def test_a_convergence_study_with_a_store_it_cannot_create_is_bad_input(capsys):
    # /proc takes no new folders: the store is refused before any run, as a sweep's is (exit 2)
    code, _, err = _cli(
        ["convergence", "heat_dirichlet", "--particles", "16,32", "--store", "/proc/sph1d-store"],
        capsys,
    )
    assert code == 2 and "cannot be created" in err and "study failed" not in err, err
