"""Deterministic starts of the optimal-stiffness OCP (vsaopt.studies.stiffness_starts,
issue 22 item 2): the guesses, the choice of the kept start, and what the records say."""

from dataclasses import dataclass

import numpy as np
import pytest

from nlp_checks import assert_kkt
from vsaopt.config.problem import load_problem
from vsaopt.core.errors import InputError
from vsaopt.core.solver_options import MAX_STIFFNESS_STARTS
from vsaopt.ocp import OcpSpec, StiffnessSpec, build_problem
from vsaopt.physics.model import Model
from vsaopt.physics.stiffness import StiffnessProfile
from vsaopt.reports.findings import starts_note
from vsaopt.studies import stiffness_starts
from vsaopt.studies.free_throw import starts_spread
from vsaopt.studies.optimal import run_one
from vsaopt.studies.stiffness_starts import GUESSES, blended, guess_profiles, solve_from_starts

T = np.linspace(0.0, 0.3, 601)


def test_one_guess_per_start_and_the_setting_has_the_same_limit():
    assert len(GUESSES) == MAX_STIFFNESS_STARTS
    for bad in (0, MAX_STIFFNESS_STARTS + 1):
        with pytest.raises(InputError, match="ocp.starts"):
            load_problem("optimal-stiffness", {"ocp": {"starts": bad}})
        with pytest.raises(ValueError, match="starts"):
            guess_profiles(StiffnessProfile((0.0, 1.0), (124.0,)), bad)


@pytest.mark.parametrize(
    "profile",
    [
        StiffnessProfile((0.0, 0.1, 0.3), (124.0, 549.0)),
        StiffnessProfile((0.0, 0.1, 0.3), (124.0, 549.0, 300.0), kind="piecewise_linear"),
        StiffnessProfile(
            (0.0, 0.1, 0.3),
            (124.0, 549.0, 300.0),
            kind="cubic_hermite",
            slopes=(0.0, 1000.0, -500.0, 0.0),
        ),
    ],
)
def test_guesses_are_the_profile_and_exact_blends_toward_constants(profile):
    guesses = guess_profiles(profile, MAX_STIFFNESS_STARTS)
    assert guesses[0] is profile
    k = profile.value(T)
    first, top = k[0], max(np.max(k), max(profile.values))
    targets = {"start": first, "largest": top}
    for g, (_name, toward, w) in zip(guesses[1:], stiffness_starts.BLENDS[1:], strict=True):
        # (1 - w) k(t) + w c at every time, to round-off (one multiply-add per value)
        np.testing.assert_allclose(
            g.value(T), (1 - w) * k + w * targets[toward], rtol=1e-14, atol=1e-12
        )
    assert guess_profiles(profile, 2) == guesses[:2]


def test_blend_zero_is_the_profile_and_one_the_constant():
    p = StiffnessProfile((0.0, 0.1, 0.3), (124.0, 549.0, 300.0), kind="piecewise_linear")
    np.testing.assert_array_equal(blended(p, 200.0, 0.0).value(T), p.value(T))
    np.testing.assert_array_equal(blended(p, 200.0, 1.0).value(T), np.full(T.size, 200.0))


@dataclass
class _Fake:
    success: bool
    energy_J: float
    status: str = "Solve_Succeeded"
    iterations: int = 7


@pytest.mark.parametrize(
    ("solves", "kept", "spread"),
    [
        ([_Fake(True, 3.0), _Fake(True, 1.0), _Fake(True, 2.0)], 1, 2.0),
        # a failed start does not count, however low its last iterate
        ([_Fake(True, 3.0), _Fake(False, 0.5, "Infeasible_Problem_Detected")], 0, 0.0),
        # the same energy to SAME_ENERGY_REL: the earlier start, whatever the last bits
        ([_Fake(True, 2.0), _Fake(True, 2.0 - 1e-13)], 0, 1e-13),
        ([_Fake(True, 2.0), _Fake(True, 2.0 - 1.9e-6)], 0, 1.9e-6),
        ([_Fake(True, 2.0), _Fake(True, 2.0 - 2.1e-6)], 1, 2.1e-6),
        # none converged: the first, reported as failed; no spread
        ([_Fake(False, 1.0, "Maximum_Iterations_Exceeded"), _Fake(False, 0.0)], 0, None),
    ],
)
def test_the_lowest_converged_start_is_kept(monkeypatch, solves, kept, spread):
    it = iter(solves)
    monkeypatch.setattr(stiffness_starts, "build_problem", lambda *a, **k: None)
    monkeypatch.setattr(stiffness_starts, "default_mesh", lambda *a, **k: None)
    monkeypatch.setattr(stiffness_starts, "solve", lambda *a, **k: next(it))
    profile = StiffnessProfile((0.0, 1.0), (124.0,))
    res, starts, every = solve_from_starts(None, None, None, profile, len(solves))
    assert res is solves[kept]
    assert starts.kept == kept
    assert every == tuple(solves)
    assert starts.spread_J == (pytest.approx(spread, abs=1e-15) if spread is not None else None)
    # the other converged starts of the kept energy (to 1e-6): the ties of the first case
    same = [
        i
        for i, s in enumerate(solves)
        if i != kept
        and s.success
        and solves[kept].success
        and abs(s.energy_J - solves[kept].energy_J) <= 1e-6 * solves[kept].energy_J
    ]
    assert starts.same_energy_as_kept() == same
    d = starts.to_dict()
    assert d["starts"] == len(solves)
    assert d["kept_start"] == GUESSES[kept]
    assert d["start_energies_J"] == [s.energy_J if s.success else None for s in solves]


def test_each_start_is_an_optimum_on_one_mesh_and_the_kept_one_is_lowest(throw, profile):
    """Every start solved on the first guess's mesh (one layout), each converged start a
    KKT point of that NLP, and the kept energy the least of them."""
    spec = OcpSpec("serial", "electrical", "hermite-simpson", 40, stiffness=StiffnessSpec("free"))
    model = Model()
    res, starts, every = solve_from_starts(spec, throw, model, profile, 3)
    built = build_problem(spec, throw, model, profile=profile)
    for r in every:
        assert r.success, r.status
        assert r.x.size == built.x0.size
        assert_kkt(built, r)
    low = min(r.energy_J for r in every)
    assert res.energy_J - low <= stiffness_starts.SAME_ENERGY_REL * abs(low)
    assert starts.spread_J == max(r.energy_J for r in every) - low


def test_run_one_records_its_starts(throw, profile):
    one = run_one("serial", "positive", throw, profile, Model(), n=30)
    three = run_one("serial", "positive", throw, profile, Model(), n=30, starts=3)
    assert one.starts is None
    assert "spread_J" not in one.row()
    row = three.row()
    assert row["starts"] == 3
    assert len(row["start_energies_J"]) == 3
    # the first start is the single-start solve: the kept energy can only be lower
    assert row["start_energies_J"][0] == one.optimal_energy_J
    assert three.optimal_energy_J <= one.optimal_energy_J


def test_free_throw_spread_is_over_the_converged_starts():
    assert starts_spread({"direct": 2.0, "continuation": 2.5, "kept": "direct"}) == 0.5
    assert starts_spread({"direct": 2.0, "continuation": None, "kept": "direct"}) == 0.0
    assert starts_spread({"direct": None, "kept": "direct"}) is None


def test_starts_note_is_written_from_the_largest_relative_spread():
    rows = [("a / positive", 0.0, 10.0), ("b / electrical", 0.5, 100.0), ("c", 1.0, 1e4)]
    note = starts_note(rows, "Two starts")
    # b: 0.5 % of its energy, c: 0.01 % (larger in J, smaller relative)
    assert "In 2 of 3 solves" in note
    assert "0.5 J (0.5 % of the best; b / electrical" in note
    # differences within Ipopt's tolerance are not called local optima
    same = starts_note([("a", 0.0, 1.0), ("b", 1e-7, 1.0)], "Two starts", "the first kept")
    assert "reached the same energy to 1e-06" in same
    assert "local optima" not in same
    assert same.startswith("Two starts, the first kept.")
    assert starts_note([("a", None, 1.0)], "Two starts") is None


def test_a_relative_difference_to_a_zero_energy_is_not_defined():
    """vsaopt.run.baseline_run._rel_diff: a lossless rest-to-rest net energy is zero up to
    round-off (1e-11 J); below the files' 1e-9 J the relative difference is None."""
    from vsaopt.run.baseline_run import ZERO_ENERGY_J, _rel_diff

    assert ZERO_ENERGY_J == 1e-9
    assert _rel_diff(1.2e-11, -1.4e-11) is None
    assert _rel_diff(27.18, 27.0) == pytest.approx(0.18 / 27.0, rel=1e-12)
    assert _rel_diff(-1.0, -2.0) == pytest.approx(0.5, rel=1e-12)
