"""Where runs execute: in this process, on a pool of processes on this machine, or on a Dask
cluster. Every engine is a :class:`concurrent.futures.Executor` (Dask's through
``Client.get_executor()``), so a suite or a sweep goes through one code path whatever runs it,
and a run's metrics do not depend on where it ran: each run draws only from its own seed.
"""

from __future__ import annotations

import functools
import os
import signal
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, CancelledError, Executor, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager

from nrc_cli import runner
from nrc_cli.errors import UsageError
from nrc_cli.results import RunResult
from nrc_cli.spec import ExperimentSpec

ENGINES = ("local", "dask")


def cores() -> int:
    """The cores this process may run on (its CPU affinity where the system says)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def in_process(engine: str, jobs: int | None) -> bool:
    """Whether runs on ``engine`` with ``jobs`` at once go one after the other in this process
    (no pool: each can show a progress bar of its own)."""
    return engine == "local" and (jobs or cores()) == 1


@contextmanager
def executor(engine: str = "local", jobs: int | None = None, address: str | None = None):
    """The executor of an engine: ``local`` with ``jobs`` processes (None for one: the runs then
    go one after the other in this process), or ``dask`` on the scheduler at ``address``
    (default ``DASK_SCHEDULER_ADDRESS``, else a LocalCluster of ``jobs`` workers started here)."""
    if engine == "local":
        if in_process(engine, jobs):
            yield None
            return
        pool = ProcessPoolExecutor(max_workers=jobs or cores(), initializer=_worker_signals)
        try:
            yield pool
        except BaseException:  # Ctrl-C, SIGTERM, an error: the workers stop with the command
            stop_workers(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        return
    if engine != "dask":
        raise UsageError(f"--engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise UsageError("--engine dask needs dask's distributed scheduler: pip install 'nrc[dask]'") from None
    address = address or os.environ.get("DASK_SCHEDULER_ADDRESS")
    if address:
        try:
            client = Client(address, timeout="10s")
        except OSError as exc:
            raise UsageError(f"--address {address}: no Dask scheduler answers there ({exc})") from None
        with client:
            yield client.get_executor(pure=False)
        return
    with (
        LocalCluster(n_workers=jobs or cores(), threads_per_worker=1, processes=True) as cluster,
        Client(cluster) as client,
    ):
        yield client.get_executor(pure=False)


def _worker_signals() -> None:
    """A pool worker leaves Ctrl-C to the command (a terminal sends it to every process of the
    group; the command then stops the workers itself) and dies at once on SIGTERM."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def stop_workers(pool: ProcessPoolExecutor, grace_s: float = 5.0) -> None:
    """Cancel what has not started and end the pool's worker processes now: terminated, then
    killed if one has not gone within ``grace_s`` (the executor itself only waits for them)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # no public list; shutdown drops it
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    deadline = time.monotonic() + grace_s
    for process in processes:
        process.join(max(0.0, deadline - time.monotonic()))
        if process.is_alive():
            process.kill()
            process.join(1.0)


def lost(outcome: object) -> bool:
    """Whether a run's outcome says its worker went away (a pool whose process was killed, a
    Dask worker lost too often, a run cancelled), not that the run itself failed: such a run has
    no result to record, and a resumed sweep runs it again."""
    if not isinstance(outcome, BaseException):
        return False
    if isinstance(outcome, (BrokenProcessPool, CancelledError)):
        return True
    distributed = sys.modules.get("distributed")  # only a Dask engine loses Dask workers
    return distributed is not None and isinstance(outcome, distributed.KilledWorker)


#: Off a terminal (a log file, CI, a pipe), a line of progress at least this often, so a long run,
#: suite or sweep is never silent.
HEARTBEAT_S = 60.0


def run_all(
    specs: Sequence[ExperimentSpec],
    pool: Executor | None,
    quick: bool = False,
    one: Callable[[ExperimentSpec], RunResult] | None = None,
    heartbeat: Callable[[float, list[str]], None] | None = None,
    every_s: float | None = None,
    keep_going: bool = False,
) -> Iterator[tuple[int, RunResult | BaseException]]:
    """Run every spec; yield (index in ``specs``, result) as each finishes. Without a pool the
    runs go one after the other here, through ``one(spec)`` (a run with its progress bar;
    default :func:`runner.run`). On a pool, ``heartbeat(elapsed_s, names of the runs under
    way)`` is called every ``every_s`` seconds (at most) while runs are in flight, from this
    process (the workers' own output is not the parent's), so a long suite is never silent. With
    ``keep_going`` a run that raised is yielded as its exception (a sweep records it and goes
    on); else the exception stops everything."""
    task = functools.partial(runner.run, quick=quick)
    if pool is None:
        for i, spec in enumerate(specs):
            try:
                yield i, (one or task)(spec)
            except Exception as exc:
                if not keep_going:
                    raise
                yield i, exc
        return
    every_s = HEARTBEAT_S if every_s is None else every_s
    futures = {pool.submit(task, spec): i for i, spec in enumerate(specs)}
    start = last = time.monotonic()
    pending = set(futures)
    try:
        while pending:  # woken by a finished run or when the next beat is due, whichever is first
            due = max(0.0, every_s - (time.monotonic() - last))
            done, pending = wait(pending, timeout=due, return_when=FIRST_COMPLETED)
            for future in sorted(done, key=futures.__getitem__):
                exc = future.exception()
                if exc is not None and not keep_going:
                    raise exc
                yield futures[future], exc if exc is not None else future.result()
            now = time.monotonic()
            if heartbeat and pending and now - last >= every_s:
                last = now
                running = [f for f in sorted(pending, key=futures.__getitem__) if f.running()]
                heartbeat(now - start, [specs[futures[f]].name for f in running])
    finally:
        for future in pending:
            future.cancel()
