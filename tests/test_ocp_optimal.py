"""Optimal stiffness OCPs: optimal <= baseline, independent re-evaluation, failures,
warm start, losses, writer (issue 3, items 3, 4 and 7)."""

import json
from dataclasses import replace

import numpy as np
import pytest

from nlp_checks import assert_kkt, assert_same_nlp_at
from vsaopt.core.errors import SolverFailed
from vsaopt.ocp import (
    ActuatorLosses,
    MotorLosses,
    OcpSpec,
    StiffnessSpec,
    build_problem,
    solve,
)
from vsaopt.physics.model import Model
from vsaopt.reports.optimal import write_optimal_stiffness
from vsaopt.studies.optimal import reevaluate, run_optimal_stiffness

#: one worker (tests/conftest.py): the optima and their files are computed once
pytestmark = pytest.mark.xdist_group("test_ocp_optimal")

N = 80  # small mesh: the suite stays fast; larger meshes live in tests/benchmarks


@pytest.fixture(scope="module")
def results(throw, profile):
    return run_optimal_stiffness(
        throw,
        profile,
        Model(),
        designs=("antagonistic", "serial"),
        objectives=("net", "positive", "absolute"),
        n=N,
    )


def test_all_solves_succeed(results):
    assert len(results) == 6
    for r in results:
        assert r.success, (r.design, r.objective, r.status)
        assert r.iterations > 0


def test_optimal_not_worse_than_baseline(results):
    for r in results:
        # the Table I steps are outside the free problem's rate bound, so "<=" holds up to
        # the discretisation error of the two OCPs (< 1e-3 relative at this mesh)
        assert r.optimal_energy_J <= r.baseline_energy_J + 1e-3 * abs(r.baseline_energy_J), (
            r.design,
            r.objective,
        )


def test_positive_and_absolute_strictly_improve(results):
    for r in results:
        if r.objective != "net":
            # at least the Table I tuning work can be saved: several percent in both designs
            assert r.saving_pct > 1.0, (r.design, r.objective, r.saving_pct)


def test_independent_reevaluation_within_one_percent(results):
    for r in results:
        # issue's acceptance tolerance; observed <= 0.5 % at n = 80 (the kinks of max(),
        # which the fine grid resolves and the collocation points do not)
        assert abs(r.reevaluation_rel_diff) < 1e-2, (r.design, r.objective)


def test_energy_balance_closes(results):
    for r in results:
        b = r.balance
        # residual = discretisation error of the quadrature; < 0.5 % of the input work
        assert abs(b["residual_J"]) < 5e-3 * max(abs(b["input_work_J"]), 1.0), (
            r.design,
            r.objective,
            b,
        )


def test_net_is_end_state_degenerate(results):
    """Under net only the end values of k matter: the optimum equals the end-state bound."""
    for r in (x for x in results if x.objective == "net"):
        k = r.optimal.histories["k"]
        if r.design == "antagonistic":
            # Table I already starts at k_min and ends at k_max: no net saving possible
            assert k[0] == pytest.approx(124.0, rel=1e-6)
            assert k[-1] == pytest.approx(549.0, rel=1e-6)
            assert abs(r.saving_pct) < 0.1
        else:
            # the tuning spring returns its energy if k ends low: start high, end low
            assert k[0] == pytest.approx(549.0, rel=1e-6)
            assert k[-1] == pytest.approx(124.0, rel=1e-6)


def test_infeasible_problem_reports_failure(throw, profile):
    # the antagonistic springs deflect ~+-60 mm at Table I stiffness: confining them to the
    # conical spring's 0..22.5 mm makes the tracked throw infeasible
    spec = OcpSpec(
        "antagonistic",
        "positive",
        "hermite-simpson",
        30,
        stiffness=StiffnessSpec("free"),
        compression_bounds=(0.0, 22.5e-3),
    )
    built = build_problem(spec, throw, Model(), profile=profile)
    res = solve(built, ipopt_options={"max_iter": 200})
    assert not res.success
    assert res.status != "Solve_Succeeded"
    with pytest.raises(SolverFailed):
        solve(built, ipopt_options={"max_iter": 200}, raise_on_failure=True)


def _reevaluation_rel(design, throw, res) -> float:
    """The optimum against its own closed-form re-evaluation (8x finer grid)."""
    return reevaluate(design, throw, res, Model()) / res.energy_J - 1


def test_warm_start_reduces_iterations(throw, profile):
    """Warm start from the optimum of a nearby problem: Ipopt starts there, and needs fewer
    iterations than from the builder's guess. Cold and warm are two solves of a problem
    that may have several local optima: each must be a KKT point whose closed-form
    re-evaluation agrees with it; their optima are not compared with each other."""
    spec = OcpSpec("serial", "positive", "hermite-simpson", 60, stiffness=StiffnessSpec("free"))
    first = solve(build_problem(spec, throw, Model(), profile=profile))
    nearby = replace(spec, stiffness=StiffnessSpec("free", k_max=540.0))
    built = build_problem(nearby, throw, Model(), profile=profile)
    # where Ipopt starts (no iteration taken): the previous optimum, moved into the
    # bounds by the warm start's bound push (1e-9, relative) beyond the clipping of
    # k <= 540; 1e-6 leaves 1000x that. The cold start (the builder's guess) is 1e-2 or
    # more away in some variable: a start that ignored warm_start would fail here
    at_start = solve(built, warm_start=first, ipopt_options={"max_iter": 0})
    clipped = np.clip(first.x, built.lbx, built.ubx)
    assert np.max(np.abs(at_start.x - clipped) / (1 + np.abs(clipped))) < 1e-6
    assert np.max(np.abs(built.x0 - clipped)) > 1e-2
    cold = solve(built)
    warm = solve(built, warm_start=first)
    for r in (cold, warm):
        assert_kkt(built, r, "warm" if r is warm else "cold")
        # mesh tolerance of the re-evaluation (test_independent_reevaluation_within_one_percent)
        assert abs(_reevaluation_rel("serial", throw, r)) < 1e-2
    # the warm start's purpose; measured 9 against 35 iterations: a margin of 4x, far
    # beyond the few iterations by which Ipopt's path moves between machines
    assert warm.iterations < cold.iterations


def test_electrical_objective_and_losses(throw, profile):
    base = OcpSpec("serial", "electrical", "hermite-simpson", 40, stiffness=StiffnessSpec("free"))
    built = build_problem(base, throw, Model(), profile=profile)
    lossless = solve(built)
    assert_kkt(built, lossless)
    # zero losses and no regeneration: the electrical energy is the positive mechanical
    # work. The same NLP as the positive objective's (same layout, f and g equal to
    # round-off at the guess and at the electrical optimum), and the same energy read at
    # the optimum (two sums of the same powers: 1e-12)
    positive = build_problem(replace(base, objective="positive"), throw, Model(), profile=profile)
    assert [v[:3] for v in built.layout] == [v[:3] for v in positive.layout]
    assert_same_nlp_at(built, positive, [built.x0, lossless.x])
    tot = lossless.totals
    assert tot["energy_electrical_J"] == pytest.approx(tot["energy_positive_J"], rel=1e-12)
    lossy = ActuatorLosses(MotorLosses(viscous=0.5, coulomb=0.2, coulomb_eps=0.05, copper=1e-4))
    res = solve(build_problem(replace(base, losses=lossy), throw, Model(), profile=profile))
    assert res.success
    assert res.totals["losses_J"] > 0
    # losses cost energy: measured 115.7 J against 78.9 J lossless (52 J of losses), a
    # margin far beyond the spread of the NLP's local optima (< 1e-4 relative)
    assert res.energy_J > lossless.energy_J
    # the balance includes the losses: residual is discretisation error only
    assert abs(res.totals["balance"]["residual_J"]) < 1e-3 * res.energy_J
    regen = ActuatorLosses(MotorLosses(regen_efficiency=1.0))
    net_like = solve(build_problem(replace(base, losses=regen), throw, Model(), profile=profile))
    # full regeneration, no losses: the electrical energy is the (end-state) net work
    # (measured -1.7 J against 78.9 J)
    assert net_like.energy_J < lossless.energy_J


def test_serial_input_drive_form(throw, profile):
    model = Model(serial_drive="input")
    spec = OcpSpec("serial", "positive", "hermite-simpson", 60)
    res = solve(build_problem(spec, throw, model, profile=profile))
    from vsaopt.closed_form.evaluate import evaluate

    ref = evaluate("serial", throw, profile, model, n=16001).totals["energy_positive_J"]
    # baseline of the input form reproduces the closed form like the output form (0.1 %)
    assert res.energy_J == pytest.approx(ref, rel=1e-3)


@pytest.fixture(scope="module")
def written(results, tmp_path_factory):
    """The results written once with figures (the writer's figures cost seconds)."""
    out = tmp_path_factory.mktemp("optimal")
    write_optimal_stiffness(results, out)
    return out


def test_writer(written, optimal_result_keys):
    tmp_path = written
    doc = json.loads((tmp_path / "results.json").read_text())
    assert len(doc["results"]) == 6
    # wall-clock timings are not in the committed results.json (they differ run to run):
    # they are in timings.json, git-ignored
    keys = optimal_result_keys - {"solve_time_s"}
    for row in doc["results"]:
        assert keys <= set(row)
        assert "solve_time_s" not in row
        assert "build_time_s" not in row
    for name in ("results.json", "table.md", "table.csv", "README.md"):
        assert "solve_time_s" not in (tmp_path / name).read_text(), name
    timings = json.loads((tmp_path / "timings.json").read_text())["results"]
    assert len(timings) == 6
    assert all("solve_time_s" in t for t in timings)
    assert (tmp_path / "table.md").exists()
    assert (tmp_path / "table.csv").exists()
    assert (tmp_path / "optimal_stiffness_antagonistic.png").stat().st_size > 0
    assert doc["figures"] == [
        "optimal_stiffness_antagonistic.png",
        "optimal_stiffness_serial.png",
        "realizability_margins.png",  # the margins on the paper's springs (issue 13 item 7)
    ]
    assert (tmp_path / "realizability_margins.png").stat().st_size > 0
    # every row carries its realizability on the paper's springs, in the JSON and the tables
    header = (tmp_path / "table.csv").read_text().splitlines()[0].split(",")
    for key in ("realizable", "baseline_realizable", "saving_on_paper_springs"):
        assert key in header
        assert all(key in row for row in doc["results"])
    readme = (tmp_path / "README.md").read_text()
    assert "the paper's springs (Table II)" in readme
    for row in doc["results"]:  # the README says, per row, what the flags say
        verdict = "NOT realizable" if not row["realizable"] else "is realizable"
        assert verdict in readme


def test_writer_without_figures(results, written, tmp_path):
    """--no-figures: the same tables and findings, no figure drawn or listed."""
    write_optimal_stiffness(results, tmp_path / "b", figures=False)
    assert not list((tmp_path / "b").glob("*.p[dn][gf]"))
    assert json.loads((tmp_path / "b" / "results.json").read_text())["figures"] == []
    for name in ("table.md", "table.csv"):
        assert (written / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_start_from_the_baseline_stiffness(throw, profile):
    """stiffness.start = "baseline": k(t_start) is Table I's first value, so elastic energy
    stored before the window is not free. Fixing it restricts the free-start problem: its
    optimum can only cost more (1e-6 relative for the solver's tolerance), and still no
    more than the baseline. The serial input form is where it matters (it starts at k_max
    when free)."""
    from vsaopt.studies.optimal import run_one

    model = replace(Model(), serial_drive="input")
    k0 = float(profile.value(profile.times[:1], "right")[0])
    free = run_one("serial", "positive", throw, profile, model, n=N)
    fixed = run_one(
        "serial",
        "positive",
        throw,
        profile,
        model,
        n=N,
        stiffness=StiffnessSpec("free", k_start=k0),
    )
    assert fixed.success
    assert fixed.optimal.histories["k"][0] == pytest.approx(k0, abs=1e-6)
    assert free.optimal.histories["k"][0] > k0 + 100  # the free start is used
    # a restriction costs: measured 85.6 J against 77.3 J (10 %), far beyond the spread of
    # the NLP's local optima (< 1e-4 relative), so this comparison of two solves holds
    # whichever local optimum each reaches
    assert fixed.optimal_energy_J >= free.optimal_energy_J * (1 - 1e-6)
    assert fixed.optimal_energy_J <= fixed.baseline_energy_J * (1 + 1e-6)
    with pytest.raises(ValueError, match="k_start"):
        StiffnessSpec("free", k_start=1000.0)
