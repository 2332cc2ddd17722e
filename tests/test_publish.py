"""`vsaopt publish` is deterministic: run twice, it writes byte-identical files.

The OCP problems and the OCP sweeps (heavy=False skips them, to keep the suite fast) are
covered by their own tests (test_ocp_optimal: results written twice are identical); this one
checks the closed-form products, the spring report, the composed problems that decide nothing
(among them the baseline sweeps, solved on two workers: their sweep.csv must not depend on
which NLP finished first) and the README block. Wall-clock timings are never in committed
files: they go to ``timings.json`` / ``timings.jsonl`` (git-ignored), the only files allowed
to differ.

The sweeps of the copied problems/ are thinned to at most SWEEP_POINTS points per range or
list of values (26 and 11 in the shipped baseline sweeps; they took two thirds of this test's
time): every product is still written, by two workers finishing in either order; how many
points a range has is not what determinism depends on.
"""

import csv
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from vsaopt.publish import publish

#: two publishes end to end (tests/conftest.py: run first)
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
TIMINGS = ("timings.json", "timings.jsonl")
SWEEP_POINTS = 5


def _thin_sweeps(problems: Path) -> int:
    """Every ``num = N`` of the kind-based sweep files under ``problems``, and every composed
    study's ``[sweep] values`` list, capped at SWEEP_POINTS; returns how many were thinned."""
    thinned = 0
    for path in sorted(problems.glob("*.toml")):
        text = path.read_text()
        raw = tomllib.loads(text)
        if raw.get("kind") == "sweep":

            def cap(m):
                return f"num = {min(int(m.group(1)), SWEEP_POINTS)}"

            new, k = re.subn(r"num = (\d+)", cap, text)
        elif isinstance(raw.get("sweep"), dict) and "task" in raw:

            def cap(m):
                kept = ", ".join(v.strip() for v in m.group(1).split(",")[:SWEEP_POINTS])
                return f"values = [{kept}]"

            new, k = re.subn(r"^values = \[([^\]]*)\]", cap, text, flags=re.M)
        else:
            continue
        path.write_text(new)
        thinned += k
    return thinned


def _files(root: Path) -> dict:
    return {
        p.relative_to(root): p.read_bytes()
        for p in sorted((root / "results").rglob("*"))
        if p.is_file() and p.name not in TIMINGS
    }


_PUBLISH = """import sys
from pathlib import Path

from vsaopt.publish import publish

if __name__ == "__main__":
    publish(Path(sys.argv[1]), figures=False, heavy=False)
"""


def _checkout(root: Path) -> None:
    shutil.copytree(ROOT / "problems", root / "problems")
    assert _thin_sweeps(root / "problems") >= 2  # sweep-ball-mass, sweep-throw-speed
    (root / "docs").mkdir()
    shutil.copy(ROOT / "docs" / "results.md", root / "docs" / "results.md")


def test_publish_twice_gives_byte_identical_files(tmp_path):
    """Two runs, at the same time (the second in another process, so no in-process state
    is shared): one into a fresh checkout, one over the committed results/ (as `vsaopt
    publish` runs in the repository: every file rewritten, none appended to). Every file
    the first writes, the second writes with the same bytes, and the same docs/results.md."""
    one, two = tmp_path / "one", tmp_path / "two"
    _checkout(one)
    _checkout(two)
    shutil.copytree(ROOT / "results", two / "results")
    # the one input publish reads from results/ (measured by `vsaopt sweep sweep-throughput
    # --measure-throughput`, quoted in the README when present): not in a fresh checkout
    for f in (two / "results" / "sweeps" / "sweep-throughput").glob("throughput.*"):
        f.unlink()
    (tmp_path / "publish.py").write_text(_PUBLISH)
    env = os.environ | {"MPLBACKEND": "Agg"}
    other = subprocess.Popen(
        [sys.executable, str(tmp_path / "publish.py"), str(two)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        publish(one, figures=False, heavy=False)
    finally:
        out, err = other.communicate(timeout=600)
    assert other.returncode == 0, err
    first = _files(one)
    readme = (one / "docs" / "results.md").read_text()
    second = _files(two)
    # the second holds the committed results of the heavy problems besides
    second = {k: v for k, v in second.items() if k in first}
    assert first.keys() == second.keys()
    assert len(first) > 10
    for k in first:
        assert first[k] == second[k], k
    assert (two / "docs" / "results.md").read_text() == readme
    assert "(run `vsaopt publish`)" not in readme
    # no timing column or key in any published table
    for k, data in first.items():
        if k.suffix in (".md", ".csv", ".tex", ".json", ".jsonl"):
            text = data.decode()
            assert "solve_time_s" not in text, k
            assert '"seconds"' not in text, k
    # a composed sweep's table is in the file's order of values, whichever NLP finished first
    with (one / "results" / "sweep-ball-mass" / "sweep.csv").open() as f:
        masses = [float(r["task.ball_mass_kg"]) for r in csv.DictReader(f)]
    assert masses == pytest.approx([0.05 * i for i in range(SWEEP_POINTS)], abs=1e-12)
