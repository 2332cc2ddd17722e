"""What a test may assert of an Ipopt optimum on any machine: the point is a KKT point of
the NLP (stationary, feasible, within its bounds), and two NLPs meant to be the same agree
where they are evaluated at the same point. Never the path Ipopt took (its iterations) nor
which of several local optima it reached: both move with the rounding of the machine.

Tolerances (one set, used by every test that imports these):

- KKT_TOL on the stationarity of the Lagrangian, relative to the largest of its terms
  (grad f, J^T lam_g, lam_x): Ipopt stops when its scaled dual infeasibility is below
  ``tol`` (1e-9 for the check solves, 1e-8 for a problem's) after dividing by s_d <= 1e4
  (the mean multiplier over 100) and after its own gradient-based scaling of f and g
  (factors up to 100 / max|grad|); 1e-6 bounds those factors with room, and is far above
  round-off (~1e-13 relative at these sizes) yet far below what a wrong derivative leaves
  (a wrong entry is off by its own size, O(1) relative).
- FEAS_TOL on the constraint violation and on the bounds. Ipopt's success needs the
  violation below ``tol`` (<= 1e-8) after its gradient-based scaling of each row (by
  min(1, 100 / max|grad g_i|) at the start), and below constr_viol_tol 1e-4 unscaled; its
  bounds (of x and g) are relaxed by bound_relax_factor 1e-8 relative. So each row's
  violation relative to 1 + |bound|, times that scaling factor, is checked against 1e-6
  (100x tol and of the relaxation), and the unscaled violation against CONSTR_VIOL_TOL:
  both hold at any success and fail at any infeasible point.
- SAME_TOL on f and g of two builds of one NLP at one point, relative to max(1, |value|):
  the builds differ by the order of their operations (structured derivatives, data as
  parameters), which moves a value by a few ulps of its largest intermediate; 1e-9 is
  10^7 ulps, and still far below any modelling or discretisation change.
"""

from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np

KKT_TOL = 1e-6
FEAS_TOL = 1e-6
CONSTR_VIOL_TOL = 1e-4  # Ipopt's default constr_viol_tol (unscaled)
SAME_TOL = 1e-9


def _p(built):
    return [built.p] if "p" in built.nlp else []


def nlp_function(built, derivatives: bool = False) -> ca.Function:
    """x, [p] -> f, g (and grad f, jac g with ``derivatives``), by CasADi's own AD of the
    NLP's expressions (not the derivatives a structured build hands to nlpsol)."""
    x = built.nlp["x"]
    ins = [x] + ([built.nlp["p"]] if "p" in built.nlp else [])
    f, g = built.nlp["f"], built.nlp["g"]
    outs = [f, g]
    if derivatives:
        outs += [ca.gradient(f, x), ca.jacobian(g, x)]
    return ca.Function("nlp", ins, outs)


def evaluate(built, x, derivatives: bool = False) -> list[np.ndarray]:
    """f, g [, grad f, jac g (dense)] of the built NLP at x, as numpy arrays."""
    out = nlp_function(built, derivatives).call([np.asarray(x, float), *_p(built)])
    return [np.asarray(ca.DM(v).full()) for v in out]


def _row_scaling(built) -> np.ndarray:
    """Ipopt's gradient-based scaling of each constraint row: min(1, 100 / max|grad g_i|)
    at the initial point (nlp_scaling_max_gradient = 100)."""
    jac0 = evaluate(built, built.x0, derivatives=True)[3]
    top = np.max(np.abs(jac0), axis=1, initial=0.0)
    return np.minimum(1.0, 100.0 / np.maximum(top, 1e-300))


def kkt_residuals(built, res) -> dict:
    """The KKT residuals of a solve at its own point and multipliers: stationarity
    (relative), constraint violation (as Ipopt scales it, and unscaled), bound violation
    (relative to 1 + |bound|)."""
    f, g, grad, jac = evaluate(built, res.x, derivatives=True)
    lam_g, lam_x = np.asarray(res.lam_g).ravel(), np.asarray(res.lam_x).ravel()
    jtl = jac.T @ lam_g
    grad_l = grad.ravel() + jtl + lam_x
    scale = max(1.0, *(float(np.max(np.abs(v), initial=0.0)) for v in (grad, jtl, lam_x)))
    g = g.ravel()
    viol_g = np.maximum(built.lbg - g, 0.0) + np.maximum(g - built.ubg, 0.0)
    # relative to the bound (Ipopt relaxes bounds by 1e-8 relative), as for x below
    below = np.nan_to_num(np.maximum(built.lbg - g, 0.0) / (1 + np.abs(built.lbg)), posinf=0.0)
    above = np.nan_to_num(np.maximum(g - built.ubg, 0.0) / (1 + np.abs(built.ubg)), posinf=0.0)
    rel_g = np.maximum(below, above)
    x = np.asarray(res.x).ravel()
    viol_x = np.maximum(built.lbx - x, 0.0) / (1 + np.abs(built.lbx))
    viol_x = np.maximum(viol_x, np.maximum(x - built.ubx, 0.0) / (1 + np.abs(built.ubx)))
    finite = np.nan_to_num(viol_x, nan=0.0, posinf=0.0)
    return {
        "stationarity": float(np.max(np.abs(grad_l), initial=0.0)) / scale,
        "constraints": float(np.max(rel_g * _row_scaling(built), initial=0.0)),
        "constraints_unscaled": float(np.max(viol_g, initial=0.0)),
        "bounds": float(np.max(finite, initial=0.0)),
    }


#: Ipopt's acceptable level: its scaled error below acceptable_tol 1e-6 instead of tol
#: 1e-9, so the tolerances of a point accepted there are 1e3 times wider.
ACCEPTABLE_FACTOR = 1e3


def assert_kkt(built, res, what: str = "", acceptable: bool = False) -> dict:
    """The solve succeeded (or, with ``acceptable``, stopped at Ipopt's acceptable level)
    and its point is a KKT point of ``built`` (CasADi's own derivatives of it): stationary
    to KKT_TOL, feasible to FEAS_TOL (ACCEPTABLE_FACTOR wider at the acceptable level)."""
    at_acceptable = acceptable and res.status == "Solved_To_Acceptable_Level"
    assert res.success or at_acceptable, (what, res.status)
    factor = ACCEPTABLE_FACTOR if at_acceptable else 1.0
    r = kkt_residuals(built, res)
    assert r["stationarity"] <= factor * KKT_TOL, (what, r)
    assert r["constraints"] <= factor * FEAS_TOL, (what, r)
    assert r["constraints_unscaled"] <= CONSTR_VIOL_TOL, (what, r)
    assert r["bounds"] <= factor * FEAS_TOL, (what, r)
    return r


def assert_same_nlp_at(a, b, points, what: str = "") -> None:
    """Two builds meant to be one NLP: f and g agree to SAME_TOL at every point (the
    optimum of one, the initial guess, ...), and their bounds are the same."""
    for k in ("lbx", "ubx", "lbg", "ubg"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), (what, k)
    for i, x in enumerate(points):
        for name, va, vb in zip(("f", "g"), evaluate(a, x), evaluate(b, x), strict=True):
            scale = max(1.0, float(np.max(np.abs(va), initial=0.0)))
            diff = float(np.max(np.abs(va - vb), initial=0.0)) / scale
            assert diff <= SAME_TOL, (what, f"point {i}", name, diff)


def started_at(built, x0):
    """The same problem from another initial point (a deterministic start)."""
    return replace(built, x0=np.clip(np.asarray(x0, float), built.lbx, built.ubx), _outputs=None)
