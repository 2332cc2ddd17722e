"""One case of a solved problem: a design (under an objective, a drive form) with its status,
energy and time histories under the same column names in every problem kind.

Columns of ``Case.histories`` (numpy arrays of one length, over time; nodes duplicated at
jumps): ``t_s``, ``theta_rad``, ``omega_rad_per_s``, ``alpha_rad_per_s2``, ``torque_Nm``
(J theta_dd, eq. (12)), ``stiffness_Nm_per_rad``, ``power_W`` (the drives' total),
``energy_J`` (the input work so far), and per drive d ``position_d`` [m or rad],
``force_d`` [N or Nm] and ``power_W_d``. From a closed-form evaluation (vsaopt.closed_form)
they are its own histories; from an OCP (vsaopt.ocp) its collocation points, the power
interpolated from its quadrature points and ``energy_J`` the cumulative quadrature of the
drives' power by the transcription's own rule (Simpson or trapezoid) at the interval ends,
linear in between; the work of jumps at duplicated nodes is not in it (the OCP's totals
``jump_work_*`` hold it), nor is the end-state form of a ``net`` optimum (its energy).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: The columns every case has, in order (then the per-drive ones).
COLUMNS = (
    "t_s",
    "theta_rad",
    "omega_rad_per_s",
    "alpha_rad_per_s2",
    "torque_Nm",
    "stiffness_Nm_per_rad",
    "power_W",
    "energy_J",
)


@dataclass(frozen=True)
class Case:
    """A design's solution in a problem: ``objective`` the energy convention of ``energy_J``
    ("net" for a closed-form baseline, the paper's signed work), ``drive`` the serial
    drive form where one applies, ``status`` Ipopt's status or "closed-form"."""

    design: str
    objective: str
    drive: str | None
    status: str
    energy_J: float
    histories: dict[str, np.ndarray] = field(repr=False)

    def to_pandas(self):
        """The histories as a pandas DataFrame (``pip install vsaopt[pandas]``)."""
        try:
            import pandas as pd
        except ImportError:  # an optional extra
            raise ImportError("to_pandas needs pandas: pip install 'vsaopt[pandas]'") from None
        return pd.DataFrame(self.histories)


def _cumulative_quadrature(tp: np.ndarray, p: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The integral of p from the start, at times t: interval by interval with the rule its
    quadrature points tp show (3 per interval: Simpson; 2: trapezoid), linear inside."""
    hs = tp.size % 3 == 0 and np.all(tp[2::3][:-1] == tp[3::3]) and np.all(tp[1::3] > tp[0::3])
    k = 3 if hs else 2
    t0, t1 = tp[0::k], tp[k - 1 :: k]
    h = t1 - t0
    simpson = h / 6.0 * (p[0::3] + 4.0 * p[1::3] + p[2::3]) if hs else None
    w = simpson if hs else h / 2.0 * (p[0::2] + p[1::2])
    ends = np.concatenate([[t0[0]], t1])
    cum = np.concatenate([[0.0], np.cumsum(w)])
    return np.interp(t, ends, cum)


def from_closed_form(table: dict, drive_names: tuple[str, ...], forces: dict) -> dict:
    """Uniform columns of a closed-form Evaluation.table (vsaopt.closed_form.evaluate);
    ``forces``: drive -> its force history."""
    out = {
        "t_s": table["t"],
        "theta_rad": table["theta"],
        "omega_rad_per_s": table["theta_d"],
        "alpha_rad_per_s2": table["theta_dd"],
        "torque_Nm": table["torque_Nm"],
        "stiffness_Nm_per_rad": table["k_tors"],
        "power_W": table["power_W"],
        "energy_J": table["work_in_J"],
    }
    for d in drive_names:
        out[f"position_{d}"] = table[f"position_{d}"]
        out[f"force_{d}"] = np.asarray(forces[d])
        out[f"power_W_{d}"] = table[f"power_{d}_W"]
    return out


def from_ocp(hist: dict, drive_names: tuple[str, ...]) -> dict:
    """Uniform columns of an OCP solution's histories (vsaopt.ocp.solve.OcpResult)."""
    t = np.asarray(hist["t"])
    tp = np.asarray(hist["power_t"])
    out = {
        "t_s": t,
        "theta_rad": hist["theta"],
        "omega_rad_per_s": hist["theta_d"],
        "alpha_rad_per_s2": hist["theta_dd"],
        "torque_Nm": hist["torque"],
        "stiffness_Nm_per_rad": hist["k"],
        "power_W": np.interp(t, tp, hist["power_total"]),
    }
    energy = _cumulative_quadrature(tp, np.asarray(hist["power_total"]), t)
    per = {}
    for d in drive_names:
        per |= {
            f"position_{d}": np.asarray(hist[f"pos_{d}"]),
            f"force_{d}": np.asarray(hist[f"force_{d}"]),
            f"power_W_{d}": np.interp(t, tp, hist[f"power_{d}"]),
        }
    return out | {"energy_J": energy} | per


def cases_to_pandas(cases):
    """Every case's histories in one long DataFrame with design, objective, drive columns."""
    import pandas as pd

    frames = []
    for c in cases:
        df = c.to_pandas()
        df.insert(0, "drive", c.drive)
        df.insert(0, "objective", c.objective)
        df.insert(0, "design", c.design)
        frames.append(df)
    return pd.concat(frames, ignore_index=True)
