"""The OCP equivalence set shared by tests that compare two builds of the same NLP
(vsaopt.ocp.structured, vsaopt.core.fast_sx): design x transcription x objective x stiffness
mode x drive form x losses, 128 combinations."""

from itertools import product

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
