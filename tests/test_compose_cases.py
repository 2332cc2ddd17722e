"""A study of cases (vsaopt.compose.cases): baseline against optimum as the same problem with other
decisions, a sweep as a product, one directory per case, refusals naming the case."""

from __future__ import annotations

import json

import pytest

from test_compose_cli import run, write
from vsaopt.compose.cases import load_cases
from vsaopt.compose.problem import load_composed
from vsaopt.core.errors import InputError

BASE = """description = "a flexion: sea baseline against its optimal stiffness"
designs = ["rigid", "sea"]
[task]
csv = "flexion.csv"
[[objective]]
quantity = "drive_power"
activation = "absolute"
[ocp]
intervals = 60
starts = 2

[[case]]
name = "baseline"
decisions.stiffness_Nm_per_rad = 300.0

[[case]]
name = "optimal"
decisions.stiffness = "constant"
"""


def test_cases_are_the_same_problem_with_other_decisions(tmp_path):
    cases = load_cases(write(tmp_path, BASE))
    assert [c.name for c in cases] == ["baseline", "optimal"]
    base, opt = (c.problem for c in cases)
    assert base.decisions.stiffness == "data"
    assert base.decisions.stiffness_Nm_per_rad == 300.0
    assert opt.decisions.stiffness == "constant"
    assert base.task.describe() == opt.task.describe()
    assert base.terms == opt.terms


def test_sweep_is_a_product_over_the_cases(tmp_path):
    text = BASE + '\n[sweep]\nkey = "ocp.intervals"\nvalues = [40, 80]\n'
    cases = load_cases(write(tmp_path, text))
    assert [c.name for c in cases] == [
        "baseline_intervals=40",
        "baseline_intervals=80",
        "optimal_intervals=40",
        "optimal_intervals=80",
    ]
    assert cases[2].problem.mesh.intervals == 40
    assert cases[2].problem.decisions.stiffness == "constant"
    assert cases[1].problem.decisions.stiffness_Nm_per_rad == 300.0


def test_study_solves_writes_a_directory_per_case_and_the_optimum_is_no_worse(tmp_path):
    """From the command line: one table with a case column, study.json with each case's
    document, each case's directory equal to solving that case alone; the optimal case's
    sea objective is no larger than the baseline's (the baseline's 300 Nm/rad lies within the
    decided stiffness' bounds: a feasible point of the optimum's NLP; both NLP values on the
    same mesh, the absolute power by exact slacks; tolerance 1e-9 relative; the re-evaluation
    on a finer mesh may order them otherwise by ~1e-8) and the workers do not change a byte."""
    p = write(tmp_path, BASE)
    outs = []
    for n in ("1", "2"):
        out = tmp_path / f"out{n}"
        r = run(["solve", str(p), "--out", str(out), "--workers", n, "--no-figures"], tmp_path)
        assert r.returncode == 0, r.stderr
        assert "case " in r.stdout.splitlines()[0]
        outs.append(out)
    study = json.loads((outs[0] / "study.json").read_text())
    assert set(study["cases"]) == {"baseline", "optimal"}
    sea = {c: study["cases"][c]["designs"]["sea"]["objective_nlp"] for c in study["cases"]}
    assert sea["optimal"] <= sea["baseline"] * (1 + 1e-9)
    for f in sorted(outs[0].rglob("*")):
        if f.is_file():
            assert f.read_bytes() == (outs[1] / f.relative_to(outs[0])).read_bytes(), f
    # the baseline case alone, as a problem file of its own, writes the same result.json
    alone = write(
        tmp_path, BASE.split("[[case]]")[0] + "[decisions]\nstiffness_Nm_per_rad = 300.0\n"
    )
    r = run(["solve", str(alone), "--out", str(tmp_path / "alone"), "--no-figures"], tmp_path)
    assert r.returncode == 0, r.stderr
    a = json.loads((tmp_path / "alone" / "result.json").read_text())
    b = json.loads((outs[0] / "baseline" / "result.json").read_text())
    assert a["designs"] == b["designs"]


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ('\n[[case]]\ndecisions.stiffness = "constant"\n', "case 3: name is required"),
        ('\n[[case]]\nname = "optimal"\n', "name must be a distinct plain name"),
        ('\n[[case]]\nname = "odd"\ndecisions.stifness = 1.0\n', "case odd: .*did you mean"),
        ('\n[sweep]\nkey = "decisions"\n', r"\[sweep\] takes key"),
    ],
)
def test_case_refusals(tmp_path, extra, message):
    with pytest.raises(InputError, match=message):
        load_cases(write(tmp_path, BASE + extra))


def test_load_composed_refuses_a_study(tmp_path):
    with pytest.raises(InputError, match="a study of cases"):
        load_composed(write(tmp_path, BASE))


def test_a_study_on_a_dask_cluster_writes_the_same_bytes(tmp_path):
    """The study's NLPs on a local Dask cluster (separate worker processes: the problems are
    pickled to them) write the same files, byte for byte, as on local processes."""
    distributed = pytest.importorskip("distributed")
    p = write(tmp_path, BASE)
    r = run(["solve", str(p), "--out", str(tmp_path / "local"), "--no-figures"], tmp_path)
    assert r.returncode == 0, r.stderr
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        out = tmp_path / "dask"
        args = ["solve", str(p), "--out", str(out), "--no-figures"]
        r = run([*args, "--scheduler", cluster.scheduler_address], tmp_path)
    assert r.returncode == 0, r.stderr
    for f in sorted((tmp_path / "local").rglob("*")):
        if f.is_file():
            assert f.read_bytes() == (out / f.relative_to(tmp_path / "local")).read_bytes(), f


def test_scheduler_refusals(tmp_path):
    p = write(tmp_path, BASE)
    r = run(["solve", str(p), "--scheduler", "nowhere", "--out", str(tmp_path / "o")], tmp_path)
    assert r.returncode == 2
    assert "--scheduler nowhere:" in r.stderr
    assert not (tmp_path / "o").exists()  # nothing written
    r = run(["solve", "paper-baseline", "--scheduler", "tcp://localhost:8786"], tmp_path)
    assert r.returncode == 2
    assert "--scheduler has no effect on a kind-based problem" in r.stderr


def test_a_set_that_the_study_sets_again_is_refused(tmp_path):
    """--set of a key every case (or the sweep) sets again would take no effect: refused."""
    p = write(tmp_path, BASE + '\n[sweep]\nkey = "ocp.starts"\nvalues = [1, 2]\n')
    with pytest.raises(InputError, match="--set ocp.starts has no effect"):
        load_cases(p, overrides={"ocp": {"starts": 3}})
    assert load_cases(p, overrides={"ocp": {"intervals": 40}})[0].problem.mesh.intervals == 40
