"""Tasks and designs as objects (issue 20): the registry, the reference designs rigid and sea,
a toy design registered by this module only, settings that do not apply (the motion task:
tests/test_compose_motion.py)."""

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vsaopt.compose.motion_file import write_minimum_jerk_csv
from vsaopt.config.problem import load_problem
from vsaopt.core.errors import InputError
from vsaopt.physics.actuators import serial as ser
from vsaopt.physics.designs import (
    DESIGNS,
    ClosedForm,
    Drive,
    SegmentDrives,
    design_names,
    register,
    unregister,
)
from vsaopt.physics.designs.base import at
from vsaopt.run.runner import run_problem

#: one worker (tests/conftest.py): the four-design run and the motion run are solved once
pytestmark = pytest.mark.xdist_group("test_tasks_and_designs")

EXE = str(Path(sys.executable).with_name("vsaopt"))
FOUR = ["rigid", "sea", "antagonistic", "serial"]
#: The same keys for every design (issue 20, item 3).
COMMON_KEYS = {
    "energy_J",
    "link_work_J",
    "energy_positive_J",
    "energy_net_J",
    "spring_energy_change_J",
    "initial_torque_Nm",
    "final_torque_Nm",
}


def run(*args, cwd):
    env = os.environ | {"MPLBACKEND": "Agg"}
    return subprocess.run(
        [EXE, *args], cwd=cwd, capture_output=True, text=True, env=env, timeout=300
    )


@pytest.fixture(scope="module")
def four(tmp_path_factory):
    """paper-baseline with all four designs, closed form and the OCP confirmation."""
    prob = load_problem("paper-baseline", {"designs": FOUR, "evaluation": {"readings": False}})
    return run_problem(prob, studies=False)


def test_registry_holds_the_four_designs():
    assert set(FOUR) <= set(design_names())


def test_every_design_reports_the_same_keys(four):
    doc = four.to_dict()
    assert list(doc["designs"]) == FOUR
    for design, entry in doc["designs"].items():
        assert set(entry) >= COMMON_KEYS, design
        assert entry["ocp_status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")


def test_rigid_input_work_is_the_link_work(four):
    d = four.to_dict()["designs"]["rigid"]
    # energy_J is the trapezoidal Stieltjes sum of T dtheta, link_work_J the exact kinetic
    # energy change: equal up to the closed form's second-order quadrature error (4001
    # nodes: ~1e-6 relative, measured 8e-7)
    assert d["energy_J"] == pytest.approx(d["link_work_J"], rel=1e-5)
    assert d["spring_energy_change_J"] == 0.0
    assert d["stiffness_Nm_per_rad"] is None if "stiffness_Nm_per_rad" in d else True


def test_sea_spring_energy_change_from_its_own_torques_and_stiffness(four):
    d = four.to_dict()["designs"]["sea"]
    k = d["stiffness_Nm_per_rad"]
    t0, tf = d["initial_torque_Nm"], d["final_torque_Nm"]
    assert d["spring_energy_change_J"] == pytest.approx((tf**2 - t0**2) / (2 * k), rel=1e-12)
    # input work = link work + the spring's energy change (the energy identity, exact at
    # the nodes up to the same quadrature error as the rigid drive's)
    assert d["energy_J"] == pytest.approx(d["link_work_J"] + d["spring_energy_change_J"], rel=1e-6)


def test_the_paper_designs_are_unchanged_by_the_references(four):
    """Adding rigid and sea changes no number of the paper's two designs."""
    alone = run_problem(
        load_problem("paper-baseline", {"evaluation": {"readings": False}}), studies=False
    ).to_dict()["designs"]
    for design in ("antagonistic", "serial"):
        assert four.to_dict()["designs"][design]["energy_J"] == alone[design]["energy_J"]


# --- a toy third design, registered here only --------------------------------------------


class Parallel:
    """A drive at the joint with a linear spring of 10 Nm/rad in parallel (toy design):
    T_drive = J theta_dd + k_p theta, input work = link work + k_p (theta_f^2 - theta_0^2)/2."""

    name = "toy-parallel"
    k_p = 10.0
    drive_names = ("drive",)
    total_keys = (
        "step_work_J",
        "stored_energy_end_J",
        "spring_energy_change_J",
        "energy_identity_residual_J",
    )
    position_keys = {"drive": "theta_drive"}
    force_keys = {"drive": "torque_drive"}
    preload_key = None
    compression_keys = ()
    has_drive_forms = False
    ocp_scales = (1e2, 1e1)
    opposed_drives = None
    uses_stiffness = False

    def closed_form(self, th, al, k, j, model):
        force = ser.drive_torque(al, j) + self.k_p * th
        return ClosedForm(
            drives={"drive": Drive(th, force, None)},
            extras={},
            histories={"torque_drive": force, "theta_drive": th},
            spring_energy=0.5 * self.k_p * th * th,
            springs={},
        )

    def spring_tracks(self, history, law, pulley_radius):
        return {}

    def torque_moves_drives(self, model):
        return False

    def ocp_drives(self, nlp, sd, si, th, al, k, kg, spec, model, out):
        force = ser.drive_torque(al, sd["J"]) + self.k_p * th
        out("torque", force)
        return SegmentDrives({"drive": (th, force)})

    def ocp_exact_jump(self, name, left, right, model):
        return 0.0 * at(left["th"], -1)

    def ocp_spring_energy(self, sx, i, model):
        th = at(sx["th"], i)
        return 0.5 * self.k_p * th * th


@pytest.fixture
def toy():
    design = register(Parallel())
    yield design
    unregister(design.name)


def test_a_registered_design_solves_a_baseline(toy):
    prob = load_problem(
        "paper-baseline", {"designs": [toy.name, "rigid"], "evaluation": {"readings": False}}
    )
    run = run_problem(prob, studies=False)  # once: the run's document and its evaluations
    doc = run.to_dict()
    d, rigid = doc["designs"][toy.name], doc["designs"]["rigid"]
    th = run.result.evaluations[toy.name].history["theta"]
    spring = 0.5 * toy.k_p * (th[-1] ** 2 - th[0] ** 2)
    assert d["spring_energy_change_J"] == pytest.approx(spring, rel=1e-12)
    # the toy's input work = the rigid drive's + its spring's change (same quadrature)
    assert d["energy_J"] == pytest.approx(rigid["energy_J"] + spring, rel=1e-9, abs=1e-9)
    assert d["ocp_energy_J"] == pytest.approx(d["energy_J"], rel=1e-5)


def test_a_registered_design_solves_an_optimal_stiffness_case(toy):
    prob = load_problem(
        "optimal-stiffness",
        {
            "designs": [toy.name],
            "ocp": {
                "intervals": 40,
                "objectives": ["positive"],
                "serial_drives": ["output"],
                "studies": False,
            },
        },
    )
    run = run_problem(prob, studies=False)
    (row,) = run.to_dict()["results"]
    assert row["design"] == toy.name
    assert row["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    # the stiffness does not act on it: the optimum is its baseline (Ipopt tolerance)
    assert row["optimal_energy_J"] == pytest.approx(row["baseline_energy_J"], rel=1e-6)
    assert row["reevaluated_energy_J"] == pytest.approx(row["optimal_energy_J"], rel=1e-2)


def test_register_refuses_a_taken_or_odd_name():
    with pytest.raises(ValueError, match="registered already"):
        register(DESIGNS["rigid"])
    odd = Parallel()
    odd.name = "a b"
    with pytest.raises(ValueError, match="plain name"):
        register(odd)


def test_an_unregistered_design_is_refused_in_one_line(tmp_path):
    proc = run("solve", "paper-baseline", "--set", 'designs=["rigid","nope"]', cwd=tmp_path)
    assert proc.returncode == 2
    assert "designs" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("problem", "setting", "needle"),
    [
        ("paper-baseline", "motion.stiffness=[100.0]", "motion"),
        ("motion", "throw.t_peak=0.2", "throw"),
        ("motion", "task.release_speed_rad_per_s=20.0", "task.release_speed_rad_per_s"),
        ("motion", "decisions.stiffness_steps_s=[0.1,0.2]", "decisions.stiffness_steps_s"),
    ],
)
def test_a_setting_that_does_not_apply_is_refused(tmp_path, problem, setting, needle):
    proc = run("solve", problem, "--set", setting, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "Traceback" not in proc.stderr
    assert not any(tmp_path.iterdir())


def test_a_throw_stiffness_with_a_csv_is_refused_not_ignored(tmp_path):
    """With a CSV the throw's phases are identified on it: throw.stiffness would be ignored."""
    csv = write_minimum_jerk_csv(tmp_path / "m.csv")
    proc = run(
        "solve",
        "paper-baseline",
        "--trajectory",
        str(csv),
        "--set",
        "throw.stiffness=[100.0, 200.0, 300.0]",
        cwd=tmp_path,
    )
    assert proc.returncode == 2, proc.stderr
    assert "throw.stiffness" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "results").exists()


def test_the_kind_based_motion_task_is_refused_naming_the_composed_layout(tmp_path):
    """task = "motion" of the kind-based layout is gone (issue 30): a user's motion is a
    composed problem; the old file is refused in one line saying so."""
    (tmp_path / "old.toml").write_text(
        f'kind = "baseline"\ntask = "motion"\n[trajectory]\ncsv = "{tmp_path / "m.csv"}"\n'
    )
    with pytest.raises(InputError, match=r'task = "motion" is a problem of the composed layout'):
        load_problem(str(tmp_path / "old.toml"))


@pytest.mark.parametrize("command", [["list"], ["show", "paper-baseline"], ["show", "motion"]])
def test_list_and_show_load_neither_casadi_nor_the_solvers(command):
    code = (
        "import sys\n"
        "from vsaopt.cli import main\n"
        "try:\n"
        f"    main({command!r})\n"
        "except SystemExit:\n"
        "    pass\n"
        "bad = [m for m in ('casadi', 'vsaopt.ocp.solve', 'vsaopt.studies.baseline') "
        "if m in sys.modules]\n"
        "print(bad, file=sys.stderr)\n"
        "sys.exit(1 if bad else 0)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def test_the_package_tree_has_no_cycle_and_no_upward_import():
    """Layers as packages: every import of src/vsaopt goes down the layers or stays in its
    package, no file-level cycle, at most 6 top-level modules, none over 500 lines."""
    import ast

    rank = [
        "core",
        "physics",
        "tasks",
        "closed_form",
        "ocp",
        "specs",
        "studies",
        "config",
        "results",
        "reports",
        "run",
    ]
    src = Path(__file__).resolve().parents[1] / "src" / "vsaopt"
    mods = {}
    for p in src.rglob("*.py"):
        parts = list(p.relative_to(src.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join(parts)] = p
    top = [p for p in src.glob("*.py")]
    assert len(top) <= 6, top
    for m, p in mods.items():
        lines = p.read_text().count("\n")
        assert lines <= 500, (m, lines)

    def layer(m):
        parts = m.split(".")
        return rank.index(parts[1]) if len(parts) > 1 and parts[1] in rank else len(rank)

    edges = set()
    for m, p in mods.items():
        for node in ast.walk(ast.parse(p.read_text())):
            if (
                isinstance(node, ast.ImportFrom)
                and node.module
                and node.module.startswith("vsaopt")
            ):
                subs = [f"{node.module}.{a.name}" for a in node.names]
                targets = [s for s in subs if s in mods] or [node.module]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names if a.name.startswith("vsaopt")]
            else:
                continue
            edges |= {(m, t) for t in targets if t in mods and t != m}
    up = sorted((a, b) for a, b in edges if layer(b) > layer(a))
    assert not up, up
    graph = {}
    for a, b in edges:
        graph.setdefault(a, set()).add(b)
    state = {}

    def visit(v, path):
        state[v] = 1
        for w in graph.get(v, ()):
            assert state.get(w) != 1, f"import cycle: {' -> '.join([*path, v, w])}"
            if w not in state:
                visit(w, [*path, v])
        state[v] = 2

    for v in mods:
        if v not in state:
            visit(v, [])
    assert math.isfinite(len(edges))


# --- one result type with cases ----------------------------------------------------------


def _check_case_columns(case):
    from vsaopt.results.cases import COLUMNS

    h = case.histories
    assert set(COLUMNS) <= set(h)
    n = h["t_s"].size
    assert all(np.asarray(v).shape == (n,) for v in h.values())
    # the drive powers add up to the total (both sources; interpolation is linear, so the
    # sum commutes with it): round-off only
    per = sum(h[f"power_W_{d}"] for d in _drives(case))
    # away from the jumps (duplicated nodes, where the closed form's total keeps the left
    # interval's power) the drive powers add up to the total: round-off only
    dt = np.diff(h["t_s"])
    smooth = np.concatenate([[True], dt > 0]) & np.concatenate([dt > 0, [True]])
    scale = np.abs(h["power_W"]).max()
    assert np.allclose(per[smooth], h["power_W"][smooth], rtol=1e-9, atol=1e-9 * scale)
    assert np.all(np.diff(h["t_s"]) >= 0)


def _drives(case):
    from vsaopt.physics.designs import get_design

    return get_design(case.design).drive_names


def test_baseline_cases(four):
    cases = four.cases
    assert [c.design for c in cases] == FOUR
    for c in cases:
        _check_case_columns(c)
        assert c.status == "closed-form"
        assert c.objective == "net"
        # the closed form's cumulative input work ends at its energy_J (same sum)
        assert c.histories["energy_J"][-1] == pytest.approx(c.energy_J, rel=1e-12, abs=1e-12)
    assert {c.drive for c in cases if c.design == "serial"} == {"output"}
    assert {c.drive for c in cases if c.design != "serial"} == {None}


def test_optimal_cases_have_the_same_columns():
    prob = load_problem(
        "optimal-stiffness",
        {
            "designs": ["serial", "rigid"],
            "ocp": {
                "intervals": 30,
                "objectives": ["net", "positive"],
                "serial_drives": ["output"],
                "studies": False,
            },
        },
    )
    run_ = run_problem(prob, studies=False)
    cases = run_.cases
    assert [(c.design, c.objective) for c in cases] == [
        ("serial", "net"),
        ("serial", "positive"),
        ("rigid", "net"),
        ("rigid", "positive"),
    ]
    for c in cases:
        _check_case_columns(c)
    for c, r in zip(cases, run_.results, strict=True):
        # energy_J: the histories' power integrated again here by the transcription's rule,
        # against the OCP's own quadrature of the drives' works (its output expressions):
        # the same sum by two codes, round-off only
        tot = r.optimal.totals
        works = sum(tot[f"work_{d}_J"] for d in _drives(c))
        assert c.histories["energy_J"][-1] == pytest.approx(works, rel=1e-9, abs=1e-9)


def test_histories_by_design_keep_working(four):
    """run.histories by design, under the Case's column names (vsaopt.results.columns)."""
    assert set(four.histories) == set(FOUR)
    assert "t_s" in four.histories["rigid"]
