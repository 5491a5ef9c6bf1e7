"""A function over items in spawned worker processes, results in order, that never hangs on a dead worker.

multiprocessing.Pool does not notice a worker that dies (SIGKILL from the OOM killer, a crash): the parent waits
forever. ProcessPoolExecutor does (BrokenProcessPool, within a moment); here that becomes a WorkerFailed naming
the worker's pid, how it ended and what was in progress. Workers ignore Ctrl-C (the parent's to handle); when the
parent stops (Ctrl-C, SIGTERM, an error) the workers are killed, so none is left behind.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
import threading
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Callable, Iterable, Iterator

STOPS = {signal.SIGINT, signal.SIGTERM}


@contextmanager
def stops_held() -> Iterator[None]:
    """Ctrl-C and SIGTERM held back (delivered on exit) while worker processes start. Why: a stop that lands while
    the parent writes a spawned worker's start-up data cuts it short, and that worker prints a traceback of its
    own ("pickle data was truncated", seen once on a SIGTERM of a training run). A worker inherits the held mask
    and releases it first thing. The mask holds the signal only for this thread: the kernel may hand it to another
    (torch's, an executor's), whose C handler has the main thread run the Python one at once (a SIGTERM of distill
    between a worker's spawn and its start-up data: "EOFError: Ran out of input"), so the main thread's handlers
    only note a stop meanwhile and it is delivered on exit."""
    held = signal.pthread_sigmask(signal.SIG_BLOCK, STOPS)
    noted: list[int] = []
    handlers = {}
    if threading.current_thread() is threading.main_thread():
        handlers = {s: signal.signal(s, lambda signum, frame: noted.append(signum)) for s in STOPS}
    try:
        yield
    finally:
        for s, handler in handlers.items():
            signal.signal(s, handler)
        signal.pthread_sigmask(signal.SIG_SETMASK, held)
        for s in dict.fromkeys(noted):
            signal.raise_signal(s)

from ..errors import WorkerFailed


def how_it_ended(exitcode: int | None) -> str:
    """'killed by SIGKILL', 'exit code 3', or 'still running'."""
    if exitcode is None:
        return "still running"
    if exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit code {exitcode}"


def _start(initializer: Callable | None, initargs: tuple) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOPS)  # a spawned process inherits the mask it started with
    if initializer is not None:
        initializer(*initargs)


def map_in_workers(fn: Callable[[Any], Any], items: Iterable[Any], workers: int, what: str,
                   initializer: Callable | None = None, initargs: tuple = (),
                   doing: Callable[[Any], str] = lambda item: f"item {item!r}") -> Iterator[Any]:
    """fn(item) for every item in `workers` spawned processes, yielded in the items' order. `what` names the
    workers in an error ('an eval worker'); doing(item) says what the first unfinished item was."""
    items = list(items)
    executor = ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=_start,
                                   initargs=(initializer, initargs))
    processes = []
    try:
        with stops_held():  # the executor starts its workers within the first submits
            futures = [executor.submit(fn, item) for item in items]
        processes = list(executor._processes.values())  # for the error: which one died, and how
        for item, future in zip(items, futures):
            try:
                yield future.result()
            except BrokenProcessPool:
                # let the executor finish breaking down first: it terminates the others (SIGTERM) and reaps every
                # worker, so each exit code is known; reading them while it reaps could lose one (ECHILD)
                executor.shutdown(wait=True, cancel_futures=True)
                codes = [(p, p.exitcode) for p in processes]
                dead = ([pc for pc in codes if pc[1] not in (None, 0, -signal.SIGTERM)]
                        or [pc for pc in codes if pc[1] not in (None, 0)] or codes)
                ended = f"pid {dead[0][0].pid} {how_it_ended(dead[0][1])}"
                raise WorkerFailed(f"{what} ({ended}) died while {doing(item)} was in progress") from None
    finally:
        processes = processes or list((executor._processes or {}).values())
        for p in processes:
            if p.is_alive():
                p.kill()
        executor.shutdown(wait=True, cancel_futures=True)
