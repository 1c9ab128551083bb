"""Running batches on a Dask distributed cluster (``--scheduler tcp://HOST:PORT``).

The commands never talk to Dask directly: they add the option with :func:`add_scheduler_argument`
and run their batch inside :func:`executor_for`, which yields the executor to hand to
:func:`scalegrasp.batch.run_tasks` (``None`` = the default local process pool, no cluster needed)::

    with executor_for(args, workers=args.workers) as executor:
        results = run_tasks(fn, items, workers=args.workers, executor=executor)

With a scheduler address the executor is the ``concurrent.futures`` view of a
``distributed.Client`` connected to that scheduler. Every task is submitted with ``pure=False``,
so each submission gets its own key: two equal items are two tasks and a re-run never silently
reuses (or drops) the result of an earlier submission. A worker that dies while running a task is
handled by the scheduler, which re-runs the task on another worker up to its
``distributed.scheduler.allowed-failures`` limit; past that the task fails with ``KilledWorker``
and :func:`~scalegrasp.batch.run_tasks` reports it as a :class:`~scalegrasp.batch.TaskError` for
that item only.

``distributed`` is imported only when a scheduler is given; it is the optional extra
``pip install 'scalegrasp[cluster]'``.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import secrets
from collections.abc import Iterator, Sequence
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

from scalegrasp.errors import ScalegraspError

log = logging.getLogger(__name__)

CONNECT_TIMEOUT_S: float = 10.0
"""How long to try to reach the scheduler before giving up [s]."""

_PROTOCOLS = ("tcp", "tls", "ws", "wss", "ucx", "inproc")
_PROBE_PREFIX = ".scalegrasp-cluster-probe-"


def add_scheduler_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--scheduler ADDR`` (default: none, i.e. the local process pool) to ``parser``."""
    parser.add_argument(
        "--scheduler", default=None, metavar="ADDR",
        help="run the tasks on a Dask distributed cluster, e.g. tcp://HOST:8786 (the address "
             "printed by `dask scheduler`); inputs and outputs must be at the same path on every "
             "worker; --workers is then ignored (default: local worker processes)")


def scheduler_address(args_or_address: argparse.Namespace | str | None, /) -> str | None:
    """The validated scheduler address, or None for the local pool.

    Args:
        args_or_address: Parsed arguments (their ``scheduler`` attribute, missing = None), an
            address string or None.

    Returns:
        The address with surrounding blanks removed (``HOST:PORT`` means ``tcp://HOST:PORT``),
        or None.

    Raises:
        ScalegraspError: The address is empty, names an unknown protocol or has no host.
    """
    if isinstance(args_or_address, argparse.Namespace):
        address = getattr(args_or_address, "scheduler", None)
    else:
        address = args_or_address
    if address is None:
        return None
    if not isinstance(address, str) or not address.strip():
        raise ScalegraspError(f"--scheduler: expected an address like tcp://HOST:8786, "
                              f"got {address!r}")
    address = address.strip()
    protocol, sep, rest = address.rpartition("://")
    if sep and protocol not in _PROTOCOLS:
        raise ScalegraspError(f"--scheduler {address}: unknown protocol {protocol!r}; valid: "
                              f"{', '.join(_PROTOCOLS)} (e.g. tcp://HOST:8786)")
    if not rest or rest.startswith(":"):
        raise ScalegraspError(f"--scheduler {address}: no host; expected tcp://HOST:PORT")
    return address


def _import_distributed() -> Any:
    try:
        import distributed
    except ImportError as exc:
        raise ScalegraspError(
            f"--scheduler needs the Dask distributed package, which is not installed ({exc}); "
            "install it with: pip install 'scalegrasp[cluster]'") from None
    return distributed


def connect(address: str, /, *, timeout_s: float | None = None) -> Any:
    """A ``distributed.Client`` connected to the scheduler at ``address``.

    Args:
        address: Scheduler address (``tcp://HOST:PORT``).
        timeout_s: Give up after this long [s] (default :data:`CONNECT_TIMEOUT_S`).

    Returns:
        The client (not installed as Dask's default client); close it when done.

    Raises:
        ScalegraspError: ``distributed`` is not installed or the scheduler cannot be reached.
    """
    distributed = _import_distributed()
    timeout_s = CONNECT_TIMEOUT_S if timeout_s is None else float(timeout_s)
    try:
        client = distributed.Client(address, timeout=timeout_s, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise ScalegraspError(
            f"--scheduler {address}: cannot reach a Dask scheduler there within {timeout_s:g} s "
            f"({exc}); start one with `dask scheduler` and check the host, port and firewall"
        ) from None
    except ValueError as exc:  # malformed address
        raise ScalegraspError(f"--scheduler {address}: {exc}") from None
    n_workers = len(client.scheduler_info().get("workers", {}))
    if n_workers == 0:
        log.warning("scheduler %s has no workers yet; the tasks wait until one joins "
                    "(start one with `dask worker %s`)", address, address)
    else:
        log.info("connected to %s (%d workers)", address, n_workers)
    return client


def _probe_on_worker(checks: Sequence[tuple[str, str, str]]) -> list[str]:
    """Run on each worker: the checks that fail there, as messages.

    Args:
        checks: ``(kind, path, expected)``: kind ``"file"`` checks that ``path`` is a readable
            file of ``expected`` bytes, ``"dir"`` that ``path`` is a folder holding the probe file
            ``expected`` (proof that it is the same folder as on the client, not a local one).
    """
    problems = []
    for kind, path, expected in checks:
        p = Path(path)
        if kind == "file":
            if not p.is_file() or not os.access(p, os.R_OK):
                problems.append(f"{path}: not a readable file")
            elif str(p.stat().st_size) != expected:
                problems.append(f"{path}: a different file (size {p.stat().st_size} bytes, "
                                f"{expected} bytes on the client)")
        elif not (p / expected).is_file():
            problems.append(f"{path}: not the client's folder (a shared filesystem is needed)")
        elif not os.access(p, os.W_OK):
            problems.append(f"{path}: not writable")
    return problems


def check_shared_paths(client: Any, paths: Sequence[str | Path], /) -> None:
    """Check that every worker connected now sees ``paths`` as the client does.

    Files must be readable with the same size; folders must be the very same folder (a probe file
    written here must be visible there) and writable. Without any worker yet (a batch system
    still queueing the jobs) this waits for the first one; workers that join later are not
    checked.

    Args:
        client: A connected ``distributed.Client``.
        paths: Existing files and folders on the client.

    Raises:
        ScalegraspError: A worker cannot see a path, or cannot import scalegrasp.
    """
    checks: list[tuple[str, str, str]] = []
    probes: list[Path] = []
    try:
        for path in paths:
            p = Path(path).absolute()
            if p.is_dir():
                name = _PROBE_PREFIX + secrets.token_hex(8)
                (p / name).write_text("scalegrasp cluster probe\n")
                probes.append(p / name)
                checks.append(("dir", str(p), name))
            else:
                checks.append(("file", str(p), str(p.stat().st_size)))
        if not client.scheduler_info().get("workers"):
            log.warning("waiting for the first Dask worker to join before checking the paths")
            client.wait_for_workers(1)
        try:
            found = client.run(_probe_on_worker, checks)
        except ImportError as exc:
            raise ScalegraspError(f"a Dask worker cannot import scalegrasp ({exc}); install "
                                  "scalegrasp (same version) in every worker's environment"
                                  ) from None
    finally:
        for probe in probes:
            probe.unlink(missing_ok=True)
    problems = [f"worker {w}: {msg}" for w, msgs in sorted(found.items()) for msg in msgs]
    if problems:
        raise ScalegraspError(
            "the Dask workers do not see the data at the same paths as this machine: "
            + "; ".join(problems[:5]) + ("; ..." if len(problems) > 5 else "")
            + " (put the manifest, videos and --out folder on a filesystem every worker mounts "
              "at the same path)")


@contextlib.contextmanager
def executor_for(
    args_or_address: argparse.Namespace | str | None,
    /,
    *,
    workers: int | None = None,
    shared_paths: Sequence[str | Path] = (),
    timeout_s: float | None = None,
) -> Iterator[Executor | None]:
    """The executor a batch should run on, for the duration of the ``with`` block.

    Args:
        args_or_address: Parsed arguments with a ``scheduler`` attribute, an address or None.
        workers: The local worker count (``--workers``); only validated here, the local pool is
            created by :func:`~scalegrasp.batch.run_tasks`, and a cluster has its own size.
        shared_paths: Files and folders the tasks read or write; with a scheduler, every worker
            must see them at the same path (see :func:`check_shared_paths`).
        timeout_s: Connection timeout [s] (default :data:`CONNECT_TIMEOUT_S`).

    Yields:
        None without a scheduler (``run_tasks`` then uses its local pool), else a
        ``concurrent.futures.Executor`` submitting to the cluster with ``pure=False``.

    Raises:
        ScalegraspError: Bad ``workers`` or address, ``distributed`` missing, scheduler
            unreachable, or workers that do not share ``shared_paths``.
    """
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise ScalegraspError(f"--workers must be an integer >= 1, got {workers!r}")
    address = scheduler_address(args_or_address)
    if address is None:
        yield None
        return
    if workers is not None and workers > 1:
        log.info("--workers %d ignored: the Dask cluster at %s decides the parallelism",
                 workers, address)
    client = connect(address, timeout_s=timeout_s)
    try:
        if shared_paths:
            check_shared_paths(client, shared_paths)
        executor = client.get_executor(pure=False)
        try:
            yield executor
        finally:
            executor.shutdown(wait=False)
    finally:
        client.close()
