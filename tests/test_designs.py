"""The design registry (vsaopt.physics.designs): every design keeps the protocol and its physics."""

from __future__ import annotations

import numpy as np
import pytest

from vsaopt.closed_form.evaluate import evaluate
from vsaopt.physics.designs import DESIGN_NAMES, DESIGNS, get_design
from vsaopt.physics.model import Model
from vsaopt.physics.stiffness import identify_stiffness
from vsaopt.tasks.throw import ThrowParams, reconstruct_throw


def test_registry_names_and_unknown_design():
    assert DESIGN_NAMES == ("antagonistic", "serial")
    for name, d in DESIGNS.items():
        assert d.name == name
        assert get_design(name) is d
        assert get_design(d) is d
    with pytest.raises(ValueError, match="design must be one of rigid, sea, antagonistic, serial"):
        get_design("nope")


@pytest.fixture(scope="module")
def throw():
    traj = reconstruct_throw(ThrowParams(release_speed=30.0))
    return traj, identify_stiffness(traj).profile(traj.t_start, traj.t_end)


@pytest.mark.parametrize("design", DESIGN_NAMES)
@pytest.mark.parametrize("drive", ["output", "input"])
def test_table_columns_and_drive_powers(design, drive, throw):
    """The tidy table: equal-length columns; the drive powers integrate to the drive works
    (left-point rule on the same intervals: exact by construction, 1e-9 J)."""
    traj, prof = throw
    model = Model(serial_drive=drive)
    ev = evaluate(design, traj, prof, model, n=801)
    tab = ev.table(model)
    n = tab["t"].size
    assert all(v.shape == (n,) for v in tab.values())
    d = get_design(design)
    dt = np.diff(tab["t"])
    for name in d.drive_names:
        assert f"position_{name}" in tab
        w = float(np.sum(tab[f"power_{name}_W"][:-1] * dt))
        jumps = float(np.sum(ev.increments[name][dt == 0]))
        assert w + jumps == pytest.approx(ev.totals[f"work_{name}_J"], abs=1e-9)
    # each spring's force is the law's at its compression
    for name in ("spring1", "spring2"):
        x, f = tab[f"{name}_compression_m"], tab[f"{name}_force_N"]
        np.testing.assert_allclose(f, model.law.force(x), rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("design", DESIGN_NAMES)
def test_exact_steps_conserve_energy(design, throw):
    """With exact step work the input work is the springs' energy change plus the link
    work, jumps included; the residual is the trapezoidal error of the smooth parts, so it
    falls as h^2: a factor 4 from 801 to 1601 nodes (3.5 .. 4.5 allowed)."""
    traj, prof = throw
    r = [
        evaluate(design, traj, prof, Model(), n=n).totals["energy_identity_residual_J"]
        for n in (801, 1601)
    ]
    assert abs(r[0]) < 1e-2
    assert 3.5 < r[0] / r[1] < 4.5


def test_no_name_switch_outside_the_registries():
    """Designs and transcriptions are objects: no `== "serial"`-style comparison of their
    names anywhere in src/ (the registries look names up instead)."""
    import re
    from pathlib import Path

    src = Path(__file__).resolve().parents[1] / "src" / "vsaopt"
    names = "antagonistic|serial|trapezoidal|hermite-simpson"
    pat = re.compile(rf"""[!=]=\s*["']({names})["']|["']({names})["']\s*[!=]=""")
    hits = [
        f"{p.relative_to(src)}:{i}"
        for p in src.rglob("*.py")
        for i, line in enumerate(p.read_text().splitlines(), 1)
        if pat.search(line)
    ]
    assert hits == []
