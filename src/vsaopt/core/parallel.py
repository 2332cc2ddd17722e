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

import contextlib
import multiprocessing as mp
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator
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


#: How long a stopped pool's workers get to end after SIGTERM before SIGKILL [s].
STOP_GRACE_S = 0.5


def terminate_pool(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: its queued jobs cancelled, its workers terminated (SIGTERM, then
    SIGKILL after STOP_GRACE_S) and reaped, so that Ctrl-C or SIGTERM ends a run at once
    and leaves no orphan process. (``shutdown`` alone lets the running and queued jobs
    finish: seconds to minutes.)"""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    for proc in procs:
        proc.join(timeout=STOP_GRACE_S)
        if proc.is_alive():
            proc.kill()
            proc.join(timeout=STOP_GRACE_S)


@contextlib.contextmanager
def stoppable_pool(**kwargs) -> Iterator[ProcessPoolExecutor]:
    """A ProcessPoolExecutor (``kwargs`` its arguments) that, on leaving by an exception
    (KeyboardInterrupt, SIGTERM's, an error), is terminated at once (terminate_pool)
    instead of waiting for its jobs; on a normal exit it is shut down as usual."""
    pool = ProcessPoolExecutor(**kwargs)
    try:
        yield pool
    except BaseException:
        terminate_pool(pool)
        raise
    pool.shutdown(wait=True)


def ordered_map(job: Callable[[int], T], n: int, workers: int) -> list[T]:
    """``[job(i) for i in range(n)]``, on up to ``workers`` forked processes (module doc);
    an interrupt stops the pool at once (stoppable_pool)."""
    global _JOB
    procs = min(workers, n)
    if procs <= 1 or not can_fork():
        return [job(i) for i in range(n)]
    _JOB = job
    try:
        with stoppable_pool(
            max_workers=procs, mp_context=mp.get_context("fork"), initializer=child_signals
        ) as pool:
            return list(pool.map(_run, range(n)))
    finally:
        _JOB = None


def _die_with_parent() -> None:
    """In a forked grandchild: end when the process that forked it ends (Linux prctl
    PR_SET_PDEATHSIG), so that a helper stopped by its parent takes its twin with it."""
    import contextlib
    import ctypes

    # without prctl, the twin ends after its current job (the queue is closed)
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG = 1


def _helper_loop(job: Callable[[int], T], queue: _Queue, conns: list, prepare) -> None:
    """A SharedMap's helper: ``prepare``, then (given a second pipe and more than one job
    left) a forked twin that shares its work; each takes jobs from the front of the queue
    until none is left, then sends their results in one message on its own pipe,
    [(index, ok, value)] (value the error's text when not ok): sent at the end, so that a
    helper never waits on a pipe the parent does not read yet."""
    child_signals()
    conn, twin = conns[0], None
    try:
        if prepare is not None:
            prepare()
        if len(conns) > 1:
            twin = os.fork() if queue.left() > 1 else None
            if twin == 0:  # the twin: the second pipe
                _die_with_parent()
                conn.close()
                conn, twin = conns[1], None
            else:  # no twin, or the helper: the second pipe is the twin's alone
                conns[1].close()
        done = []
        while (i := queue.take()) is not None:
            try:
                done.append((i, True, job(i)))
            except BaseException as exc:  # reported: the parent does that job itself
                done.append((i, False, f"{type(exc).__name__}: {exc}"))
        conn.send(done)
        if twin:
            os.waitpid(twin, 0)
    except BaseException:  # the parent is gone or stopped us: nothing to report to
        pass
    finally:
        os._exit(0)  # no atexit handlers or buffers of the parent's in the child


class _Queue:
    """Job indices 0..n-1 shared by forked processes: taken from the front or the back,
    each exactly once."""

    def __init__(self, n: int, ctx) -> None:
        self._lock = ctx.Lock()
        self._front = ctx.RawValue("q", 0)
        self._back = ctx.RawValue("q", n - 1)

    def left(self) -> int:
        """How many jobs are not taken yet."""
        with self._lock:
            return max(0, self._back.value - self._front.value + 1)

    def close(self) -> None:
        """No job is taken any more."""
        with self._lock:
            self._front.value = self._back.value + 1

    def take(self, back: bool = False, leave: int = 0) -> int | None:
        """The next index from the front (or the back); None once no more than ``leave``
        are left."""
        with self._lock:
            if self._back.value - self._front.value < leave:
                return None
            if back:
                self._back.value -= 1
                return self._back.value + 1
            self._front.value += 1
            return self._front.value - 1


#: How long SharedMap.results waits for the helper's results before doing its jobs
#: itself [s].
HELPER_TIMEOUT_S = 120.0


class SharedMap:
    """``[job(0), ..., job(n - 1)]`` started now on a forked helper process, which makes
    ``prepare`` (e.g. an import the jobs need) and, with ``twins``, then forks a twin of
    itself (where more than one job is left; the twin has what the helper prepared): they
    take the jobs from the first on, so that the jobs overlap with this process's other
    work and keep two CPUs busy once that is done. ``results`` then takes the jobs left
    from the last one on in this process (after ``prepare``, made only if it takes one),
    leaving the helpers the first ``leave`` of them (worth it where ``prepare`` costs
    about as much as that many jobs), and collects the helpers'. Each job runs exactly
    once, on one of the processes; as each is a pure function of its index and of what
    the process held when it forked (``prepare`` adds nothing a result depends on), the
    results do not depend on who ran which. Where ordered_map would not fork, or
    ``enabled`` is false, no helper starts and ``results`` runs every job here; a job that
    failed in a helper, or a helper that died or went silent for HELPER_TIMEOUT_S, leaves
    its jobs to this process (which raises their errors itself)."""

    def __init__(
        self,
        job: Callable[[int], T],
        n: int,
        *,
        enabled: bool = True,
        prepare: Callable[[], None] | None = None,
        twins: bool = False,
    ) -> None:
        self._job, self._n = job, n
        self._proc = self._queue = None
        self._conns: list = []
        if enabled and n > 0 and can_fork():
            ctx = mp.get_context("fork")
            self._queue = _Queue(n, ctx)
            pipes = [ctx.Pipe(duplex=False) for _ in range(2 if twins else 1)]
            self._conns = [recv for recv, _ in pipes]
            sends = [send for _, send in pipes]
            self._proc = ctx.Process(
                target=_helper_loop, args=(job, self._queue, sends, prepare), daemon=True
            )
            self._proc.start()
            for send in sends:
                send.close()

    @property
    def started(self) -> bool:
        """Whether a helper process was started."""
        return self._proc is not None

    def results(self, prepare: Callable[[], None] | None = None, *, leave: int = 0) -> list[T]:
        """Every job's result, in order (class doc)."""
        prepared = prepare is None

        def here(i: int) -> T:
            nonlocal prepared
            if not prepared:
                prepare()
                prepared = True
            return self._job(i)

        if self._proc is None:
            return [here(i) for i in range(self._n)]
        done: dict[int, T] = {}
        while (i := self._queue.take(back=True, leave=leave)) is not None:
            done[i] = here(i)
        try:
            for conn in self._conns:
                try:
                    if conn.poll(HELPER_TIMEOUT_S):
                        done |= {i: value for i, ok, value in conn.recv() if ok}
                except EOFError:  # a helper died (or no twin was forked): done here
                    pass
        finally:
            self._stop(wait=1.0)  # the helper exits once it and its twin have sent
        return [done[i] if i in done else here(i) for i in range(self._n)]

    def cancel(self) -> None:
        """Stop the helpers if they still run (their results are not needed)."""
        if self._queue is not None:
            self._queue.close()
        self._stop(wait=0.0)

    def _stop(self, wait: float) -> None:
        if self._proc is not None:
            self._proc.join(timeout=wait)
            if self._proc.is_alive():
                self._proc.terminate()
                self._proc.join()
            for conn in self._conns:
                conn.close()
            self._proc = None
