"""The sized-OCP benchmark runs and prints the fields issue 13 asks of it (no timing
asserted: speed targets live in the benchmark, not in tests)."""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "benchmarks"))

import bench_sized  # noqa: E402


def test_bench_sized_prints_one_json_line_per_case(capsys):
    rc = bench_sized.main(["--ns", "40", "--designs", "serial", "--repeat", "1"])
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
