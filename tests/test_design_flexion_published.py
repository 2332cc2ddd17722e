"""The published design-flexion study (results/design-flexion/, `vsaopt solve design-flexion`)
checked from its written files alone: each chosen design's written parameters (motor size, gear
ratios, capstans, stiffness, rest angle), evaluated again by the exact re-evaluation
(vsaopt.compose.evaluate, numpy, exact signs: no NLP), give its written energy and validity;
the chosen row is the least energy among the valid candidates the file lists; and every chosen
optimum re-simulated (its currents forward through the dynamics) within 1 % in speed and 2 %
in energy (issue 31's tolerances).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from vsaopt.compose.cases import load_cases
from vsaopt.compose.designs import get_face
from vsaopt.compose.evaluate import REFINE, metrics
from vsaopt.compose.study import with_motor

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "design-flexion"
CASES = {c.name: c.problem for c in load_cases(ROOT / "problems" / "design-flexion.toml")}


def _rows():
    for name in CASES:
        doc = json.loads((OUT / name / "result.json").read_text())
        for design, row in doc["designs"].items():
            yield name, design, row


ROWS = list(_rows())


@pytest.mark.parametrize(("case", "design", "row"), ROWS, ids=[f"{c}-{d}" for c, d, _ in ROWS])
def test_written_parameters_give_the_written_energy_and_validity(case, design, row):
    """Tolerance 1e-6 relative (the reproduction standard of a published number): the same
    numpy evaluation of parameters written to 10 significant figures. The last digit's rounding
    moves a one-drive design's energy by ~1e-10 and a two-drive design's by ~1e-8: its springs
    sit at the edge where they stop pushing, so their force, near zero, is sensitive to the
    stiffness' last digit."""
    assert row["success"], row["status"]
    prob = with_motor(CASES[case], row["motor"])
    m = metrics(prob, get_face(design), row["parameters"], REFINE * prob.mesh.intervals)
    assert math.isclose(m["energy_J"], row["metrics"]["energy_J"], rel_tol=1e-6)
    assert m["valid"] == row["valid"]
    valid = [c["objective"] for c in row["candidates"] if c["valid"]]
    assert valid, "no valid candidate"
    assert row["metrics"]["objective"] <= min(valid) * (1 + 1e-12)


@pytest.mark.parametrize(("case", "design", "row"), ROWS, ids=[f"{c}-{d}" for c, d, _ in ROWS])
def test_every_chosen_optimum_resimulates(case, design, row):
    rs = row["resimulation"]
    assert "failed" not in rs, rs
    assert rs["speed_error"] <= 1e-2
    assert rs["energy_error"] <= 2e-2
