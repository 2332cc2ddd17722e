"""Independent review of the realizable-designs spring bank (issue 13): the published sized
spring recomputed by hand from Shigley's formulas, the compression window against a brute
force scan, the serial deflection r T / k_tors exact for a quadratic law, and one
former failure: the window was judged on the fitted law's force, and the sized bank's own
force at the window's top overstressed the wire (fixed: the window and the realizability
check now take the larger of the two forces).

The geometry and law are a bank the search once published (HEAD e3068c1), kept as a fixed
test case.
"""

import numpy as np
import pytest

from vsaopt.physics.spring import SpringLaw
from vsaopt.physics.spring_design import CHROME_SILICON, HelicalSpring, SpringBank
from vsaopt.studies.realizable import compression_window

# published geometry: 12 conical chrome-silicon springs per side, squared and ground
D_WIRE, D_SMALL, D_LARGE = 8e-3, 76.8e-3, 192e-3
N_ACTIVE, L_FREE, COUNT = 9.584061655808053, 592.907248258353e-3, 12
# published fitted law of the bank (dF/dx = K_RATE x + K_OFFSET, F(0) = C)
K_RATE, K_OFFSET, C = 286731.6964211987, -36963.597297128974, 4369.811613620819
G = 77.2e9


@pytest.fixture(scope="module")
def bank():
    one = HelicalSpring(
        D_WIRE, D_SMALL, D_LARGE, N_ACTIVE, L_FREE, "squared-ground", CHROME_SILICON, 0.15
    )
    return SpringBank(one, COUNT)


@pytest.fixture(scope="module")
def law(bank):
    return SpringLaw("fitted", 0.5 * K_RATE, K_OFFSET, C, K_RATE, K_OFFSET, bank.max_compression)


def _hand_spring():
    """Shigley by hand: rate, solid length, allowable, mass; conical force by discretising
    the coils (each element bottoms on its gap), stress on the largest active coil."""
    r1, r2 = D_SMALL / 2, D_LARGE / 2
    k0 = G * D_WIRE**4 / (16 * N_ACTIVE * (r1 + r2) * (r1**2 + r2**2))
    solid = (N_ACTIVE + 2) * D_WIRE
    travel = L_FREE - solid
    allow = 0.5 * 1974e6 / (D_WIRE * 1e3) ** 0.108
    mass = 7850 * np.pi * D_WIRE**2 / 4 * np.pi * (D_SMALL + D_LARGE) / 2 * (N_ACTIVE + 2)
    m = 20000
    u = (np.arange(m) + 0.5) / m
    radius = r1 + (r2 - r1) * u
    compliance = 64 * radius**3 * (N_ACTIVE / m) / (G * D_WIRE**4)
    gap = travel / N_ACTIVE * (N_ACTIVE / m)

    def compression(force):
        return np.minimum(force * compliance, gap).sum()

    def force(x):
        lo, hi = 0.0, 1e6
        for _ in range(70):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if compression(mid) < x else (lo, mid)
        return 0.5 * (lo + hi)

    def stress(f):
        active = f * compliance < gap
        d_star = 2 * (radius[active].max() if active.any() else r1)
        c = d_star / D_WIRE
        kw = (4 * c - 1) / (4 * c - 4) + 0.615 / c
        return kw * 8 * f * d_star / (np.pi * D_WIRE**3)

    return k0, solid, travel, allow, mass, force, stress


def test_published_bank_matches_shigley_by_hand(bank):
    k0, solid, travel, allow, mass, force, stress = _hand_spring()
    assert bank.initial_rate == pytest.approx(COUNT * k0, rel=1e-9)  # 17.22 N/mm
    assert bank.spring.solid_length == pytest.approx(solid, rel=1e-12)  # 92.67 mm
    assert bank.max_compression == pytest.approx(0.85 * travel, rel=1e-12)  # 425.2 mm
    assert bank.allowable_shear_stress == pytest.approx(allow, rel=1e-12)  # 788.5 MPa
    assert bank.mass == pytest.approx(COUNT * mass, rel=1e-12)  # 23.16 kg per side
    assert not bank.spring.buckling_safe  # L0 593 mm > 2.63 * 76.8 / 0.5 = 404 mm
    for x in (0.15, 0.30, 0.42):
        f_hand = force(x) * COUNT
        assert float(bank.force(x)[0]) == pytest.approx(f_hand, rel=2e-3)
        tau = float(np.max(bank.shear_stress(f_hand)))
        assert tau == pytest.approx(stress(f_hand / COUNT), rel=2e-3)


def test_stress_is_increasing_in_force(bank):
    f = np.linspace(1.0, 3e4, 3000)
    assert np.all(np.diff(bank.shear_stress(f)) > 0)


def test_window_is_the_brute_force_feasible_interval(bank, law):
    lo, hi = compression_window(bank, law)
    x = np.linspace(0.0, bank.max_compression, 400001)
    f = law.force(x)
    ok = (f >= 0) & (law.tangent_stiffness(x) >= 0)
    ok &= bank.shear_stress(np.maximum(f, 0.0)) <= bank.allowable_shear_stress
    ok &= bank.shear_stress(bank.force(x)) <= bank.allowable_shear_stress  # the bank's own
    idx = np.flatnonzero(ok)
    assert np.all(np.diff(idx) == 1)  # one interval
    step = x[1] - x[0]
    assert x[idx[0]] == pytest.approx(lo, abs=step)  # 128.9 mm: the law's vertex, dF/dx = 0
    assert x[idx[-1]] == pytest.approx(hi, abs=step)  # the stress limit (own force binds)
    # without "law increasing" the lower end is 0: x >= 0 and F >= 0 never bind here
    ok_all = (f >= 0) & (bank.shear_stress(np.maximum(f, 0.0)) <= bank.allowable_shear_stress)
    assert x[np.flatnonzero(ok_all)[0]] == 0.0


def test_serial_deflection_is_exact_for_a_quadratic_law(law):
    r = 0.06
    x = np.linspace(0.19, 0.39, 11)
    k_tors = 2 * r * r * law.tangent_stiffness(x)
    torque = np.linspace(-264.0, 264.0, 11)
    d = r * torque / k_tors
    assert np.allclose(r * (law.force(x + d) - law.force(x - d)), torque, rtol=0, atol=1e-9)


def test_window_top_is_stress_safe_under_the_banks_own_force(bank, law):
    """The window's top is safe under the bank's own force too (the review found it was
    judged on the fitted law's force alone: 800 MPa > 788.5 MPa at its top)."""
    _, hi = compression_window(bank, law)
    own = bank.force(hi)
    assert float(np.max(bank.shear_stress(own))) <= bank.allowable_shear_stress
