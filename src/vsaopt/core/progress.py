"""Progress of a long run, and whether Ipopt should print: set by the CLI (stderr, ``-q``,
``-v``), silent by default (the library and its tests print nothing)."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from contextvars import ContextVar
from dataclasses import dataclass, field

#: Seconds a run must have taken before progress lines appear (short runs stay quiet).
QUIET_FOR_S = 2.0


@dataclass
class Reporter:
    """Prints "[i/n] label (elapsed)" lines to ``write`` once QUIET_FOR_S have passed."""

    write: Callable[[str], None] = field(default=lambda s: print(s, file=sys.stderr))
    start: float = field(default_factory=time.monotonic)
    total: int = 0
    done: int = 0
    what: str = ""

    def begin(self, total: int, what: str) -> None:
        self.total, self.done, self.what = total, 0, what

    def step(self, label: str) -> None:
        self.done += 1
        elapsed = time.monotonic() - self.start
        if elapsed >= QUIET_FOR_S:
            of = f"/{self.total}" if self.total else ""
            self.write(f"[{self.done}{of}] {self.what}{label} ({elapsed:.0f} s)")


REPORTER: ContextVar[Reporter | None] = ContextVar("vsaopt_progress", default=None)
#: Whether Ipopt prints its own iterations (``vsaopt solve -v``).
VERBOSE: ContextVar[bool] = ContextVar("vsaopt_verbose", default=False)
#: Processes a problem's independent OCPs may run on (vsaopt solve --workers N).
WORKERS: ContextVar[int] = ContextVar("vsaopt_workers", default=1)


def begin(total: int, what: str = "") -> None:
    """A run of ``total`` steps starts (no-op without a reporter)."""
    r = REPORTER.get()
    if r is not None:
        r.begin(total, what)


def step(label: str) -> None:
    """One step of the run is done (no-op without a reporter)."""
    r = REPORTER.get()
    if r is not None:
        r.step(label)
