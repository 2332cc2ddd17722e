"""Table III of the paper beside the composed energies: which number was calibrated on it and
which is a prediction.

A problem file of the composed layout asks for it with ``[paper] table_iii = true``. Each case's
designs are rows: the input work W_in (the net drive work, each stiffness step's work as the
reading counts it; vsaopt.compose.evaluate.metrics), the paper's value (Table III: 26.5 J
antagonistic, 19 J serial), their relative difference, the link work W_out, the energy the
springs end with, W_in - W_out, and the role of the number:

* ``calibrated``: the design whose W_in the case's calibrated key was found on
  (vsaopt.compose.calibrate; the target is the paper's value, so the difference is the
  calibration's tolerance, not a result);
* ``computed (METRIC calibrated)``: the calibrated design, matched on another metric (the link
  work: the paper's alternative reading);
* ``prediction``: another design of the paper at that key;
* ``reference (not in the paper)``: a design the paper does not have (rigid, sea, pea).

Only the documents' numbers are read here: nothing is evaluated.
"""

from __future__ import annotations

from vsaopt.core.params import TABLE_III_ENERGY

ENERGY = "net_drive_work_J"


def role(design: str, calibration: dict | None, case: str) -> str:
    """The role of a design's W_in in a case (module docstring)."""
    cal = calibration or {}
    if cal and cal["design"] == design and cal.get("case", case) == case:
        metric = cal.get("metric", "objective")
        return (
            "calibrated" if metric in (ENERGY, "objective") else f"computed ({metric} calibrated)"
        )
    return "prediction" if design in TABLE_III_ENERGY else "reference (not in the paper)"


def rows(cases, docs: dict) -> list[dict]:
    """The table's rows: every case (its name) x design of its document (a successful NLP)."""
    out = []
    for c in cases:
        doc = docs[c.name]
        for design, d in doc["designs"].items():
            if not d["success"]:
                continue
            m = d["metrics"]
            w_in = m[ENERGY]
            paper = TABLE_III_ENERGY.get(design)
            row = {"case": c.name} if c.name else {}
            out.append(
                row
                | {
                    "design": design,
                    "W_in_J": w_in,
                    "paper_J": paper,
                    "relative_difference": None if paper is None else (w_in - paper) / paper,
                    "role": role(design, c.problem.calibration, getattr(c, "group", "")),
                    "W_out_J": m["link_work_J"],
                    "stored_at_end_J": w_in - m["link_work_J"],
                    "valid": d["valid"],
                }
            )
    return out


def write(cases, docs: dict, out_tmp) -> list[dict]:
    """table_iii.md and table_iii.csv into out_tmp; the rows."""
    from vsaopt.reports.tables import to_csv, to_markdown

    table = rows(cases, docs)
    text = (
        "# Table III beside the computed energies\n\n"
        "Written by `vsaopt solve` (vsaopt.paper.table_iii): W_in is each design's net drive "
        "work under the case's reading, paper_J the paper's Table III; `role` says which "
        "number was calibrated on the paper and which is a prediction. `valid` is False where "
        "a spring leaves its range (its energy is then not a device's).\n\n" + to_markdown(table)
    )
    (out_tmp / "table_iii.md").write_text(text)
    (out_tmp / "table_iii.csv").write_text(to_csv(table))
    return table
