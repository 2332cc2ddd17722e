"""Nothing accepted and ignored: a setting a problem does not read is refused in one line
naming it and why (vsaopt.config.effect), and so is a budget that makes the device OCP
infeasible before it starts."""

from __future__ import annotations

import dataclasses
import os
import re

import numpy as np
import pytest

import vsaopt
from vsaopt import cli
from vsaopt.config.effect import READS
from vsaopt.config.settings import SECTIONS
from vsaopt.core.fields import default_of, specs

#: A named problem of each kind (its settings are the base of the checks).
OF_KIND = {
    "baseline": "paper-baseline",
    "optimal-stiffness": "optimal-stiffness",
    "free-throw": "free-throw",
    "realizable-designs": "motor-limited-designs",
    "device-limited-throw": "device-limited-throw",
}


@pytest.fixture(autouse=True)
def _cli_state_restored():
    err, env = np.geterr(), os.environ.get("PYTHONWARNINGS")
    yield
    np.seterr(**err)
    if env is None:
        os.environ.pop("PYTHONWARNINGS", None)
    else:
        os.environ["PYTHONWARNINGS"] = env


@pytest.mark.parametrize(
    ("problem", "overrides", "words"),
    [
        ("paper-baseline", {"motors": {"starts": 2}}, ["motors.starts", "realizable-designs only"]),
        (
            "paper-baseline",
            {"losses": {"viscous_linear": 0.1}},
            ["losses.viscous_linear", "baseline"],
        ),
        (
            "paper-baseline",
            {"stiffness": {"k_min": 10.0}},
            ["stiffness.k_min", "optimised stiffness"],
        ),
        ("paper-baseline", {"sizing": {"buckling": "guided"}}, ["sizing.buckling"]),
        ("paper-baseline", {"ocp": {"objectives": ["net"]}}, ["ocp.objectives"]),
        ("paper-baseline", {"sea": {"stiffness": 100.0}}, ["sea.stiffness", "not in designs"]),
        ("free-throw", {"stiffness": {"ramp_time": 0.01}}, ["stiffness.ramp_time"]),
        ("free-throw", {"losses": {"copper_linear": 1.0}}, ["losses.copper_linear"]),
        ("optimal-stiffness", {"motors": {"counts": [1, 2]}}, ["motors.counts"]),
        ("realizable-designs", {"motors": {"counts": [1, 2]}}, ['motors.motor = "none"']),
        ("device-limited-throw", {"ocp": {"intervals": 50}}, ["ocp.intervals", "[device]"]),
        ("device-limited-throw", {"throw": {"release_speed": 20.0}}, ["throw.release_speed"]),
        ("device-limited-throw", {"model": {"law": "consistent"}}, ["model.law"]),
        ("device-limited-throw", {"evaluation": {"grid_points": 2001}}, ["evaluation.grid"]),
    ],
)
def test_setting_without_effect_is_refused(problem, overrides, words):
    with pytest.raises(vsaopt.InputError) as info:
        vsaopt.load_problem(problem, overrides)
    text = str(info.value)
    assert "has no effect" in text
    for w in words:
        assert w in text
    assert "\n" not in text


def test_trajectory_on_the_device_throw_is_refused_by_name(tmp_path, monkeypatch, capsys):
    """`--trajectory` on device-limited-throw: exit 2 before any work, one line saying
    why, nothing written (it was ignored with exit 0)."""
    monkeypatch.chdir(tmp_path)
    csv = tmp_path / "my.csv"
    csv.write_text("t_s,theta_rad\n" + "".join(f"{i / 100},{i / 50}\n" for i in range(20)))
    code = cli.main(["solve", "device-limited-throw", "--trajectory", str(csv), "--out", "o"])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "--trajectory" in err
    assert "device-limited-throw frees the motion" in err
    assert not (tmp_path / "o").exists()


def _alternatives(spec, default):
    """Valid values other than the default of a setting (a few candidates, checked)."""
    cands: list = []
    if isinstance(default, bool):
        cands = [not default]
    elif isinstance(default, int):
        cands = [default + 1, default - 1]
    elif isinstance(default, float):
        cands = [default * 1.05, default * 0.95, default + 0.01, 0.5]
    elif isinstance(default, str):
        m = re.match(r"one of (.*)", spec.form)
        cands = m.group(1).split(", ") if m else []
    out = []
    for c in cands:
        toml = spec.to_toml(c)
        if c != default and spec.check(toml):
            out.append(toml)
    return out


def _unread_keys():
    for kind, reads in READS.items():
        for section, cls in SECTIONS.items():
            if section == "device":
                continue
            keys = reads.get(section, ())
            if section in reads and keys is None:
                continue
            for key, spec in specs(cls).items():
                if key in (keys or ()):
                    continue
                alts = _alternatives(spec, default_of(cls, key))
                if alts:
                    yield kind, section, key, alts[0]


UNREAD = list(_unread_keys())


def test_the_table_covers_many_keys():
    """The class below is not a handful of examples: every kind has keys it does not read."""
    assert {k for k, *_ in UNREAD} == set(READS)
    assert len(UNREAD) > 100


@pytest.mark.parametrize(
    ("kind", "section", "key", "value"), UNREAD, ids=[f"{k}-{s}.{n}" for k, s, n, _ in UNREAD]
)
def test_every_unread_key_is_refused(kind, section, key, value):
    """Each key a kind does not read, given a valid non-default value, is refused naming
    it (or by an earlier check of that value, never accepted)."""
    with pytest.raises(vsaopt.InputError) as info:
        vsaopt.load_problem(OF_KIND[kind], {section: {key: value}})
    assert f"{section}." in str(info.value)


def test_read_keys_are_never_called_ineffective():
    """The converse: a key a kind reads is never refused as having no effect."""
    for kind, reads in READS.items():
        for section, keys in reads.items():
            cls = SECTIONS[section]
            for key, spec in specs(cls).items():
                if keys is not None and key not in keys:
                    continue
                if section in ("sea", "throw", "calibration", "motors"):
                    continue  # conditional on designs, task or motor: tested above
                for value in _alternatives(spec, default_of(cls, key))[:1]:
                    refused = _refusal(OF_KIND[kind], {section: {key: value}})
                    assert "has no effect" not in refused, (kind, section, key)


def _refusal(problem: str, overrides: dict) -> str:
    """The InputError's message of loading a problem ('' when it loads)."""
    try:
        vsaopt.load_problem(problem, overrides)
    except vsaopt.InputError as exc:
        return str(exc)
    return ""


@pytest.mark.parametrize(
    ("device", "words"),
    [
        ({"motor_mass_kg": 0.5}, ["device.motor_mass_kg = 0.5 kg buys 0 unit(s)", "rigid"]),
        ({"motor_mass_kg": 1.0}, ["buys 1 unit(s)", "antagonistic needs at least 2"]),
        ({"motor_mass_kg": 3.0, "motor": "large"}, ["buys 1 unit(s)", '"large"']),
    ],
)
def test_a_budget_below_the_drives_is_refused_before_solving(device, words):
    """It ended in a CasADi traceback ("Ill-posed problem ... LBX <= UBX"), exit 1."""
    with pytest.raises(vsaopt.InputError) as info:
        vsaopt.load_problem("device-limited-throw", {"device": device})
    for w in words:
        assert w in str(info.value)


def test_a_spring_budget_below_one_bank_is_refused():
    with pytest.raises(vsaopt.InputError, match="device.spring_mass_kg = 0.001 kg is below one"):
        vsaopt.load_problem("device-limited-throw", {"device": {"spring_mass_kg": 0.001}})
    # without a design carrying conical banks, the budget is not the limit
    vsaopt.load_problem(
        "device-limited-throw", {"designs": ["rigid", "sea"], "device": {"spring_mass_kg": 0.001}}
    )


def test_a_budget_of_enough_units_is_accepted():
    prob = vsaopt.load_problem(
        "device-limited-throw", {"device": {"motor_mass_kg": 0.6, "motor": "small"}}
    )
    assert dataclasses.asdict(prob.settings.device)["motor_mass_kg"] == 0.6


@pytest.mark.parametrize(
    ("flags", "named"),
    [(["--columns", "design"], "--columns"), (["--all-columns"], "--all-columns"), (["-v"], "-v")],
)
def test_flags_without_effect_under_json_are_refused(tmp_path, monkeypatch, capsys, flags, named):
    """With --json, --columns / --all-columns were ignored and -v's Ipopt log broke the
    document: each refused before any work, nothing written."""
    monkeypatch.chdir(tmp_path)
    assert cli.main(["solve", "paper-baseline", "--json", "--out", "o", *flags]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.startswith(f"vsaopt: error: {named} has no effect with --json")
    assert not (tmp_path / "o").exists()
