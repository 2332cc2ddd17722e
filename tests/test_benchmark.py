"""The benchmark's two independent NLPs agree, and its report is complete (small N).

tests/benchmarks/handwritten_ocp.py writes the optimal-stiffness ``positive`` OCP out
flat, with the physics inlined; vsaopt.ocp builds it from the actuator modules. They are
the same discrete problem, so their Ipopt optima must agree to the solver's tolerance
(the problem file's ocp.ipopt_tol on the scaled problem; 1e-7 relative on the energy leaves
room for a different path to the same local optimum).
"""

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "benchmarks"))

import bench_ocp  # noqa: E402

from vsaopt.config.problem import load_problem  # noqa: E402


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    rc = bench_ocp.main(
        [
            "--out",
            str(out),
            "--ns",
            "20",
            "30",
            "40",
            "--repeat",
            "1",
            "--no-jit",
            "--detail-n",
            "20",
            "--multistart-n",
            "20",
            "--starts",
            "3",
            "--sweep-n",
            "20",
            "--sweep-masses",
            "0.14",
            "0.16",
            "--no-commands",
        ]
    )
    assert rc == 0
    return json.loads((out / "bench_ocp.json").read_text()), (out / "bench_ocp.md").read_text()


def test_handwritten_script_and_library_agree(report):
    data, _md = report
    assert len(data["rows"]) == 2 * 2 * 3  # transcriptions x designs x N
    for row in data["rows"]:
        ours, hand = row["ours"], row["hand"]
        assert ours["status"] == hand["status"] == "Solve_Succeeded", row
        assert ours["objective_J"] == pytest.approx(hand["objective_J"], rel=1e-7), row


def test_breakdown_adds_up(report):
    data, md = report
    for b in data["breakdown"]:
        assert b["status"] == "Solve_Succeeded"
        assert 0 < b["functions_s"] < b["solve_s"]
        assert b["ipopt_s"] == pytest.approx(b["solve_s"] - b["functions_s"])
    tol_rows = data["tolerance"]
    assert {r["tol"] for r in tol_rows} == set(bench_ocp.TOLS)
    for r in tol_rows:  # a looser tolerance stops no later and moves the optimum little
        # the tolerance table's reference is the tightest tolerance
        ref = next(q for q in tol_rows if q["design"] == r["design"] and q["tol"] == 1e-9)
        # Ipopt's path is the same until the looser test is met, but its final barrier
        # steps may differ: a few iterations of slack
        assert r["iterations"] <= ref["iterations"] + 5
        # tol 1e-6 moves the serial optimum by 3e-4 relative at N = 400 (bench_ocp.md)
        assert r["objective_J"] == pytest.approx(ref["objective_J"], rel=1e-3)
    assert md.count("build+solve time ~ N^") == 4  # per transcription x design
    # benchmarked with the problem file's Ipopt settings, as `vsaopt solve` runs it
    assert data["meta"]["ipopt"]["tol"] == load_problem("optimal-stiffness").settings.ocp.ipopt_tol
    for section in (
        "## Targets",
        "## Warm start",
        "## Where the time goes",
        "## Ipopt tolerance",
        "## Safe Ipopt options",
        "## Multi-start",
        "## Sweep throughput",
        "## SX arithmetic",
    ):
        assert section in md
    assert {r["design"] for r in data["fast_sx"]} == {"antagonistic", "serial"}
    assert all(min(r["plain_build_s"], r["fast_build_s"]) > 0 for r in data["fast_sx"])


def test_cases_and_new_sections(report, capsys):
    """Every case times build, setup and solve and carries both option sets; the
    multi-start and sweep sections are complete; a reused solver's sweep has one miss."""
    data, _md = report
    for row in data["rows"]:
        for part in (row["ours"], row["hand"]):
            assert min(part["build_s"], part["setup_s"], part["solve_s"]) > 0
        assert set(row["options"]) >= {"ipopt_default", "safe", "confirmed"}
    ms = data["multistart"]
    assert len(ms["rows"]) == 3
    assert sum(c["count"] for c in ms["optima"]) == sum(
        r["status"] == "Solve_Succeeded" for r in ms["rows"]
    )
    modes = {(r["design"], r["mode"]): r for r in data["sweep"]}
    assert len(modes) == 2 * len(bench_ocp.SWEEP_MODES)
    for (_d, mode), r in modes.items():
        assert r["all_succeeded"]
        if mode == "reused":  # the same NLP up to rounding (warm starts may find another
            # local optimum: 0.075 J away at N = 20)
            assert r["max_objective_diff_J"] < 1e-6
            assert (r["cache_misses"], r["cache_hits"]) == (1, 1)


def test_json_lines(tmp_path, capsys):
    """One JSON line per case with the issue's keys (--ns/--designs/--transcriptions)."""
    rc = bench_ocp.main(
        [
            "--out",
            str(tmp_path),
            "--ns",
            "20",
            "--designs",
            "serial",
            "--transcriptions",
            "trapezoidal",
            "--repeat",
            "1",
            "--cases-only",
        ]
    )
    assert rc == 0
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines() if x.startswith("{")]
    cases = [x for x in lines if x["kind"] == "case"]
    assert len(cases) == 1
    keys = ("design", "transcription", "N", "build_s", "setup_s", "solve_s", "iterations")
    assert set(keys) | {"objective_J"} <= set(cases[0])
    assert (cases[0]["design"], cases[0]["transcription"], cases[0]["N"]) == (
        "serial",
        "trapezoidal",
        20,
    )


def test_command_targets_render_what_limits_them(tmp_path):
    """The command targets' lines from measured timings: each says met or NOT met and
    the share of the parts switched off (a real `vsaopt list` timing, and the other
    commands' rows built from it so that the test stays fast)."""
    wall = bench_ocp.time_command(["list"], 1, tmp_path)
    assert wall > 0
    runs = [
        {"name": name, "wall_s": wall * (i + 1)}
        for i, (name, _, _) in enumerate(bench_ocp.COMMANDS)
    ]
    tp = [
        {
            "workers": 2,
            "warm_start": w,
            "reuse_solvers": r,
            "points_per_s": 3.0 + w + 0.5 * r,
            "ipopt_iterations": 1000 * (3 - 2 * w),
            "iterations_per_point": 20.0 * (3 - 2 * w),
        }
        for w, r in ((False, False), (True, False), (False, True), (True, True))
    ]
    lines = bench_ocp._command_targets({"runs": runs, "throughput": tp})
    assert len(lines) == 2 + len(tp) + 1
    assert all(("met" in x) for x in lines[:-1])
    assert "reading map" in lines[0]
    assert "studies cost" in lines[1]
    # the limits line from the rows: iterations x1/3 with warm start, points/s x4/3
    assert "iterations x0.33" in lines[-1]
    assert "points/s only x1.33" in lines[-1]
    assert bench_ocp._command_targets({}) == [
        "- Command targets not measured in this run (--no-commands)."
    ]


def test_census_counts_solves_structures_and_times():
    """census records every OCP solve (build, setup, Ipopt, structure key); a sweep point's
    parts add up to no more than the point, and reused solvers serve later points with
    the structures of the first."""
    cold = bench_ocp._sweep_point_census(points=1, reuse=False)
    reused = bench_ocp._sweep_point_census(points=1, reuse=True)
    for r in (cold, reused):
        assert r["solves_per_point"] == 4  # baseline and optimum, per design
        parts = sum(r[f"{k}_per_point"] for k in ("build_s", "setup_s", "solve_s"))
        assert 0 < parts < r["point_s"]
    assert cold["structures"] == 4
    assert reused["structures"] == 4
    # a hit's setup is the cache lookup (structure key), far below an nlpsol setup
    assert reused["setup_s_per_point"] < cold["setup_s_per_point"]


def test_command_targets_with_census_lines(tmp_path):
    """The census lines are computed from their rows: solves vs structures, and the bound
    on points/s once builds and setups are gone."""
    runs = [{"name": name, "wall_s": 1.0 + i} for i, (name, _, _) in enumerate(bench_ocp.COMMANDS)]
    point = {
        "points": 10,
        "point_s": 0.5,
        "build_s_per_point": 0.1,
        "setup_s_per_point": 0.15,
        "solve_s_per_point": 0.2,
        "solves_per_point": 4,
        "structures": 40,
    }
    commands = {
        "runs": runs,
        "throughput": [],
        "census": {
            "wall_s": 20.0,
            "solves": 18,
            "structures": 17,
            "setup_s": 5.0,
            "solve_s": 9.0,
            "build_s": 2.0,
        },
        "sweep_point": [
            point | {"reuse_solvers": False},
            point
            | {"reuse_solvers": True, "setup_s_per_point": 0.01, "point_s": 0.4, "structures": 4},
        ],
    }
    text = "\n".join(bench_ocp._command_targets(commands))
    assert "18 solves of 17 distinct structures" in text
    assert "save at most 1 setups" in text
    assert "would still take 0.250 s" in text  # 0.5 - 0.1 - 0.15
    assert "x2.00 at most" in text
    assert "the rest, 0.050 s" in text
    assert "(x1.25 points/s)" in text  # 0.5 / 0.4
