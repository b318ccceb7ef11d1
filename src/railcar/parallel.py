"""Run independent tasks here, on local worker processes, or on a Dask cluster, and get each
result as it finishes.

``run_tasks(function, context, tasks, workers=..., scheduler=...)`` calls ``function(context, task)``
for every task and yields ``(position, result)`` in the order they complete:

* ``workers=1`` and no scheduler: in this process, in order;
* ``workers=N``: N local processes (``concurrent.futures`` with the ``spawn`` start method); the
  context is sent once per process, not once per task;
* ``scheduler="tcp://host:port"``: the Dask cluster there (``dask.distributed``), the context
  scattered to every worker once.

Every task runs with the BLAS limited to one thread (:func:`railcar.threads.one_blas_thread`): on
small matrices one thread is faster than two, N processes on N cores do not fight over them, and a
result does not depend on where it ran, so the same seed gives the same numbers in one process, in
many and on Dask.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from .errors import ParallelError
from .units import as_integer

__all__ = ["run_tasks"]

Context = TypeVar("Context")
Task = TypeVar("Task")
Result = TypeVar("Result")

#: How long to try to reach a Dask scheduler.
CONNECT_TIMEOUT = "5s"

_WORKER_CONTEXT: Any = None


def _single_threaded(function: Callable[[Any, Any], Any], context: Any, task: Any) -> Any:
    from .threads import one_blas_thread

    with one_blas_thread():
        return function(context, task)


def _set_worker_context(context: Any) -> None:
    global _WORKER_CONTEXT
    _WORKER_CONTEXT = context


def _run_in_worker(function: Callable[[Any, Any], Any], task: Any) -> Any:
    return _single_threaded(function, _WORKER_CONTEXT, task)


def run_tasks(function: Callable[[Context, Task], Result], context: Context, tasks: Sequence[Task],
              workers: int = 1, scheduler: str | None = None) -> Iterator[tuple[int, Result]]:
    """``(position in tasks, function(context, task))`` for every task, as each completes (module
    docstring). ``function`` must be importable by name (a module-level function) for workers."""
    workers = as_integer("workers", workers, minimum=1, error=ParallelError)
    if scheduler is not None:
        yield from _on_dask(function, context, tasks, scheduler)
    elif workers == 1:
        for position, task in enumerate(tasks):
            yield position, _single_threaded(function, context, task)
    else:
        yield from _on_processes(function, context, tasks, workers)


def _on_processes(function: Callable[[Any, Any], Any], context: Any, tasks: Sequence[Any], workers: int
                  ) -> Iterator[tuple[int, Any]]:
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    executor = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_set_worker_context, initargs=(context,))
    try:
        pending = {executor.submit(_run_in_worker, function, task): position for position, task in enumerate(tasks)}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                position = pending.pop(future)
                yield position, future.result()
    finally:
        executor.shutdown(wait=True, cancel_futures=True)


def _on_dask(function: Callable[[Any, Any], Any], context: Any, tasks: Sequence[Any], scheduler: str
             ) -> Iterator[tuple[int, Any]]:
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise ParallelError("--scheduler needs dask.distributed: pip install 'railcar[cluster]'") from None
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT)  # the default client while the sweep runs
    except (OSError, TimeoutError) as error:
        raise ParallelError(f"cannot reach the Dask scheduler at {scheduler!r}: {error}") from None
    try:
        shared = client.scatter(context, broadcast=True)
        futures = {client.submit(_single_threaded, function, shared, task, pure=False): position
                   for position, task in enumerate(tasks)}
        for future in as_completed(futures):
            yield futures[future], future.result()
    finally:
        client.close()
