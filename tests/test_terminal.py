"""What the terminal shows (issue 23, item 3): tables of at most 120 characters by default,
chosen columns, units in headers, 4 significant figures, progress on stderr, --version."""

import os
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

import pytest

from vsaopt.core import progress
from vsaopt.reports import terminal

#: one worker (tests/conftest.py): the free-throw run is solved once
pytestmark = pytest.mark.xdist_group("test_terminal")

EXE = str(Path(sys.executable).with_name("vsaopt"))


def run(*args, cwd):
    env = os.environ | {"MPLBACKEND": "Agg"}
    return subprocess.run(
        [EXE, *args], cwd=cwd, capture_output=True, text=True, env=env, timeout=600
    )


def test_version_is_the_installed_one(tmp_path):
    proc = run("--version", cwd=tmp_path)
    assert proc.returncode == 0
    assert proc.stdout.strip() == f"vsaopt {version('vsaopt')}"


@pytest.fixture(scope="module")
def free_throw(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("ft")
    args = ["--set", "ocp.intervals=40", "--set", "ocp.studies=false", "--no-figures"]
    proc = run("solve", "free-throw", "--out", "out", *args, cwd=cwd)
    assert proc.returncode == 0, proc.stderr
    return cwd, proc


def test_solve_free_throw_prints_no_line_over_120(free_throw):
    _, proc = free_throw
    lines = proc.stdout.splitlines()
    assert max(map(len, lines)) <= terminal.WIDTH
    assert "{" not in proc.stdout  # no Python dict text in a cell
    assert "e-52" not in proc.stdout


def test_table_md_fits_and_columns_choose(free_throw):
    cwd, _ = free_throw
    md = run("table", "out", "--format", "md", cwd=cwd)
    assert md.returncode == 0, md.stderr
    assert max(map(len, md.stdout.splitlines())) <= terminal.WIDTH
    chosen = run("table", "out", "--columns", "design,free_energy_J", cwd=cwd)
    head = chosen.stdout.splitlines()[0]
    assert head == "| design | free_energy [J] |"
    wide = run("table", "out", "--all-columns", cwd=cwd)
    assert max(map(len, wide.stdout.splitlines())) > terminal.WIDTH  # everything, as asked
    bad = run("table", "out", "--columns", "nope", cwd=cwd)
    assert bad.returncode == 2
    assert len(bad.stderr.strip().splitlines()) == 1
    assert "nope" in bad.stderr


def test_progress_lines_go_to_stderr_after_the_quiet_time(monkeypatch):
    lines = []
    monkeypatch.setattr(progress, "QUIET_FOR_S", 0.0)
    token = progress.REPORTER.set(progress.Reporter(write=lines.append))
    try:
        progress.begin(2, "case ")
        progress.step("a")
        progress.step("b")
    finally:
        progress.REPORTER.reset(token)
    assert [ln.split(" (")[0] for ln in lines] == ["[1/2] case a", "[2/2] case b"]
    progress.step("nobody listens")  # no reporter: silent, no error


def test_cells_and_headers():
    assert terminal.header("energy_J") == "energy [J]"
    assert terminal.header("stiffness_Nm_per_rad") == "stiffness [Nm/rad]"
    assert terminal.header("design") == "design"
    assert terminal.cell(-2.6885315566289792e-52) == "0"
    assert terminal.cell(123.456789) == "123.5"
    assert terminal.cell({"a": 1}) == "..."
    assert terminal.cell(None) == "-"
    assert terminal.cell("3.14159265") == "3.142"


def test_savings_only_where_they_mean_a_percentage():
    rows = [
        {"objective": "net", "baseline_energy_J": 19.0, "saving_pct": 52.9},
        {"objective": "positive", "baseline_energy_J": -6.6, "saving_pct": 3449.0},
        {"objective": "positive", "baseline_energy_J": 94.4, "saving_pct": 10.6},
    ]
    shown = terminal.savings_shown(rows, degenerate_net=True)
    assert [r["saving_pct"] for r in shown] == ["degenerate", "n/a (baseline <= 0)", 10.6]
    assert rows[0]["saving_pct"] == 52.9  # the rows themselves are not changed


def test_a_wide_table_is_trimmed_with_a_note():
    rows = [{f"column_{i}_J": float(i) for i in range(30)}]
    text = terminal.table(rows, list(rows[0]))
    assert max(map(len, text.splitlines())) <= terminal.WIDTH
    assert "--all-columns" in text
