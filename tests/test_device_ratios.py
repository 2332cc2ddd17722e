"""The gear ratios by enumeration (issue 31): the gearhead family's sold reductions next to
the continuous optimum, each combination a candidate solved on its own (not rounded)."""

import itertools

import pytest

from vsaopt.physics.motors import GEARHEAD_FAMILIES
from vsaopt.studies.device_refine import ratio_candidates

GP42 = GEARHEAD_FAMILIES["maxon-gp42c-2"]


def test_the_family_lists_its_sourced_ratios():
    assert GP42.catalogue_ratios() == (12.0, 91.0 / 6.0, 26.0)
    for r in GP42.catalogue_ratios():
        assert GP42.ratio_min <= r <= GP42.ratio_max
    # a family without a list offers its range's two ends
    assert GEARHEAD_FAMILIES["maxon-gp52c-3"].catalogue_ratios() == (81.0, 91.0)


@pytest.mark.parametrize(
    ("ratio", "expected"),
    [(17.3, (91.0 / 6.0, 26.0)), (12.0, (12.0,)), (13.0, (12.0, 91.0 / 6.0)), (26.0, (26.0,))],
)
def test_neighbours_bracket_the_relaxed_ratio(ratio, expected):
    got = GP42.neighbours(ratio)
    assert got == pytest.approx(expected, rel=1e-15)
    assert min(got) <= ratio + 1e-9
    assert max(got) >= ratio - 1e-9


def test_the_enumeration_contains_every_combination_of_the_neighbours():
    """Two drives at relaxed 13.0 and 20.3: the candidates are the 2 x 2 combinations of
    each drive's neighbours (12 or 91/6; 91/6 or 26), every one a sold ratio pair."""
    relaxed = {"q1": 13.0, "q2": 20.3}
    cands = ratio_candidates(relaxed, GP42)
    want = {(a, b) for a, b in itertools.product((12.0, 91.0 / 6.0), (91.0 / 6.0, 26.0))}
    assert {(c["q1"], c["q2"]) for c in cands} == want
    assert len(cands) == 4
    sold = set(GP42.catalogue_ratios())
    for c in cands:
        assert set(c.values()) <= sold
