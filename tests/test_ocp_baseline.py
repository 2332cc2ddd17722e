"""The baseline as an OCP: Ipopt reproduces the closed-form evaluation (issue 3, item 2)."""

import numpy as np
import pytest

from vsaopt.closed_form.evaluate import evaluate
from vsaopt.ocp import solve_baseline_ocp
from vsaopt.ocp.builders import OcpSpec, StiffnessSpec, build_problem
from vsaopt.ocp.solve import solve
from vsaopt.physics.designs import DESIGN_NAMES
from vsaopt.physics.model import Model
from vsaopt.physics.stiffness import StiffnessProfile

DESIGNS = DESIGN_NAMES
OBJECTIVES = ("net", "positive", "absolute")


@pytest.fixture(scope="module")
def reference(throw, profile):
    """Closed-form energies at n = 64001: their own error is ~1e-6 relative (they change by
    < 1e-5 relative from n = 16001 on), far below the 0.1 % tolerance."""
    out = {}
    for d in DESIGNS:
        tot = evaluate(d, throw, profile, Model(), n=64001).totals
        for o in OBJECTIVES:
            out[d, o] = tot[f"energy_{o}_J"]
    return out


@pytest.mark.parametrize("design", DESIGNS)
@pytest.mark.parametrize("objective", OBJECTIVES)
def test_hermite_simpson_baseline_matches_closed_form(throw, profile, reference, design, objective):
    res = solve_baseline_ocp(
        design, throw, profile, Model(), objective=objective, transcription="hermite-simpson", n=100
    )
    assert res.success, res.status
    ref = reference[design, objective]
    # 0.1 %: the acceptance tolerance (observed <= 2e-4 at n = 100, see results)
    assert abs(res.energy_J - ref) <= 1e-3 * abs(ref)


@pytest.mark.parametrize("design", DESIGNS)
def test_trapezoidal_baseline_matches_closed_form(throw, profile, reference, design):
    for objective in OBJECTIVES:
        res = solve_baseline_ocp(
            design,
            throw,
            profile,
            Model(),
            objective=objective,
            transcription="trapezoidal",
            n=1600,
        )
        assert res.success, res.status
        ref = reference[design, objective]
        # 0.1 %: acceptance tolerance; trapezoidal is 2nd order, so it needs n ~ 1600
        # because the antagonistic net work is a ~2 J difference of two ~1000 J works
        assert abs(res.energy_J - ref) <= 1e-3 * abs(ref), objective


def test_mesh_nodes_on_every_discontinuity(throw, profile):
    built = build_problem(OcpSpec("serial", n=40), throw, Model(), profile=profile)
    bounds = built.static["mesh"].boundaries
    for t in (throw.release_time, *profile.steps):
        assert min(abs(b - t) for b in bounds) == 0.0


def observed_orders(throw, profile, transcription, objective, n, levels=4, design="antagonistic"):
    """Self-convergence orders log2(|E1 - E2| / |E2 - E3|) over meshes halved each level
    (no reference needed, so the closed form's own error cannot pollute the estimate)."""
    e = []
    for lev in range(levels):
        spec = OcpSpec(design, objective, transcription, n, refine=2**lev)
        res = solve(build_problem(spec, throw, Model(), profile=profile))
        assert res.success
        e.append(res.energy_J)
    d = np.abs(np.diff(e))
    return list(np.log2(d[:-1] / d[1:]))


def test_mesh_convergence_orders(throw, profile):
    trap = observed_orders(throw, profile, "trapezoidal", "net", 50)
    hs = observed_orders(throw, profile, "hermite-simpson", "net", 25)
    # nominal orders 2 and 4 (every interval halved per level): observed 2.00 and 3.9-4.0;
    # the margins allow the pre-asymptotic first level
    assert all(1.9 < p < 2.1 for p in trap), trap
    assert all(3.7 < p < 4.3 for p in hs), hs


def test_energy_balance_of_baseline(throw, profile):
    for design in DESIGNS:
        res = solve_baseline_ocp(design, throw, profile, Model(), objective="positive", n=100)
        bal = res.totals["balance"]
        # the residual is discretisation error of the quadrature: < 1e-5 of the input work
        # at n = 100 with Hermite-Simpson (4th order on the net work)
        assert abs(bal["residual_J"]) < 1e-5 * abs(bal["input_work_J"])
        assert bal["ball_energy_J"] > 0


def test_net_is_path_independent(throw, profile):
    """Same end values, different middle phase: equal net work, different positive work."""
    other = StiffnessProfile(profile.times, (profile.values[0], 100.0, profile.values[2]))
    smooth = StiffnessProfile(
        (profile.times[0], profile.times[-1]),
        (profile.values[0], profile.values[2]),
        kind="piecewise_linear",
    )
    cases = [
        ("antagonistic", Model()),
        ("serial", Model()),
        ("serial", Model(serial_drive="input")),
    ]  # input: needs the tuning reaction
    for design, model in cases:
        e = [
            solve_baseline_ocp(design, throw, p, model, objective=o, n=100).energy_J
            for p in (profile, other, smooth)
            for o in ("net", "positive")
        ]
        nets, pos = np.array(e[0::2]), np.array(e[1::2])
        # net: equal up to the 4th-order discretisation error (< 1e-5 relative at n = 100)
        assert np.ptp(nets) < 1e-4 * abs(nets[0]), nets
        # positive: path dependent (0.2 % serial, more antagonistic): 10x the net spread
        assert np.ptp(pos) > 1e-3 * pos[0], pos


@pytest.mark.parametrize("design", DESIGNS)
def test_square_baseline_solves_the_same_with_a_quasi_newton_hessian(throw, profile, design):
    """Motion and stiffness imposed: the NLP is square (the drives follow from g = 0), so
    solve_baseline_ocp's limited-memory Hessian reaches the exact-Hessian solution: the
    energies agree to 1e-10 relative (both solves stop at g = 0 to Ipopt's 1e-8 check
    tolerance, from the same guess, in Newton steps that the Hessian does not enter)."""
    built = build_problem(
        OcpSpec(design, "net", "hermite-simpson", 100), throw, Model(), profile=profile
    )
    assert built.square
    exact = solve(built, ipopt_options={"hessian_approximation": "exact"})
    quasi = solve_baseline_ocp(design, throw, profile, Model(), n=100)
    assert exact.success
    assert quasi.success
    assert abs(quasi.energy_J - exact.energy_J) <= 1e-10 * max(1.0, abs(exact.energy_J))
    free = OcpSpec(design, "net", "hermite-simpson", 20, stiffness=StiffnessSpec(mode="free"))
    # the stiffness free: more unknowns than constraints
    assert not build_problem(free, throw, Model(), profile=profile).square
