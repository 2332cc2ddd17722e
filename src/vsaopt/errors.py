"""Deprecated alias of vsaopt.core.errors (moved there; this alias goes in the next release).

``except vsaopt.errors.InputError`` keeps working, with a DeprecationWarning on import; the
classes are also ``vsaopt.InputError`` and so on.
"""

import warnings

from vsaopt.core.errors import (  # noqa: F401 (the alias's names)
    EXCERPT_MAX,
    InputError,
    SolverFailed,
    SweepInterrupted,
    VsaoptError,
    excerpt,
)

__all__ = ["VsaoptError", "InputError", "SolverFailed", "SweepInterrupted"]

warnings.warn(
    "vsaopt.errors is deprecated: import the exceptions from vsaopt (vsaopt.InputError, ...) "
    "or vsaopt.core.errors",
    DeprecationWarning,
    stacklevel=2,
)
