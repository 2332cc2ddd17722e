"""Run: the problem kinds' runner, sweeps and their store; solve, then hand results to
vsaopt.reports."""

from __future__ import annotations

from vsaopt.core.errors import InputError, excerpt
from vsaopt.core.fields import got

#: Most local worker processes of a sweep (`vsaopt sweep --workers`, ``vsaopt.sweep``).
WORKERS_MAX = 256


def check_workers(workers: object, name: str = "workers") -> int:
    """``workers`` if it is an int in 1..WORKERS_MAX; TypeError for a non-int, InputError
    (one line) out of range, each naming ``name``."""
    if isinstance(workers, bool) or not isinstance(workers, int):
        raise TypeError(f"{name}: expected an int in 1..{WORKERS_MAX}, got {got(workers)}")
    if not 1 <= workers <= WORKERS_MAX:
        raise InputError(f"{name} must be an integer in 1..{WORKERS_MAX}, got {excerpt(workers)}")
    return workers
