"""Solving sweep points: in this process, on local worker processes, or on Dask.

Workers receive plain data (a point's validated, frozen Settings and the warm start of its
chain predecessor), never paths or live objects. A chain is run in order (each point
warm-started from the one before); chains run in parallel. A dead local worker, a lost Dask
scheduler or no Dask worker for a while stops the sweep (SweepInterrupted) with the
finished points kept.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import math
import os
import re
import sys
import threading
import time

from vsaopt.config.problem import problem_of
from vsaopt.config.settings import Settings
from vsaopt.core.errors import InputError, SolverFailed, SweepInterrupted, VsaoptError, excerpt
from vsaopt.physics.designs import get_design

#: Seconds without any Dask worker (or without the scheduler) before a sweep stops.
DASK_LOST_TIMEOUT_S = 60.0


def dask_timeout() -> float:
    """Seconds without any Dask worker before a sweep stops: $VSAOPT_DASK_TIMEOUT if set
    (non-empty), else DASK_LOST_TIMEOUT_S; InputError (one line, naming the variable)
    unless it is a finite, positive number."""
    raw = os.environ.get("VSAOPT_DASK_TIMEOUT", "")
    if not raw.strip():
        return DASK_LOST_TIMEOUT_S
    try:
        value = float(raw) if len(raw) <= 40 else math.nan
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise InputError(
            f"VSAOPT_DASK_TIMEOUT={excerpt(raw)}: expected a finite, positive number of "
            f"seconds (default {DASK_LOST_TIMEOUT_S:g}), or unset"
        )
    return value


class Progress:
    """A progress bar with ETA on a terminal, one plain line per point otherwise."""

    def __init__(self, total: int, *, stream=None) -> None:
        self.total, self.done, self.t0 = total, 0, time.perf_counter()
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.lock = threading.Lock()

    def step(self, pid: str, status: str) -> None:
        with self.lock:
            self.done += 1
            el = time.perf_counter() - self.t0
            eta = el / self.done * (self.total - self.done)
            if self.tty:
                n = int(30 * self.done / max(self.total, 1))
                bar = "#" * n + "-" * (30 - n)
                self.stream.write(f"\r[{bar}] {self.done}/{self.total} ETA {eta:5.0f} s")
                if self.done == self.total:
                    self.stream.write("\n")
            else:
                self.stream.write(
                    f"[{self.done}/{self.total}] point {pid} {status} "
                    f"(elapsed {el:.1f} s, ETA {eta:.0f} s)\n"
                )
            self.stream.flush()


def flatten(doc: dict) -> dict:
    """The scalar figures of a solve document, keyed design.key / design.objective.key."""
    row = {}
    for design, d in doc.get("designs", {}).items():
        for k, v in d.items():
            if isinstance(v, int | float | str | bool) or v is None:
                row[f"{design}.{k}"] = v
    for r in doc.get("results", []):
        design = r.get("design")
        if get_design(design).has_drive_forms and r.get("serial_drive") == "input":
            design = f"{design}_input"  # the deflection form, apart from the paper's form
        prefix = f"{design}.{r.get('objective')}"
        for k, v in r.items():
            if k not in ("design", "objective", "serial_drive") and (
                isinstance(v, int | float | str | bool) or v is None
            ):
                row[f"{prefix}.{k}"] = v
    if "release_speed_rad_per_s" in doc:
        row["release_speed_rad_per_s"] = doc["release_speed_rad_per_s"]
    return row


def solve_point(name: str, settings: Settings, warm: dict | None = None) -> dict:
    """Solve one point from plain data; returns {'row', 'status', 'warm', 'seconds'}.

    Runs in a worker process: the point's settings were validated when the sweep loaded
    (a frozen Settings carries valid values only). With ``ocp.reuse_solvers`` its OCPs are
    built parametric and solved by the solvers of this process's cache
    (vsaopt.ocp.cache.process_cache): the same numbers whatever the process solved before.
    """
    import warnings

    from vsaopt.ocp.cache import process_cache, reusing
    from vsaopt.run.runner import solve_problem_full

    warnings.simplefilter("ignore")  # numerical warnings never reach the user as noise
    t0 = time.perf_counter()
    scope = reusing(process_cache()) if settings.ocp.reuse_solvers else contextlib.nullcontext()
    try:
        prob = problem_of(settings, name)
        with scope:
            doc, _, warm_out = solve_problem_full(prob, None, figures=False, warm_start=warm)
        status, row = "ok", flatten(doc)
    except SolverFailed as exc:
        status, warm_out, row = f"solver-failed: {exc}", None, {}
    except VsaoptError as exc:
        status, warm_out, row = f"error: {exc}", None, {}
    return {"row": row, "status": status, "warm": warm_out, "seconds": time.perf_counter() - t0}


def _orphan_guard(parent: int) -> None:
    """In a worker process: exit once the sweep's process is gone (killed with SIGKILL, the
    pool cannot tell its workers), so that no orphan keeps solving."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def run_local(workers, name, jobs, warm, record) -> None:
    """Chains on local worker processes; Ctrl-C or a dead worker stops after finished points."""
    import multiprocessing as mp
    from concurrent.futures.process import BrokenProcessPool

    from vsaopt.core.parallel import terminate_pool

    ctx = mp.get_context("spawn")
    stop = threading.Event()
    with cf.ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=_orphan_guard, initargs=(os.getpid(),)
    ) as pool:

        def lane_runner(job):
            prev = None
            for pt, rec in job:
                if stop.is_set():
                    return
                res = pool.submit(solve_point, name, pt.settings, prev if warm else None).result()
                if rec:
                    record(pt, res)
                prev = res["warm"]

        with cf.ThreadPoolExecutor(max_workers=max(1, min(workers, len(jobs)))) as threads:
            futures = [threads.submit(lane_runner, job) for job in jobs]
            try:
                for f in futures:
                    f.result()
            except BrokenProcessPool:
                stop.set()
                raise SweepInterrupted(
                    "a worker process died; finished points are kept, rerun with --resume"
                ) from None
            except KeyboardInterrupt:
                stop.set()
                terminate_pool(pool)  # the points being solved are not waited for
                raise


_ADDRESS = re.compile(
    r"(?:(?:tcp|tls|ucx|ws|wss)://)?(?:[A-Za-z0-9](?:[A-Za-z0-9._-]{0,252})|\[[0-9A-Fa-f:.]+\])"
    r"(?::[0-9]{1,5})?"
)


def check_scheduler_address(address: str, option: str = "--scheduler") -> None:
    """Refuse, before any work, a scheduler address (``option`` names it) that is not a
    Dask address."""
    if len(address) > 300 or _ADDRESS.fullmatch(address) is None:
        raise InputError(
            f"{option} {excerpt(address)}: expected a Dask scheduler address such as "
            "tcp://HOST:8786 (protocol tcp, tls, ucx, ws or wss; host; optional port)"
        )
    port = re.search(r":([0-9]+)$", address)
    if port and not 0 < int(port.group(1)) < 65536:
        raise InputError(f"{option} {excerpt(address)}: port must be in 1..65535")


def _quiet_dask() -> None:
    """Dask's own logging (reconnect attempts, tracebacks of lost connections) stays off the
    terminal: vsaopt reports what happened in one line."""
    import logging

    import distributed  # noqa: F401 - its logging configuration first, then switched off

    logging.disable(logging.CRITICAL)  # vsaopt itself does not log


def connect(address: str):
    """A Dask distributed Client for the scheduler at ``address``."""
    check_scheduler_address(address)
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--scheduler needs dask distributed: pip install 'vsaopt[dask]'") from None
    _quiet_dask()
    try:
        return Client(address, timeout="10s")
    except Exception as exc:  # noqa: BLE001 - any failure to connect is one line
        reason = " ".join(str(exc).split())[:120] or exc.__class__.__name__
        raise InputError(f"--scheduler {address}: cannot connect ({reason})") from None


def _lost(what: str) -> SweepInterrupted:
    return SweepInterrupted(f"{what}; finished points are kept, resume with --resume")


def _workers_alive(client) -> int | None:
    """The number of workers the scheduler knows, or None if the scheduler cannot be asked."""
    try:
        return len(client.scheduler_info(n_workers=-1).get("workers", {}))
    except Exception:  # noqa: BLE001 - a lost scheduler shows as any of many errors
        return None


def run_dask(client, name, jobs, warm, record, *, lost_after: float | None = None) -> None:
    """Chains on a Dask cluster (each point depends on its chain's previous one); closes the
    client. A lost scheduler, or no worker for ``lost_after`` seconds (default
    DASK_LOST_TIMEOUT_S, or $VSAOPT_DASK_TIMEOUT), stops the sweep: SweepInterrupted."""
    import uuid

    from distributed import wait

    limit = dask_timeout() if lost_after is None else lost_after
    tag = uuid.uuid4().hex[:8]
    try:
        keep, futures = [], {}
        for job in jobs:
            prev = None
            for pt, rec in job:
                fut = client.submit(
                    _dask_point,
                    name,
                    pt.settings,
                    prev if warm else None,
                    pure=False,
                    key=f"vsaopt-{pt.point_id}-{tag}-{len(keep)}",
                )
                keep.append(fut)
                if rec:
                    futures[fut] = pt
                prev = fut
        pending = set(futures)
        bad_since = None
        while pending:
            try:
                done, pending = wait(list(pending), timeout=1.0, return_when="FIRST_COMPLETED")
                pending = set(pending)
            except TimeoutError:
                done = set()
            except Exception:  # noqa: BLE001
                raise _lost("lost the Dask scheduler") from None
            for fut in done:
                if fut.status == "finished":
                    try:
                        res = fut.result(timeout=30)
                    except Exception:  # noqa: BLE001
                        raise _lost("lost the Dask scheduler") from None
                    record(futures[fut], res)
                elif fut.status == "error":  # the task raised outside solve_point's catch
                    exc = fut.exception()
                    reason = " ".join(str(exc).split())[:120] or type(exc).__name__
                    record(
                        futures[fut],
                        {"row": {}, "status": f"error: {reason}", "warm": None, "seconds": 0.0},
                    )
                else:  # cancelled or lost: the scheduler is gone
                    raise _lost("lost the Dask scheduler")
            n = _workers_alive(client) if pending else 1
            if n:
                bad_since = None
                continue
            bad_since = bad_since or time.monotonic()
            if time.monotonic() - bad_since > limit:
                what = "lost the Dask scheduler" if n is None else "no Dask worker left"
                raise _lost(f"{what} (for {limit:g} s)")
    finally:
        with contextlib.suppress(Exception):  # closing a lost connection
            client.close(timeout=5)


def _dask_point(name: str, settings: Settings, prev: dict | None) -> dict:
    """Dask task: the previous point's result (a finished future's value) gives the warm start."""
    return solve_point(name, settings, prev["warm"] if prev else None)
