"""The reports layer (vsaopt.reports): one renderer, one JSON encoder, one figure saver,
plot functions on a given ax, matplotlib left alone, no physics in the baseline document."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vsaopt.reports.common import clean, save_figure, to_json
from vsaopt.reports.tables import Column, to_csv, to_latex, to_markdown

ROWS = [
    {"name": "a", "x": 1.23456789, "n": 3, "ok": True, "none": None},
    {"name": "b_c", "x": float("nan"), "n": 4, "ok": False, "none": None},
]


def test_import_leaves_matplotlib_alone():
    """`import vsaopt` (and the solve, report and CLI modules) import no matplotlib; a
    drawn report figure needs no pyplot, so the user's backend is never set."""
    code = (
        "import sys, vsaopt, vsaopt.cli, vsaopt.run.runner, vsaopt.publish, vsaopt.reports.optimal,"
        " vsaopt.reports.free_throw, vsaopt.reports.figures, vsaopt.reports.spring,"
        " vsaopt.reports.sweep, vsaopt.reports.spring_study, vsaopt.run.sweeps\n"
        "assert 'matplotlib' not in sys.modules, 'matplotlib imported'\n"
        "from vsaopt.reports.sweep import plot\n"
        "rows = [{'status': 'ok', 'x': 1.0, 'y': 2.0}, {'status': 'ok', 'x': 2.0, 'y': 3.0}]\n"
        "plot(rows, {'x': 'x', 'y': ['y']})\n"
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_markdown_default_style():
    assert to_markdown(ROWS, ["name", "x", "n", "ok", "none", "missing"]) == (
        "| name | x | n | ok | none | missing |\n"
        "|---|---|---|---|---|---|\n"
        "| a | 1.235 | 3 | True | None |  |\n"
        "| b_c | n/a | 4 | False | None |  |\n"
    )
    assert to_markdown([]) == "(no rows)\n"
    assert to_markdown([], ["a", "b"], empty=None) == "| a | b |\n|---|---|\n"
    assert "| 1.2346e+05 |" in to_markdown([{"v": 123456.0}])  # large: exponent


def test_markdown_columns_and_cells():
    cols = [Column("name", "case"), Column("x", "x [mm]", ".2f"), Column("n", fmt=lambda v: "#")]
    assert to_markdown(ROWS[:1], cols) == "| case | x [mm] | n |\n|---|---|---|\n| a | 1.23 | # |\n"
    cell = lambda key, v: "-" if v is None else f"<{key}>"  # noqa: E731
    assert to_markdown(ROWS[:1], ["x", "none"], cell=cell).splitlines()[-1] == "| <x> | - |"


def test_csv_fixed_digits_and_line_endings():
    """Floats at 10 significant digits (the round-off of 0.1 + 0.2 is not written: a
    re-run on another machine writes the same bytes), shortest form."""
    row = {"x": 0.1 + 0.2, "n": np.int64(2), "y": np.float64(1e-5), "z": None, "w": 1 / 3}
    text = to_csv([row])
    assert text == "x,n,y,z,w\n0.3,2,1e-05,,0.3333333333\n"
    assert to_csv(ROWS, ["name"], lineterminator="\r\n") == "name\r\na\r\nb_c\r\n"
    assert to_csv([]) == ""


def test_latex_escapes():
    tex = to_latex(ROWS[1:], ["name", "x"])
    assert r"name & x \\" in tex
    assert r"b\_c & n/a \\" in tex
    assert tex.startswith(r"\begin{tabular}{ll}")
    assert tex.endswith("\\end{tabular}\n")


def test_json_encoder():
    doc = {
        "nan": float("nan"),
        "inf": np.float64("inf"),
        "i": np.int64(3),
        "b": np.bool_(True),
        "t": (1, 2.5),
        "a": np.array([1.0, np.nan]),
        "p": Path("/x/y"),
        1: "key",
    }
    back = json.loads(to_json(doc))
    assert back == {
        "nan": None,
        "inf": None,
        "i": 3,
        "b": True,
        "t": [1, 2.5],
        "a": [1.0, None],
        "p": "/x/y",
        "1": "key",
    }
    assert to_json({"x": 1}) == '{\n  "x": 1\n}\n'
    assert clean([0.1]) == [0.1]


def _figure():
    from vsaopt.reports.common import new_figure

    fig, ax = new_figure()
    ax.plot([0, 1], [0, 1], label="line")
    ax.legend()
    return fig


def test_figure_saver_is_deterministic(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    assert save_figure(_figure(), a, "f") == ["f.png", "f.pdf"]
    save_figure(_figure(), b, "f")
    for name in ("f.png", "f.pdf"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


@pytest.fixture(scope="module")
def baseline():
    from vsaopt.studies.baseline import BaselineSpec, run_baseline
    from vsaopt.tasks.throw import ThrowParams

    thr = ThrowParams(release_speed=31.0)
    return run_baseline(BaselineSpec(throw=thr, calibrate=None, grid_points=1001))


def test_plot_functions_draw_into_a_given_ax(baseline):
    from matplotlib.figure import Figure

    from vsaopt.reports import figures

    fig = Figure()
    ax = fig.subplots()
    assert figures.fig8_torque_angle(baseline, ax=ax) is fig
    assert figures.spring_range(baseline, ax=ax) is fig
    assert figures.design_plot(baseline, "power", "P", "t", ax=ax) is fig
    other = Figure()
    assert figures.fig7_trajectory(baseline, fig=other) is other
    assert len(other.axes) == 3
    assert isinstance(figures.fig8_torque_angle(baseline), Figure)  # a new one without ax


def test_baseline_document_does_no_physics(baseline, monkeypatch):
    """The report layer takes the convention and sensitivity rows; it evaluates nothing."""
    import vsaopt.closed_form.evaluate
    import vsaopt.studies.baseline
    from vsaopt.reports.baseline import baseline_document

    def forbidden(*_a, **_k):
        raise AssertionError("the report layer evaluated the physics")

    monkeypatch.setattr(vsaopt.closed_form.evaluate, "evaluate", forbidden)
    monkeypatch.setattr(vsaopt.studies.baseline, "evaluate", forbidden)
    conv = [{"tuning_work_convention": "exact", "serial_J": 1.0}]
    doc = baseline_document(baseline, "p", conventions=conv, sensitivity=[])
    assert doc["conventions"] == conv
    assert doc["sensitivity"] == []
    assert set(doc["designs"]) == {"antagonistic", "serial"}


def test_no_figures_writes_no_figure(tmp_path):
    """--no-figures: the baseline runner, the spring report and a sweep report draw nothing."""
    from vsaopt.config.problem import load_problem
    from vsaopt.reports.spring_study import write_spring_report
    from vsaopt.reports.sweep import write_report
    from vsaopt.run.runner import solve_problem

    prob = load_problem(
        "paper-baseline",
        {"ocp": {"confirm_baseline": False}, "evaluation": {"readings": False}},
    )
    solve_problem(prob, tmp_path / "b", figures=False)
    assert (tmp_path / "b" / "baseline.json").is_file()
    res = write_spring_report(tmp_path / "s", figures=False)
    assert res["figures"] == []
    rows = [{"status": "ok", "x": 1.0, "y": 2.0}, {"status": "ok", "x": 2.0, "y": 3.0}]
    (tmp_path / "w").mkdir()
    write_report(rows, {"x": "x", "y": ["y"]}, tmp_path / "w", figures=False)
    assert (tmp_path / "w" / "finding.md").is_file()
    drawn = [p for p in tmp_path.rglob("*") if p.suffix in (".png", ".pdf")]
    assert drawn == []
