"""The sized-OCP benchmark runs and prints the fields issue 13 asks of it (no timing
asserted: speed targets live in the benchmark, not in tests)."""

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "benchmarks"))

import bench_sized  # noqa: E402

from vsaopt.config.build import baseline_spec, sizing_settings  # noqa: E402

#: one worker with test_realizable (tests/conftest.py): the spring search is shared
pytestmark = pytest.mark.xdist_group("sized-springs")


def test_bench_sized_prints_one_json_line_per_case(
    capsys, monkeypatch, realizable_problem, realizable_run
):
    """The benchmark sizes the springs of realizable-designs as conftest's run of that
    problem did: the same baseline, search settings and margin (asserted here), so it is
    given that run's (deterministic) search result instead of searching a third time (~15
    s); its OCP is built and solved as the benchmark does."""
    s = realizable_problem.settings  # what the run sized with
    calls = []

    def shared(design, base, settings, *, margin):
        assert base.spec == baseline_spec(s)
        assert base.release_speed == realizable_run.meta["release_speed_rad_per_s"]
        assert settings == sizing_settings(s)
        assert margin == s.sizing.limit_margin
        calls.append(design)
        return realizable_run.sized[design]

    monkeypatch.setattr(bench_sized, "sized_design", shared)
    rc = bench_sized.main(["--ns", "40", "--designs", "serial", "--repeat", "1"])
    assert calls == ["serial"]
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines() if x.startswith("{")]
    assert rc == 0
    assert len(lines) == 1
    row = lines[0]
    for key in (
        "design",
        "transcription",
        "N",
        "build_s",
        "setup_s",
        "solve_s",
        "iterations",
        "objective_J",
    ):
        assert key in row
    assert row["design"] == "serial"
    assert row["status"] == "Solve_Succeeded"
    assert row["N"] >= 40
