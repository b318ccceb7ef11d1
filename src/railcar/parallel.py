"""Run independent tasks here, on local worker processes, or on a Dask cluster, and get each
result as it finishes.

``run_tasks(function, context, tasks, workers=..., scheduler=..., if_lost=...)`` calls
``function(context, task)`` for every task and yields ``(position, result)`` in the order they
complete:

* ``workers=1`` and no scheduler: in this process, in order;
* ``workers=N``: N local processes (``concurrent.futures`` with the ``spawn`` start method; at most
  :data:`MAX_WORKERS_PER_CPU` per CPU this process may use, and no more than there are tasks); the
  context is sent once per process, not once per task; a worker exits when the process that started
  it is gone;
* ``scheduler="tcp://host:port"``: the Dask cluster there (``dask.distributed``). It is given
  :data:`WORKER_WAIT_S` for a first worker to join (else a :class:`~railcar.errors.ParallelError`
  says the scheduler has no workers). The context is sent once, as the argument of one task that
  returns it, on which every task depends: the scheduler keeps that task, so when the workers
  holding the context are lost another computes it again (data scattered to workers would be lost
  with them). Each result is taken as its task finishes and its future released at once, so no
  finished result waits in a worker's memory and a lost worker costs only the tasks it was running,
  which the scheduler runs again elsewhere (``retries`` is not set: it repeats tasks that raised,
  and these raise only for a bug, which repeating would not cure). A cluster left without workers
  for :data:`WORKER_WAIT_S`, a task whose workers died one after another
  (``distributed.scheduler.allowed-failures`` of them), or a lost scheduler is one
  :class:`~railcar.errors.ParallelError` saying what the cluster lost and how many tasks had
  finished (their results already yielded), followed by what ``if_lost()`` returns: the caller's
  word on what became of the finished work.

Every task runs with the BLAS limited to one thread (:func:`railcar.threads.one_blas_thread`, with
numpy's, scipy's and slycot's BLAS loaded first): on small matrices one thread is faster than two,
N processes on N cores do not fight over them, and a result does not depend on where it ran, so the
same seed gives the same numbers in one process, in many and on Dask.
"""

from __future__ import annotations

import os
import queue
import re
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from .errors import ParallelError
from .units import as_integer

__all__ = ["MAX_WORKERS_PER_CPU", "WORKER_WAIT_S", "check_scheduler_address", "check_workers", "run_tasks",
           "usable_cpus"]

Context = TypeVar("Context")
Task = TypeVar("Task")
Result = TypeVar("Result")

#: How long to try to reach a Dask scheduler.
CONNECT_TIMEOUT = "5s"
#: Seconds a Dask cluster is given for a first worker to join, and to have one again after losing all.
WORKER_WAIT_S = 30.0
#: Seconds between looks at a Dask cluster's workers while no result comes.
POLL_S = 1.0

#: Local workers are refused beyond this many per CPU: more only compete for the CPUs, and each is a
#: process holding its own copy of the designs and the samples.
MAX_WORKERS_PER_CPU = 4
#: A Dask scheduler's address: ``[protocol://]host:port`` (an IPv6 host in brackets).
_ADDRESS = re.compile(r"(?:(?P<protocol>[a-z][a-z0-9+.-]*)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+)"
                      r":(?P<port>[0-9]{1,5})")
#: The protocols of ``dask.distributed``'s communications that take a host and a port.
_PROTOCOLS = ("tcp", "tls", "ws", "wss", "ucx")

_WORKER_CONTEXT: Any = None


def usable_cpus() -> int:
    """The CPUs this process may run on: its affinity (what ``taskset`` or a container's cpuset
    allows), or every CPU of the machine where the affinity is not known.

    Returns
    -------
    int
        The number of CPUs, at least 1.
    """
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def check_workers(workers: int, name: str = "workers") -> int:
    """``workers`` as an int: at least 1, at most :data:`MAX_WORKERS_PER_CPU` x the CPUs this process
    may use (:func:`usable_cpus`; ``name`` is the option or field named in the error).

    Parameters
    ----------
    workers : int
        The number of worker processes asked for (an integer, Python or numpy).
    name : str, optional
        The option or field named in the error message; default ``"workers"``.

    Returns
    -------
    int
        ``workers``, checked.

    Raises
    ------
    railcar.errors.ParallelError
        If ``workers`` is not an integer, is below 1, or exceeds :data:`MAX_WORKERS_PER_CPU`
        times :func:`usable_cpus`.
    """
    workers = as_integer(name, workers, minimum=1, error=ParallelError)
    cpus = usable_cpus()
    limit = MAX_WORKERS_PER_CPU * cpus
    if workers > limit:
        raise ParallelError(f"{name} {workers} is more than {MAX_WORKERS_PER_CPU} x the {cpus} CPU"
                            f"{'s' if cpus > 1 else ''} this process may use: give at most {limit} (more processes "
                            "only compete for the CPUs, each with its own copy of the work; a cluster is --scheduler)")
    return workers


def check_scheduler_address(address: str) -> str:
    """``address`` if it is a Dask scheduler's address (``tcp://host:port``), else a one-line
    :class:`~railcar.errors.ParallelError` naming it and the expected form.

    The form is ``[protocol://]host:port``: the protocol one of ``dask.distributed``'s that take a
    host and a port (``tcp``, the default, ``tls``, ``ws``, ``wss``, ``ucx``), an IPv6 host in
    brackets, the port from 1 to 65535; surrounding blanks are allowed. Nothing is contacted.

    Parameters
    ----------
    address : str
        The scheduler's address, e.g. ``"tcp://127.0.0.1:8786"``.

    Returns
    -------
    str
        ``address``, unchanged (blanks included).

    Raises
    ------
    railcar.errors.ParallelError
        If ``address`` is not a string of that form.
    """
    match = _ADDRESS.fullmatch(address.strip()) if isinstance(address, str) else None
    if match is None or (match["protocol"] or "tcp") not in _PROTOCOLS or not 0 < int(match["port"]) < 65536:
        raise ParallelError(f"--scheduler {address!r} is not the address of a Dask scheduler: expected "
                            "tcp://host:port (for example tcp://127.0.0.1:8786)")
    return address


def _exit_with_parent() -> None:
    """In a worker process: exit as soon as the process that started it is gone (killed with SIGKILL,
    it cannot shut its workers down; without this they would wait for work for ever)."""
    import multiprocessing
    import threading
    from multiprocessing.connection import wait

    parent = multiprocessing.parent_process()
    if parent is None or parent.sentinel is None:
        return

    def watch() -> None:
        wait([parent.sentinel])
        os._exit(1)

    threading.Thread(target=watch, name="railcar-exit-with-parent", daemon=True).start()


def _load_every_blas() -> None:
    """Load the BLAS of numpy, scipy and slycot (each wheel brings its own) before a task's limit:
    :func:`~railcar.threads.one_blas_thread` limits the libraries loaded when its block starts, and a
    task that loaded slycot's inside it (a design, the first stage sent as tasks) would run it on
    every thread."""
    import scipy.linalg  # noqa: F401
    import slycot  # noqa: F401


def _single_threaded(function: Callable[[Any, Any], Any], context: Any, task: Any) -> Any:
    from .threads import one_blas_thread

    _load_every_blas()
    with one_blas_thread():
        return function(context, task)


def _set_worker_context(context: Any) -> None:
    global _WORKER_CONTEXT
    _exit_with_parent()
    _WORKER_CONTEXT = context


def _run_in_worker(function: Callable[[Any, Any], Any], task: Any) -> Any:
    return _single_threaded(function, _WORKER_CONTEXT, task)


def run_tasks(function: Callable[[Context, Task], Result], context: Context, tasks: Sequence[Task],
              workers: int = 1, scheduler: str | None = None, if_lost: Callable[[], str] | None = None
              ) -> Iterator[tuple[int, Result]]:
    """``(position in tasks, function(context, task))`` for every task, as each completes (module
    docstring). ``function`` must be importable by name (a module-level function) for workers.
    ``if_lost``: what to add to the error of a Dask cluster that lost its workers.

    A generator: nothing is checked or started until the first result is asked for. Every task
    runs with the BLAS limited to one thread.

    Parameters
    ----------
    function : callable
        ``function(context, task)``, giving the task's result; a module-level function (picklable
        by name) when the tasks run on workers.
    context : object
        What every task shares (picklable for workers): sent once per process, or once to a Dask
        cluster.
    tasks : sequence
        The tasks, each picklable for workers.
    workers : int, optional
        Local worker processes: 1 (the default) runs the tasks in this process, in order; more
        start that many ``spawn`` processes (no more than there are tasks). Ignored with a
        ``scheduler``, but still checked.
    scheduler : str or None, optional
        The address of a Dask scheduler (``tcp://host:port``) to run the tasks on; ``None`` (the
        default) runs them here.
    if_lost : callable or None, optional
        Called without arguments when a Dask cluster is lost, giving a str added to the error
        (what became of the finished work); ``None`` (the default) adds nothing.

    Yields
    ------
    position : int
        The task's position in ``tasks``.
    result : object
        ``function(context, task)``; the pairs come in the order the tasks complete.

    Raises
    ------
    railcar.errors.ParallelError
        If ``workers`` is not an integer from 1 to :data:`MAX_WORKERS_PER_CPU` times
        :func:`usable_cpus`, ``scheduler`` is not a scheduler's address, ``dask.distributed``
        is not installed, the scheduler cannot be reached or no worker joins within
        :data:`WORKER_WAIT_S`, or the cluster loses its scheduler or its workers while the tasks
        run. An exception of ``function`` itself is raised as it is.
    """
    workers = check_workers(workers)
    if scheduler is not None:
        address = check_scheduler_address(scheduler)
        if tasks:  # nothing to do is no reason to connect
            yield from _on_dask(function, context, tasks, address, if_lost)
    elif workers == 1:
        for position, task in enumerate(tasks):
            yield position, _single_threaded(function, context, task)
    elif tasks:  # no more processes than tasks
        yield from _on_processes(function, context, tasks, min(workers, len(tasks)))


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


def _on_dask(function: Callable[[Any, Any], Any], context: Any, tasks: Sequence[Any], scheduler: str,
             if_lost: Callable[[], str] | None) -> Iterator[tuple[int, Any]]:
    try:
        from dask.distributed import Client
    except ImportError:
        raise ParallelError("--scheduler needs dask.distributed: pip install 'railcar[cluster]'") from None
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT)  # the default client while the sweep runs
    except (OSError, TimeoutError, ValueError) as error:
        raise ParallelError(f"cannot reach the Dask scheduler at {scheduler!r}: {error}") from None
    try:
        yield from _dask_results(client, function, context, tasks, scheduler, if_lost)
    finally:
        client.close()


def _the_context(context: Any) -> Any:
    """The task that gives every other task its context (module docstring)."""
    return context


class _Cluster:
    """The workers of a Dask cluster while its tasks run: how long it has had none."""

    def __init__(self, client: Any, scheduler: str, total: int, if_lost: Callable[[], str] | None) -> None:
        self.client, self.scheduler, self.total, self.if_lost = client, scheduler, total, if_lost
        self.finished = 0
        self.without_workers_since: float | None = None

    def lost(self, what: str) -> ParallelError:
        """The one-line error of a cluster that lost ``what`` (its workers, and why)."""
        after = f"; {self.if_lost()}" if self.if_lost is not None else ""
        return ParallelError(f"the Dask cluster at {self.scheduler!r} lost {what}: {self.finished} of {self.total} "
                             f"tasks finished{after}")

    def check(self) -> None:
        """:meth:`lost` when it has had no worker for :data:`WORKER_WAIT_S`, or has lost its scheduler."""
        from distributed.utils import CancelledError

        try:
            workers = len(self.client.nthreads())
        except (OSError, CancelledError) as error:
            raise self.lost(f"its scheduler ({error})") from None
        now = time.monotonic()
        if workers:
            self.without_workers_since = None
        elif self.without_workers_since is None:
            self.without_workers_since = now
        elif now - self.without_workers_since >= WORKER_WAIT_S:
            raise self.lost(f"its workers (none for {WORKER_WAIT_S:g} s)")

    def result(self, future: Any) -> Any:
        """The finished ``future``'s result (fetched again if the worker holding it was lost)."""
        from distributed import KilledWorker
        from distributed.utils import CancelledError

        while True:
            try:
                return future.result(timeout=POLL_S)
            except KilledWorker:
                raise self.lost("its workers (those running a task died one after another)") from None
            except CancelledError:
                raise self.lost("its workers (a task was cancelled)") from None
            except TimeoutError:
                if future.status == "error":  # the task's own TimeoutError
                    raise
                self.check()


def _dask_results(client: Any, function: Callable[[Any, Any], Any], context: Any, tasks: Sequence[Any],
                  scheduler: str, if_lost: Callable[[], str] | None) -> Iterator[tuple[int, Any]]:
    import dask

    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_S)
    except TimeoutError:
        raise ParallelError(f"the Dask scheduler at {scheduler!r} has no workers: none joined in {WORKER_WAIT_S:g} s "
                            f"(start some with: dask worker {scheduler})") from None
    except OSError as error:
        raise ParallelError(f"lost the Dask scheduler at {scheduler!r}: {error}") from None
    # One task, sent once: the size warning is for data repeated in many tasks.
    with dask.config.set({"distributed.admin.large-graph-warning-threshold": "1 PiB"}):
        shared = client.submit(_the_context, context, pure=False)
    done: queue.SimpleQueue[str] = queue.SimpleQueue()
    pending: dict[str, tuple[int, Any]] = {}
    for position, task in enumerate(tasks):
        future = client.submit(_single_threaded, function, shared, task, pure=False)
        pending[future.key] = (position, future)
        future.add_done_callback(lambda finished: done.put(finished.key))
    cluster = _Cluster(client, scheduler, len(tasks), if_lost)
    while pending:
        try:
            key = done.get(timeout=POLL_S)
        except queue.Empty:
            cluster.check()
            continue
        if key not in pending:
            continue
        position, future = pending[key]
        result = cluster.result(future)
        del pending[key]
        future.release()  # the worker drops the result: nothing finished is lost, or run again, with it
        del future
        cluster.finished += 1
        yield position, result
