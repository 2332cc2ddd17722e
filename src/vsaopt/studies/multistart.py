"""What the multi-start studies share (vsaopt.studies.device_throw, vsaopt.studies.motor_study,
vsaopt.studies.stiffness_starts): which of two solves is better, the best of a list of
starts, the spread of the converged ones' values, their statuses in one line, and
independent cases run on a local process pool with their results read in a fixed order,
so that no number depends on the worker count."""

from __future__ import annotations

import multiprocessing
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager

from vsaopt.core import progress
from vsaopt.core.parallel import can_fork, child_signals, stoppable_pool

#: A later solve replaces the best so far only when lower by more than this (ties keep the
#: earlier one, so that the choice does not hang on the last bit).
TIE = 1e-12


def better(a: dict | None, b: dict) -> bool:
    """Whether solve b ({"success", "f"}) beats a: successful first, then the lower f."""
    if not b["success"]:
        return False
    if a is None or not a["success"]:
        return True
    return b["f"] < a["f"] - TIE


def best_index(values: Sequence[float | None]) -> int | None:
    """The index of the lowest value among those given (None: that start did not converge),
    the earliest of equal ones (TIE); None when none converged."""
    best = None
    for i, v in enumerate(values):
        if v is not None and (best is None or v < values[best] - TIE):
            best = i
    return best


def spread(values: Sequence[float]) -> float | None:
    """max - min of the converged starts' values (0 when they agree); None without any."""
    vals = list(values)
    return float(max(vals) - min(vals)) if vals else None


def status_summary(statuses) -> str:
    """Statuses with their counts, in order of first appearance: "A x2, B"."""
    return ", ".join(f"{s} x{n}" if n > 1 else s for s, n in Counter(statuses).items())


@contextmanager
def local_pool(workers: int, *, fork: bool = False) -> Iterator[ProcessPoolExecutor | None]:
    """A pool of ``workers`` processes, or None for 1 (the caller then runs in-process).
    ``fork``: the workers are forked, so that they inherit the parent's module state (for
    arguments that do not pickle); where it may not fork (vsaopt.core.parallel.can_fork)
    the cases run in-process."""
    if workers <= 1 or (fork and not can_fork()):
        yield None
        return
    ctx = multiprocessing.get_context("fork") if fork else None
    init = child_signals  # Ctrl-C reaches the parent alone, which stops the pool
    # stopped at once by an interrupt (its queued solves cancelled, its workers terminated)
    with stoppable_pool(max_workers=workers, mp_context=ctx, initializer=init) as pool:
        yield pool


def run_cases(
    fn: Callable,
    args: Sequence[tuple],
    pool: ProcessPoolExecutor | None,
    *,
    labels: Sequence[str],
    stage: str,
    cost: Sequence[float] | None = None,
) -> list:
    """fn(*a) for every a of ``args``, in this process or on ``pool``; the results in the
    order of ``args`` (progress on stderr from this process, one step per result, in that
    order). ``cost``: on a pool, the costliest are submitted first (a shorter tail)."""
    progress.begin(len(args), stage)
    out = []
    if pool is None:
        for a, label in zip(args, labels, strict=True):
            out.append(fn(*a))
            progress.step(label)
        return out
    order = range(len(args)) if cost is None else sorted(range(len(args)), key=lambda i: -cost[i])
    submitted = {i: pool.submit(fn, *args[i]) for i in order}
    for i, label in enumerate(labels):
        out.append(submitted[i].result())
        progress.step(label)
    return out
