"""Structured derivatives (vsaopt.ocp.structured, issue 14 item 1): the NLP of a structured
build is today's (f, g, bounds, guess bit for bit), its derivatives equal CasADi's at
random points, at the initial guess and at the optimum, and Ipopt on the structured build
reaches a KKT point of today's NLP (by CasADi's own derivatives of it).

Not asserted: that Ipopt takes the same iterations or reaches the same local optimum on
both builds. The derivatives differ by rounding, which moves Ipopt's path on some cases
and machines (measured: 1-8 iterations on 5 of 128 cases here, and with motor limits
another local optimum 0.08 % away on another machine)."""

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from nlp_checks import FEAS_TOL, KKT_TOL, assert_kkt, kkt_residuals
from ocp_cases import (
    CASES,
    DERIVATIVE_CASES,
    FAST_SX_CASES,
    SOLVED_CASES,
    case_id,
    coverage,
)
from vsaopt.ocp import (
    ActuatorLosses,
    FreeMotionSpec,
    MotorLosses,
    OcpSpec,
    StiffnessSpec,
    build_problem,
    solve,
)
from vsaopt.ocp.cache import reusing
from vsaopt.ocp.solve import make_solver
from vsaopt.ocp.structured import structured_derivatives
from vsaopt.physics.model import Model
from vsaopt.physics.stiffness import ramped

N = 12
#: Derivative agreement, relative to the largest entry of each matrix: the templates
#: evaluate the same expressions in another order (a product distributed over a sum,
#: the Hessian of one cluster instead of the whole Lagrangian), which moves results by a
#: few ulps of the largest intermediate; 1e-10 is 10^6 ulps, far below any modelling or
#: discretisation change (a wrong entry is off by its own size).
DERIV_RTOL = 1e-10


@pytest.fixture(scope="module")
def base(optimal_base):
    return optimal_base


def _spec(design, tr, objective, mode, drives, losses, **kw):
    st = StiffnessSpec(mode=mode)
    return OcpSpec(design, objective, tr, N, stiffness=st, drives=drives, losses=losses, **kw)


def _pair(spec, base, model=None, profile=None):
    model = model or base.spec.model
    profile = profile or base.profile
    plain = build_problem(spec, base.trajectory, model, profile=profile)
    struct = build_problem(spec, base.trajectory, model, profile=profile, structured=True)
    return plain, struct


def _same_nlp(plain, struct, points=()) -> None:
    """The structured build's NLP is today's: f, g bit for bit at random points (and at
    ``points``), the same bounds, guess, layout and objective scale."""
    assert struct.static["structured"] == "structured"
    assert struct.derivatives is not None
    for k in ("lbx", "ubx", "lbg", "ubg", "x0"):
        assert np.array_equal(getattr(plain, k), getattr(struct, k)), k
    assert plain.layout == struct.layout
    assert plain.objective_scale == struct.objective_scale
    assert np.array_equal(plain.p, struct.p)

    def fun(b):
        ins = [b.nlp["x"]] + ([b.nlp["p"]] if "p" in b.nlp else [])
        return ca.Function("nlp", ins, [b.nlp["f"], b.nlp["g"]])

    fa, fb = fun(plain), fun(struct)
    rng = np.random.default_rng(3)
    randoms = [plain.x0 * (1 + 0.1 * rng.standard_normal(plain.x0.size)) for _ in range(2)]
    for x in [*randoms, *points]:
        args = [x] + ([plain.p] if "p" in plain.nlp else [])
        for a, b in zip(fa(*args), fb(*args), strict=True):
            assert np.array_equal(np.asarray(a), np.asarray(b))


def _random_points(plain) -> list:
    """Two random points near the guess, each with random constraint multipliers."""
    rng = np.random.default_rng(7)
    out = []
    for _ in range(2):
        x = plain.x0 * (1 + 0.05 * rng.standard_normal(plain.x0.size))
        out.append((x + 0.01 * rng.standard_normal(x.size), rng.standard_normal(plain.lbg.size)))
    return out


def _max_rel_diff(plain, struct, points=None) -> float:
    """The largest derivative difference (grad f, jac g, triu Hessian of the Lagrangian)
    at ``points`` ((x, lam_g) pairs; two random ones by default), relative to each
    matrix's largest entry; sparsities equal."""
    solver = make_solver(plain)
    worst = 0.0
    for x, lam_g in points if points is not None else _random_points(plain):
        p = plain.p if "p" in plain.nlp else []
        for name, key, args in (
            ("nlp_grad_f", "grad_f", [x, p]),
            ("nlp_jac_g", "jac_g", [x, p]),
            ("nlp_hess_l", "hess_lag", [x, p, 0.7, lam_g]),
        ):
            ref = solver.get_function(name).call(args)
            got = struct.derivatives[key].call(args)
            for a, b in zip(ref, got, strict=True):
                a, b = ca.DM(a), ca.DM(b)
                assert a.sparsity() == b.sparsity(), name
                va, vb = np.asarray(a.nonzeros()), np.asarray(b.nonzeros())
                if va.size:
                    scale = max(1.0, float(np.max(np.abs(va))))
                    worst = max(worst, float(np.max(np.abs(va - vb))) / scale)
    return worst


def test_sampled_cases_cover_the_kinds():
    """The subsets of tests/ocp_cases.py hold what its docstring says: every combination of
    any three factors' values (derivatives, fast_sx), of any two (solves)."""
    assert coverage(DERIVATIVE_CASES, 3) == 1.0
    assert coverage(FAST_SX_CASES, 3) == 1.0
    assert not set(map(case_id, DERIVATIVE_CASES)) & set(map(case_id, FAST_SX_CASES))
    assert coverage(SOLVED_CASES, 2) == 1.0
    assert len(CASES) == 128


@pytest.mark.parametrize("case", DERIVATIVE_CASES, ids=case_id)
def test_structured_derivatives_equal_casadis(base, case):
    plain, struct = _pair(_spec(*case), base)
    _same_nlp(plain, struct)
    assert _max_rel_diff(plain, struct) <= DERIV_RTOL


def _solved_is_a_kkt_point_of_the_plain_nlp(plain, struct) -> None:
    """Ipopt on the structured build succeeds, and its point is a KKT point of today's NLP
    (CasADi's own derivatives: stationary, feasible, in bounds; tolerances in
    tests/nlp_checks.py); at that point and at the guess f and g are today's bit for bit
    and the derivatives agree to DERIV_RTOL (with the solve's multipliers at the optimum)."""
    res = solve(struct)
    assert_kkt(plain, res, struct.spec)
    _same_nlp(plain, struct, points=(plain.x0, res.x))
    lam0 = np.linspace(-1.0, 1.0, plain.lbg.size)
    assert _max_rel_diff(plain, struct, [(plain.x0, lam0), (res.x, res.lam_g)]) <= DERIV_RTOL


@pytest.mark.parametrize("case", SOLVED_CASES, ids=case_id)
def test_ipopt_on_the_structured_build_reaches_a_kkt_point_of_the_plain_nlp(base, case):
    _solved_is_a_kkt_point_of_the_plain_nlp(*_pair(_spec(*case), base))


@pytest.mark.parametrize(
    "kind",
    [
        "spring_limits",
        "motor_limits",
        "serial_input",
        "inertia",
        "free_motion",
        "parametric",
        "scope",
    ],
)
def test_other_problem_kinds(base, kind):
    """The realizability constraints, motor limits with a gearhead (the motor study), the
    serial input drive form, motor inertia, a free motion (the free throw's NLP), a
    parametric build (solver reuse) and the scope."""
    spec = _spec("antagonistic", "hermite-simpson", "positive", "free", "constraints", None)
    model, profile = None, None
    if kind == "spring_limits":
        # the springs' path constraints, wide enough to be feasible: on the paper's springs
        # any window that binds the free optimum (-12.8 ... 35.3 mm) makes this N = 12
        # problem infeasible, and what Ipopt reports on an infeasible problem is its path;
        # the rows' derivatives are compared at random multipliers either way
        spec = replace(spec, spring_limits=(-0.05, 0.05))
    elif kind == "motor_limits":
        from vsaopt.physics.motors import GEARHEADS, MOTORS, MotorDrive

        unit = MotorDrive(MOTORS["maxon-re40-148867"], GEARHEADS["maxon-gp42c-203115"], 512, 0.05)
        ml = replace(unit.losses(), inertia=0.0)
        spec = replace(
            spec,
            objective="electrical",
            losses=ActuatorLosses(ml),
            motor_limits=(("q1", unit.limits()), ("q2", unit.limits())),
        )
    elif kind == "serial_input":
        spec = replace(spec, design="serial")
        model = Model(serial_drive="input")
    elif kind == "inertia":
        spec = replace(spec, losses=ActuatorLosses(MotorLosses(inertia=0.5)), drives="eliminated")
        profile = ramped(base.profile, 0.005)
    elif kind == "free_motion":
        tr = base.trajectory
        th0 = float(tr.sample(np.array([tr.t_start]))[0][0])
        om_r = float(tr.sample(np.array([tr.release_time]), "right")[1][0])
        spec = replace(spec, motion=FreeMotionSpec(th0, om_r, -3.0, 3.0))
    if kind == "parametric":
        with reusing():
            plain, struct = _pair(spec, base)
        assert "p" in struct.nlp
        assert struct.nlp["p"].numel() == plain.nlp["p"].numel()
    elif kind == "scope":
        plain = build_problem(spec, base.trajectory, base.spec.model, profile=base.profile)
        with structured_derivatives():
            struct = build_problem(spec, base.trajectory, base.spec.model, profile=base.profile)
    else:
        plain, struct = _pair(spec, base, model, profile)
    _same_nlp(plain, struct)
    assert _max_rel_diff(plain, struct) <= DERIV_RTOL
    _solved_is_a_kkt_point_of_the_plain_nlp(plain, struct)


def test_a_wrong_template_is_caught(base, monkeypatch):
    """The comparison can fail: a Hessian scaled by 1 + 1e-6 is reported."""
    import vsaopt.ocp.structured as st

    orig = st._derivative_funs

    def off(c, ng):
        jparts, (fh, hr, hc) = orig(c, ng)
        xs, ps, lam = (ca.SX.sym(n, fh.size1_in(i)) for i, n in enumerate("xpl"))
        wrong = ca.Function("w", [xs, ps, lam], [(1 + 1e-6) * fh(xs, ps, lam)])
        return jparts, (wrong, hr, hc)

    monkeypatch.setattr(st, "_derivative_funs", off)
    spec = _spec("antagonistic", "hermite-simpson", "positive", "free", "eliminated", None)
    assert _max_rel_diff(*_pair(spec, base)) > DERIV_RTOL


def test_a_point_off_the_optimum_is_not_a_kkt_point(base):
    """The KKT check can fail: the optimum moved by 1e-4 (scaled variables) is neither
    stationary nor feasible to the tolerances of tests/nlp_checks.py."""
    spec = _spec("serial", "hermite-simpson", "positive", "free", "constraints", None)
    plain, struct = _pair(spec, base)
    res = solve(struct)
    assert kkt_residuals(plain, res)["stationarity"] <= KKT_TOL
    moved = res.x + 1e-4 * np.random.default_rng(0).standard_normal(res.x.size)
    r = kkt_residuals(plain, replace(res, x=moved))
    assert r["stationarity"] > KKT_TOL
    assert r["constraints"] > FEAS_TOL
