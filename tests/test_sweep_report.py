"""A sweep's written finding, from hand-made rows (vsaopt.reports.sweep)."""

from vsaopt.reports.sweep import finding

SPEC = {
    "x": "losses.inertia_linear",
    "y": ["antagonistic.positive.baseline_energy_J", "antagonistic.positive.optimal_energy_J"],
}


def _rows():
    # baseline 100 / 200 J against closed forms 101 / 198 J: gaps 0.99 % and 1.01 %, the
    # larger at x = 5; optimum 10 / 20 J against re-evaluations 10.1 / 20 J: 0.99 % at x = 0
    return [
        {
            "status": "ok",
            "losses.inertia_linear": x,
            "stiffness.ramp_time": 0.005,
            "ocp.intervals": 400,
            "antagonistic.positive.baseline_energy_J": b,
            "antagonistic.positive.baseline_closed_form_J": bc,
            "antagonistic.positive.optimal_energy_J": o,
            "antagonistic.positive.reevaluated_energy_J": oc,
        }
        for x, b, bc, o, oc in ((0.0, 100.0, 101.0, 10.0, 10.1), (5.0, 200.0, 198.0, 20.0, 20.0))
    ]


def test_finding_gives_the_gap_to_each_independent_evaluation():
    text = finding(_rows(), SPEC)
    # |100/101 - 1| = 0.990 %, |200/198 - 1| = 1.010 %: the largest is at x = 5
    assert (
        "baseline_energy_J against the independent baseline_closed_form_J: within 1 % "
        "(largest at losses.inertia_linear = 5)" in text
    )
    assert (
        "optimal_energy_J against the independent reevaluated_energy_J: within 0.99 % "
        "(largest at losses.inertia_linear = 0)" in text
    )


def test_finding_names_the_settings_held_fixed_and_the_ramps():
    text = finding(_rows(), SPEC)
    assert "Held fixed: stiffness.ramp_time = 0.005, ocp.intervals = 400." in text
    assert "Table I's steps are 5 ms linear ramps here" in text
    rows = [r | {"stiffness.ramp_time": 0.0} for r in _rows()]
    assert "linear ramps" not in finding(rows, SPEC)
