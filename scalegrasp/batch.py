"""Batch execution: run one function over many items, serially or in worker processes.

:func:`run_tasks` is the only executor the commands use. It keeps the input order, shows a progress
bar on stderr and turns an unexpected exception in one task into a :class:`TaskError` for that item,
so one bad trial never loses the results of the others.

Parallelism goes through the :class:`concurrent.futures.Executor` interface: ``workers > 1``
creates a local process pool, and any other executor (for instance the Dask one of
:func:`scalegrasp.cluster.executor_for`) can be passed as ``executor=``. Tasks must therefore be
picklable: module-level functions, or ``functools.partial`` of them, over picklable items.

Every item is submitted exactly once and its entry in the result list is filled exactly once: with
its value, with a :class:`TaskError` when the task raised, or when its worker died (a broken local
pool; on Dask, a ``KilledWorker`` after the scheduler's own retries on other workers). A task that a
cluster re-ran after a worker died counts once; tasks must therefore tolerate being run again
(``analyze`` rewrites a trial's folder atomically).
"""

from __future__ import annotations

import multiprocessing
import sys
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, TypeVar

from scalegrasp.errors import ScalegraspError

T = TypeVar("T")
R = TypeVar("R")


@dataclass(frozen=True)
class TaskError:
    """The outcome of a task that raised instead of returning.

    Attributes:
        index: Position of the item in the input sequence.
        exc_type: Name of the exception class.
        message: ``str()`` of the exception.
        traceback: The formatted traceback (from the worker process when run in a pool).
    """

    index: int
    exc_type: str
    message: str
    traceback: str = ""

    def __str__(self) -> str:
        return f"{self.exc_type}: {self.message}"


def _error(index: int, exc: BaseException) -> TaskError:
    tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
    return TaskError(index, type(exc).__name__, str(exc), tb)


def _progress_bar(total: int, desc: str, enabled: bool) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc=desc or None, disable=not enabled, file=sys.stderr,
                unit="task", dynamic_ncols=True, leave=True)


def run_tasks(
    fn: Callable[[T], R],
    items: Sequence[T],
    /,
    *,
    workers: int = 1,
    desc: str = "",
    progress: bool = True,
    executor: Executor | None = None,
) -> list[R | TaskError]:
    """Apply ``fn`` to every item and return the results in input order.

    Args:
        fn: The task; must be picklable when run in other processes.
        items: The inputs, one task each.
        workers: Number of worker processes; 1 runs everything in this process (no pickling).
            Ignored when ``executor`` is given.
        desc: Label of the progress bar.
        progress: Show a tqdm progress bar on stderr.
        executor: An already running executor to submit to instead of a local pool (not shut down
            here).

    Returns:
        ``len(items)`` entries; entry ``i`` is ``fn(items[i])`` or a :class:`TaskError` if that call
        raised an ``Exception`` (or its worker process died).

    Raises:
        ScalegraspError: ``workers`` is not a positive integer.
        KeyboardInterrupt: Propagated after cancelling the tasks not yet started.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ScalegraspError(f"`workers` must be an integer >= 1, got {workers!r}")
    items = list(items)
    results: list[Any] = [None] * len(items)
    with _progress_bar(len(items), desc, progress) as bar:
        if executor is None and (workers == 1 or len(items) <= 1):
            for i, item in enumerate(items):
                try:
                    results[i] = fn(item)
                except Exception as exc:  # noqa: BLE001 - one bad item must not stop the batch
                    results[i] = _error(i, exc)
                bar.update(1)
            return results
        if executor is not None:
            _collect(executor, fn, items, results, bar)
            return results
        ctx = multiprocessing.get_context("spawn")
        pool = ProcessPoolExecutor(max_workers=min(workers, len(items)), mp_context=ctx)
        try:
            _collect(pool, fn, items, results, bar)
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)
    return results


def _worker_died(i: int, exc: BaseException) -> TaskError | None:
    """The :class:`TaskError` of a task whose worker process died, or None for any other error."""
    if isinstance(exc, BrokenProcessPool):
        return TaskError(i, type(exc).__name__,
                         f"a worker process died while running this task ({exc})")
    if type(exc).__name__ == "KilledWorker":  # distributed.scheduler.KilledWorker (no import)
        return TaskError(i, "KilledWorker",
                         f"the Dask workers running this task died (after the scheduler's "
                         f"retries on other workers); see the worker logs ({exc})")
    return None


def _collect(executor: Executor, fn: Callable[[Any], Any], items: list[Any],
             results: list[Any], bar: Any) -> None:
    futures: dict[Future[Any], int] = {}
    filled = [False] * len(items)

    def fill(i: int, value: Any) -> None:
        if filled[i]:  # pragma: no cover - would be a bug in the executor
            raise RuntimeError(f"task {i} completed twice")
        filled[i] = True
        results[i] = value
        bar.update(1)

    try:
        for i, item in enumerate(items):
            try:
                futures[executor.submit(fn, item)] = i
            except BrokenProcessPool as exc:
                fill(i, _error(i, exc))
        for fut in as_completed(futures):
            i = futures[fut]
            try:
                value = fut.result()
            except Exception as exc:  # noqa: BLE001 - the task's own failure or a dead worker
                value = _worker_died(i, exc) or _error(i, exc)
            fill(i, value)
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    missing = [i for i, ok in enumerate(filled) if not ok]
    if missing:  # pragma: no cover - as_completed yields every future
        raise RuntimeError(f"tasks {missing} never completed")
