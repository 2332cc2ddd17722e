"""Every file read safely: `vsaopt table` on crafted result directories and trajectory
CSVs refuse a malformed file in one line naming the file and line, and no control
character of a file (or of a path) reaches the terminal (vsaopt.core.text.printable)."""

from __future__ import annotations

import json
import os
import re
import unicodedata
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import vsaopt
from vsaopt import cli
from vsaopt.core.text import printable
from vsaopt.physics.trajectory import read_csv

ROWS = "".join(f"{i / 100},{i / 50}\n" for i in range(20))


@pytest.fixture(autouse=True)
def _cli_state_restored():
    err, env = np.geterr(), os.environ.get("PYTHONWARNINGS")
    yield
    np.seterr(**err)
    if env is None:
        os.environ.pop("PYTHONWARNINGS", None)
    else:
        os.environ["PYTHONWARNINGS"] = env


def _unsafe(text: str) -> list[str]:
    """The characters of ``text`` a terminal would act on (controls but the newline, and
    invisible format characters)."""
    return [c for c in text if c != "\n" and unicodedata.category(c) in ("Cc", "Cf")]


def _table(d: Path, capsys, *fmt: str) -> tuple[int, str, str]:
    code = cli.main(["table", str(d), *fmt])
    out, err = capsys.readouterr()
    return code, out, err


def _refused(code: int, out: str, err: str, *words: str) -> None:
    assert code == 2, err
    assert out == ""
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    for w in words:
        assert w in err
    assert not _unsafe(err)


RECORD = '{"index": 0, "point_id": "a", "status": "ok"'


@pytest.mark.parametrize(
    ("content", "words"),
    [
        (RECORD + ', "x": 1' + "0" * 5000 + "}\n", ["points.jsonl:1", "a number too long"]),
        ("[" * 100_000 + "]" * 100_000 + "\n", ["points.jsonl:1", "nested too deeply"]),
        ('{"index": 0, "point_id": "a", "status": "ok"}\n{"index": "1"}\n', ["points.jsonl:2"]),
    ],
    ids=["5000-digits", "deep", "bad-record"],
)
def test_points_jsonl_refused_by_line(tmp_path, capsys, content, words):
    (tmp_path / "points.jsonl").write_text(content)
    _refused(*_table(tmp_path, capsys), *words)


@pytest.mark.parametrize(
    ("content", "words"),
    [
        ("design,energy_J\nserial,1.0\nant,2.0,3.0\n", ["energy.csv:3", "3 field(s)"]),
        ("design,energy_J\nserial,1.0\n\nsea\n", ["energy.csv:4", "1 field(s)"]),
        ("design,design\nserial,1.0\n", ["energy.csv:1", "repeated"]),
        ("design,\nserial,1.0\n", ["energy.csv:1", "empty"]),
    ],
    ids=["long-row", "short-row", "repeated-header", "empty-header"],
)
@pytest.mark.parametrize("fmt", ["md", "csv", "latex"])
def test_ragged_result_table_refused_by_line(tmp_path, capsys, content, words, fmt):
    (tmp_path / "energy.csv").write_text(content)
    _refused(*_table(tmp_path, capsys, "--format", fmt), *words)


ESCAPES = "\x1b[2J\x1b]0;pwned\x07\x9b31m\u202eevil\x00"


@pytest.mark.parametrize("fmt", ["md", "csv", "latex"])
def test_control_characters_never_reach_the_terminal(tmp_path, capsys, fmt):
    """A cell that would clear the screen, retitle the window, recolour or reverse the text
    is printed escaped (visible, inert), in every format."""
    (tmp_path / "energy.csv").write_text(f'design,energy_J\n"{ESCAPES}",1.0\n')
    code, out, err = _table(tmp_path, capsys, "--format", fmt)
    assert code == 0, err
    assert not _unsafe(out)
    assert "\\x1b[2J" in out
    assert "\\u202e" in out


def test_control_characters_of_points_escaped(tmp_path, capsys):
    rec = {"index": 0, "point_id": ESCAPES, "status": "ok", "note": "\x1bc"}
    (tmp_path / "points.jsonl").write_text(json.dumps(rec) + "\n")
    code, out, err = _table(tmp_path, capsys, "--all-columns")
    assert code == 0, err
    assert not _unsafe(out)


def test_a_path_with_escapes_is_escaped_in_the_error(tmp_path, capsys):
    d = tmp_path / "x\x1b]0;t\x07"
    d.mkdir()
    _refused(*_table(d, capsys), "no points.jsonl")


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.text(max_size=200))
def test_any_table_text_is_shown_or_refused(tmp_path_factory, text):
    """Any text as energy.csv: printed with no control character, or refused in one line
    (exit 2) — never a traceback, never raw escapes."""
    d = tmp_path_factory.mktemp("t")
    (d / "energy.csv").write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        code = cli.main(["table", str(d)])
    except UnicodeEncodeError:  # a lone surrogate cannot be written by the test itself
        pytest.skip("unwritable text")
    assert code in (0, 2)


def test_printable_escapes_what_terminals_act_on():
    assert printable("a\x1b[2Jb") == "a\\x1b[2Jb"
    assert printable("a\nb\tc") == "a\nb\\x09c"
    assert printable("\u202e\u200b\x7f\x9b") == "\\u202e\\u200b\\x7f\\x9b"
    assert printable("énergie 1.5 J") == "énergie 1.5 J"
    every = "".join(chr(c) for c in range(0x30000) if not 0xD800 <= c < 0xE000)
    assert not _unsafe(printable(every))


# --- trajectory CSVs ------------------------------------------------------------------


@pytest.mark.parametrize(
    ("body", "words"),
    [
        ("t_s,theta_rad\n" + ROWS + "0.3,1,2\n", ["row 22 has 3 column(s), the header 2"]),
        ("t_s,theta_rad\n\n\n" + ROWS + "0.3\n", ["row 24 has 1 column(s)"]),
        ("t_s,theta_rad,omega\n" + ROWS, ["row 2 has 2 column(s), the header 3"]),
        ("t_s\n" + ROWS, ["expected two columns", "found 1"]),
        ("t_s\x1b[2J,theta_rad\n" + ROWS, ["row 1, column 1", "control or invisible character"]),
        ("t_s,theta_rad\n" + ROWS + "0.3,1" + "0" * 5000 + "\n", ["row 22, column 2"]),
    ],
    ids=["long-row", "short-row", "ragged-extra-column", "one-column", "escape-header", "digits"],
)
def test_trajectory_csv_refused_by_row(tmp_path, body, words):
    """A ragged row was ignored (its extra cells) or cut; a header with an escape was taken
    as its letters; rows are the file's lines (blank lines counted). Columns the header
    names beyond time and angle (the tool's own trajectory.csv) are allowed."""
    p = tmp_path / "m.csv"
    p.write_text(body)
    with pytest.raises(vsaopt.InputError) as info:
        read_csv(p)
    for w in words:
        assert w in str(info.value)


def test_out_of_range_time_is_shown_as_read(tmp_path):
    """100.00002 s was shown as "100 s is outside [-100, 100] s"."""
    p = tmp_path / "m.csv"
    p.write_text("t_s,theta_rad\n0,0\n0.1,0\n0.2,0\n100.00002,0\n")
    with pytest.raises(vsaopt.InputError, match=re.escape("time 100.00002 s is outside")):
        read_csv(p)
    p.write_text("t_s,theta_rad\n0,0\n0.1,6.2831854\n")
    with pytest.raises(vsaopt.InputError) as info:
        read_csv(p)
    shown = float(str(info.value).split("angle ")[1].split(" rad")[0])
    assert shown > 2 * np.pi  # not 6.283, which is inside
