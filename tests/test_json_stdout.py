"""`vsaopt solve NAME --json` prints exactly the JSON document it writes, for every problem
kind solved by kind (issue 31: the device document's histories_csv was missing on stdout).

Each kind on a small mesh (the document's keys, not its accuracy, are tested): the printed
text is the written file's text, byte for byte."""

from __future__ import annotations

import pytest

from vsaopt.cli import main

#: (problem, its document's file, --set overrides making it small)
KINDS = [
    ("paper-baseline", "baseline.json", ["evaluation.grid_points=501"]),
    ("motion", "result.json", []),  # the composed layout's document
    (
        "free-throw",
        "results.json",
        ["ocp.intervals=20", "ocp.studies=false"],
    ),
    (
        "optimal-stiffness",
        "results.json",
        ["ocp.intervals=20", "ocp.studies=false", "ocp.objectives=['net']"],
    ),
    (
        "realizable-designs",
        "results.json",
        [
            "designs=['serial']",
            "ocp.intervals=20",
            "ocp.starts=1",
            "ocp.objectives=['net']",
            "ocp.serial_drives=['output']",
        ],
    ),
    (
        "device-limited-throw",
        "device-limited-throw.json",
        [
            "designs=['rigid']",
            "device.nodes_push=10",
            "device.nodes_brake=10",
            "device.starts=1",
            "device.refinements=0",
            "device.target_fractions=[0.6]",
        ],
    ),
]


#: realizable-designs' spring search is its time (~18 s): with the spring searches' group
#: (tests/conftest.py), where conftest's realizable_run screens the same throw's shapes
#: once for both (vsaopt.studies.sizing_screen.feasible_shapes is cached)
SHARED = {"realizable-designs": pytest.mark.xdist_group("sized-springs")}


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "doc", "sets"),
    [pytest.param(*k, id=k[0], marks=SHARED.get(k[0], ())) for k in KINDS],
)
def test_solve_json_prints_the_written_document(name, doc, sets, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    argv = ["solve", name, "--json", "--no-figures", "--out", str(tmp_path / "out")]
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert printed == (tmp_path / "out" / doc).read_text()
