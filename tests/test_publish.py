"""`vsaopt publish` is deterministic: run twice, it writes byte-identical files.

The OCP problems and the OCP sweeps (heavy=False skips them, to keep the suite fast) are
covered by their own tests (test_ocp_optimal: results written twice are identical); this one
checks the closed-form products, the spring report, the baseline sweeps (run with two
workers: their points.jsonl must not depend on which point finished first) and the README
block. Wall-clock timings are never in committed files: they go to ``timings.json`` /
``timings.jsonl`` (git-ignored), the only files allowed to differ.

The sweeps of the copied problems/ are thinned to at most SWEEP_POINTS points per range
(26 and 11 in the shipped files; they took two thirds of this test's time): every product
is still written, by two workers finishing in either order; how many points a range has
is not what determinism depends on.
"""

import json
import re
import shutil
import tomllib
from pathlib import Path

from vsaopt.publish import publish

ROOT = Path(__file__).resolve().parents[1]
TIMINGS = ("timings.json", "timings.jsonl")
SWEEP_POINTS = 5


def _thin_sweeps(problems: Path) -> int:
    """Every ``num = N`` of the sweep files under ``problems`` capped at SWEEP_POINTS;
    returns how many ranges were thinned."""
    thinned = 0
    for path in sorted(problems.glob("*.toml")):
        text = path.read_text()
        if tomllib.loads(text).get("kind") != "sweep":
            continue

        def cap(m):
            return f"num = {min(int(m.group(1)), SWEEP_POINTS)}"

        new, k = re.subn(r"num = (\d+)", cap, text)
        path.write_text(new)
        thinned += k
    return thinned


def _files(root: Path) -> dict:
    return {
        p.relative_to(root): p.read_bytes()
        for p in sorted((root / "results").rglob("*"))
        if p.is_file() and p.name not in TIMINGS
    }


def test_publish_twice_gives_byte_identical_files(tmp_path):
    shutil.copytree(ROOT / "problems", tmp_path / "problems")
    assert _thin_sweeps(tmp_path / "problems") >= 2  # sweep-ball-mass, sweep-throw-speed
    shutil.copy(ROOT / "README.md", tmp_path / "README.md")
    publish(tmp_path, figures=False, heavy=False)
    first = _files(tmp_path)
    readme = (tmp_path / "README.md").read_text()
    publish(tmp_path, figures=False, heavy=False)
    second = _files(tmp_path)
    assert first.keys() == second.keys()
    assert len(first) > 10
    for k in first:
        assert first[k] == second[k], k
    assert (tmp_path / "README.md").read_text() == readme
    assert "(run `vsaopt publish`)" not in readme
    # no timing column or key in any published table
    for k, data in first.items():
        if k.suffix in (".md", ".csv", ".tex", ".json", ".jsonl"):
            text = data.decode()
            assert "solve_time_s" not in text, k
            assert '"seconds"' not in text, k
    # points.jsonl is in point order
    pts = tmp_path / "results" / "sweeps" / "sweep-ball-mass" / "points.jsonl"
    idx = [json.loads(x)["index"] for x in pts.read_text().splitlines()]
    assert idx == sorted(idx) == list(range(len(idx)))
