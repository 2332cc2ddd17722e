"""Text that is safe to print (no control character of a file ever reaches the terminal), and
the one-line check of a small table's keys (``known_keys``)."""

from __future__ import annotations


def _escape(c: str) -> str:
    n = ord(c)
    if n <= 0xFF:
        return f"\\x{n:02x}"
    return f"\\u{n:04x}" if n <= 0xFFFF else f"\\U{n:08x}"


def printable(text: str) -> str:
    """``text`` with every character Python does not call printable (controls, DEL, C1,
    format characters such as bidi overrides and zero-width spaces, line separators,
    unassigned code points) written as an escape (``\\x1b``, ``\\u202e``): an escape
    sequence in a result file or a path cannot clear the screen, retitle the window or
    reorder what is shown. Newlines are kept."""
    if text.replace("\n", "").isprintable():
        return text
    return "".join(c if c == "\n" or c.isprintable() else _escape(c) for c in text)


def outside(value: float, lo: float, hi: float, digits: int = 4) -> str:
    """``value`` with the fewest significant digits (at least ``digits``) that show it
    outside [lo, hi]: a message never rounds the offending value into the range it states
    (100.00002 s is "100.00002", not "100")."""
    for d in range(digits, 18):
        text = f"{value:.{d}g}"
        if not lo <= float(text) <= hi:
            return text
    return repr(float(value))


def known_keys(spec, keys: tuple[str, ...], what: str, where: str) -> dict:
    """A small table of its own (a [[figure]], a sweep's report): a table whose every key is
    one of ``keys``; InputError naming the first other key (with the closest valid one)."""
    import difflib

    from vsaopt.core.errors import InputError

    if not isinstance(spec, dict):
        raise InputError(f"{where}: {what} must be a table ({', '.join(keys)})")
    for k in spec:
        if k not in keys:
            close = difflib.get_close_matches(str(k), list(keys), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise InputError(f"{where}: {what}.{k}: unknown key{hint} (expected {', '.join(keys)})")
    return spec
