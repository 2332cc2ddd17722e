"""Nothing overwritten by surprise: where a run writes by default, published results kept
from a changed run, inputs never replaced, an earlier run's files removed, the user's path
in every write error (vsaopt.run.outputs, vsaopt.reports.outdir).

The CLI runs in this process on the composed motion problem (a few seconds a run) and, for
the kind-based writers' own rules (histories, figures, the API, sweeps), on
the main job, paper-baseline, along the throw it writes (its trajectory.csv, ~3 s a run)."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import vsaopt
from vsaopt import cli
from vsaopt.reports import outdir
from vsaopt.reports.outdir import MANIFEST, output_session, write_atomically

ROOT = Path(__file__).resolve().parents[1]
FLEXION = ROOT / "problems" / "flexion.csv"
#: a throw as a user's CSV (the kind-based baseline identifies Table I's phases on it)
THROW = ROOT / "results" / "paper-baseline" / "trajectory.csv"
#: the kind-based problem of these tests
KIND = "paper-baseline"


def _user_motion(name: str | None = None) -> str:
    """problems/motion.toml as a user's own file: its CSV by absolute path, its name given."""
    text = (ROOT / "problems" / "motion.toml").read_text()
    text = text.replace('csv = "flexion.csv"', f'csv = "{FLEXION}"')
    return (f'name = "{name}"\n' if name else "") + text


@pytest.fixture(autouse=True)
def _cli_state_restored():
    """cli.main silences numpy's warnings and sets PYTHONWARNINGS for the process: undone."""
    err, env = np.geterr(), os.environ.get("PYTHONWARNINGS")
    yield
    np.seterr(**err)
    if env is None:
        os.environ.pop("PYTHONWARNINGS", None)
    else:
        os.environ["PYTHONWARNINGS"] = env


@pytest.fixture
def checkout(tmp_path, monkeypatch):
    """A working directory like the repository's root: results/motion/ as published (a copy
    of the committed files), the user's my.csv; returns (cwd, the published bytes)."""
    shutil.copytree(ROOT / "results" / "motion", tmp_path / "results" / "motion")
    shutil.copy(FLEXION, tmp_path / "my.csv")
    monkeypatch.chdir(tmp_path)
    return tmp_path, _snapshot(tmp_path / "results" / "motion")


def _snapshot(d: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(d.iterdir())}


def _solve(*argv: str) -> int:
    return cli.main(["solve", *argv, "-q", "--no-figures"])


def test_readme_example_leaves_published_results_alone(checkout, capsys):
    """README's `vsaopt solve motion --trajectory my.csv` from the root: the committed
    results/motion/ keep their bytes, the run is in vsaopt-out/motion/ (git-ignored)."""
    cwd, before = checkout
    assert _solve("motion", "--trajectory", "my.csv") == 0
    assert _snapshot(cwd / "results" / "motion") == before
    assert (cwd / "vsaopt-out" / "motion" / "result.json").is_file()
    assert "results written to vsaopt-out/motion/" in capsys.readouterr().out


def test_outputs_of_a_user_run_are_git_ignored():
    """vsaopt-out/ and the manifest are ignored by the repository's .gitignore, so README's
    example leaves `git status` clean."""
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    paths = ["vsaopt-out/motion/result.json", f"results/motion/{MANIFEST}"]
    proc = subprocess.run(
        ["git", "check-ignore", "--no-index", *paths], cwd=ROOT, capture_output=True, text=True
    )
    assert proc.stdout.split() == paths


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["motion", "--trajectory", "my.csv"], ["--trajectory", "--force"]),
        (["motion", "--set", "decisions.stiffness_Nm_per_rad=300.0"], ["--set", "--force"]),
        (["paper-baseline"], ["published results of motion, not of paper-baseline"]),
        (["user.toml"], ["not the named problem's", "--force"]),
    ],
    ids=["trajectory", "set", "other-problem", "user-file"],
)
def test_changed_run_refuses_published_dir_without_force(checkout, capsys, argv, words):
    """Pointed at results/motion, a changed run (or another problem) is refused before any
    work: exit 2, one line naming --out and the reason, the files untouched."""
    cwd, before = checkout
    (cwd / "user.toml").write_text(_user_motion("motion"))
    assert _solve(*argv, "--out", "results/motion") == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "--out results/motion" in err
    for w in words:
        assert w in err
    assert _snapshot(cwd / "results" / "motion") == before


def test_force_lets_a_changed_run_replace_published_results(checkout):
    cwd, before = checkout
    argv = ["--set", "decisions.stiffness_Nm_per_rad=300.0", "--out", "results/motion"]
    assert _solve("motion", *argv, "--force") == 0
    after = _snapshot(cwd / "results" / "motion")
    assert after["result.json"] != before["result.json"]


def test_published_run_rewrites_its_own_results(checkout):
    """A named problem as published writes results/NAME by default (the main job's rule)."""
    cwd, before = checkout
    assert _solve("motion") == 0
    after = _snapshot(cwd / "results" / "motion")
    assert MANIFEST in after
    assert after["designs.csv"] == before["designs.csv"]


def test_user_problem_file_defaults_to_vsaopt_out(checkout):
    cwd, _ = checkout
    (cwd / "mine.toml").write_text(_user_motion())
    assert _solve("mine.toml") == 0
    assert (cwd / "vsaopt-out" / "mine" / "result.json").is_file()
    assert not (cwd / "results" / "mine").exists()


def test_input_in_out_is_refused_before_solving(checkout, capsys):
    """A user's CSV in --out under a name the run writes would be replaced: refused in one
    line, the input's bytes kept (a kind-based run's trajectory.csv, a composed run's
    designs.csv)."""
    cwd, _ = checkout
    for problem, name in ((KIND, "trajectory.csv"), ("motion", "designs.csv")):
        run = cwd / f"run-{name}"
        run.mkdir()
        shutil.copy(THROW if problem == KIND else FLEXION, run / name)
        before = (run / name).read_bytes()
        assert _solve(problem, "--trajectory", str(run / name), "--out", str(run)) == 2
        err = capsys.readouterr().err
        assert f"holds this run's input {name}" in err
        assert (run / name).read_bytes() == before
        assert sorted(p.name for p in run.iterdir()) == [name]


def test_api_never_replaces_an_input(tmp_path):
    """The Python API's out= has the same guard at write time (any input, any name)."""
    shutil.copy(THROW, tmp_path / "trajectory.csv")
    before = (tmp_path / "trajectory.csv").read_bytes()
    prob = vsaopt.load_problem(KIND, {"trajectory": {"csv": str(tmp_path / "trajectory.csv")}})
    with pytest.raises(vsaopt.InputError, match="an input of this run, never replaced"):
        vsaopt.solve(prob, out=tmp_path)
    assert (tmp_path / "trajectory.csv").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trajectory.csv"]


def test_earlier_runs_files_are_removed_users_kept(checkout):
    """A run with --histories, then one without: the histories go (they are not this run's
    numbers), the user's own file stays, the manifest lists exactly this run's files."""
    cwd, _ = checkout
    out = cwd / "o"
    assert _solve(KIND, "--out", "o", "--histories") == 0
    assert (out / "histories_serial.csv").is_file()
    (out / "notes.txt").write_text("mine\n")
    assert cli.main(["solve", KIND, "--out", "o", "-q"]) == 0  # with figures now
    names = {p.name for p in out.iterdir()}
    assert not any(n.startswith("histories_") for n in names)
    assert "notes.txt" in names
    assert "fig7_trajectory.png" in names
    listed = set((out / MANIFEST).read_text().split())
    assert listed == names - {"notes.txt", MANIFEST}
    assert _solve(KIND, "--out", "o") == 0  # --no-figures: the figures go in turn
    names = {p.name for p in out.iterdir()}
    assert "fig7_trajectory.png" not in names
    assert "notes.txt" in names


def test_session_records_several_writes(tmp_path):
    """One session, two write_atomically calls (files, then histories): both kept; the next
    session without the second removes its files only."""
    out = tmp_path / "d"

    def put(*names):
        return lambda tmp: [(tmp / n).write_text(n) for n in names]

    with output_session(out):
        write_atomically(out, put("a.csv", "b.md"))
        write_atomically(out, put("h.csv"))
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "a.csv", "b.md", "h.csv"]
    with output_session(out):
        write_atomically(out, put("a.csv", "b.md"))
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "a.csv", "b.md"]


def test_manifest_names_outside_the_directory_are_ignored(tmp_path):
    """A crafted manifest cannot make a run delete anything outside its directory."""
    out = tmp_path / "d"
    out.mkdir()
    (tmp_path / "victim").write_text("keep")
    (out / MANIFEST).write_text("../victim\n/etc/passwd\n..\n.\n")
    with output_session(out):
        write_atomically(out, lambda tmp: (tmp / "a.csv").write_text("a"))
    assert (tmp_path / "victim").read_text() == "keep"


def test_write_error_names_the_users_path(tmp_path):
    """An OSError while writing names the output path, never the temporary directory."""
    out = tmp_path / "o"

    def fail(tmp):
        raise OSError(28, "No space left on device", str(tmp / "energy.csv"))

    with pytest.raises(OSError, match="No space left") as info:
        write_atomically(out, fail)
    assert info.value.filename == str(out / "energy.csv")
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".vsaopt-")]


def test_unwritable_parent_writes_inside_the_directory(tmp_path, monkeypatch):
    """An existing, writable out whose parent cannot be written (the temporary directory
    cannot go beside it): the files are written through a temporary inside out."""
    out = tmp_path / "o"
    out.mkdir()
    (out / "old.csv").write_text("old")
    monkeypatch.setattr(outdir, "_writable", lambda d: Path(d) != tmp_path)
    made = []
    real_new = outdir._new_dir_in
    monkeypatch.setattr(
        outdir, "_new_dir_in", lambda parent: made.append(parent) or real_new(parent)
    )
    write_atomically(out, lambda tmp: (tmp / "a.csv").write_text("a"))
    assert made == [out]
    assert sorted(p.name for p in out.iterdir()) == ["a.csv", "old.csv"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes in read-only directories")
def test_read_only_out_refused_before_solving(tmp_path, capsys):
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o555)
    try:
        assert _solve("motion", "--out", str(out)) == 2
    finally:
        out.chmod(0o755)
    err = capsys.readouterr().err
    assert f"--out {out}: cannot create" in err


def test_sweep_file_of_ones_own_keeps_published_sweep(tmp_path, monkeypatch, capsys):
    """A sweep file of the user's pointed at results/sweeps/NAME of a named sweep: refused
    before any point is solved."""
    monkeypatch.chdir(tmp_path)
    pub = tmp_path / "results" / "sweeps" / "sweep-damping"
    pub.mkdir(parents=True)
    (pub / "points.jsonl").write_text("")
    text = (ROOT / "problems" / "sweep-damping.toml").read_text()
    (tmp_path / "sweep-damping.toml").write_text(text)
    code = cli.main(["sweep", "sweep-damping.toml", "--out", str(pub)])
    assert code == 2
    assert "published results of sweep-damping" in capsys.readouterr().err
    assert (pub / "points.jsonl").read_text() == ""


SWEEP = (
    f'kind = "sweep"\n[sweep]\nproblem = "{KIND}"\n[sweep.set]\n"ocp.confirm_baseline" = false\n'
    '[sweep.zip]\n"body.m_ball" = [0.1, 0.2]\n'
)


def test_sweep_takes_a_trajectory_for_every_point(tmp_path, monkeypatch, capsys):
    """`vsaopt sweep FILE --trajectory CSV`: every point on the CSV, written to
    vsaopt-out/sweeps/NAME (a changed run); it had no such option."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(SWEEP)
    shutil.copy(THROW, tmp_path / "my.csv")
    assert cli.main(["sweep", "s.toml", "--trajectory", "my.csv"]) == 0
    out = tmp_path / "vsaopt-out" / "sweeps" / "s"
    capsys.readouterr()
    assert cli.main(["table", str(out), "--format", "csv", "--columns", "trajectory.csv"]) == 0
    cells = capsys.readouterr().out.split()
    assert cells == ["trajectory.csv", *[str(tmp_path / "my.csv")] * 2]


def test_sweep_trajectory_is_checked_before_any_point(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(SWEEP)
    (tmp_path / "bad.csv").write_text("t_s,theta_rad\n0,0\n")
    assert cli.main(["sweep", "s.toml", "--trajectory", "bad.csv"]) == 2
    assert "--trajectory:" in capsys.readouterr().err
    swept = SWEEP.replace('"body.m_ball" = [0.1, 0.2]', '"trajectory.csv" = ["a.csv", "b.csv"]')
    (tmp_path / "s.toml").write_text(swept)
    shutil.copy(THROW, tmp_path / "my.csv")
    assert cli.main(["sweep", "s.toml", "--trajectory", "my.csv"]) == 2
    assert "--trajectory: trajectory.csv is swept by" in capsys.readouterr().err
    assert not (tmp_path / "vsaopt-out").exists()


def test_a_sweeps_report_of_an_earlier_run_is_removed(tmp_path, monkeypatch):
    """A sweep run with [sweep.report], then without: finding.md and the figure go (they
    describe no longer what the directory holds); the point records and tables stay, and a
    user's file too."""
    monkeypatch.chdir(tmp_path)
    report = '[sweep.report]\nx = "body.m_ball"\ny = ["serial.energy_positive_J"]\n'
    (tmp_path / "s.toml").write_text(SWEEP + report)
    assert cli.main(["sweep", "s.toml", "--out", "o"]) == 0
    out = tmp_path / "o"
    assert {"finding.md", "sweep.png", "points.jsonl"} <= {p.name for p in out.iterdir()}
    (out / "notes.txt").write_text("mine\n")
    (tmp_path / "s.toml").write_text(SWEEP)
    assert cli.main(["sweep", "s.toml", "--out", "o", "--resume"]) == 0
    names = {p.name for p in out.iterdir()}
    assert not names & {"finding.md", "sweep.png", "sweep.pdf"}
    assert {"points.jsonl", "table.csv", "notes.txt"} <= names
    assert len((out / "points.jsonl").read_text().splitlines()) == 2
