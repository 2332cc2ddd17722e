"""The published optima on the paper's springs (vsaopt.closed_form.validity,
vsaopt.reports.validity;
issue 13, items 2 and 7): the flags and extremes against an independent recomputation from
the histories, synthetic realizable and violating cases, and sentences that follow the
numbers."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from vsaopt.closed_form.evaluate import Evaluation, evaluate
from vsaopt.closed_form.validity import (
    PUBLISHED_KEYS,
    on_paper_springs,
    published_fields,
    realizability_detail,
    saving_verdict,
)
from vsaopt.physics.model import Model
from vsaopt.physics.spring import paper_law
from vsaopt.physics.spring_design import table_ii_design
from vsaopt.reports import validity as rv
from vsaopt.studies.optimal import reevaluation_profile, run_one

N = 40  # small mesh: the checks are of bookkeeping, not of the optimum's accuracy
R = 0.05  # the paper's pulley radius (Section VI), the Model's default


@pytest.fixture(scope="module")
def optima(throw, profile):
    return {
        d: run_one(d, "positive", throw, profile, Model(), n=N) for d in ("antagonistic", "serial")
    }


def _tracks_by_hand(design: str, h: dict) -> tuple[np.ndarray, np.ndarray]:
    """Each spring's compression [m] and force [N] from an evaluation's histories, written
    out here: antagonistic x1 = theta r + q1, x2 = q2 - theta r (eqs. (2), (3)); serial
    preload x -/+ r J theta_dd / k (Fig. 4, eq. (12)); the paper's force law (eq. 17)."""
    law = paper_law()
    if design == "antagonistic":
        x = np.stack([h["theta"] * R + h["q1"], h["q2"] - h["theta"] * R])
    else:
        defl = R * h["inertia"] * h["theta_dd"] / h["k_tors"]
        x = np.stack([h["x_tune"] + defl, h["x_tune"] - defl])
    return x, law.force(x)


@pytest.mark.parametrize("design", ["antagonistic", "serial"])
def test_published_fields_agree_with_the_histories(optima, throw, design):
    """Flags and extremes of the row against a recomputation from an independent closed
    form of the same optimum (same interpolant and grid as the re-evaluation). Tolerances:
    1e-9 relative (the same arithmetic in another order), fractions exact."""
    r = optima[design]
    row = r.row()
    ev = evaluate(design, throw, reevaluation_profile(r.optimal), Model(), n=8 * r.optimal.n + 1)
    x, f = _tracks_by_hand(design, ev.history)
    spring = table_ii_design()
    tau = spring.shear_stress(f)
    x_max, tau_max = spring.max_compression, spring.allowable_shear_stress
    bad = (x < 0) | (x > x_max) | (f < 0) | (tau > tau_max)
    assert row["max_compression_mm"] == pytest.approx(1e3 * x.max(), rel=1e-9)
    assert row["min_spring_force_N"] == pytest.approx(f.min(), rel=1e-9)
    assert row["max_shear_stress_MPa"] == pytest.approx(1e-6 * tau.max(), rel=1e-9)
    assert row["max_compression_allowed_mm"] == pytest.approx(22.5, rel=1e-12)  # Table II
    assert row["realizable"] is (not bad.any())
    assert row["spring_range_violated"] is bool(((x < 0) | (x > x_max) | (f < 0)).any())
    assert row["fraction_of_time_violated"] == pytest.approx(np.mean(bad.any(axis=0)), abs=0)
    assert row["reevaluated_energy_J"] == pytest.approx(ev.totals["energy_positive_J"], rel=1e-12)
    if (
        design == "antagonistic"
    ):  # drive exchange, interval by interval (vsaopt.closed_form.realizability)
        w1, w2 = ev.increments["q1"], ev.increments["q2"]
        ex = np.where(w1 * w2 < 0, np.minimum(np.abs(w1), np.abs(w2)), 0.0).sum()
        pos = np.maximum(w1, 0).sum() + np.maximum(w2, 0).sum()
        assert row["drive_exchange_J"] == pytest.approx(ex, rel=1e-9)
        assert row["drive_exchange_fraction_of_positive_work"] == pytest.approx(ex / pos, rel=1e-9)
    else:
        assert row["drive_exchange_J"] is None
    for key in PUBLISHED_KEYS:  # the baseline beside its energy too
        assert f"baseline_{key}" in row


def test_baseline_fields_are_the_closed_form_baselines(optima, throw, profile):
    """The baseline's fields are of the Table I closed form the baseline energy is from."""
    r = optima["antagonistic"]
    ev = evaluate("antagonistic", throw, profile, Model(), n=4001)
    x, f = _tracks_by_hand("antagonistic", ev.history)
    assert r.row()["baseline_max_compression_mm"] == pytest.approx(1e3 * x.max(), rel=1e-9)
    assert r.row()["baseline_min_spring_force_N"] == pytest.approx(f.min(), rel=1e-9)
    assert r.baseline_closed_form_J == pytest.approx(ev.totals["energy_positive_J"], rel=1e-12)


def _synthetic(x_top: float, pull: float | None = None) -> Evaluation:
    """An antagonistic evaluation whose springs move between 1 mm and x_top, with a force
    of 15 N/mm (about the Table II spring's initial rate; 180 N at 12 mm, within the
    allowable stress), the force ``pull`` at the first node if given, and opposed drive
    works of 3 J and -1 J per interval (exchange 1 J each)."""
    t = np.linspace(0.0, 1.0, 201)
    x1 = 1e-3 + (x_top - 1e-3) * 0.5 * (1 - np.cos(2 * np.pi * t))
    x2 = x1[::-1].copy()
    f1, f2 = 15e3 * x1, 15e3 * x2
    if pull is not None:
        f1[0] = pull
    inc = {"q1": np.full(200, 3.0), "q2": np.full(200, -1.0)}
    h = {"t": t, "x1": x1, "x2": x2, "F1": f1, "F2": f2}
    return Evaluation("antagonistic", h, inc, {}, {})


def test_synthetic_realizable_and_violating_cases():
    ok = on_paper_springs(_synthetic(12e-3), Model())
    d = published_fields(ok)
    assert d["realizable"] is True
    assert d["spring_range_violated"] is False
    assert d["fraction_of_time_violated"] == 0.0
    assert d["max_compression_mm"] == pytest.approx(12.0, rel=1e-12)
    assert d["drive_exchange_J"] == pytest.approx(200.0, rel=1e-12)
    assert d["drive_exchange_fraction_of_positive_work"] == pytest.approx(200.0 / 600.0)
    over = published_fields(on_paper_springs(_synthetic(25e-3), Model()))
    assert over["realizable"] is False
    assert over["spring_range_violated"] is True
    assert over["max_compression_mm"] == pytest.approx(25.0, rel=1e-12)
    assert 0.0 < over["fraction_of_time_violated"] < 1.0
    pull = published_fields(on_paper_springs(_synthetic(12e-3, pull=-1.0), Model()))
    assert pull["realizable"] is False
    assert pull["min_spring_force_N"] == pytest.approx(-1.0)
    assert pull["fraction_of_time_violated"] == pytest.approx(1 / 201)


def _row(optimum, baseline, saving_name="baseline") -> dict:
    rz_o, rz_b = on_paper_springs(optimum, Model()), on_paper_springs(baseline, Model())
    return (
        {"saving_on_paper_springs": saving_verdict(rz_o.realizable, rz_b.realizable)}
        | published_fields(rz_o)
        | published_fields(rz_b, "baseline_")
        | {"realizability": realizability_detail(optimal=rz_o, baseline=rz_b)}
    )


def test_sentences_follow_the_numbers():
    """Flip the input (a realizable or a violating evaluation): the verdict, the sentence
    and the table's label change with it; the numbers in the text are the row's."""
    good, bad = _synthetic(12e-3), _synthetic(25e-3)
    both = _row(good, good)
    none = _row(bad, bad)
    ref_bad = _row(good, bad)
    assert both["saving_on_paper_springs"] == "achievable"
    assert none["saving_on_paper_springs"] == "needs an impossible device"
    assert ref_bad["saving_on_paper_springs"] == "reference impossible"
    s_good = rv.row_sentence(both, "x", 10.0, "baseline")
    s_bad = rv.row_sentence(none, "x", 10.0, "baseline")
    assert "the re-evaluated optimum is realizable" in s_good
    assert "achievable with these springs" in s_good
    assert "impossible" not in s_good
    assert "the re-evaluated optimum is NOT realizable" in s_bad
    assert "needs an impossible device" in s_bad
    assert f"{none['max_compression_mm']:.1f} mm" in s_bad  # 25.0, from the row
    assert f"{100 * none['fraction_of_time_violated']:.0f} % of the time" in s_bad
    assert "the optimum itself is realizable" in rv.row_sentence(ref_bad, "x", 1.0, "baseline")
    spring = table_ii_design()
    lab_good = rv.summary_sentence([both, both], spring, "optima")
    lab_mixed = rv.summary_sentence([both, none], spring, "optima")
    assert "the paper's springs (Table II)" in lab_good
    assert "Realizable on them: 2 of 2" in lab_good
    assert "no saving needs" in lab_good
    assert "Realizable on them: 1 of 2" in lab_mixed
    assert "1 of the savings need an impossible device" in lab_mixed


def test_cells_and_verdicts():
    assert rv.cell("realizable", True) == "yes"
    assert rv.cell("baseline_realizable", False) == "no"
    assert rv.cell("tracked_drive_exchange_J", None) == "-"
    assert rv.cell("saving_pct", 1.0) is None  # not a realizability column
    assert saving_verdict(None, True) == "not checked"


def test_no_pyplot_without_figures(tmp_path):
    """--no-figures: writing an optimal-stiffness result imports no pyplot (a fresh
    interpreter, so other tests' imports do not count)."""
    code = (
        "import sys\n"
        "from vsaopt.physics.model import Model\n"
        "from vsaopt.studies.optimal import run_one\n"
        "from vsaopt.reports.optimal import write_optimal_stiffness\n"
        "from vsaopt.physics.stiffness import identify_stiffness\n"
        "from vsaopt.tasks.throw import ThrowParams, reconstruct_throw\n"
        "th = reconstruct_throw(ThrowParams(release_speed=30.0))\n"
        "pr = identify_stiffness(th).profile(th.t_start, th.t_end)\n"
        "r = run_one('serial', 'positive', th, pr, Model(), n=20)\n"
        f"write_optimal_stiffness([r], {str(tmp_path)!r}, figures=False)\n"
        "assert 'matplotlib.pyplot' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    assert (tmp_path / "table.md").is_file()
    assert not list(tmp_path.glob("*.png"))


@pytest.mark.parametrize("name", ["optimal-stiffness", "optimal-stiffness-losses", "free-throw"])
def test_published_results_state_their_realizability_consistently(name):
    """The committed results (results/NAME): every row's flags agree with its own extremes
    and detail, the verdict with the flags, and the README's sentences with the verdicts."""
    import json
    from pathlib import Path

    out = Path(__file__).resolve().parents[1] / "results" / name
    doc = json.loads((out / "results.json").read_text())
    readme = (out / "README.md").read_text()
    ref = "tracked" if name == "free-throw" else "baseline"
    for row in doc["results"]:
        for prefix, key in (("", "free" if name == "free-throw" else "optimal"), (ref, ref)):
            p = f"{prefix}_" if prefix else ""
            d = row["realizability"][key]
            assert row[f"{p}realizable"] is d["realizable"]
            flags = d["compression_violated"], d["force_violated"], d["stress_violated"]
            assert d["realizable"] is not any(flags)
            assert d["compression_violated"] is (
                d["max_compression_mm"] > d["max_compression_allowed_mm"]
                or d["min_compression_mm"] < 0
            )
            assert d["force_violated"] is (d["min_spring_force_N"] < 0)
            assert d["stress_violated"] is (
                d["max_shear_stress_MPa"] > d["allowable_shear_stress_MPa"]
            )
            assert row[f"{p}spring_range_violated"] is (flags[0] or flags[1])
            assert row[f"{p}max_compression_mm"] == d["max_compression_mm"]
        verdict = saving_verdict(row["realizable"], row[f"{ref}_realizable"])
        assert row["saving_on_paper_springs"] == verdict
        assert rv._VERDICT_TEXT[verdict] in readme
    assert "the paper's springs (Table II)" in readme
    assert doc["paper_spring"]["max_compression_mm"] == pytest.approx(22.5)
