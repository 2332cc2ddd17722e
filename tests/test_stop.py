"""Prompt stops: an interrupt ends a run whose pool still has running and queued jobs at
once, leaving no process behind (vsaopt.core.parallel.stoppable_pool / terminate_pool).

Each case runs a small script in a subprocess whose pool's jobs sleep 20 s each (the old
pools waited for them: 20 s and more); the script is signalled once its workers run, and
must be gone within STOP_S. The margin is generous against a loaded machine: measured
0.1-0.3 s on 2 busy cores, against 48 s before (device-limited-throw --workers 2)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

#: The most a stop may take [s] (the issue's bound; measured 0.1-0.3 s).
STOP_S = 2.0

_POOLS = {
    "ordered_map": """
        import time
        from vsaopt.core.parallel import ordered_map
        def job(i):
            print("running", flush=True)
            time.sleep(20)
        ordered_map(job, 8, 2)
    """,
    "local_pool": """
        import time
        from vsaopt.studies.multistart import local_pool
        with local_pool(2) as pool:  # spawned workers, as device-limited-throw's
            pool.submit(print, "running", flush=True)
            futures = [pool.submit(time.sleep, 20) for _ in range(8)]
            futures[0].result()
    """,
    "local_pool_fork": """
        import time
        from vsaopt.studies.multistart import local_pool
        with local_pool(2, fork=True) as pool:
            pool.submit(print, "running", flush=True)
            futures = [pool.submit(time.sleep, 20) for _ in range(8)]
            futures[0].result()
    """,
}

_WRAP = """
import signal, sys
from vsaopt.cli import _install_handlers
_install_handlers()  # the CLI's: SIGTERM unwinds like Ctrl-C
try:
{body}
except KeyboardInterrupt:
    print("stopped", file=sys.stderr)
    sys.exit(130)
"""


def _children(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry))
    return out + [g for c in out for g in _children(c)]


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("pool", list(_POOLS))
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_interrupt_stops_the_pool_at_once(pool, sig):
    body = textwrap.indent(textwrap.dedent(_POOLS[pool]), "    ")
    with subprocess.Popen(
        [sys.executable, "-c", _WRAP.format(body=body)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    ) as proc:
        try:
            assert "running" in proc.stdout.readline()  # a worker runs a job (or both)
            time.sleep(0.3)  # the other worker takes its first sleep
            kids = _children(proc.pid)
            start = time.monotonic()
            # Ctrl-C reaches the whole process group; SIGTERM (kill PID) the parent only
            (os.killpg if sig == signal.SIGINT else os.kill)(proc.pid, sig)
            _, err = proc.communicate(timeout=60)
            took = time.monotonic() - start
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.communicate()
    assert len(kids) >= 2
    assert proc.returncode == 130, err
    assert err.strip() == "stopped"  # one line: no worker's traceback
    assert took < STOP_S, f"stopped in {took:.2f} s"
    time.sleep(0.2)
    assert [k for k in kids if _alive(k)] == []
