"""Messages show an offending value outside the range they state (vsaopt.core.text.outside)."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

import vsaopt
from vsaopt.core.text import outside


@pytest.mark.parametrize(
    ("value", "lo", "hi", "shown"),
    [
        (100.00002, -100.0, 100.0, "100.00002"),
        (-100.0000001, -100.0, 100.0, "-100.0000001"),
        (150.0, -100.0, 100.0, "150"),
        (22.5 * (1 + 2e-9), 0.0, 22.5, "22.50000005"),
    ],
)
def test_outside_keeps_the_value_out_of_the_range(value, lo, hi, shown):
    assert outside(value, lo, hi) == shown


@given(st.floats(allow_nan=False, allow_infinity=False), st.floats(0, 1e6))
def test_outside_never_rounds_into_the_range(value, hi):
    if -hi <= value <= hi:
        return
    assert not -hi <= float(outside(value, -hi, hi)) <= hi


def test_preload_message_is_outside_the_spring_range():
    """A stiffness whose preload just exceeds the spring's range is shown beyond it."""
    with pytest.raises(vsaopt.InputError) as info:
        vsaopt.load_problem("paper-baseline", {"throw": {"stiffness": [124.0, 252.0, 1e5]}})
    text = str(info.value)
    shown = float(text.split("preload of ")[1].split(" mm")[0])
    top = float(text.split("range 0..")[1].split(" mm")[0])
    assert not 0 < shown <= top
