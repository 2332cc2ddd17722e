"""Problem files: schema, extends, validation errors, and fuzzing of the parser."""

import contextlib
import re
import string
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vsaopt.config.problem import (
    SCHEMA,
    defaults,
    list_problems,
    load_problem,
    parse_override,
    schema_markdown,
)
from vsaopt.core.errors import InputError
from vsaopt.tasks.throw import CALIBRATE

ROOT = Path(__file__).resolve().parents[1]


def _write(tmp_path, text, name="p.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_readme_documents_the_schema():
    assert schema_markdown() in (ROOT / "problems" / "README.md").read_text()


def test_every_shipped_problem_loads():
    names = list_problems()
    assert "paper-baseline" in names
    from vsaopt.compose.cases import load_cases
    from vsaopt.config.layout import is_composed

    for n in names:
        path = ROOT / "problems" / f"{n}.toml"
        raw = tomllib.loads(path.read_text())
        if is_composed(raw):  # the composed layout (vsaopt.compose)
            assert all(c.problem.name == n for c in load_cases(path))
        elif raw.get("kind") != "sweep":
            kind = load_problem(n).settings.kind
            assert kind == raw.get("kind", kind)  # inherited through extends when absent


def test_extends_merges_key_by_key(tmp_path):
    p = _write(tmp_path, 'extends = "paper-baseline"\n[model]\ntuning_work_convention = "ignore"\n')
    s = load_problem(str(p)).settings
    assert s.model.tuning_work_convention == "ignore"
    assert s.model.law == "paper"
    assert s.throw.release_speed is CALIBRATE
    assert s.to_dict()["throw"]["release_speed"] == "calibrate"
    assert s.name == "p"


def test_csv_path_is_relative_to_the_problem_file(tmp_path):
    (tmp_path / "sub").mkdir()
    t = [i * 0.01 for i in range(31)]
    (tmp_path / "sub" / "throw.csv").write_text(
        "t_s,theta_rad\n" + "".join(f"{x},{x * x}\n" for x in t)
    )
    p = _write(tmp_path / "sub", '[trajectory]\ncsv = "throw.csv"\n')
    assert load_problem(str(p)).settings.trajectory.csv == str(tmp_path / "sub" / "throw.csv")


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[throw]\nrelease_sped = 3.0\n", "did you mean 'release_speed'"),
        ("[thorw]\nrelease_speed = 3.0\n", "did you mean 'throw'"),
        ('[body]\nm_hand = "heavy"\n', "body.m_hand must be a number > 0 and <= 100 [kg]"),
        ("[body]\nm_forearm = 0.0\n", "body.m_forearm must be a number > 0"),
        ("[body]\nm_ball = -0.1\n", "body.m_ball must be a number >= 0"),
        ("[throw]\nt_peak = 0.1\n", "throw times must satisfy"),
        ("[throw]\nt_peak = 0.1\n", "got throw.t_push = 0.16, throw.t_peak = 0.1,"),
        ("m_ball = 0.1\n", "unknown key m_ball (m_ball belongs in [body])"),
        ("[throw]\nm_ball = 0.1\n", "unknown key throw.m_ball (m_ball belongs in [body])"),
        ("[throw]\nstiffness = [124, 252]\n", "three numbers"),
        ("[throw]\nstiffness = [124, 252, 900]\n", "outside the spring's range"),
        ("[spring]\nmax_compression = 0.02\n", "outside the spring's range"),
        ('[model]\nlaw = "hooke"\n', "model.law must be one of paper, consistent"),
        ("[evaluation]\ngrid_points = 10\n", "grid_points must be an integer >= 101"),
        ("[spring]\nk_rate = true\n", "spring.k_rate must be a number > 0"),
        ("model = 3\n", "[model] must be a table"),
        ('extends = "nope"\n', "not a known problem"),
        ("this is = not toml = \n", "not valid TOML"),
        ('[calibration]\ndesign = "none"\n', 'release_speed is "calibrate"'),
        ('[trajectory]\ncsv = "a\\u0000b"\n', "trajectory.csv must be a non-empty path"),
        ('[trajectory]\ncsv = "missing.csv"\n', "trajectory file not found"),
        ('[trajectory]\ncsv = "missing.csv"\n', ".toml: trajectory.csv: "),
        ("[losses]\ninertia_linear = 1.0\n", "needs stiffness.ramp_time > 0"),
        (
            '[ocp]\nobjectives = ["positive", "positive"]\n',
            "ocp.objectives must be a list of distinct",
        ),
        ("[ocp]\nobjectives = [{a = 1}]\n", "ocp.objectives must be a list of distinct"),
        ('[stiffness]\nstart = "table"\n', "stiffness.start must be one of baseline, free"),
        ("[losses]\ninertia_rotary = -1.0\n", "losses.inertia_rotary must be a number >= 0"),
        (
            "[losses]\ninertia_linear = 1.0\n[stiffness]\nramp_time = 0.005\n"
            '[ocp]\ntranscription = "trapezoidal"\n',
            'needs ocp.transcription = "hermite-simpson"',
        ),
    ],
)
def test_validation_errors_are_one_line_and_name_the_field(tmp_path, text, needle):
    p = _write(tmp_path, text)
    with pytest.raises(InputError) as exc:
        load_problem(str(p))
    msg = str(exc.value)
    assert needle in msg
    assert "\n" not in msg


def test_extends_cycle(tmp_path):
    _write(tmp_path, 'extends = "b"\n', "a.toml")
    _write(tmp_path, 'extends = "a"\n', "b.toml")
    with pytest.raises(InputError, match="cycle"):
        load_problem(str(tmp_path / "a.toml"))


def test_override_parsing():
    assert parse_override("throw.release_speed=30") == {"throw": {"release_speed": 30}}
    assert parse_override("model.law=consistent") == {"model": {"law": "consistent"}}
    with pytest.raises(InputError, match="section.key=value"):
        parse_override("nonsense")


def test_defaults_cover_the_schema():
    d = defaults()
    for key, entry in SCHEMA.items():
        assert key in d
        if isinstance(entry, dict):
            assert set(d[key]) == set(entry)


# --- fuzzing: arbitrary TOML documents never escape as anything but InputError ----------

_keys = st.sampled_from(
    [
        *SCHEMA,
        *[k for e in SCHEMA.values() if isinstance(e, dict) for k in e],
        "x",
        "kind",
        "release_speed",
    ]
)
_scalars = st.one_of(
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.text(string.printable, max_size=12),
)
_values = st.recursive(
    _scalars,
    lambda c: st.one_of(st.lists(c, max_size=4), st.dictionaries(_keys, c, max_size=4)),
    max_leaves=8,
)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return {float("inf"): "inf", float("-inf"): "-inf"}.get(v, "nan" if v != v else repr(v))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.encode("unicode_escape").decode().replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return "{" + ", ".join(f'"{k}" = {_toml_value(x)}' for k, x in v.items()) + "}"


@settings(
    max_examples=300,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(doc=st.dictionaries(_keys, _values, max_size=5))
def test_fuzz_structured_documents(tmp_path, doc):
    text = "\n".join(f'"{k}" = {_toml_value(v)}' for k, v in doc.items())
    p = tmp_path / "fuzz.toml"
    p.write_text(text)
    msg = ""
    try:
        load_problem(str(p))
    except InputError as exc:
        msg = str(exc)
    assert "\n" not in msg


@settings(
    max_examples=200,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(text=st.text(max_size=200))
def test_fuzz_raw_text(tmp_path, text):
    p = tmp_path / "fuzz.toml"
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    with contextlib.suppress(InputError):
        load_problem(str(p))


# --- the typed settings model: one source of defaults, checks and physics objects -------


def test_defaults_are_the_settings_model():
    from vsaopt.config.settings import Settings
    from vsaopt.core.params import ActuatorParams, BodyParams, SpringParams
    from vsaopt.tasks.throw import ThrowParams

    s = Settings()
    assert s.to_dict() == defaults()
    # the physics parameter classes are the sections: one default each
    assert (s.body, s.spring, s.actuator, s.throw) == (
        BodyParams(),
        SpringParams(),
        ActuatorParams(),
        ThrowParams(),
    )
    for key, entry in SCHEMA.items():
        if isinstance(entry, dict):
            for sub, f in entry.items():
                assert f.check(f.default) or f.default is None, f"{key}.{sub}"


def test_every_shipped_problem_round_trips_through_plain_data():
    from vsaopt.config.layout import is_composed
    from vsaopt.config.settings import Settings

    for n in list_problems():
        raw = tomllib.loads((ROOT / "problems" / f"{n}.toml").read_text())
        if raw.get("kind") == "sweep" or is_composed(raw):  # composed: no Settings
            continue
        s = load_problem(n).settings
        assert Settings.from_dict(s.to_dict()) == s


@pytest.mark.slow
def test_calibrate_is_a_state_until_the_calibration():
    from vsaopt.config.build import baseline_spec
    from vsaopt.run.baseline_run import calibrated
    from vsaopt.studies.baseline import run_baseline
    from vsaopt.tasks.throw import reconstruct_throw

    s = load_problem("paper-baseline", {"evaluation": {"grid_points": 1001}}).settings
    spec = baseline_spec(s)
    assert spec.throw.release_speed is CALIBRATE  # no placeholder number
    assert spec.calibrate == "serial"
    with pytest.raises(InputError, match='release_speed is "calibrate"'):
        reconstruct_throw(spec.throw)
    held = calibrated(s)
    w = held.throw.release_speed
    assert isinstance(w, float)
    assert w == run_baseline(spec).release_speed  # the same calibration, bit for bit
    assert baseline_spec(held).calibrate is None  # a held speed is not calibrated again
    assert calibrated(held) is held


def test_builders_take_the_settings_values():
    from vsaopt.config.build import actuator_losses, model, stiffness_spec

    s = load_problem("optimal-stiffness-losses").settings
    m = model(s)
    assert m.body is s.body
    assert m.actuator is s.actuator
    assert m.law.max_compression == s.spring.max_compression
    losses = actuator_losses(s)
    assert losses.default.viscous == s.losses.viscous_linear
    assert losses.for_drive("drive").viscous == s.losses.viscous_rotary
    st = stiffness_spec(s)
    assert (st.k_min, st.k_max, st.rate_max) == (124.0, 549.0, 5e4)
    assert s.ocp.ipopt_options() == {"max_iter": 3000, "tol": s.ocp.ipopt_tol}
    assert s.ocp.ipopt_tol == 1e-10  # the problem file's, over the default 1e-8
    assert load_problem("optimal-stiffness").settings.ocp.ipopt_tol == 1e-8
    assert actuator_losses(load_problem("paper-baseline").settings) is None


@pytest.mark.parametrize(
    ("make", "needle"),
    [
        (
            lambda: __import__("vsaopt.core.params").core.params.BodyParams(m_forearm=0.0),
            "body.m_forearm",
        ),
        (
            lambda: __import__("vsaopt.tasks.throw").tasks.throw.ThrowParams(t_peak=0.1),
            "throw times",
        ),
        (
            lambda: __import__("vsaopt.config.settings").config.settings.StiffnessSettings(
                k_min=600.0
            ),
            "k_min",
        ),
        (
            lambda: __import__("vsaopt.config.settings").config.settings.Settings(designs=("x",)),
            "designs",
        ),
    ],
)
def test_sections_check_themselves(make, needle):
    """Built in Python, a section runs the same checks as a problem file."""
    with pytest.raises(InputError, match=needle):
        make()


#: Private imports still to go: the JSON sanitiser shared by the OCP writers (issue 12's
#: one JSON encoder removes it).
_PRIVATE_IMPORTS_LEFT = {("free_throw.py", "_json_default")}


def test_no_private_import_across_modules():
    import ast

    found = set()
    for path in (ROOT / "src" / "vsaopt").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("vsaopt"):
                found |= {
                    (path.name, a.name)
                    for a in node.names
                    if a.name.startswith("_") and not a.name.startswith("__")
                }
    assert found <= _PRIVATE_IMPORTS_LEFT


def test_readme_problem_table_lists_every_named_problem():
    """README's table (written by tests/benchmarks/bench_problems.py) has one row per named
    problem, with the problem file's own description and a runtime."""
    from vsaopt.config.problem import catalogue

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    block = text.split("<!-- BEGIN problems -->", 1)[1].split("<!-- END problems -->", 1)[0]
    rows = {
        line.split("|")[1].strip().strip("`"): line.split("|")[2:4]
        for line in block.strip().splitlines()[2:]
    }
    named = {name: desc for name, kind, desc in catalogue() if kind != "invalid"}
    assert set(rows) == set(named)
    for name, (desc, runtime) in rows.items():
        assert desc.strip() == named[name], name
        assert re.fullmatch(r"\s*[0-9.]+ (s|min)\s*", runtime), (name, runtime)
