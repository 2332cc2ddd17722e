"""The reconstructed throw and the stiffness identification (Section V)."""

import numpy as np
import pytest

from vsaopt.core.params import TABLE_I_STIFFNESS, BodyParams
from vsaopt.physics.stiffness import identify_stiffness
from vsaopt.physics.trajectory import from_samples, inertia_at
from vsaopt.tasks.throw import ThrowParams, reconstruct_throw

# events the paper states (Section V, Figs. 12-13); 0.215 s = "about 0.01 s before release"
STATED = {"push_start": 0.16, "torque_peak": 0.203, "torque_zero": 0.215, "release": 0.225}


def test_identification_recovers_table_i_within_2_percent(throw):
    ident = identify_stiffness(throw)
    for ph, k in zip(ident.phases, TABLE_I_STIFFNESS, strict=True):
        assert ph.stiffness == pytest.approx(k, rel=0.02)


def test_identified_events_within_2_ms_of_the_paper(throw):
    events = identify_stiffness(throw).events
    for name, t in STATED.items():
        assert abs(events[name] - t) < 2e-3, name


@pytest.mark.parametrize("speed", [10.0, 30.0, 60.0])
def test_identification_is_invariant_to_amplitude(speed):
    ident = identify_stiffness(reconstruct_throw(ThrowParams(release_speed=speed)))
    assert [p.stiffness for p in ident.phases] == pytest.approx(TABLE_I_STIFFNESS, rel=1e-4)


def test_release_speed_and_rest_at_both_ends(throw):
    th, om, al = throw.sample([0.0, throw.release_time, throw.t_end])
    assert om[1] == pytest.approx(30.0, rel=1e-12)
    assert abs(om[0]) < 1e-12
    assert abs(al[0]) < 1e-9
    assert abs(om[2]) < 1e-9
    assert abs(al[2]) < 1e-6


def test_closed_form_derivatives_agree_with_finite_differences(throw):
    # central differences of the closed-form angle, h = 1e-6 s, away from the kinks:
    # truncation error ~ h^2 * theta''' ~ 1e-12 * 1e6, so 1e-4 relative is loose enough
    body = BodyParams()
    t = np.linspace(0.01, throw.t_end - 0.01, 400)
    t = t[np.min(np.abs(t[:, None] - np.array(list(throw.events.values()))), axis=1) > 1e-4]
    h = 1e-6
    th_p, om_p, _ = throw.sample(t + h)
    th_m, om_m, _ = throw.sample(t - h)
    _, om, al = throw.sample(t)
    scale_om, scale_al = np.abs(om).max(), np.abs(al).max()
    assert np.max(np.abs((th_p - th_m) / (2 * h) - om)) < 1e-4 * scale_om
    assert np.max(np.abs((om_p - om_m) / (2 * h) - al)) < 1e-4 * scale_al
    # the torque (J theta_dd) is continuous at the release, theta_dd jumps by J_b/J_a
    _, _, al_l = throw.sample([throw.release_time], "left")
    _, _, al_r = throw.sample([throw.release_time], "right")
    assert body.j_before * al_l[0] == pytest.approx(body.j_after * al_r[0], rel=1e-12)


def test_identification_on_sampled_data():
    # the throw sampled at 2 kHz and differentiated by local cubic fits (as a CSV would
    # be): the kinks at the phase boundaries smear over ~3 samples, which costs up to a
    # few percent of slope in the short phase 2 (12 ms = 24 samples); 5 % tolerance
    traj = reconstruct_throw(ThrowParams(release_speed=30.0))
    t = np.arange(0.0, traj.t_end, 5e-4)
    th, _, _ = traj.sample(t)
    sampled = from_samples(t, th, release_time=0.225, half_window=3)
    ident = identify_stiffness(sampled)
    for ph, k in zip(ident.phases, TABLE_I_STIFFNESS, strict=True):
        assert ph.stiffness == pytest.approx(k, rel=0.05)


def test_inertia_schedule_section_iv():
    b = BodyParams()
    j = inertia_at(np.array([0.1, 0.225, 0.225, 0.3]), "left", 0.225, b.j_before, b.j_after)
    assert list(j) == [b.j_before, b.j_before, b.j_before, b.j_after]
    j = inertia_at(np.array([0.225]), "right", 0.225, b.j_before, b.j_after)
    assert j[0] == b.j_after
