"""Realizability of closed-form evaluations (vsaopt.closed_form.realizability), checked by hand."""

import numpy as np
import pytest

from vsaopt.closed_form.realizability import drive_exchange, plot_margins, realizability
from vsaopt.physics.spring import paper_law
from vsaopt.physics.spring_design import table_ii_design
from vsaopt.studies.baseline import BaselineSpec, run_baseline


@pytest.fixture(scope="module")
def base():
    return run_baseline(BaselineSpec(grid_points=2001))


def test_antagonistic_margins_from_the_drive_positions(base):
    ev = base.evaluations["antagonistic"]
    s = table_ii_design()
    rz = realizability(ev, s)
    h = ev.history
    x1 = h["theta"] * 0.05 + h["q1"]  # eq. (2), by hand
    x2 = h["q2"] - h["theta"] * 0.05  # eq. (3)
    np.testing.assert_allclose(rz.margins["spring1"]["lower_m"], x1, rtol=0, atol=1e-15)
    np.testing.assert_allclose(rz.margins["spring2"]["upper_m"], 22.5e-3 - x2, atol=1e-15)
    d = rz.to_dict()
    assert d["max_compression_mm"] == pytest.approx(1e3 * max(x1.max(), x2.max()), rel=1e-12)
    law = paper_law()
    assert d["min_spring_force_N"] == pytest.approx(
        min(law.force(x1).min(), law.force(x2).min()), rel=1e-9
    )
    assert d["spring_range_violated"]
    assert not d["realizable"]
    assert d["max_compression_allowed_mm"] == pytest.approx(22.5)
    assert d["allowable_shear_stress_MPa"] == pytest.approx(0.45 * 2211 / 3**0.145, rel=1e-12)


def test_serial_deflected_springs(base):
    ev = base.evaluations["serial"]
    law = paper_law()
    rz = realizability(ev, table_ii_design(), law=law, pulley_radius=0.05)
    h = ev.history
    defl = 0.05 * h["inertia"] * h["theta_dd"] / h["k_tors"]  # r T / k_tors, T = J theta_dd
    np.testing.assert_allclose(rz.compression["spring1"], h["x_tune"] + defl, atol=1e-15)
    np.testing.assert_allclose(rz.force["spring2"], law.force(h["x_tune"] - defl), rtol=1e-12)
    with pytest.raises(ValueError, match="law and pulley radius"):
        realizability(ev, table_ii_design())


def test_drive_exchange_by_hand_and_on_the_baseline(base):
    inc = {"q1": np.array([3.0, -2.0, 1.0, 4.0]), "q2": np.array([-1.0, 5.0, 2.0, -6.0])}
    # interval by interval: min(3,1) + min(5,2) + 0 (same sign) + min(4,6) = 1 + 2 + 0 + 4
    assert drive_exchange(inc) == pytest.approx(7.0)
    d = realizability(base.evaluations["antagonistic"], table_ii_design()).to_dict()
    # issue 13 measured 96 % of the Table I positive work as exchange; same here within 1 %
    assert d["drive_exchange_fraction_of_positive_work"] == pytest.approx(0.96, abs=0.01)
    assert d["drive_exchange_J"] <= d["positive_work_J"]


def test_plot_margins_returns_a_figure(base):
    import matplotlib

    matplotlib.use("Agg")
    rz = realizability(base.evaluations["antagonistic"], table_ii_design())
    fig = plot_margins(rz)
    assert fig.axes
    assert len(fig.axes[0].lines) == 9
    import matplotlib.pyplot as plt

    plt.close(fig)
