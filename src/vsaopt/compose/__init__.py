"""The composed problem: task x design(s) x device x objective terms x decisions.

One problem file of the composed layout (a ``[task]`` table, ``[decisions]``, ``[[objective]]``)
is loaded and validated as a whole into a frozen ``ComposedProblem`` (vsaopt.compose.spec),
transcribed once (vsaopt.compose.transcribe), solved per design, re-evaluated independently
(vsaopt.compose.evaluate) and written by vsaopt.compose.report.
"""
