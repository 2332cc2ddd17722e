"""The device run re-simulated from its WRITTEN files alone (vsaopt.studies.device_replay,
issue 31): the published rows of results/device-limited-throw reach their claimed release
speed within 1 % and energy within 2 %, and the check reads the file, not a solution."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from vsaopt.core.errors import InputError
from vsaopt.studies.device_replay import read_histories, replay, replay_row, replay_run

RESULTS = Path(__file__).resolve().parents[1] / "results" / "device-limited-throw"


def _doc() -> dict:
    return json.loads((RESULTS / "device-limited-throw.json").read_text())


@pytest.mark.slow
@pytest.mark.parametrize("design", ["rigid", "sea", "antagonistic", "serial"])
def test_the_published_rows_resimulate_from_their_written_histories(design):
    """Every published row of the design, from its CSV and the document alone: within 1 %
    of the claimed release speed and 2 % of the claimed energy wherever the in-memory
    re-simulation holds (its verdict the same), and close to its errors in every row (the
    same model, another input path). A row that does not hold is said by both."""
    doc = _doc()
    rows = [r for r in doc["results"] if r["design"] == design]
    assert len(rows) == 4
    for r in rows:
        got = replay_row(r, doc, RESULTS)
        assert got["success"], got
        assert got["holds"] == r["resim_holds"], (r["objective"], got)
        if got["holds"]:
            assert abs(got["speed_error_rel"]) <= 0.01, (r["objective"], got)
            assert abs(got["energy_error_rel"]) <= 0.02, (r["objective"], got)
        assert got["speed_error_rel"] == pytest.approx(r["resim_speed_error_rel"], abs=2e-3)
        assert got["energy_error_rel"] == pytest.approx(r["resim_energy_error_rel"], abs=2e-3)
        if "histories_resimulation" in r:  # written by the run from the same file
            assert r["histories_resimulation"]["holds"] == got["holds"]
            assert r["histories_resimulation"]["speed_error_rel"] == pytest.approx(
                got["speed_error_rel"], rel=1e-2
            )


def _write_csv(path: Path, cols: dict) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(cols))
        for i in range(len(next(iter(cols.values())))):
            w.writerow([repr(float(v[i])) for v in cols.values()])


@pytest.mark.slow
def test_the_check_reads_the_written_file_not_the_solution(tmp_path):
    """A small run written to disk: its document's histories_resimulation is the file's
    re-simulation; currents 10 % lower in the file give a slower throw (the inputs come
    from the file); a missing file is refused naming it."""
    from vsaopt.config.problem import load as load_problem
    from vsaopt.run.runner import run_problem, write_run

    small = {
        "designs": ["rigid"],
        "device": {
            "nodes_push": 12,
            "nodes_brake": 10,
            "starts": 1,
            "target_fractions": [0.6],
            "refinements": 0,
        },
    }
    run = run_problem(load_problem("device-limited-throw", small))
    write_run(run, tmp_path, figures=False)
    del run
    doc = json.loads((tmp_path / "device-limited-throw.json").read_text())
    got = replay_run(tmp_path)
    for r, g in zip(doc["results"], got, strict=True):
        assert g["success"]
        assert r["histories_resimulation"]["speed_error_rel"] == pytest.approx(
            g["speed_error_rel"],
            rel=1e-2,  # the JSON keeps 3 digits of an error
        )
        assert abs(g["speed_error_rel"]) <= 0.01
    row = doc["results"][0]
    h = read_histories(tmp_path / row["histories_csv"])
    h["current_A_drive"] = 0.9 * h["current_A_drive"]
    _write_csv(tmp_path / "weak.csv", h)
    weak = replay(row, doc, read_histories(tmp_path / "weak.csv"))
    assert weak["release_speed_rad_per_s"] < 0.97 * got[0]["release_speed_rad_per_s"]
    with pytest.raises(InputError, match="histories .*missing.csv"):
        replay_row(row | {"histories_csv": "missing.csv"}, doc, tmp_path)
