"""Structured derivatives (vsaopt.ocp.structured, issue 14 item 1): the NLP of a structured
build is today's (f, g, bounds, guess bit for bit), its derivatives equal CasADi's, and
Ipopt takes the same path on it."""

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from ocp_cases import CASES
from vsaopt.config.problem import load_problem, to_baseline_spec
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
from vsaopt.studies.baseline import run_baseline

N = 12
#: Derivative agreement, relative to the largest entry of each matrix: the templates
#: evaluate the same expressions in another order (a product distributed over a sum,
#: the Hessian of one cluster instead of the whole Lagrangian), which moves results by a
#: few ulps of the largest intermediate; 1e-10 is 10^6 ulps, far below any modelling or
#: discretisation change (a wrong entry is off by its own size).
DERIV_RTOL = 1e-10
#: Ipopt on the two: the same iterations, the objective equal to this (rounding of the
#: derivatives moves the iterates by rounding only; Ipopt's tol is 1e-9 relative).
OBJ_RTOL = 1e-9


@pytest.fixture(scope="module")
def base():
    return run_baseline(to_baseline_spec(load_problem("optimal-stiffness")))


def _spec(design, tr, objective, mode, drives, losses, **kw):
    st = StiffnessSpec(mode=mode)
    return OcpSpec(design, objective, tr, N, stiffness=st, drives=drives, losses=losses, **kw)


def _pair(spec, base, model=None, profile=None):
    model = model or base.spec.model
    profile = profile or base.profile
    plain = build_problem(spec, base.trajectory, model, profile=profile)
    struct = build_problem(spec, base.trajectory, model, profile=profile, structured=True)
    return plain, struct


def _same_nlp(plain, struct) -> None:
    """The structured build's NLP is today's: f, g bit for bit at random points, the same
    bounds, guess, layout and objective scale."""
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
    for _ in range(2):
        x = plain.x0 * (1 + 0.1 * rng.standard_normal(plain.x0.size))
        args = [x] + ([plain.p] if "p" in plain.nlp else [])
        for a, b in zip(fa(*args), fb(*args), strict=True):
            assert np.array_equal(np.asarray(a), np.asarray(b))


def _max_rel_diff(plain, struct) -> float:
    """The largest derivative difference (grad f, jac g, triu Hessian of the Lagrangian)
    at two random points, relative to each matrix's largest entry; sparsities equal."""
    solver = make_solver(plain)
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(2):
        x = plain.x0 * (1 + 0.05 * rng.standard_normal(plain.x0.size))
        x = x + 0.01 * rng.standard_normal(x.size)
        lam_g = rng.standard_normal(plain.lbg.size)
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


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(str(v)[:5] for v in c))
def test_structured_derivatives_equal_casadis(base, case):
    plain, struct = _pair(_spec(*case), base)
    _same_nlp(plain, struct)
    assert _max_rel_diff(plain, struct) <= DERIV_RTOL


#: Cases whose Ipopt path moves with the derivatives' rounding (measured on all 128
#: cases: 123 take the same iterations; these 5, all with free stiffness, take 1-8 more
#: or fewer and reach the same optimum to 8e-13 relative): (design, transcription,
#: objective, stiffness, drives, with losses).
ROUNDING_SENSITIVE = {
    ("antagonistic", "trapezoidal", "electrical", "free", "eliminated", True),
    ("serial", "hermite-simpson", "positive", "free", "constraints", False),
    ("serial", "hermite-simpson", "absolute", "free", "eliminated", False),
    ("serial", "hermite-simpson", "absolute", "free", "eliminated", True),
    ("serial", "hermite-simpson", "electrical", "free", "constraints", False),
}


def _same_solve(plain, struct, same_path: bool = True) -> None:
    a, b = solve(plain), solve(struct)
    assert a.status == b.status
    if same_path:
        assert a.iterations == b.iterations
    assert b.energy_J == pytest.approx(a.energy_J, rel=OBJ_RTOL, abs=1e-9)


#: Ipopt on a quarter of the cases (every design, transcription, objective and drive
#: form; the stiffness and losses alternating): solves cost most of the suite's time.
SOLVED = [c for i, c in enumerate(CASES) if i % 4 in (0, 3)][::2]


@pytest.mark.parametrize("case", SOLVED, ids=lambda c: "-".join(str(v)[:5] for v in c))
def test_ipopt_takes_the_same_path(base, case):
    sensitive = (*case[:5], case[5] is not None) in ROUNDING_SENSITIVE
    _same_solve(*_pair(_spec(*case), base), same_path=not sensitive)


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
        spec = replace(spec, spring_limits=(0.0, 0.05))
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
    # with motor limits Ipopt's path is rounding-sensitive (measured: 106 vs 108
    # iterations, objectives equal to 1e-15): the optimum is compared, not the path
    _same_solve(plain, struct, same_path=kind != "motor_limits")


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
