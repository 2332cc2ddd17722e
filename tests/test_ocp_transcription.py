"""Unit tests of the physics-free layers: mesh and collocation."""

import casadi as ca
import numpy as np
import pytest

from vsaopt.ocp.collocation import TRANSCRIPTIONS, Transcription, column
from vsaopt.ocp.mesh import build_mesh


def test_mesh_hard_breakpoints_are_duplicated_nodes():
    m = build_mesh(0.0, 1.0, 20, hard=[0.3, 0.7], soft=[0.5])
    assert m.boundaries == (0.3, 0.5, 0.7)
    assert m.hard == (0.3, 0.7)
    nodes = m.nodes()
    assert np.count_nonzero(nodes == 0.3) == 2  # duplicated: one per side


def test_mesh_refine_halves_every_interval():
    a = build_mesh(0.0, 1.0, 10, hard=[0.25])
    b = build_mesh(0.0, 1.0, 10, hard=[0.25], refine=2)
    assert b.n_intervals == 2 * a.n_intervals


@pytest.mark.parametrize("name", TRANSCRIPTIONS)
def test_quadrature_and_rates_exactness(name):
    tr = Transcription(name)
    nodes = np.linspace(0.0, 1.0, 6)
    t = tr.points(nodes)
    h = column(np.diff(nodes))
    deg = 3 if tr.hs else 1  # Simpson is exact for cubics, the trapezoid for lines
    f = column(1.0 + t + (t**deg if deg > 1 else 0))
    exact = 1.0 + 0.5 + (1.0 / (deg + 1) if deg > 1 else 0)
    assert float(ca.sum1(tr.quadrature(f, h))) == pytest.approx(exact, rel=1e-12)
    p = column(t**2 if tr.hs else 2 * t)  # interpolant degree 2 (H-S) or 1 (trapezoidal)
    for rate, tq in zip(tr.rates(p, h), tr.interval_values(column(t)), strict=True):
        want = 2 * np.asarray(tq).ravel() if tr.hs else 2.0
        assert np.allclose(np.asarray(rate).ravel(), want, rtol=1e-12)


@pytest.mark.parametrize("name", TRANSCRIPTIONS)
def test_control_defects_vanish_on_exact_solution(name):
    tr = Transcription(name)
    nodes = np.linspace(0.0, 2.0, 5)
    t = tr.points(nodes)
    h = column(np.diff(nodes))
    if tr.hs:  # linear control u = t, state x = t^2/2 (cubic Hermite exact)
        u, x = column(nodes), column(t**2 / 2)
    else:  # constant control per interval, piecewise linear state
        u, x = column(np.full(4, 3.0)), column(3.0 * t)
    for d in tr.control_defects(x, u, h):
        assert np.allclose(np.asarray(d).ravel(), 0.0, atol=1e-12)


def test_unknown_transcription_rejected():
    with pytest.raises(ValueError, match="transcription"):
        Transcription("euler")
