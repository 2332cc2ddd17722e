"""Designs on sized springs (vsaopt.studies.realizable): the compression window, spring banks, the
OCP's path constraints, and the realizable-designs problem end to end on a small mesh."""

import copy

import numpy as np
import pytest

from nlp_checks import assert_kkt, started_at
from vsaopt.ocp.builders import OcpSpec, StiffnessSpec, build_problem
from vsaopt.ocp.solve import solve
from vsaopt.physics.spring_design import SpringBank, table_ii_design
from vsaopt.reports.realizable import findings
from vsaopt.studies.baseline import BaselineSpec, run_baseline
from vsaopt.studies.realizable import (
    REEVALUATION_TOL,
    SizedDesign,
    compression_window,
    force_allowed,
)

#: one worker with test_sizing (tests/conftest.py): the spring searches are shared; run first
pytestmark = [pytest.mark.xdist_group("sized-springs"), pytest.mark.slow]

N = 60  # mesh intervals of the OCP tests: seconds per solve, enough for the constraints


@pytest.fixture(scope="module")
def base(base_2001):
    return base_2001


@pytest.fixture(scope="module")
def sized(serial_sized):
    assert isinstance(serial_sized, SizedDesign)
    return serial_sized


def test_spring_bank_adds_rates_and_shares_the_force():
    """n springs side by side: n times the force and rate at a compression, each wire at
    the stress of one spring carrying F / n (Shigley Sec. 10-4)."""
    one = table_ii_design()
    bank = SpringBank(one, 3)
    x = np.linspace(0.0, 0.9 * one.max_compression, 7)
    f1, k1 = one.state(x)
    fb, kb = bank.state(x)
    np.testing.assert_allclose(fb, 3 * f1, rtol=1e-14)
    np.testing.assert_allclose(kb, 3 * k1, rtol=1e-14)
    np.testing.assert_allclose(bank.shear_stress(fb), one.shear_stress(f1), rtol=1e-14)
    assert bank.mass == pytest.approx(3 * one.mass, rel=1e-14)
    with pytest.raises(ValueError, match="count"):
        SpringBank(one, 0)


def test_force_allowed_is_where_the_stress_reaches_the_allowable(sized):
    """Bisection to 1e-12: the stress just below F_allow is allowed, just above it is not."""
    bank = sized.spring
    f = force_allowed(bank)
    allow = bank.allowable_shear_stress
    assert float(bank.shear_stress(f)[()]) == pytest.approx(allow, rel=1e-9)
    assert float(bank.shear_stress(f * (1 + 1e-6))[()]) > allow


def test_compression_window_is_every_condition_at_once(sized):
    """Inside the window (no margin) every condition holds; its ends are where one stops:
    the law's vertex, zero force or x = 0 below; x_max or the stress limit above."""
    bank, law = sized.spring, sized.model.law
    lo, hi = compression_window(bank, law)
    x = np.linspace(lo, hi, 2001)
    f = law.force(x)
    assert np.all(f >= 0)
    assert np.all(law.tangent_stiffness(x[1:]) > 0)
    assert np.all(bank.shear_stress(f) <= bank.allowable_shear_stress * (1 + 1e-9))
    assert hi <= bank.max_compression
    vertex = -law.b / (2 * law.a)
    assert lo == pytest.approx(max(0.0, vertex, law.zero_force_compression), abs=1e-15)
    at_stress = float(bank.shear_stress(law.force(hi))[()]) >= bank.allowable_shear_stress * (
        1 - 1e-9
    )
    assert at_stress or hi == pytest.approx(bank.max_compression, abs=1e-12)
    m_lo, m_hi = compression_window(bank, law, margin=0.1)
    assert m_lo == pytest.approx(lo + 0.1 * (hi - lo))
    assert m_hi == pytest.approx(hi - 0.1 * (hi - lo))


@pytest.mark.parametrize("design", ["antagonistic", "serial"])
def test_path_constraints_bind_every_spring(base, sized, design):
    """A window narrower than the free optimum uses: without limits the optimum leaves it,
    with them every spring's compression at every collocation point stays inside (the
    serial springs deflected by -/+ r T / k too)."""
    model = sized.model
    st = StiffnessSpec(mode="free", k_start=124.0)
    spec = OcpSpec(design, "positive", "hermite-simpson", N, stiffness=st, drives="eliminated")

    def springs(res):
        h = res.histories
        if design == "antagonistic":
            return np.concatenate([h["x1"], h["x2"]])
        d = model.actuator.pulley_radius * h["torque"] / h["k"]
        return np.concatenate([h["x_tune"] + d, h["x_tune"] - d])

    free_nlp = build_problem(spec, base.trajectory, model, profile=base.profile)
    free = solve(free_nlp)
    assert_kkt(free_nlp, free, "free")
    x_free = springs(free)
    lo, hi = float(x_free.min()), float(x_free.max())
    # the sized window for the serial design, whose unlimited optimum leaves it; for the
    # antagonistic one (inside it) the lower end raised by 2 % of the range it uses
    window = sized.limits if design == "serial" else (lo + 0.02 * (hi - lo), hi)
    assert lo < window[0] or hi > window[1]  # the unlimited optimum leaves the window
    limited_nlp = build_problem(
        OcpSpec(**{**spec.__dict__, "spring_limits": window}),
        base.trajectory,
        model,
        profile=base.profile,
    )
    limited = solve(limited_nlp)
    assert_kkt(limited_nlp, limited, "limited")
    x = springs(limited)
    # Ipopt meets the constraints (scaled to mm) to its tolerance: 1 um is far below it
    assert x.min() >= window[0] - 1e-6
    assert x.max() <= window[1] + 1e-6
    # a constraint cannot lower the optimum: the limited optimum is a point of the free
    # problem, so a deterministic multi-start of the free problem from the builder's guess
    # and from the limited optimum reaches no more than it (two local solves could
    # otherwise land on optima of either order). 1e-6 J: far above Ipopt's tol 1e-9 (check
    # solves) times these O(1e2) J objectives, far below any saving a window could buy
    # (measured: antagonistic 1148.14 J from both starts against 1148.45 J limited)
    again = solve(started_at(free_nlp, limited.x))
    assert again.success, again.status
    starts = {"guess": free.energy_J, "limited optimum": again.energy_J}
    best = min(starts.values())
    spread = max(starts.values()) - best
    assert limited.energy_J >= best - 1e-6, (limited.energy_J, starts, f"spread {spread:.2e} J")


@pytest.fixture(scope="module")
def run(realizable_run, realizable_problem):
    """conftest's realizable-designs run (shared with test_bench_sized), on 2 N intervals."""
    assert realizable_problem.settings.ocp.intervals == 2 * N
    return realizable_run


def test_realizable_designs_json_has_the_issue_keys(run):
    doc = run.to_dict()
    keys = {
        "design",
        "objective",
        "baseline_energy_J",
        "optimal_energy_J",
        "reevaluated_energy_J",
        "status",
        "spring",
        "spring_mass_kg",
        "pulley_radius_m",
        "spring_range_violated",
        "min_spring_force_N",
        "max_compression_mm",
        "max_compression_allowed_mm",
        "max_shear_stress_MPa",
        "allowable_shear_stress_MPa",
    }
    assert len(doc["results"]) == 6  # antagonistic, serial output and input forms x 2
    for row in doc["results"]:
        assert keys <= set(row), keys - set(row)
        assert ("drive_exchange_J" in row) == (row["design"] == "antagonistic")
        assert all(
            k.endswith(("_mm", "_N_per_mm", "_kg", "_MPa"))
            or not isinstance(v, float)
            or k
            in (
                "active_coils",
                "total_coils",
                "clash_allowance",
                "spring_index_small",
                "spring_index_large",
                "force_at_max_compression_N",
            )
            for k, v in row["spring"].items()
        )


def test_single_spring_search_is_reported(run):
    """The bank's count is justified: the same search with one spring per side is run and
    reported (found or not, and why), for every design sized with more than one."""
    doc = run.to_dict()
    for d, v in doc["sizing"]["designs"].items():
        if v["found"] and v["spring"]["springs_in_parallel"] > 1:
            one = doc["sizing"]["single_spring"][d]
            assert isinstance(one["found"], bool)
            assert one["binding"]
            assert any(f.startswith(f"{d}: with one spring per side") for f in findings(doc))


def test_sized_optima_are_realizable_reevaluated_and_no_worse(run):
    """Each optimum: Ipopt succeeded, the closed form on an 8x finer grid agrees within 1 %,
    the springs stay realizable on that grid (margin kept inside the window), and the
    optimum spends no more than the Table I baseline under its objective."""
    for r in run.results:
        assert r.success
        assert abs(r.reevaluation_rel_diff) <= REEVALUATION_TOL
        assert r.optimal_check.realizable
        assert r.optimal_check.t.size > 8 * 2 * N
        assert r.reevaluated_energy_J <= r.baseline_energy_J * (1 + REEVALUATION_TOL)
        assert r.baseline_check.realizable  # the sizing made Table I realizable
        # the OCP's baseline agrees with the closed form (same profile, fixed): two
        # discretisations of one smooth motion, 120 intervals against 16001 nodes (3e-9
        # measured at 400 intervals); 1e-4 bounds the coarse mesh's error with margin
        assert r.baseline_ocp_energy_J == pytest.approx(r.baseline_energy_J, rel=1e-4)


def test_findings_follow_the_numbers(run):
    """Flip the comparison's ratios: the verdict sentence flips with them."""
    doc = run.to_dict()

    def verdict(d):
        found = [f for f in findings(d) if f.startswith("On springs")]
        return found[0] if found else None

    assert verdict(doc)
    cases = [f"{c['objective']} ({c['serial_drive']} form)" for c in doc["comparison"]]
    flipped = copy.deepcopy(doc)
    for c in flipped["comparison"]:
        c["baseline_ratio"] = c["optimal_ratio"] = 2.0
    assert "holds under " + ", ".join(cases) in verdict(flipped)
    for c in flipped["comparison"]:
        c["baseline_ratio"] = c["optimal_ratio"] = 0.5
    assert "does not hold" in verdict(flipped)
    assert "holds under" not in verdict(flipped).replace("does not hold", "")
    for c in flipped["comparison"]:
        c["optimal_both_realizable"] = False
    assert verdict(flipped) is None


def test_stress_is_judged_at_the_larger_of_the_two_forces(sized):
    """realizability's stress is the larger of the stress at the model's force and at the
    spring's own force at that compression (recomputed here from the two forces)."""
    from vsaopt.closed_form.evaluate import evaluate

    base = run_baseline(BaselineSpec(grid_points=801))
    ev = evaluate("serial", base.trajectory, base.profile, sized.model, n=801)
    rz = sized.check(ev)
    bank = sized.spring
    for name, x in rz.compression.items():
        model = bank.shear_stress(rz.force[name])
        own = bank.shear_stress(bank.force(x))
        np.testing.assert_allclose(rz.stress[name], np.fmax(model, own), rtol=1e-14)
        assert np.any(own > model)  # the fitted law and the spring differ: both count
