"""Solver reuse (vsaopt.ocp.cache, issue 14 item 2): a parametric build solved with a
cached solver gives the same iterations and objective as a fresh build (the same function,
so exactly); and the parametric build is the plain one's NLP: f and g agree at the same
points and the reused optimum is a KKT point of the plain NLP. The plain build is not
solved and compared: its data as constants round otherwise, which may move Ipopt's path
to another local optimum (tests/nlp_checks.py)."""

from dataclasses import replace

import numpy as np
import pytest

from nlp_checks import SAME_TOL, assert_kkt, assert_same_nlp_at
from vsaopt.config.problem import to_baseline_spec
from vsaopt.ocp import OcpSpec, StiffnessSpec, build_problem, solve
from vsaopt.ocp.cache import SolverCache, structure_key
from vsaopt.ocp.collocation import TRANSCRIPTIONS
from vsaopt.ocp.solve import read_result, solver_options
from vsaopt.studies.baseline import run_baseline

N = 30


@pytest.fixture(scope="module")
def base(optimal_base):
    return optimal_base


def _spec(design, tr, objective="positive", **kw):
    st = StiffnessSpec(mode="free", k_start=None, **kw)
    return OcpSpec(design, objective, tr, N, stiffness=st, drives="eliminated")


def _heavier(model, m_ball=0.16):
    return replace(model, body=replace(model.body, m_ball=m_ball))


def _is_the_plain_optimum_too(par, plain, res) -> None:
    """A parametric build's optimum ``res`` is one of the plain build's NLP: the two NLPs'
    f and g agree at the guess and at the optimum (SAME_TOL), the optimum is a KKT point of
    the plain NLP (CasADi's derivatives of it), and the plain build reads the same energies
    there."""
    assert_same_nlp_at(par, plain, [par.x0, res.x])
    assert_kkt(plain, res, plain.spec)
    there = read_result(plain, res.x)
    for k in ("energy_positive_J", "energy_absolute_J", "link_work_J"):
        assert there.totals[k] == pytest.approx(res.totals[k], rel=SAME_TOL, abs=SAME_TOL), k


@pytest.mark.parametrize("tr", TRANSCRIPTIONS)
@pytest.mark.parametrize("design", ["antagonistic", "serial"])
def test_reused_solver_equals_fresh_build(base, design, tr):
    """The solver of the first point, reused for a second point (another ball mass),
    gives exactly what a fresh parametric build and nlpsol give (the same function of the
    same data: Ipopt's path is the same on any machine); and that optimum is one of the
    non-parametric build's NLP (the data as constants: the same NLP up to rounding)."""
    spec, traj, prof, model = _spec(design, tr), base.trajectory, base.profile, base.spec.model
    cache = SolverCache()
    first = solve(build_problem(spec, traj, model, profile=prof, parametric=True), cache=cache)
    heavy = _heavier(model)
    par = build_problem(spec, traj, heavy, profile=prof, parametric=True)
    reused = solve(par, cache=cache)
    assert (cache.hits, cache.misses, len(cache)) == (1, 1, 1)
    fresh = solve(build_problem(spec, traj, heavy, profile=prof, parametric=True))
    assert all(r.success for r in (first, reused, fresh))
    assert reused.iterations == fresh.iterations
    assert reused.energy_J == fresh.energy_J
    assert np.array_equal(reused.x, fresh.x)
    assert reused.totals["energy_positive_J"] == fresh.totals["energy_positive_J"]
    _is_the_plain_optimum_too(par, build_problem(spec, traj, heavy, profile=prof), reused)
    assert reused.energy_J != pytest.approx(first.energy_J, rel=1e-6)  # the data did change


def test_parametric_build_keeps_the_problem(base):
    """Parametric or not, the same NLP values at the guess and the same bounds."""
    spec, traj, prof, model = (
        _spec("antagonistic", "hermite-simpson"),
        *(
            base.trajectory,
            base.profile,
            base.spec.model,
        ),
    )
    plain = build_problem(spec, traj, model, profile=prof)
    par = build_problem(spec, traj, model, profile=prof, parametric=True)
    assert par.p.size > 0
    for k in ("x0", "lbx", "ubx", "lbg", "ubg"):
        assert np.array_equal(getattr(par, k), getattr(plain, k)), k
    assert par.objective_scale == plain.objective_scale


def test_structure_changes_are_not_shared(base):
    """A different objective, rate-penalty on/off or mesh is a different key; rate bound
    and k_start (parameters) are not."""
    traj, prof, model = base.trajectory, base.profile, base.spec.model
    opts = solver_options()

    def key(spec):
        return structure_key(
            build_problem(spec, traj, model, profile=prof, parametric=True).nlp, opts
        )

    ref = key(_spec("antagonistic", "trapezoidal"))
    assert key(_spec("antagonistic", "trapezoidal", rate_max=4e4)) == ref
    assert key(_spec("antagonistic", "trapezoidal", k_max=540.0)) == ref
    assert key(_spec("antagonistic", "trapezoidal", objective="absolute")) != ref
    assert key(_spec("antagonistic", "trapezoidal", rate_penalty=0.0)) != ref
    assert key(replace(_spec("antagonistic", "trapezoidal"), n=N + 4)) != ref
    assert (
        structure_key(
            build_problem(_spec("antagonistic", "trapezoidal"), traj, model, profile=prof).nlp, opts
        )
        != ref
    )  # a non-parametric build holds the data as constants


def test_reusing_scope_makes_builds_parametric_and_solves_reuse(base):
    """Inside ``reusing``, a caller that passes neither ``parametric`` nor ``cache`` (as
    vsaopt.studies.optimal does) gets a parametric build and the scope's solver: the same
    iterates as an explicit parametric build with a fresh solver; outside, neither. (The
    segments' inertias become parameters only with ``build_problem(parametric=True)``:
    builders decides that on its argument, not on the Nlp's.)"""
    from vsaopt.ocp.cache import active_cache, reusing

    spec, traj, prof, model = (
        _spec("serial", "trapezoidal"),
        base.trajectory,
        base.profile,
        base.spec.model,
    )
    other = _spec("serial", "trapezoidal", rate_max=4e4)  # a parameter (not J: see below)
    with reusing() as cache:
        assert active_cache() is cache
        solve(build_problem(spec, traj, model, profile=prof))
        built = build_problem(other, traj, model, profile=prof)
        reused = solve(built)
    assert active_cache() is None
    assert built.p.size > 0
    assert (cache.hits, cache.misses) == (1, 1)
    fresh = solve(build_problem(other, traj, model, profile=prof, parametric=True))
    assert np.array_equal(reused.x, fresh.x)
    assert reused.iterations == fresh.iterations
    assert build_problem(other, traj, model, profile=prof).p.size == 0


def test_parametric_build_keeps_variable_powers_as_variables(base):
    """A power that depends on decision variables gets its slacks in a parametric build
    too: the serial input form with explicit drives has as many variables either way (the
    earlier test for data, parameters set to zero, took J theta_dd for data). On the
    module's throw (was paper-baseline's, whose reading map costs 5 s: any throw has
    the same layout)."""
    from vsaopt.physics.model import Model

    model = Model(serial_drive="input")
    spec = OcpSpec("serial", "positive", "hermite-simpson", 12, drives="constraints")
    plain = build_problem(spec, base.trajectory, model, profile=base.profile)
    par = build_problem(spec, base.trajectory, model, profile=base.profile, parametric=True)
    assert par.nlp["x"].numel() == plain.nlp["x"].numel()
    assert [(n, s) for n, _, s, _ in par.layout] == [(n, s) for n, _, s, _ in plain.layout]


def test_baseline_ocp_of_another_throw_reuses_its_solver():
    """A sweep over the release speed: the baseline OCP (Table I stiffness fixed, drives
    as constraints) of another throw has another trajectory and other identified
    stiffness values, which are parameters of a parametric build (the stiffness too:
    before, its values were constants and every sweep point was a new structure). The
    cached solver gives exactly what a fresh parametric build gives, and an optimum of
    the non-parametric build's NLP."""
    from vsaopt.config.problem import load

    bases = [
        run_baseline(to_baseline_spec(load("optimal-stiffness", {"throw": {"release_speed": v}})))
        for v in (30.0, 31.0)
    ]
    assert bases[0].profile.values != bases[1].profile.values  # the data do change
    spec = OcpSpec("antagonistic", "positive", "hermite-simpson", N)
    cache = SolverCache()
    runs = []
    for b in bases:
        args = (spec, b.trajectory, b.spec.model)
        runs.append(solve(build_problem(*args, profile=b.profile, parametric=True), cache=cache))
    assert (cache.hits, cache.misses) == (1, 1)
    b = bases[1]
    par = build_problem(spec, b.trajectory, b.spec.model, profile=b.profile, parametric=True)
    fresh = solve(par)
    assert all(r.success for r in (*runs, fresh))
    assert runs[1].iterations == fresh.iterations
    assert np.array_equal(runs[1].x, fresh.x)
    plain = build_problem(spec, b.trajectory, b.spec.model, profile=b.profile)
    _is_the_plain_optimum_too(par, plain, runs[1])
    assert runs[1].energy_J != pytest.approx(runs[0].energy_J, rel=1e-6)
