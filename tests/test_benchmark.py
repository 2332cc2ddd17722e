"""The benchmark's two independent NLPs are one NLP, and its report is complete (small N).

tests/benchmarks/handwritten_ocp.py writes the optimal-stiffness ``positive`` OCP out
flat, with the physics inlined; vsaopt.ocp builds it from the actuator modules. They are
the same discrete problem: the same variables, bounds and guess, f and g equal to
round-off wherever both are evaluated (the guess, a random point, each one's optimum), and
each one's Ipopt optimum a KKT point of the other's NLP. Their two optima are not
compared with each other: the two builds round differently, which may move Ipopt's path
to another local optimum on another machine.
"""

import json
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "benchmarks"))

import bench_ocp  # noqa: E402
from handwritten_ocp import build as build_hand  # noqa: E402
from handwritten_ocp import build_and_solve  # noqa: E402

from nlp_checks import assert_kkt, assert_same_nlp_at  # noqa: E402
from vsaopt.config.problem import load_problem  # noqa: E402
from vsaopt.ocp import build_problem, solve  # noqa: E402

#: one worker (tests/conftest.py): the report and the setup are computed once
pytestmark = pytest.mark.xdist_group("test_benchmark")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    rc = bench_ocp.main(
        [
            "--out",
            str(out),
            "--ns",  # three meshes: the report fits the time's exponent in N to them
            "12",
            "16",
            "20",
            "--repeat",
            "1",
            "--no-jit",
            "--detail-n",
            "20",
            "--multistart-n",
            "20",
            "--warm-n",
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


def test_handwritten_script_and_library_both_converge(report):
    data, _md = report
    assert len(data["rows"]) == 2 * 2 * 3  # transcriptions x designs x N
    for row in data["rows"]:
        ours, hand = row["ours"], row["hand"]
        assert ours["status"] == hand["status"] == "Solve_Succeeded", row


@pytest.fixture(scope="module")
def setup():
    return bench_ocp._setup()


@pytest.mark.parametrize("tr", ["hermite-simpson", "trapezoidal"])
@pytest.mark.parametrize("design", ["antagonistic", "serial"])
def test_handwritten_script_and_library_are_one_nlp(setup, design, tr):
    """The same variables (names, sizes, order), bounds, guess and objective scale bit for
    bit; f and g to round-off at the guess, a random point and both optima
    (tests/nlp_checks.py, SAME_TOL); each optimum a KKT point of the other's NLP."""
    su, n = setup, 20
    lib = build_problem(bench_ocp._spec(design, n, su, tr), su.traj, su.model, profile=su.prof)
    st = su.stiffness
    kw = {
        "transcription": tr,
        "k_min": st.k_min,
        "k_max": st.k_max,
        "rate_max": st.rate_max,
        "rate_penalty": st.rate_penalty,
        "k_start": st.k_start,
    }
    with bench_ocp.plain_casadi_operators():
        hand = build_hand(design, su.traj, su.prof, su.model, n, **kw)
        ipopt = bench_ocp.library_ipopt(su)
        hand_opt = build_and_solve(
            design, su.traj, su.prof, su.model, n, ipopt=ipopt, keep_x=True, **kw
        )
    names = [(name.replace("_", ""), size) for name, size in hand.names]
    assert [(name.replace("_", ""), size) for name, _, size, _ in lib.layout] == names
    assert np.array_equal(lib.x0, hand.x0)
    assert lib.objective_scale == hand.scale
    ours = solve(lib, ipopt_options=su.ipopt)
    theirs = SimpleNamespace(
        success=hand_opt["status"] == "Solve_Succeeded",
        status=hand_opt["status"],
        **{k: hand_opt[k] for k in ("x", "lam_x", "lam_g")},
    )
    rng = np.random.default_rng(1)
    near = lib.x0 + 0.1 * rng.standard_normal(lib.x0.size)
    assert_same_nlp_at(lib, hand, [lib.x0, near, ours.x, theirs.x], (design, tr))
    assert_kkt(hand, ours, "library optimum in the hand-written NLP")
    assert_kkt(lib, theirs, "hand-written optimum in the library's NLP")


def test_breakdown_adds_up(report):
    data, md = report
    for b in data["breakdown"]:
        assert b["status"] == "Solve_Succeeded"
        assert 0 < b["functions_s"] < b["solve_s"]
        assert b["ipopt_s"] == pytest.approx(b["solve_s"] - b["functions_s"])
    tol_rows = data["tolerance"]
    assert {r["tol"] for r in tol_rows} == set(bench_ocp.TOLS)
    for r in tol_rows:  # a looser tolerance moves the optimum little
        assert r["status"] == "Solve_Succeeded", r
        # the tolerance table's reference is the tightest tolerance. One problem from one
        # guess: Ipopt's iterates are the same until its barrier parameter reaches the
        # looser run's floor (tol / 11), so both stop in the same basin, near the same
        # optimum (tol 1e-6 moves the serial optimum by 3e-4 relative at N = 400,
        # bench_ocp.md). Their iteration counts are not compared: after that floor the
        # two runs take their own final steps, a machine-dependent number of them.
        ref = next(q for q in tol_rows if q["design"] == r["design"] and q["tol"] == 1e-9)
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
        # the objectives' differences to the cold sweep are reported, not bounded: a reused
        # solver's NLP is the plain one up to rounding (checked at the same points by
        # tests/test_ocp_cache.py), which may move Ipopt to another local optimum, as warm
        # starts do (0.075 J away at N = 20)
        assert np.isfinite(r["max_objective_diff_J"])
        if mode == "reused":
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
