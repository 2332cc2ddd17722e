"""The conical spring of Section VI (Table II) and the consistent spring law."""

import json

import numpy as np
import pytest

from vsaopt.closed_form.evaluate import evaluate
from vsaopt.core.params import SpringParams
from vsaopt.physics import conical_spring as cs
from vsaopt.physics.designs import DESIGN_NAMES
from vsaopt.physics.model import Model
from vsaopt.physics.spring import paper_law

E, NU, D = 206e9, 0.33, 3e-3
G = E / (2 * (1 + NU))


def _textbook_k0(r1: float, r2: float, n: float) -> float:
    """Conical spring before any coil bottoms: k = G d^4 / (16 n (R1+R2)(R1^2+R2^2))."""
    return G * D**4 / (16 * n * (r1 + r2) * (r1**2 + r2**2))


@pytest.mark.parametrize(("n", "diameters"), [(3.5, "mean"), (4.5, "mean"), (5.5, "outer")])
def test_small_deflection_stiffness_is_the_textbook_formula(n, diameters):
    s = cs.table_ii_spring(n, diameters)
    d_small, d_large = (13.5e-3, 29.5e-3) if diameters == "mean" else (10.5e-3, 26.5e-3)
    k0 = _textbook_k0(d_small / 2, d_large / 2, n)
    x, h = 1e-3, 1e-6  # well before the first bottoming (~9-10 mm)
    fd = (s.force(x + h)[0] - s.force(x - h)[0]) / (2 * h)
    assert fd == pytest.approx(k0, rel=1e-9)
    assert s.initial_stiffness == pytest.approx(k0, rel=1e-12)
    assert s.first_bottoming[0] > 5e-3


def test_inferred_coil_count():
    # solid height 42 - 22.5 = 19.5 mm = 6.5 d; 2 inactive coils (squared-and-ground)
    assert cs.infer_active_coils() == pytest.approx(4.5)
    assert cs.infer_active_coils(end_type="squared") == pytest.approx(3.5)
    assert cs.infer_active_coils(end_type="plain") == pytest.approx(5.5)
    assert cs.table_ii_spring().active_coils == pytest.approx(4.5)


def test_model_matches_a_sum_of_elementary_turns():
    """Independent check of the closed forms: 20000 discrete turns, each deflecting by
    min(F * 64 R^3 dn / (G d^4), g dn); the model's force at that deflection must be F."""
    s = cs.table_ii_spring()
    m = 20000
    dn = s.active_coils / m
    radii = s.r_small + (s.r_large - s.r_small) * (np.arange(m) + 0.5) / m
    comp = 64 * radii**3 * dn / (G * D**4)
    gap = s.gap_per_coil * dn
    forces = np.array([50.0, 150.0, 300.0, 600.0, 1200.0])
    x = np.array([np.sum(np.minimum(f * comp, gap)) for f in forces])
    # midpoint rule on a smooth integrand with a kink at R*: error O(1/m) ~ 1e-4 relative
    assert s.force(x) == pytest.approx(forces, rel=2e-4)


def test_stiffening_is_monotonic_and_progressive():
    s = cs.table_ii_spring()
    x = np.linspace(0.0, 0.999 * s.travel, 3000)
    k = s.stiffness(x)
    assert np.all(np.diff(k) >= -1e-9 * k[:-1])
    after = x > s.first_bottoming[0]
    assert np.all(np.diff(k[after]) > 0)
    assert k[-1] > 10 * s.initial_stiffness


def test_model_force_derivative_is_its_stiffness():
    """Central differences, h = 1e-7 m: truncation h^2 F'''/6 and round-off eps F / h are
    both below 1e-8 relative up to 98 % of the travel; 1e-6 leaves margin."""
    s = cs.table_ii_spring()
    x = np.linspace(5e-4, 0.98 * s.travel, 1500)
    h = 1e-7
    fd = (s.force(x + h) - s.force(x - h)) / (2 * h)
    np.testing.assert_allclose(fd, s.stiffness(x), rtol=1e-6)


def test_compression_for_stiffness_inverts_the_model():
    s = cs.table_ii_spring()
    k = np.array([24.8e3, 50.4e3, 109.8e3])
    np.testing.assert_allclose(s.stiffness(s.compression_for_stiffness(k)), k, rtol=1e-9)


def test_consistent_law_derivative_is_eq17_and_anchor_is_the_model():
    s = cs.table_ii_spring()
    p = SpringParams()
    law = cs.consistent_law_from_model(s, p)
    x = np.linspace(15e-3, 22.5e-3, 50)
    h = 1e-6  # F is quadratic: central differences are exact up to round-off (~1e-9 rel.)
    fd = (law.force(x + h) - law.force(x - h)) / (2 * h)
    np.testing.assert_allclose(fd, p.k_rate * x + p.k_offset, rtol=1e-6, atol=1e-3)
    k_a = cs.default_anchor_stiffness()
    assert k_a == pytest.approx(252 / (2 * 0.05**2))
    x_a = (k_a - p.k_offset) / p.k_rate
    assert law.force(x_a) == pytest.approx(s.force_at_stiffness(k_a)[0], rel=1e-12)
    # the paper's own law does not satisfy dF/dx = k(x)
    pl = paper_law(p)
    assert pl.tangent_stiffness(x_a) != pytest.approx(pl.stiffness(x_a), rel=0.1)


def test_regression_recovers_a_known_line():
    x = np.linspace(18e-3, 22.5e-3, 200)
    k = 2.4e7 * x - 4.3e5
    fit = cs.fit_line(x, k)
    assert fit.k_rate == pytest.approx(2.4e7, rel=1e-9)
    assert fit.k_offset == pytest.approx(-4.3e5, rel=1e-9)
    assert fit.r_squared == pytest.approx(1.0)
    noisy = k + np.random.default_rng(5).normal(0.0, 500.0, x.size)
    fit = cs.fit_line(x, noisy)
    # slope standard error: 500 / (std(x) sqrt(200)) ~ 2.7e4 N/m^2; 5 sigma
    assert fit.k_rate == pytest.approx(2.4e7, abs=1.5e5)


def test_working_range_fit_spans_the_paper_stiffness_range():
    s = cs.table_ii_spring()
    fit = cs.working_range_fit(s)
    k_lo, k_hi = cs.working_stiffness_range()
    assert (k_lo, k_hi) == pytest.approx((24.8e3, 109.8e3))
    assert s.stiffness(fit.x_lo)[0] == pytest.approx(k_lo, rel=1e-9)
    assert s.stiffness(fit.x_hi)[0] == pytest.approx(k_hi, rel=1e-9)
    assert fit.k_rate > 0


def test_consistent_law_antagonistic_energy_identity(throw, profile):
    """Input work = spring-energy change + link work. The works are trapezoidal Stieltjes
    sums (O(h^2)); the residual must be below 1e-4 of the energy scale at 4001 nodes
    (measured ~2e-5) and shrink by > 3x when the grid is refined 2x (it would stay put
    for a missing term, and shrink only 2x for a first-order slip)."""
    law = cs.consistent_law_from_model()
    res = {}
    for n in (2001, 4001):
        t = evaluate("antagonistic", throw, profile, Model(law=law), n=n).totals
        res[n] = t["energy_identity_residual_J"]
        scale = max(abs(t["energy_J"]), abs(t["link_work_J"]))
    assert abs(res[4001]) < 1e-4 * scale
    assert abs(res[2001]) > 3 * abs(res[4001])


def test_consistent_law_gives_both_designs_the_same_net_energy(throw, profile):
    """At rest with zero torque at both ends the antagonistic springs sit at the serial
    preload when dF/dx = k(x): same spring-energy change, same link work."""
    law = cs.consistent_law_from_model()
    e = {d: evaluate(d, throw, profile, Model(law=law)).totals["energy_J"] for d in DESIGN_NAMES}
    assert e["antagonistic"] == pytest.approx(e["serial"], rel=1e-9)
    p = {d: evaluate(d, throw, profile, Model()).totals["energy_J"] for d in DESIGN_NAMES}
    assert abs(p["antagonistic"] - p["serial"]) > 1.0


def test_write_spring_report(tmp_path):
    from vsaopt.reports.spring_study import write_spring_report

    res = write_spring_report(tmp_path)
    for name in res["files"]:
        assert (tmp_path / name).stat().st_size > 0
    data = json.loads((tmp_path / "spring_report.json").read_text())
    assert data["fit"]["model"]["active_coils"] == pytest.approx(4.5)
    assert data["fit"]["paper"]["k_rate_N_per_m2"] == pytest.approx(2.4e7)
    assert "k_rate" in (tmp_path / "README.md").read_text()
