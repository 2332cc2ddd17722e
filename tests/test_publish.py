"""`vsaopt publish` is deterministic: the same inputs give identical tables.

The OCP problems and sweeps (heavy=False skips them, to keep the suite fast) are covered by
their own tests; this one checks the closed-form products, the spring report and the baseline
sweeps, and the README block. Wall-clock measurements (columns and keys ending in
``time_s`` or named ``seconds``) are the only entries allowed to differ between runs; they
are dropped before comparing.
"""

import csv
import io
import json
import shutil
from pathlib import Path

from vsaopt.publish import publish

ROOT = Path(__file__).resolve().parents[1]


def _timing(key: str) -> bool:
    return key.endswith("time_s") or key == "seconds"


def _strip(v):
    if isinstance(v, dict):
        return {k: _strip(x) for k, x in v.items() if not _timing(k)}
    if isinstance(v, list):
        return [_strip(x) for x in v]
    return v


def _content(p: Path):
    text = p.read_text()
    if p.suffix == ".json":
        return _strip(json.loads(text))
    if p.suffix == ".jsonl":
        return sorted(json.dumps(_strip(json.loads(x)), sort_keys=True) for x in text.splitlines())
    if p.suffix == ".csv":
        rows = list(csv.DictReader(io.StringIO(text)))
        return [_strip(r) for r in rows]
    if "time_s" in text or "time\\_s" in text:  # timing column: compared via the CSV twin
        return None
    return text


def _tables(root: Path) -> dict:
    return {
        p.relative_to(root): _content(p)
        for p in sorted((root / "results").rglob("*"))
        if p.suffix in (".md", ".csv", ".tex", ".json", ".jsonl")
    }


def test_publish_twice_gives_identical_tables(tmp_path):
    shutil.copytree(ROOT / "problems", tmp_path / "problems")
    shutil.copy(ROOT / "README.md", tmp_path / "README.md")
    publish(tmp_path, figures=False, heavy=False)
    first = _tables(tmp_path)
    readme = (tmp_path / "README.md").read_text()
    publish(tmp_path, figures=False, heavy=False)
    second = _tables(tmp_path)
    assert first.keys() == second.keys()
    assert len(first) > 10
    for k in first:
        assert first[k] == second[k], k
    assert (tmp_path / "README.md").read_text() == readme
    assert "(run `vsaopt publish`)" not in readme
