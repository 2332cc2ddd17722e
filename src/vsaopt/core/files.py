"""Reading and writing files that a user (or anyone with write access) may have planted.

``read_regular`` reads at most a cap of bytes of a regular file (never a FIFO, a device or
a directory, which could block or never end), counting the bytes actually read rather than
trusting ``st_size``; with ``follow=False`` a symbolic link is refused too (inside an output
or sweep directory). ``write_file`` writes a new file beside the target and renames it over
the target, so that a symbolic link planted there is replaced, never written through.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import stat
from contextvars import ContextVar
from pathlib import Path

from vsaopt.core.errors import InputError

#: Bytes read per system call.
CHUNK = 1 << 20


def kind_of(mode: int) -> str:
    """What a file of ``mode`` is, in words (for a refusal)."""
    for test, name in (
        (stat.S_ISDIR, "a directory"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
        (stat.S_ISLNK, "a symbolic link"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def _refuse_link(path: Path, what: str) -> InputError:
    return InputError(
        f"{path}: {what} is a symbolic link; vsaopt does not follow links inside its "
        "directories (replace it by a regular file or remove it)"
    )


def check_regular(path: Path, what: str, *, follow: bool = True) -> os.stat_result:
    """The stat of ``path`` if it is a regular file (``follow=False``: not a symbolic link
    either); InputError (one line) otherwise. FileNotFoundError passes through."""
    st = os.stat(path) if follow else os.lstat(path)
    if stat.S_ISLNK(st.st_mode):
        raise _refuse_link(path, what)
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{path}: {what} is {kind_of(st.st_mode)}; expected a regular file")
    return st


def read_regular(path: str | Path, cap: int, what: str, *, follow: bool = True) -> bytes:
    """At most ``cap`` bytes of the regular file ``path``; InputError (one line) if it is
    missing, not a regular file (``follow=False``: or a symbolic link), unreadable or
    longer than ``cap`` bytes (counted as read: at most cap + 1 bytes are read)."""
    path = Path(path)
    flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
    if not follow:
        flags |= getattr(os, "O_NOFOLLOW", 0)
    try:
        st = check_regular(path, what, follow=follow)
        if st.st_size > cap:
            raise InputError(f"{path}: {what} of {st.st_size} bytes, more than {cap}")
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise InputError(f"{path}: {what} not found") from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise _refuse_link(path, what) from None
        raise InputError(f"{path}: cannot read {what} ({exc.__class__.__name__})") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):  # replaced between the check and the open
            raise InputError(f"{path}: {what} is {kind_of(mode)}; expected a regular file")
        chunks, n = [], 0
        while n <= cap:
            piece = os.read(fd, min(CHUNK, cap + 1 - n))
            if not piece:
                break
            chunks.append(piece)
            n += len(piece)
    except OSError as exc:
        raise InputError(f"{path}: cannot read {what} ({exc.__class__.__name__})") from None
    finally:
        os.close(fd)
    if n > cap:
        raise InputError(f"{path}: {what} of more than {cap} bytes; at most {cap} allowed")
    return b"".join(chunks)


def read_text(path: str | Path, cap: int, what: str, *, follow: bool = True) -> str:
    """``read_regular`` decoded as UTF-8 (InputError, one line, if it is not)."""
    data = read_regular(path, cap, what, follow=follow)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(f"{path}: cannot read {what} (not UTF-8 text)") from None


def open_append(path: str | Path, what: str) -> int:
    """A file descriptor appending to the regular file ``path`` (created if missing),
    never through a symbolic link; InputError (one line) for a link or a non-regular file."""
    path = Path(path)
    flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags | getattr(os, "O_NOFOLLOW", 0), 0o644)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise _refuse_link(path, what) from None
        if exc.errno in (errno.ENXIO, errno.EISDIR):  # a FIFO without reader, a directory
            raise InputError(f"{path}: {what} is not a regular file") from None
        raise
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise InputError(f"{path}: {what} is {kind_of(mode)}; expected a regular file")
    note_written(path)
    return fd


#: The directory of an output session and the names written into it (set by
#: vsaopt.reports.outdir.output_session; write_file and open_append note each file).
WRITTEN: ContextVar[tuple[Path, set[str]] | None] = ContextVar("vsaopt_written", default=None)


def note_written(path: str | Path) -> None:
    """Record ``path`` in the output session whose directory holds it (if any)."""
    rec = WRITTEN.get()
    if rec is not None:
        p = Path(path)
        if Path(os.path.realpath(p.parent)) == rec[0]:
            rec[1].add(p.name)


def write_file(path: str | Path, data: str | bytes) -> None:
    """Write ``data`` (str: UTF-8) to ``path`` as a new file renamed over it: a symbolic
    link at ``path`` is replaced by the file, never written through, and a reader sees the
    old content or the new one, never a part."""
    path = Path(path)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    fd = os.open(tmp, flags | getattr(os, "O_CLOEXEC", 0), 0o666)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
        os.replace(tmp, path)
        note_written(path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def remove_entry(path: str | Path) -> None:
    """Remove ``path`` if present: a file or a symbolic link itself (never its target), or a
    directory tree (its links removed, not followed)."""
    import shutil

    path = Path(path)
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    if stat.S_ISDIR(st.st_mode):
        shutil.rmtree(path)
    else:
        path.unlink()


#: Longest accepted path argument [bytes] and path component [bytes] (POSIX NAME_MAX).
PATH_ARG_MAX, NAME_MAX = 1024, 255


def check_path_arg(option: str, value: str | None) -> None:
    """Refuse an empty, over-long or NUL-containing path option before any work."""
    if value is None:
        return
    if not value.strip():
        raise InputError(f"{option}: expected a path, got an empty string")
    raw = os.fsencode(value)
    if b"\x00" in raw or len(raw) > PATH_ARG_MAX:
        raise InputError(
            f"{option}: expected a path of at most {PATH_ARG_MAX} bytes without NUL, got "
            f"{len(raw)} bytes"
        )
    longest = max(len(c) for c in raw.split(b"/"))
    if longest > NAME_MAX:
        raise InputError(
            f"{option}: a path component of {longest} bytes; at most {NAME_MAX} allowed"
        )
