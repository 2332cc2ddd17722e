"""The device-limited-throw problem kind: settings, refusals, the worker count, the report."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from vsaopt.config.problem import load as load_problem
from vsaopt.core.errors import InputError
from vsaopt.core.params import BodyParams
from vsaopt.specs.device import DeviceParams
from vsaopt.studies.device_findings import findings
from vsaopt.studies.device_throw import run_study


#: a coarse mesh and one start: the study's structure, not its accuracy, is tested here
def _nested(flat: dict) -> dict:
    """{"a.b": v} as {"a": {"b": v}} (the overrides' form)."""
    out: dict = {}
    for key, v in flat.items():
        *head, last = key.split(".")
        node = out
        for h in head:
            node = node.setdefault(h, {})
        node[last] = v
    return out


SMALL = DeviceParams(
    nodes_push=12, nodes_brake=10, starts=1, target_fractions=(0.6,), refinements=0
)


def test_named_problem_loads_with_its_budget():
    p = load_problem("device-limited-throw")
    assert p.kind == "device-limited-throw"
    assert tuple(p.settings.designs) == ("rigid", "sea", "antagonistic", "serial")
    assert p.settings.device.motor_mass_kg > 0
    assert p.settings.device.spring_mass_kg > 0


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        ({"device.motor": "huge"}, "device.motor"),
        ({"device.target_fractions": [0.9, 0.5]}, "device.target_fractions"),
        ({"device.capstan_min_m": 0.06}, "device.capstan_min_m"),
        ({"device.starts": 0}, "device.starts"),
    ],
)
def test_bad_device_settings_are_refused_naming_the_field(overrides, field):
    with pytest.raises(InputError, match=field.replace(".", r"\.")):
        load_problem("device-limited-throw", _nested(overrides))


def test_device_settings_on_another_kind_are_refused():
    with pytest.raises(InputError, match="device"):
        load_problem("paper-baseline", _nested({"device.motor_mass_kg": 2.0}))


def test_a_design_without_a_device_model_is_refused():
    from vsaopt.physics.designs import get_design, register, unregister

    class Bare(type(get_design("rigid"))):
        name = "bare"

    Bare.device_drives = property(lambda self: (_ for _ in ()).throw(AttributeError))
    register(Bare())
    try:
        with pytest.raises(InputError, match="bare"):
            load_problem("device-limited-throw", {"designs": ["rigid", "bare"]})
    finally:
        unregister("bare")


@pytest.mark.slow
def test_the_numbers_do_not_depend_on_the_worker_count():
    """Each OCP is deterministic and the cases keep their order: 1 and 2 workers agree to
    the last bit (JSON of every row)."""
    args = (("rigid", "sea"), SMALL, BodyParams(), 0.05)
    one = run_study(*args, workers=1)
    two = run_study(*args, workers=2)
    rows = [json.dumps(o["row"], sort_keys=True) for o in one["outputs"]]
    assert rows == [json.dumps(o["row"], sort_keys=True) for o in two["outputs"]]
    assert len(rows) == 4  # 2 designs x (max_speed + 1 target)
    for o in one["outputs"]:
        r = o["row"]
        assert r["success"], r["status"]
        assert r["motor_mass_kg"] <= SMALL.motor_mass_kg + 1e-9  # the budget holds
        assert r["spring_mass_kg"] <= SMALL.spring_mass_kg * (1 + 1e-6)
        if r["objective"] == "min_energy":  # the target is met (Ipopt's 1e-8 tolerance)
            assert r["release_speed_rad_per_s"] >= r["target_release_speed_rad_per_s"] - 1e-6
    # the findings are computed from these rows
    text = [f["statement"] for f in findings([o["row"] for o in one["outputs"]], one["targets"])]
    fast = max(
        (o["row"] for o in one["outputs"] if o["row"]["objective"] == "max_speed"),
        key=lambda r: r["release_speed_rad_per_s"],
    )
    assert fast["design"] in text[0]


def test_cli_refuses_a_bad_worker_count_in_one_line():
    p = subprocess.run(
        [
            str(Path(sys.executable).with_name("vsaopt")),
            "solve",
            "device-limited-throw",
            "--workers",
            "0",
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode != 0
    assert "--workers" in p.stderr
    assert "Traceback" not in p.stderr


@pytest.mark.slow
def test_the_written_histories_alone_show_the_limits_and_the_energy(tmp_path):
    """Issue 21's check from the files alone: per row's histories CSV, |V| within the
    supply and |I| within the limit (to Ipopt's 1e-8 relative bound tolerance, plus the
    CSV's 10 digits), V - R I - k_t omega_m within 2 % of the supply (it is 0 to rounding:
    the voltage is computed so), and sum_d n_d int max(V_d I_d, 0) dt (trapezoid on the
    file's grid, regeneration 0) within 2 % of electrical_energy_J (the OCP's Simpson sum;
    the re-evaluation grid is 8x finer than its nodes)."""
    import csv

    import numpy as np

    from vsaopt.run.runner import run_problem, write_run

    small = {
        "designs": ["rigid", "serial"],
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
    doc = json.loads((tmp_path / "device-limited-throw.json").read_text())
    assert len(doc["results"]) == 4
    for row in doc["results"]:
        m = row["motor"]
        with open(tmp_path / row["histories_csv"]) as fh:
            cols = {k: [] for k in next(csv.reader(fh))}
            fh.seek(0)
            for rec in csv.DictReader(fh):
                for k, v in rec.items():
                    cols[k].append(float(v))
        h = {k: np.asarray(v) for k, v in cols.items()}
        t = h["t_s"]
        energy = 0.0
        for d in row["drives"]:
            v, i, w = h[f"voltage_V_{d}"], h[f"current_A_{d}"], h[f"motor_speed_rad_per_s_{d}"]
            vs, imax = m["supply_voltage_V"], m["max_current_A"]
            assert np.max(np.abs(v)) <= vs * (1 + 1e-6)
            assert np.max(np.abs(i)) <= imax * (1 + 1e-6)
            res = v - m["terminal_resistance_ohm"] * i - m["torque_constant_Nm_per_A"] * w
            assert np.max(np.abs(res)) <= 0.02 * vs
            p = m["count_per_drive"][d] * np.maximum(v * i, 0.0)
            energy += float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t)))
        assert energy == pytest.approx(row["electrical_energy_J"], rel=0.02)
        assert row["reevaluated_energy_J"] == pytest.approx(energy, rel=1e-6)


def _row(design, objective, speed, energy, spread, target=None):
    return {
        "design": design,
        "objective": objective,
        "release_speed_rad_per_s": speed,
        "electrical_energy_J": energy,
        "target_release_speed_rad_per_s": target,
        "success": True,
        "realizable": True,
        "spread": spread,
    }


def test_findings_carry_the_spreads_and_say_a_lead_within_them():
    rows = [
        _row("rigid", "max_speed", 22.96, 160.0, 0.0),
        _row("sea", "max_speed", 24.82, 150.0, 1e-8),
        _row("antagonistic", "max_speed", 24.66, 162.0, 0.29),
        _row("rigid", "min_energy", 11.46, 9.6, 0.0, 11.46),
        _row("sea", "min_energy", 11.46, 7.8, 0.0, 11.46),
        _row("serial", "min_energy", 11.46, 8.3, 0.1, 11.46),
    ]
    fast, energy = findings(rows, [11.46])[:2]
    assert fast["spreads"] == {"rigid": 0.0, "sea": 1e-8, "antagonistic": 0.29}
    assert fast["spread"] == 0.29
    # sea leads antagonistic by 0.16 rad/s, less than antagonistic's spread of 0.29
    assert "within antagonistic's spread over its starts, 0.29" in fast["statement"]
    # sea's 7.8 J against serial's 8.3 J: a lead of 0.5 J, beyond serial's spread of 0.1
    assert "spread" not in energy["statement"]
    assert energy["spread"] == 0.1


def test_findings_name_the_rows_that_do_not_resimulate_and_the_claims_that_survive():
    """A row whose re-simulation misses is labelled so and counted; the earlier claims
    (fastest: sea; least energy at the first speed: sea) are compared with the new rows."""
    rows = [
        _row("rigid", "max_speed", 22.0, 160.0, 0.0),
        _row("sea", "max_speed", 25.0, 150.0, 0.0),
        _row("antagonistic", "max_speed", 26.0, 162.0, 0.0),
        _row("rigid", "min_energy", 11.0, 9.6, 0.0, 11.0),
        _row("sea", "min_energy", 11.0, 7.8, 0.0, 11.0),
    ]
    for r in rows:
        r["resimulation"] = {"holds": True, "speed_error_rel": 0.001, "energy_error_rel": 0.002}
    rows[2]["resimulation"] = {"holds": False, "speed_error_rel": -0.05, "energy_error_rel": 0.01}
    out = {f["name"]: f for f in findings(rows, [11.0])}
    assert "antagonistic (does not re-simulate)" in out["fastest"]["statement"]
    res = out["resimulation"]
    assert res["values"]["held"] == 4
    assert res["values"]["rows"] == 5
    assert res["values"]["max_speed_error_rel"] == 0.05
    assert res["values"]["not_holding"] == ["antagonistic/max_speed"]
    claims = out["earlier_claims"]["values"]
    assert claims["fastest design"]["now"] == "antagonistic"
    assert claims["fastest design"]["verdict"] == "does not survive"
    assert claims["least energy at 11 rad/s"]["verdict"] == "survives"
    # the same winner on a row that does not re-simulate is not established
    rows[4]["resimulation"]["holds"] = False
    again = {f["name"]: f for f in findings(rows, [11.0])}["earlier_claims"]["values"]
    assert again["least energy at 11 rad/s"]["verdict"].startswith("the same design, not")
    assert "antagonistic/max_speed" in out["not_realizable"]["statement"]
