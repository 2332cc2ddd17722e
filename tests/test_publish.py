"""`vsaopt publish` is deterministic: the same inputs give byte-identical tables."""

import shutil
from pathlib import Path

from vsaopt.publish import publish

ROOT = Path(__file__).resolve().parents[1]


def _tables(root: Path) -> dict:
    return {
        p.relative_to(root): p.read_bytes()
        for p in sorted((root / "results").rglob("*"))
        if p.suffix in (".md", ".csv", ".tex", ".json")
    }


def test_publish_twice_gives_identical_tables(tmp_path):
    shutil.copytree(ROOT / "problems", tmp_path / "problems")
    shutil.copy(ROOT / "README.md", tmp_path / "README.md")
    publish(tmp_path, figures=False)
    first = _tables(tmp_path)
    readme = (tmp_path / "README.md").read_text()
    publish(tmp_path, figures=False)
    second = _tables(tmp_path)
    assert first.keys() == second.keys()
    assert len(first) > 10
    for k in first:
        assert first[k] == second[k], k
    assert (tmp_path / "README.md").read_text() == readme
    assert "(run `vsaopt publish`)" not in readme
