"""Spring sizing (vsaopt.studies.sizing): the duty, a relaxed search that succeeds, the real one."""

import dataclasses

import numpy as np
import pytest

from vsaopt.closed_form.evaluate import evaluate
from vsaopt.core.params import ActuatorParams
from vsaopt.physics.spring import consistent_law
from vsaopt.physics.spring_design import CHROME_SILICON
from vsaopt.studies.sizing import SizingSettings, duty_from, size_design

#: one worker with test_realizable (tests/conftest.py): serial_sized is shared; run first
pytestmark = [pytest.mark.xdist_group("sized-springs"), pytest.mark.slow]


@pytest.fixture(scope="module")
def base(base_2001):
    return base_2001


def test_both_designs_load_their_springs_alike(base):
    """With a consistent (quadratic) law the antagonistic x1,2 = S/2 -/+ r T / k_tors
    exactly, the serial springs x -/+ r T / k_tors: the duty used by the search."""
    law = consistent_law(anchor_compression=20e-3, anchor_force=800.0)
    model = dataclasses.replace(base.spec.model, law=law, actuator=ActuatorParams(0.07))
    ev = evaluate("antagonistic", base.trajectory, base.profile, model, n=1001)
    xs = duty_from(ev).compressions(law, 0.07)
    # round-off of eqs. (8)-(9) on O(0.1 m) drive positions: 1e-12 m
    np.testing.assert_allclose(xs[1], ev.history["x1"], atol=1e-12)
    np.testing.assert_allclose(xs[0], ev.history["x2"], atol=1e-12)
    ser = evaluate("serial", base.trajectory, base.profile, model, n=1001)
    np.testing.assert_allclose(0.5 * (xs[0] + xs[1]), ser.history["x_tune"], atol=1e-12)


def test_relaxed_search_finds_a_design_realizable_on_a_finer_grid(base):
    """A fictitious wire five times as strong as chrome-silicon (stress no longer binds):
    the search (801 nodes) must return a spring that the full evaluation on 16001 nodes
    finds realizable: in range, F >= 0, stress allowed. On every other cone ratio and
    every other s of the default shape grid (4 x 3 of 8 x 5 shapes, a quarter of the
    search's time): the claim is of whatever the search returns, not of the grid."""
    strong = dataclasses.replace(CHROME_SILICON, name="test: 5x A401", strength_A_MPa=5 * 1974.0)
    grid = SizingSettings()
    st = SizingSettings(
        material=strong, refine=False, betas=grid.betas[::2], s_values=grid.s_values[::2]
    )
    res, stats = size_design("serial", st, base)
    assert res.found, res.binding
    assert st.verify_grid_points > st.search_grid_points
    rz = res.realizability
    assert rz["realizable"]
    assert rz["nodes"] > 4 * st.search_grid_points
    assert rz["min_spring_force_N"] >= 0
    assert rz["max_compression_mm"] <= rz["max_compression_allowed_mm"]
    assert res.fit.max_force_error_rel <= st.max_fit_error
    d = res.to_dict()
    assert d["spring_mass_kg"] == pytest.approx(2 * res.spring.mass)
    assert d["spring"]["coils_nest"]
    assert stats["full_screens"] >= 1


def test_no_single_spring_carries_the_paper_profile(base):
    """The finding on single springs: with chrome-silicon (d <= 9.5 mm) no one conical
    spring per side of the grid carries the Table I throw; the search says which condition
    stops it (stress or the geometric rules: too many coils, buckling)."""
    st = SizingSettings(refine=False, parallel_counts=(1,))
    res, _ = size_design("antagonistic", st, base)
    assert not res.found
    assert res.binding.startswith(("stress", "geometry"))
    if res.binding.startswith("stress"):
        assert res.shape["closest"]["stress_ratio"] > 1.0


def test_a_bank_of_springs_carries_it_and_is_realizable_on_a_finer_grid(serial_sized):
    """With banks of identical springs side by side, the search finds one (more than one
    spring per side), realizable on the 16001-node verification: in range, pushing, stress
    allowed; the fitted law increasing over the compressions used. (The search of
    conftest's serial_sized: size_design("serial", SizingSettings(refine=False)) on the
    2001-point baseline, shared with test_realizable.)"""
    st = SizingSettings(refine=False)
    res = getattr(serial_sized, "sizing", serial_sized)  # a DesignSizing if none is found
    assert res.found, res.binding
    assert res.spring.count > 1
    assert res.spring.count in st.parallel_counts
    rz = res.realizability
    assert rz["realizable"]
    assert rz["nodes"] > 4 * st.search_grid_points
    law = res.fit.law
    assert law.tangent_stiffness(rz["min_compression_mm"] * 1e-3) > 0
    single = res.spring.spring
    assert res.spring.mass == pytest.approx(res.spring.count * single.mass, rel=1e-12)


def test_feasible_shapes_cache_returns_what_the_screens_give(base):
    """feasible_shapes is cached on its inputs (the searches of one throw share the shape
    screens): a hit gives the uncached screens' shapes and count, as a fresh list; another
    input (here the fit error allowed) is screened anew."""
    from vsaopt.studies import sizing_screen as ss

    ev = evaluate("serial", base.trajectory, base.profile, base.spec.model, n=201)
    duty, st = duty_from(ev), SizingSettings()
    k_min = float(min(base.profile.values))
    grid = ((0.3,), (0.7, 1.0), (0.1, 0.2, 0.3))
    plain = ss._feasible_shapes(duty, st, *grid, k_min)
    first = ss.feasible_shapes(duty, st, *grid, k_min)
    again = ss.feasible_shapes(duty, st, *grid, k_min)
    assert first == again == plain
    assert again[0] is not first[0]
    tight = dataclasses.replace(st, max_fit_error=1e-9)
    assert ss.feasible_shapes(duty, tight, *grid, k_min) == ss._feasible_shapes(
        duty, tight, *grid, k_min
    )
