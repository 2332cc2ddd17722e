"""The exception hierarchy; the CLI maps each to one line and an exit code."""


class VsaoptError(Exception):
    """Base class of every error vsaopt raises on purpose."""


class InputError(VsaoptError, ValueError):
    """Bad user input (problem file, CSV trajectory, CLI option): exit code 2."""


class SolverFailed(VsaoptError, RuntimeError):
    """The NLP solver did not report success: exit code 1."""


class SweepInterrupted(VsaoptError, RuntimeError):
    """A sweep stopped before its end (a worker died); finished points are kept: exit 1."""


#: The longest piece of user content an error message quotes.
EXCERPT_MAX = 24


def excerpt(value: object) -> str:
    """A short, sanitised rendering of user content for an error message.

    Numbers and booleans are shown (capped); short plain strings are quoted; anything long,
    multi-line, non-printable or secret-looking (``KEY=value``, long tokens) is described by
    its type and size only, so that an error never echoes a file's content.
    """
    import re

    if isinstance(value, bool | int | float):
        text = repr(value)
        return text if len(text) <= EXCERPT_MAX else f"a number of {len(text)} digits"
    if isinstance(value, str):
        plain = re.fullmatch(r"[A-Za-z0-9 _.,:/+\-\[\]()]*", value) is not None
        secret = "=" in value or re.search(r"[A-Za-z0-9_\-+/]{17,}", value) is not None
        if plain and not secret and len(value) <= EXCERPT_MAX:
            return repr(value)
        return f"a string of {len(value)} characters"
    if isinstance(value, list | tuple):
        return f"a list of {len(value)} item(s)"
    if isinstance(value, dict):
        return "a table"
    if value is None:
        return "nothing"
    return f"a {type(value).__name__}"
