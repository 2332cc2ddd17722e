"""The free throw: motion and stiffness optimised together (issue 3, item 5)."""

import json

import numpy as np
import pytest

from vsaopt.ocp import StiffnessSpec
from vsaopt.physics.model import Model
from vsaopt.reports.free_throw import write_free_throw
from vsaopt.studies.free_throw import run_free_throw

#: one worker (tests/conftest.py): the free-throw optima are solved once
pytestmark = pytest.mark.xdist_group("test_ocp_free_throw")


@pytest.fixture(scope="module")
def free(throw, profile):
    """As `vsaopt solve free-throw` runs it: k(t_start) the baseline's (stiffness.start)."""
    k0 = float(profile.value(profile.times[:1], "right")[0])
    return run_free_throw(
        throw, profile, Model(), n=60, stiffness=StiffnessSpec("free", k_start=k0)
    )


def test_free_throw_solves_and_beats_tracked(free):
    for r in free:
        assert r.success, (r.design, r.status)
        # freeing the motion enlarges the feasible set: never worse than the tracked optimum
        # up to discretisation (1e-3 relative)
        assert r.free_energy_J <= r.tracked_energy_J * (1 + 1e-3)


def test_free_throw_boundary_conditions(free, throw, profile):
    om_r = throw.sample(np.array([throw.release_time]))[1][0]
    for r in free:
        h = r.free.histories
        assert h["theta_d"][0] == pytest.approx(0.0, abs=1e-8)
        assert h["theta_d"][-1] == pytest.approx(0.0, abs=1e-8)
        # true rest: no net torque at either end, so no spring starts wound up (a
        # constraint scaled by 1e3 rad/s^2 at Ipopt's tol: 1e-5 rad/s^2 leaves room)
        assert h["theta_dd"][0] == pytest.approx(0.0, abs=1e-5)
        assert h["theta_dd"][-1] == pytest.approx(0.0, abs=1e-5)
        assert h["k"][0] == pytest.approx(float(profile.value(profile.times[:1], "right")[0]))
        i = int(np.nonzero(h["t"] == throw.release_time)[0][-1])  # right side of the node
        assert h["theta_d"][i] == pytest.approx(om_r, rel=1e-8)
        # ball carries off the same energy as in the human throw
        assert r.balance["ball_energy_J"] == pytest.approx(r.tracked.balance["ball_energy_J"])
        # energy balance: residual is discretisation error (< 1 % of the input at n = 60)
        assert abs(r.balance["residual_J"]) < 1e-2 * r.free_energy_J


def test_write_free_throw(free, tmp_path):
    write_free_throw(free, tmp_path)
    assert (tmp_path / "free_throw.png").stat().st_size > 0
    assert (tmp_path / "results.json").exists()
    assert (tmp_path / "realizability_margins.png").stat().st_size > 0
    doc = json.loads((tmp_path / "results.json").read_text())
    assert "realizability_margins.png" in doc["figures"]
    for row, r in zip(doc["results"], free, strict=True):
        # the free throw's, the tracked optimum's and the baseline's, beside each energy
        assert row["realizable"] is r.realizability.realizable
        assert row["tracked_realizable"] is r.tracked.realizability.realizable
        assert row["baseline_realizable"] is r.tracked.baseline_realizability.realizable
        assert row["max_compression_mm"] == pytest.approx(
            # the file holds 10 significant digits (vsaopt.core.jsonable.FILE_DIGITS)
            1e3 * max(float(np.max(x)) for x in r.realizability.compression.values()),
            rel=1e-9,
        )
    header = (tmp_path / "table.csv").read_text().splitlines()[0].split(",")
    assert {"realizable", "tracked_realizable", "baseline_realizable"} <= set(header)
    assert "the paper's springs (Table II)" in (tmp_path / "README.md").read_text()
    write_free_throw(free, tmp_path / "bare", figures=False)  # --no-figures
    assert not list((tmp_path / "bare").glob("*.p[dn][gf]"))
    assert (tmp_path / "bare" / "table.md").read_text() == (tmp_path / "table.md").read_text()


def test_collocated_motion_interpolates_the_collocation(free, throw):
    """The re-evaluation's Trajectory passes through every collocation point: theta_d and
    theta_dd exactly; theta (the integral of theta_d, a quartic) exactly at the nodes and,
    at the midpoints, within O(h^2 * jump of a) of Hermite-Simpson's cubic midpoint
    (about 1e-3 rad at n = 60 where the serial optimum's acceleration jumps; 5e-3 allowed);
    and its theta_d is the integral of its theta_dd (trapezoid on 20001 points, 1e-6 of
    the speed range)."""
    from vsaopt.studies.free_throw import collocated_motion

    for r in free:
        h = r.free.histories
        traj = collocated_motion(r.free, throw.release_time)
        t = h["t"]
        right = np.r_[False, np.diff(t) == 0]  # the second copy of a duplicated node
        node = np.zeros(t.size, bool)
        for seg in np.split(np.arange(t.size), np.nonzero(np.diff(t) == 0)[0] + 1):
            node[seg[0::2]] = True
        for side, sel in (("left", ~right), ("right", right)):
            th, om, al = traj.sample(t[sel], side)
            assert om == pytest.approx(h["theta_d"][sel], abs=1e-9)
            assert al == pytest.approx(h["theta_dd"][sel], rel=1e-9, abs=1e-6)
            at_node = node[sel]
            assert th[at_node] == pytest.approx(h["theta"][sel][at_node], abs=1e-12)
            assert np.max(np.abs(th - h["theta"][sel])) < 5e-3
        tt = np.linspace(throw.release_time, traj.t_end, 20001)
        _th, om, al = traj.sample(tt, "right")
        integral = np.concatenate([[0.0], np.cumsum(0.5 * (al[1:] + al[:-1]) * np.diff(tt))])
        span = np.ptp(h["theta_d"])
        assert om - om[0] == pytest.approx(integral, abs=1e-6 * span)


def test_free_throw_reevaluated_independently(free, throw, profile):
    """The closed form on the collocated motion and k(t), 64x finer. The free throw does
    NOT meet the 1 % of the tracked optima: its OCP undercounts max(P, 0) where the power
    changes sign inside an interval, so the re-evaluation is higher (measured at n = 60:
    +17 % antagonistic, +3 % serial; 25 % allowed); for the serial design the gap at least
    shrinks from n = 60 to 120 (results/free-throw/mesh.md has the published meshes)."""
    from vsaopt.studies.free_throw import solve_free

    for r in free:
        assert r.reevaluated_energy_J is not None
        assert 0 < r.reevaluation_rel_diff < 0.25, (r.design, r.reevaluation_rel_diff)
    coarse = next(r for r in free if r.design == "serial")
    k0 = float(profile.value(profile.times[:1], "right")[0])
    fs = solve_free(
        "serial",
        "positive",
        throw,
        profile,
        Model(),
        n=120,
        stiffness=StiffnessSpec("free", k_start=k0),
    )
    assert fs.result.success
    # the bang-bang optimum switches inside intervals, where the positive-part quadrature
    # undercounts: the gap shrinks with the mesh but not at a fixed order (it halved from
    # n = 60 to 120 on one machine and not on another: the switch times land differently)
    assert fs.reevaluated_energy_J / fs.result.energy_J - 1 < coarse.reevaluation_rel_diff


def test_serial_free_throw_pays_the_kinetic_energy_at_release(free):
    """Positive work from rest is at least the link's kinetic energy at release,
    1/2 J_before w_r^2 (hand bound); the serial free throw attains it (1e-4 relative)."""
    r = next(r for r in free if r.design == "serial")
    assert next(q for q in free if q.design == "antagonistic").kinetic_bound_J is None
    assert r.free_energy_J >= r.kinetic_bound_J * (1 - 1e-6)
    assert r.free_energy_J == pytest.approx(r.kinetic_bound_J, rel=1e-4)
    assert r.reevaluated_energy_J > r.kinetic_bound_J


def test_write_free_throw_with_mesh_study(free, tmp_path, throw, profile):
    from vsaopt.studies.free_throw import mesh_study

    # two coarse meshes: the writer's table and sentence are the subject, not the meshes
    # (the gap to the 1 % only grows as the mesh coarsens)
    mesh = mesh_study(throw, profile, Model(), designs=("serial",), ns=(20, 30))
    write_free_throw(free, tmp_path, mesh=mesh, figures=False)  # figures: test_write_free_throw
    text = (tmp_path / "README.md").read_text()
    assert "## Mesh study" in text
    assert "serial, mesh study" in text
    assert "NOT within the 1 %" in text  # the gap is reported, not hidden
    assert len((tmp_path / "mesh.csv").read_text().splitlines()) == 1 + 2


def test_the_lower_start_is_kept(free):
    """Both starts are solved and reported; the optimum kept is the lower (nonconvex)."""
    for r in free:
        direct, cont = r.starts_J["direct"], r.starts_J["continuation"]
        assert r.free_energy_J == pytest.approx(min(direct, cont), rel=1e-12)
        assert r.starts_J["kept"] in ("direct", "continuation")
