"""The exception hierarchy; the CLI maps each to one line and an exit code."""


class VsaoptError(Exception):
    """Base class of every error vsaopt raises on purpose."""


class InputError(VsaoptError, ValueError):
    """Bad user input (problem file, CSV trajectory, CLI option): exit code 2."""


class SolverFailed(VsaoptError, RuntimeError):
    """The NLP solver did not report success: exit code 1."""


class SweepInterrupted(VsaoptError, RuntimeError):
    """A sweep stopped before its end (a worker died); finished points are kept: exit 1."""
