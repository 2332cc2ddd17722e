"""vsaopt.core.fast_sx: SX arithmetic without CasADi's overload resolution builds the same NLP.

The check is exact: the NLP's function (x, p) -> (f, g) and its outputs serialize to the
same bytes with CasADi's own operators and with the direct calls, and bounds, guess and
objective scale are equal bit for bit; so Ipopt sees the same problem and takes the same
path (one solve checks that too)."""

import casadi as ca
import numpy as np
import pytest

from ocp_cases import FAST_SX_CASES, case_id
from vsaopt.core import fast_sx
from vsaopt.ocp import (
    ActuatorLosses,
    FreeMotionSpec,
    MotorLosses,
    OcpSpec,
    StiffnessSpec,
    build_problem,
    solve,
)
from vsaopt.physics.stiffness import ramped

N = 8
INERTIA = ActuatorLosses(MotorLosses(inertia=0.5, copper=1e-4))


@pytest.fixture(scope="module")
def base(optimal_base):
    return optimal_base


@pytest.fixture
def plain_ops():
    """CasADi's own operators inside the test, the direct calls restored after it."""
    fast_sx.uninstall()
    yield
    fast_sx.install()


def _signature(b) -> tuple:
    ins = [b.nlp["x"]] + ([b.nlp["p"]] if "p" in b.nlp else [])
    fun = ca.Function("nlp", ins, [b.nlp["f"], b.nlp["g"]])
    arrays = tuple(getattr(b, k).tobytes() for k in ("x0", "lbx", "ubx", "lbg", "ubg"))
    p = b.p.tobytes() if b.p is not None else b""
    return fun.serialize(), b.outputs.serialize(), arrays, p, b.objective_scale, b.layout


def _both(build):
    fast_sx.uninstall()
    try:
        ref = build()
    finally:
        fast_sx.install()
    return ref, build()


def test_installed_by_the_nlp_collector():
    import vsaopt.ocp.nlp  # noqa: F401

    assert fast_sx.installed()
    assert ca.SX.__mul__.__wrapped__ is fast_sx._ORIGINAL["__mul__"]
    x = ca.SX.sym("x", 3)
    # numpy operands still go through CasADi's own method (elementwise, broadcast)
    assert str(np.arange(3.0) * x) == str(ca.SX.__mul__.__wrapped__(x, ca.DM(np.arange(3.0))))


def test_operators_match_casadi_on_every_operand_type(plain_ops):
    x, y = ca.SX.sym("x", 2), ca.SX.sym("y", 2)
    operands = [y, 2.5, 3, ca.DM([1.5, -2.0]), np.float64(0.5), np.array([1.0, 2.0])]

    def serialized() -> str:
        exprs = []
        for a in operands:
            exprs += [x + a, a + x, x - a, a - x, x * a, a * x, x / a, a / x]
        return ca.Function("f", [x, y], exprs).serialize()

    ref = serialized()
    fast_sx.install()
    assert serialized() == ref


#: every third case of the equivalence set (every combination of any three factors' values,
#: tests/ocp_cases.py); the other two thirds run the same operators in the same combinations
@pytest.mark.parametrize("case", FAST_SX_CASES, ids=lambda c: case_id(c, 6))
def test_same_nlp_bit_for_bit(case, base):
    design, tr, objective, mode, drives, losses = case
    spec = OcpSpec(
        design, objective, tr, N, stiffness=StiffnessSpec(mode=mode), drives=drives, losses=losses
    )

    def build():
        return build_problem(spec, base.trajectory, base.spec.model, profile=base.profile)

    ref, fast = _both(build)
    assert _signature(ref) == _signature(fast)


@pytest.mark.parametrize("kind", ["parametric", "free-motion", "inertia"])
def test_same_nlp_other_kinds(kind, base):
    model, traj, prof = base.spec.model, base.trajectory, base.profile
    if kind == "parametric":
        spec = OcpSpec("antagonistic", "positive", "hermite-simpson", N, stiffness=StiffnessSpec())
        kw = {"parametric": True}
    elif kind == "free-motion":
        th0 = float(traj.sample(np.array([traj.t_start]))[0][0])
        om_r = float(traj.sample(np.array([traj.release_time]), "right")[1][0])
        mo = FreeMotionSpec(th0, om_r, -3.0, 3.0)
        spec = OcpSpec("serial", "positive", "hermite-simpson", N, motion=mo)
        kw = {}
    elif kind == "inertia":
        prof = ramped(prof, 0.005)
        spec = OcpSpec(
            "antagonistic", "electrical", "hermite-simpson", N, losses=INERTIA, drives="eliminated"
        )
        kw = {}

    def build():
        return build_problem(spec, traj, model, profile=prof, **kw)

    ref, fast = _both(build)
    assert _signature(ref) == _signature(fast)


def test_vec():
    """A column is its own vec; anything else is CasADi's."""
    x = ca.SX.sym("x", 2, 2)
    assert fast_sx.vec(x).shape == (4, 1)
    assert str(fast_sx.vec(x)) == str(ca.vec(x))
    col = ca.SX.sym("c", 3)
    assert fast_sx.vec(col) is col


def test_same_ipopt_path(base):
    """The same NLP (its function serialized to the same bytes, asserted here first): Ipopt,
    deterministic on identical input, takes identical iterations to an identical optimum
    (bit for bit). Exact by construction, on any machine."""
    spec = OcpSpec("antagonistic", "positive", "hermite-simpson", 20, stiffness=StiffnessSpec())

    def run():
        built = build_problem(spec, base.trajectory, base.spec.model, profile=base.profile)
        return built, solve(built)

    (ref_nlp, ref), (fast_nlp, fast) = _both(run)
    assert _signature(ref_nlp) == _signature(fast_nlp)
    assert ref.success
    assert fast.success
    assert ref.iterations == fast.iterations
    assert np.array_equal(ref.x, fast.x)
