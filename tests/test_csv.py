"""The CSV trajectory loader: good files and each kind of bad file."""

import numpy as np
import pytest

from vsaopt.core.errors import InputError
from vsaopt.physics.trajectory import load_csv, read_csv


def _write(tmp_path, text, name="traj.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_reads_degrees_and_milliseconds(tmp_path):
    p = _write(tmp_path, "time [ms],angle [deg]\n0,0\n10,90\n20,180\n")
    t, th = read_csv(p)
    np.testing.assert_allclose(t, [0.0, 0.01, 0.02])
    np.testing.assert_allclose(th, [0.0, np.pi / 2, np.pi])


def test_derivatives_of_a_polynomial_are_exact(tmp_path):
    # a cubic is reproduced exactly by the local cubic fit (up to rounding)
    t = np.linspace(0, 0.3, 61)
    th = 2 + 3 * t - 40 * t**2 + 100 * t**3
    p = tmp_path / "cubic.csv"
    np.savetxt(p, np.column_stack([t, th]), delimiter=",", header="t_s,theta_rad", comments="")
    traj = load_csv(p, release_time=0.225)
    _, om, al = traj.sample(t)
    np.testing.assert_allclose(om, 3 - 80 * t + 300 * t**2, atol=1e-8)
    np.testing.assert_allclose(al, -80 + 600 * t, atol=1e-6)


@pytest.mark.parametrize(
    ("text", "fault"),
    [
        ("", "empty"),
        ("t_s,theta_deg\n0,1\n", "at least 2 data rows"),
        ("t_s\n0\n1\n", "two columns"),
        ("t_s,theta_deg\n0,1\n0.1,abc\n", "not a number"),
        ("t_s,theta_deg\n0,1\n0.1,nan\n", "not finite"),
        ("t_s,theta_deg\n0,1\n0.1,2\n0.1,3\n", "increase strictly"),
        ("time,angle\n0,1\n0.1,2\n", "must state its unit"),
        ("t_s,theta_deg\n0,1\n0.1\n", "column"),
    ],
)
def test_bad_files_name_the_file_and_fault(tmp_path, text, fault):
    p = _write(tmp_path, text)
    with pytest.raises(InputError, match=fault) as exc:
        read_csv(p)
    assert str(p) in str(exc.value)
    assert "\n" not in str(exc.value)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_csv(tmp_path / "nope.csv")


def test_release_outside_the_trajectory(tmp_path):
    t = np.linspace(0, 0.2, 41)
    p = tmp_path / "short.csv"
    np.savetxt(p, np.column_stack([t, t]), delimiter=",", header="t_s,theta_rad", comments="")
    with pytest.raises(InputError, match="release time"):
        load_csv(p, release_time=0.225)


@pytest.mark.parametrize("half_window", [2, 3, 5])
def test_local_fit_is_savitzky_golay_on_uniform_samples(half_window):
    """On uniform time the non-uniform fit is scipy's Savitzky-Golay filter (mode 'interp':
    the end windows are fitted, not padded), value and both derivatives. Tolerance 1e-9 of
    each quantity's scale: two least-squares solutions of the same small system."""
    from scipy.signal import savgol_filter

    from vsaopt.physics.trajectory import local_polynomial_derivatives

    dt = 1e-3
    t = np.arange(200) * dt
    y = np.sin(40 * t) + 0.01 * np.cos(900 * t)  # smooth, with a ripple to filter
    mine = local_polynomial_derivatives(t, y, half_window=half_window, degree=3)
    w = 2 * half_window + 1
    for deriv, got in enumerate(mine):
        ref = savgol_filter(y, w, 3, deriv=deriv, delta=dt, mode="interp")
        assert np.max(np.abs(got - ref)) <= 1e-9 * np.max(np.abs(ref))
