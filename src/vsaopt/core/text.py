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
