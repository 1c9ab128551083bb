"""`--scheduler`: batches on a Dask distributed cluster (a LocalCluster on loopback).

One cluster of two single-threaded worker processes serves the whole module. Its scheduler allows
one worker death per task (``allowed-failures = 1``) so that both outcomes of a dying worker, a
successful retry and a ``KilledWorker`` error row, are reached with few worker restarts.
"""

from __future__ import annotations

import os
import socket
import sys
import time
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest

from scalegrasp import cluster as sg_cluster
from scalegrasp.batch import TaskError, run_tasks
from scalegrasp.cli import main
from scalegrasp.cluster import executor_for, scheduler_address
from scalegrasp.errors import ScalegraspError

distributed = pytest.importorskip("distributed")


# ---------------------------------------------------------------- tasks run on the workers


def _slow_square(x: int) -> int:
    """x**2, later for small x (so completion order differs from input order); fails for x < 0."""
    if x < 0:
        raise ValueError(f"negative item {x}")
    time.sleep(0.05 * (5 - x % 5))
    return x * x


def _record_run(arg: tuple[str, int]) -> int:
    """Leave one file per execution in folder ``arg[0]``; return ``arg[1]``."""
    folder, x = arg
    Path(folder, f"ran-{x}-{uuid.uuid4().hex}").touch()
    return x


def _die(arg: tuple[str, int, int, bool]) -> int:
    """Kill this worker process when ``i == victim`` (only the first time when ``once``)."""
    folder, i, victim, once = arg
    Path(folder, f"ran-{i}-{uuid.uuid4().hex}").touch()
    if i == victim:
        marker = Path(folder, "died")
        if not (once and marker.exists()):
            marker.touch()
            os._exit(1)
    time.sleep(0.1)
    return 10 * i


# ---------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def dask_cluster() -> Iterator[object]:
    import cloudpickle
    import dask

    # the workers cannot import this test module: ship its functions by value
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                           host="127.0.0.1", dashboard_address=None)
    try:
        yield cluster
    finally:
        cluster.close()
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


@pytest.fixture
def address(dask_cluster) -> str:
    """The scheduler address, once both workers are up (a previous test may have killed one)."""
    with distributed.Client(dask_cluster.scheduler_address, set_as_default=False) as client:
        client.wait_for_workers(2, timeout=120)
    return dask_cluster.scheduler_address


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# ---------------------------------------------------------------- no cluster needed


def test_no_scheduler_means_the_local_pool():
    with executor_for(None, workers=2) as ex:
        assert ex is None
    import argparse

    with executor_for(argparse.Namespace(scheduler=None), workers=1) as ex:
        assert ex is None


@pytest.mark.parametrize("bad", ["", "  ", "foo://host:1", "tcp://", "tcp://:8786"])
def test_bad_address_is_a_clear_error(bad):
    with pytest.raises(ScalegraspError, match="--scheduler"):
        scheduler_address(bad)


def test_address_normalisation():
    assert scheduler_address(" tcp://10.0.0.1:8786 ") == "tcp://10.0.0.1:8786"
    assert scheduler_address("10.0.0.1:8786") == "10.0.0.1:8786"


def test_bad_workers_rejected():
    for bad in (0, -2, 1.5, True):
        with pytest.raises(ScalegraspError, match="workers"), executor_for(None, workers=bad):
            pass


def test_missing_distributed_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(ScalegraspError, match=r"pip install 'scalegrasp\[cluster\]'"), \
            executor_for("tcp://127.0.0.1:8786", workers=1):
        pass


def test_unreachable_scheduler_exits_2_without_traceback(tiny_synth, tmp_path, monkeypatch,
                                                         capsys):
    monkeypatch.setattr(sg_cluster, "CONNECT_TIMEOUT_S", 1.0)
    addr = f"tcp://127.0.0.1:{_free_port()}"
    out = tmp_path / "out"
    code = main(["analyze", str(tiny_synth), "--out", str(out), "--scheduler", addr])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("error: --scheduler " + addr) and "cannot reach" in err
    assert "Traceback" not in err
    assert not (out / "trials.csv").exists()


def test_probe_reports_paths_a_worker_does_not_share(tmp_path):
    f = tmp_path / "m.csv"
    f.write_text("abc\n")
    (tmp_path / "probe").write_text("x")
    ok = [("file", str(f), "4"), ("dir", str(tmp_path), "probe")]
    assert sg_cluster._probe_on_worker(ok) == []
    bad = [("file", str(f), "5"), ("file", str(tmp_path / "none.csv"), "1"),
           ("dir", str(tmp_path), "other-probe")]
    problems = sg_cluster._probe_on_worker(bad)
    assert len(problems) == 3
    assert "different file" in problems[0] and "not a readable file" in problems[1]
    assert "shared filesystem" in problems[2]


# ---------------------------------------------------------------- on the LocalCluster


def test_run_tasks_on_dask_keeps_input_order_and_isolates_failures(address):
    items = [0, 1, 2, 3, 4, -1, 5, 6, 7, 8, 9]
    with executor_for(address, workers=1) as ex:
        assert ex is not None
        out = run_tasks(_slow_square, items, executor=ex, progress=False)
    assert len(out) == len(items)
    for i, x in enumerate(items):
        if x < 0:
            assert isinstance(out[i], TaskError) and out[i].index == i
            assert out[i].exc_type == "ValueError" and "negative item -1" in out[i].message
            assert "_slow_square" in out[i].traceback  # the worker's traceback
        else:
            assert out[i] == x * x


def test_equal_items_are_separate_tasks(address, tmp_path):
    items = [(str(tmp_path), 7)] * 4
    with executor_for(address) as ex:
        assert run_tasks(_record_run, items, executor=ex, progress=False) == [7] * 4
    assert len(list(tmp_path.glob("ran-7-*"))) == 4  # not deduplicated into one task


def test_progress_bar_on_dask(address, capsys):
    with executor_for(address) as ex:
        run_tasks(abs, [-1, 2, -3], executor=ex, desc="on-dask", progress=True)
    captured = capsys.readouterr()
    assert captured.out == "" and "on-dask" in captured.err and "3/3" in captured.err


def test_analyze_on_cluster_identical_to_local(tiny_synth, tiny_analysis, tmp_path, address):
    out = tmp_path / "dask"
    assert main(["analyze", str(tiny_synth), "--out", str(out), "--scheduler", address]) == 0
    files_local = sorted(p.relative_to(tiny_analysis)
                         for p in tiny_analysis.rglob("*") if p.is_file())
    files_dask = sorted(p.relative_to(out) for p in out.rglob("*") if p.is_file())
    assert files_local == files_dask  # no probe file left behind either
    assert Path("trials.csv") in files_dask and len(files_dask) > 4
    for rel in files_local:
        assert (tiny_analysis / rel).read_bytes() == (out / rel).read_bytes(), rel


def _probe_elsewhere(checks: list[tuple[str, str, str]]) -> list[str]:
    """The workers' path check as on a machine with another filesystem at the same paths."""
    return sg_cluster._probe_on_worker([(k, p, e + "-elsewhere" if k == "dir" else e)
                                        for k, p, e in checks])


def test_analyze_rejects_workers_that_do_not_share_the_output(tiny_synth, tmp_path, address,
                                                              monkeypatch):
    from humanobs.pipeline import AnalyzeOptions
    from scalegrasp.commands.analyze import analyze_manifest

    monkeypatch.setattr(sg_cluster, "_probe_on_worker", _probe_elsewhere)
    out = tmp_path / "out"
    with pytest.raises(ScalegraspError, match="same paths") as info:
        analyze_manifest(tiny_synth, out, AnalyzeOptions(), scheduler=address, progress=False)
    msg = str(info.value)
    assert f"{out.absolute()}: not the client's folder" in msg and "worker tcp://127.0.0.1" in msg
    assert str(tiny_synth.absolute()) not in msg  # the manifest itself is shared
    assert list(out.iterdir()) == []  # no trials.csv, probe file removed


def test_worker_dying_once_is_retried_without_loss_or_duplicates(address, tmp_path):
    victim = 2
    items = [(str(tmp_path), i, victim, True) for i in range(6)]
    with executor_for(address) as ex:
        out = run_tasks(_die, items, executor=ex, progress=False)
    assert (tmp_path / "died").exists()  # the worker really died once
    assert len(out) == len(items)
    # one death is within the scheduler's allowed failures: every item has its own result
    assert out == [10 * i for i in range(6)]
    assert len(list(tmp_path.glob(f"ran-{victim}-*"))) == 2  # killed run + retry


def test_worker_dying_every_time_becomes_an_error_row_for_that_item(address, tmp_path):
    victim = 1
    items = [(str(tmp_path), i, victim, False) for i in range(5)]
    with executor_for(address) as ex:
        out = run_tasks(_die, items, executor=ex, progress=False)
    assert len(out) == len(items)
    assert isinstance(out[victim], TaskError) and out[victim].index == victim
    assert out[victim].exc_type == "KilledWorker" and "died" in out[victim].message
    for i, r in enumerate(out):
        if i != victim:  # a task sharing the dying worker may be reported too, never lost
            assert r == 10 * i or (isinstance(r, TaskError) and r.exc_type == "KilledWorker"
                                   and r.index == i)


def test_sweep_on_the_cluster_matches_a_local_run(address, tmp_path):
    """`sweep spcm --scheduler` gives the same CSV as the local pool."""
    from scalegrasp.cli import main

    args = ["sweep", "spcm", "--grid", "2", "--max-sim-s", "1.0", "--no-progress"]
    local = tmp_path / "local.csv"
    remote = tmp_path / "remote.csv"
    assert main([*args, "--workers", "1", "--csv", str(local),
                 "--out", str(tmp_path / "l.png")]) == 0
    assert main([*args, "--scheduler", address, "--csv", str(remote),
                 "--out", str(tmp_path / "r.png")]) == 0
    assert local.read_bytes() == remote.read_bytes()
