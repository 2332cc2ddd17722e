"""The OCP equivalence set shared by tests that compare two builds of the same NLP
(vsaopt.ocp.structured, vsaopt.core.fast_sx): design x transcription x objective x stiffness
mode x drive form x losses, 128 combinations, and the fixed subsets the tests run.

The subsets are deterministic every-k-th slices of CASES (its order is that of
itertools.product, so a slice with k coprime to 2 and 4 walks through every factor):

- DERIVATIVE_CASES = CASES[0::3] and FAST_SX_CASES = CASES[1::3] (43 each, disjoint):
  each holds every combination of any three factors' values (every design with every
  transcription and every objective, every objective with every stiffness mode and drive
  form, ...), so a template or operator wrong for one kind of term in one kind of problem
  is still met; all 128 cases are the same code paths combined.
- SOLVED_CASES = CASES[4::7] (18): every pair of factors' values, for the Ipopt solves,
  which cost most of these tests' time.

tests/test_ocp_structured.py checks these coverage claims (``coverage``).
"""

from itertools import combinations, product

from vsaopt.ocp import ActuatorLosses, MotorLosses
from vsaopt.ocp.collocation import TRANSCRIPTIONS
from vsaopt.ocp.specs import OBJECTIVES

#: Every motor loss at once (viscous, Coulomb smoothed, copper).
LOSSY = ActuatorLosses(MotorLosses(viscous=0.5, coulomb=0.2, coulomb_eps=0.05, copper=1e-4))
CASES = list(
    product(
        ("antagonistic", "serial"),
        TRANSCRIPTIONS,
        OBJECTIVES,
        ("fixed", "free"),
        ("eliminated", "constraints"),
        (None, LOSSY),
    )
)
DERIVATIVE_CASES = CASES[0::3]
FAST_SX_CASES = CASES[1::3]
SOLVED_CASES = CASES[4::7]


def case_id(case, width: int = 5) -> str:
    return "-".join(str(v)[:width] for v in case)


def coverage(subset, t: int) -> float:
    """The share of all value combinations of any ``t`` factors (of CASES) that
    ``subset`` holds; 1.0: every one."""

    def combos(cases):
        keys = [tuple(str(v) for v in c) for c in cases]
        return {(idx, tuple(k[i] for i in idx)) for k in keys for idx in combinations(range(6), t)}

    return len(combos(subset)) / len(combos(CASES))
