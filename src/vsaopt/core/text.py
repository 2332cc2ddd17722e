"""Text that is safe to print: no control character of a file ever reaches the terminal."""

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
