"""Names and limits of the numerical methods that settings choose from, without loading
CasADi: the transcriptions (vsaopt.ocp.collocation) and Ipopt's iteration limit and check
tolerance (vsaopt.ocp.solve)."""

from __future__ import annotations

#: Each direct-collocation scheme by name, and whether it collocates at interval midpoints
#: (only then has a drive an acceleration inside an interval, which motor inertia needs).
TRANSCRIPTION_MIDPOINTS = {"trapezoidal": False, "hermite-simpson": True}
TRANSCRIPTIONS = tuple(TRANSCRIPTION_MIDPOINTS)

#: Ipopt's iteration limit unless a problem sets ocp.ipopt_max_iter.
IPOPT_MAX_ITER = 3000
#: Ipopt's tolerance for the checks of the closed form (baseline OCPs, re-evaluations).
CHECK_TOL = 1e-9
#: Most initial guesses of an optimal-stiffness OCP (vsaopt.studies.stiffness_starts.GUESSES).
MAX_STIFFNESS_STARTS = 5
