"""The public API: ``vsaopt.__all__`` and nothing else, the deprecated ``vsaopt.errors``
alias, constructors that name the argument they refuse, and docs/api.md's example run."""

from __future__ import annotations

import dataclasses
import importlib
import re
import subprocess
import sys
import types
import warnings
from pathlib import Path

import pytest

import vsaopt
from vsaopt.compose.motion_file import write_minimum_jerk_csv
from vsaopt.config.settings import SECTIONS, Settings
from vsaopt.core import errors as core_errors
from vsaopt.tasks.throw import ThrowParams

ROOT = Path(__file__).resolve().parents[1]


def test_all_lists_the_public_names_and_nothing_else():
    """Every public attribute of vsaopt is in __all__ (or is one of its subpackages), and
    each name in __all__ resolves; no helper import (Path, os, annotations) leaks."""
    names = set(vsaopt.__all__)
    assert {"VsaoptError", "InputError", "SolverFailed", "SweepInterrupted"} <= names
    assert {"load_problem", "solve", "sweep", "Problem", "BaselineRun", "Case"} <= names
    assert not names & {"Path", "os", "annotations", "importlib"}
    for name in vsaopt.__all__:
        assert getattr(vsaopt, name) is not None, name
    extra = [
        k
        for k, v in vars(vsaopt).items()
        if not k.startswith("_")
        and k not in names
        and not (isinstance(v, types.ModuleType) and v.__name__.startswith("vsaopt."))
    ]
    assert extra == []
    assert set(dir(vsaopt)) == names | {"__version__"}
    assert len(vsaopt.__all__) == len(names)  # no name twice


def test_exported_exceptions_are_the_ones_raised():
    assert vsaopt.InputError is core_errors.InputError
    assert issubclass(vsaopt.InputError, vsaopt.VsaoptError)
    assert issubclass(vsaopt.InputError, ValueError)
    assert issubclass(vsaopt.SolverFailed, RuntimeError)
    with pytest.raises(vsaopt.InputError, match="unknown key"):
        vsaopt.load_problem("paper-baseline", {"no_such_section": {}})


def test_importing_vsaopt_stays_light():
    """The lazily exported types load nothing until asked: not numpy, CasADi, matplotlib."""
    code = (
        "import sys, vsaopt\n"
        "heavy = [m for m in ('numpy', 'casadi', 'matplotlib') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
        "assert vsaopt.Problem.__module__ == 'vsaopt.config.problem'\n"
        "print(sorted(vsaopt.__all__))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "'InputError'" in out.stdout


def test_unknown_attribute_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'Path'"):
        vsaopt.Path  # noqa: B018


def test_errors_alias_warns_and_keeps_the_classes():
    sys.modules.pop("vsaopt.errors", None)
    with pytest.warns(DeprecationWarning, match="vsaopt.errors is deprecated"):
        alias = importlib.import_module("vsaopt.errors")
    assert alias.InputError is core_errors.InputError
    assert alias.SweepInterrupted is core_errors.SweepInterrupted
    with pytest.raises(alias.InputError, match="body.m_ball"):  # the old spelling catches
        vsaopt.load_problem("paper-baseline", {"body": {"m_ball": -1.0}})


# --- constructors name what they refuse ------------------------------------------------


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: ThrowParams(t_peak=None), ["throw.t_peak", "None (NoneType)"]),
    ],
)
def test_constructors_name_argument_type_and_value(make, words):
    with pytest.raises(vsaopt.InputError) as info:
        make()
    for w in words:
        assert w in str(info.value)


def _sections():
    return list(SECTIONS.items())


@pytest.mark.parametrize(("section", "cls"), _sections(), ids=[s for s, _ in _sections()])
def test_every_section_refuses_a_foreign_value_by_name(section, cls):
    """Each setting of each section, given an object of no TOML type, is refused with an
    InputError naming section.key and the type (not a TypeError from inside a check)."""
    for f in dataclasses.fields(cls):
        if "spec" not in f.metadata:
            continue
        with pytest.raises(vsaopt.InputError) as info:
            cls(**{f.name: object()})
        text = str(info.value)
        assert f"{section}.{f.name}" in text, text
        assert "(object)" in text, text


def test_settings_refuse_none_by_name():
    with pytest.raises(vsaopt.InputError, match=r"designs .*None \(NoneType\)"):
        Settings(designs=None)


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"duration": 0}, ["duration", "0 (int)"]),
        ({"duration": float("nan")}, ["duration", "nan (float)"]),
        ({"amplitude": float("inf")}, ["amplitude", "inf (float)"]),
        ({"samples": 3}, ["samples", "3 (int)"]),
        ({"samples": 10.0}, ["samples", "(float)"]),
    ],
)
def test_minimum_jerk_csv_refuses_before_writing(tmp_path, kwargs, words):
    path = tmp_path / "m.csv"
    with pytest.raises(vsaopt.InputError) as info:
        write_minimum_jerk_csv(path, **kwargs)
    for w in words:
        assert w in str(info.value)
    assert not path.exists()


def test_minimum_jerk_csv_refuses_a_non_path(tmp_path):
    with pytest.raises(vsaopt.InputError, match=r"path .*None \(NoneType\)"):
        write_minimum_jerk_csv(None)


# --- docs/api.md ----------------------------------------------------------------------


def test_api_page_example_runs(capsys):
    """docs/api.md's example block, run as written (a few seconds: a composed motion)."""
    text = (ROOT / "docs" / "api.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        exec(compile(blocks[0], "docs/api.md", "exec"), {})
    out = capsys.readouterr().out
    assert "refused: " in out
    assert "decisions.stiffness_Nm_per_rad must be" in out
    assert out.count("positive work") == 4


def test_api_page_lists_every_public_name():
    text = (ROOT / "docs" / "api.md").read_text()
    missing = [n for n in vsaopt.__all__ if f"`{n}" not in text]
    assert missing == []


@pytest.mark.parametrize(
    ("call", "words"),
    [
        (lambda: vsaopt.solve(5), ["problem:", "5 (int)"]),
        (lambda: vsaopt.solve("paper-baseline", out=3), ["out:", "3 (int)"]),
        (lambda: vsaopt.solve("paper-baseline", figures="yes"), ["figures:", "'yes' (str)"]),
        (lambda: vsaopt.load_problem(None), ["name_or_path:", "None (NoneType)"]),
        (lambda: vsaopt.load_problem("paper-baseline", [1]), ["overrides:", "(list)"]),
        (lambda: vsaopt.sweep("sweep-ball-mass", workers=2.0), ["workers:", "2.0 (float)"]),
        (lambda: vsaopt.sweep("sweep-ball-mass", scheduler=1), ["scheduler:", "1 (int)"]),
    ],
)
def test_functions_name_argument_type_and_value(call, words):
    """The functions' TypeErrors name the argument, and now the value with its type (they
    gave the type alone)."""
    with pytest.raises(TypeError) as info:
        call()
    for w in words:
        assert w in str(info.value)
