"""Independent computations of one run on forked local processes, in order.

``ordered_map(job, n, workers)`` returns ``[job(0), ..., job(n - 1)]``. Each job is a pure
function of its index and of what the process held when the pool was made (the children are
forked, so they see it without pickling); only the results travel back. The numbers do not
depend on ``workers``: each job is computed the same way wherever it runs. Where ``fork`` is
not available (Windows, and macOS is left out too: frameworks there are not fork-safe) or
``workers`` is 1 (or, from Python 3.12, this process has other threads), the jobs run in
this process.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import sys
import threading
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from typing import TypeVar

T = TypeVar("T")

#: The most processes ``vsaopt solve`` uses when not told (default_workers).
DEFAULT_WORKERS_MAX = 8
#: The job of the pool being run (read by the forked children; set before they start).
_JOB: Callable | None = None


def can_fork() -> bool:
    """Whether ordered_map may use forked processes: on Linux; from Python 3.12 on only from
    a process without other threads (forking one is deprecated there: it can deadlock the
    child). The children run numpy and matplotlib code only, no lock another thread holds."""
    single = threading.active_count() == 1 or sys.version_info < (3, 12)
    return sys.platform.startswith("linux") and "fork" in mp.get_all_start_methods() and single


def default_workers() -> int:
    """The CPUs this process may run on, at most DEFAULT_WORKERS_MAX (at least 1)."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cpus = os.cpu_count() or 1
    return max(1, min(cpus, DEFAULT_WORKERS_MAX))


def child_signals() -> None:
    """In a child: Ctrl-C goes to the parent, which stops the pool; SIGTERM ends the child
    (the parent's handler, which removes the run's temporary files, stays the parent's)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _run(i: int):
    assert _JOB is not None
    return _JOB(i)


def ordered_map(job: Callable[[int], T], n: int, workers: int) -> list[T]:
    """``[job(i) for i in range(n)]``, on up to ``workers`` forked processes (module doc)."""
    global _JOB
    procs = min(workers, n)
    if procs <= 1 or not can_fork():
        return [job(i) for i in range(n)]
    _JOB = job
    try:
        with ProcessPoolExecutor(
            max_workers=procs, mp_context=mp.get_context("fork"), initializer=child_signals
        ) as pool:
            return list(pool.map(_run, range(n)))
    finally:
        _JOB = None


def _ahead_child(job: Callable, conn) -> None:
    child_signals()
    try:
        value = (True, job())
    except BaseException as exc:  # reported to the parent, which does the job itself
        value = (False, f"{type(exc).__name__}: {exc}")
    try:
        conn.send(value)
    finally:
        conn.close()
        os._exit(0)  # no atexit handlers or buffers of the parent's in the child


#: How long Ahead.result waits for a job started ahead before doing it itself [s].
AHEAD_TIMEOUT_S = 120.0


class Ahead:
    """A job started now on one forked process, its result taken later (``result``), so
    that it overlaps with this process's work. Where ordered_map would not fork, or
    ``enabled`` is false, nothing starts: ``result`` is then None, as when the child
    fails, and the caller does the job itself (the same result: the job is a pure
    function of what the process held when it forked)."""

    def __init__(self, job: Callable[[], T], *, enabled: bool = True) -> None:
        self._proc = self._conn = None
        if enabled and can_fork():
            ctx = mp.get_context("fork")
            self._conn, send = ctx.Pipe(duplex=False)
            self._proc = ctx.Process(target=_ahead_child, args=(job, send), daemon=True)
            self._proc.start()
            send.close()

    def result(self, timeout: float = AHEAD_TIMEOUT_S) -> T | None:
        """The job's result (waits for it up to ``timeout`` seconds), or None (class doc;
        also when it does not come in time: the caller then does the job itself)."""
        if self._proc is None:
            return None
        ok, value = False, None
        try:
            if self._conn.poll(timeout):
                ok, value = self._conn.recv()
                self._proc.join(timeout=10.0)  # it exits once its result is sent
        except EOFError:  # the child died without a result
            pass
        finally:
            self.cancel()
        return value if ok else None

    def cancel(self) -> None:
        """Stop the job if it still runs (its result is not needed)."""
        if self._proc is not None:
            if self._proc.is_alive():
                self._proc.terminate()
            self._proc.join()
            self._conn.close()
            self._proc = None
