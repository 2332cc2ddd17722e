"""Output directories: checked before any work, written atomically, never a surprise.

``check_out_dir`` refuses, before a solve, a directory that cannot be made or written (the
user's path in the message). ``write_atomically`` writes a directory's new files beside it
and swaps them in whole. ``output_session`` groups one run's writes into a directory (a
problem's files, then its histories): the files an earlier run listed in the directory's
manifest (``.vsaopt-files``, git-ignored) that this run did not write are removed, so a
directory holds one run's files and whatever else the user keeps there; an input of the
run (its trajectory CSV, its problem file) is never replaced.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import shutil
import stat
import tempfile
from collections.abc import Callable, Iterator
from contextvars import ContextVar
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vsaopt.core.errors import InputError
from vsaopt.core.files import WRITTEN

#: The list of the files the last run wrote into a directory, one name a line.
MANIFEST = ".vsaopt-files"
#: Most names a manifest may list (a longer one is not vsaopt's: ignored).
MANIFEST_MAX = 10000


def _probe(directory: Path, p: Path, option: str) -> None:
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".vsaopt-probe-", dir=directory))
    except OSError as exc:
        reason = exc.strerror or exc.__class__.__name__
        raise InputError(
            f"{option} {p}: cannot create a directory in {directory} ({reason})"
        ) from None


def check_out_dir(out_dir: Path, option: str = "--out") -> None:
    """Refuse, before any work, an output directory that cannot be made or written: an
    existing non-directory, a nearest existing ancestor in which no directory can be
    created, or an existing directory in which no file can be created (each probed with a
    temporary directory, removed at once)."""
    p = Path(out_dir)
    if p.exists() and not p.is_dir():
        raise InputError(f"{option} {p}: exists and is not a directory")
    anc = p if p.exists() else next(a for a in p.absolute().parents if a.exists())
    if not anc.is_dir():
        raise InputError(f"{option} {p}: {anc} is not a directory")
    _probe(anc, p, option)


#: Temporary directories of write_atomically still in use (removed by remove_temporaries).
_LIVE: set[Path] = set()


def remove_temporaries() -> None:
    """Remove every temporary directory write_atomically still holds (the CLI's SIGTERM /
    SIGINT handler calls this before it exits: a kill leaves no ``.vsaopt-*`` behind)."""
    for tmp in list(_LIVE):
        shutil.rmtree(tmp, ignore_errors=True)
        _LIVE.discard(tmp)


def _exchange(a: Path, b: Path) -> bool:
    """Atomically exchange two directories (Linux renameat2 RENAME_EXCHANGE); False where
    it is not available (the caller falls back)."""
    import ctypes
    import sys

    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))


#: Most entries of an existing output directory carried into its new version; a larger
#: directory (say, --out $HOME) is written file by file instead.
CARRY_MAX = 10000


def _carry(old: Path, new: Path, names: set[str]) -> bool:
    """Hard-link (or copy) into ``new`` every entry of ``old`` the writer did not make
    (``names``), so that what a user keeps beside vsaopt's outputs survives the swap;
    symbolic links are copied as links (never followed). False (the caller falls back to
    moving files one by one) for a tree of more than CARRY_MAX entries or holding a FIFO,
    a device or a socket."""
    kept = [e for e in sorted(old.iterdir()) if e.name not in names]
    count = 0
    for entry in kept:
        if entry.is_dir() and not entry.is_symlink():
            for _, dirs, files in os.walk(entry):
                count += len(dirs) + len(files)
        count += 1
        if count > CARRY_MAX:
            return False
    for entry in kept:
        target = new / entry.name
        if entry.is_symlink():
            os.symlink(os.readlink(entry), target)
        elif entry.is_dir():
            shutil.copytree(entry, target, symlinks=True, copy_function=_link_or_copy)
        else:
            _link_or_copy(entry, target)
    return True


def _link_or_copy(src, dst) -> None:
    src, dst = Path(src), Path(dst)
    if src.is_symlink() or not src.is_file():  # a FIFO, a device: never opened
        raise OSError(errno.EPERM, "not a regular file", str(src))
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def _new_dir_in(parent: Path) -> Path:
    """A new, empty directory ``.vsaopt-XXXXXXXX`` in ``parent`` (mode as by mkdir)."""
    while True:
        tmp = parent / f".vsaopt-{secrets.token_hex(4)}"
        try:
            os.mkdir(tmp)
            return tmp
        except FileExistsError:
            continue


def _writable(directory: Path) -> bool:
    return os.access(directory, os.W_OK | os.X_OK)


# --- one run's writes ------------------------------------------------------------------


@dataclass
class _Session:
    """What one run wrote into a directory, and the inputs it must not replace."""

    out: Path
    protect: tuple[Path, ...] = ()
    names: set[str] = field(default_factory=set)


_SESSION: ContextVar[_Session | None] = ContextVar("vsaopt_output_session", default=None)


def _resolved(p: Path) -> Path:
    return Path(os.path.realpath(p))


def read_manifest(out_dir: Path) -> set[str]:
    """The names the last run listed in out_dir (plain names only; none if unreadable)."""
    try:
        text = (Path(out_dir) / MANIFEST).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return set()
    names = [n for n in text.splitlines() if n]
    if len(names) > MANIFEST_MAX:
        return set()
    return {n for n in names if n not in (".", "..", MANIFEST) and "/" not in n and "\0" not in n}


def _remove_stale(out_dir: Path, stale: set[str]) -> None:
    for name in sorted(stale):
        p = out_dir / name
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p, ignore_errors=True)
        else:
            with contextlib.suppress(FileNotFoundError):
                p.unlink()


def _write_manifest(out_dir: Path, names: set[str]) -> None:
    tmp = out_dir / f"{MANIFEST}.{secrets.token_hex(4)}"
    tmp.write_text("".join(f"{n}\n" for n in sorted(names)), encoding="utf-8")
    os.replace(tmp, out_dir / MANIFEST)


@contextlib.contextmanager
def output_session(out_dir: Path, protect: tuple[Path, ...] = ()) -> Iterator[set[str]]:
    """Group one run's writes into ``out_dir`` (each write_atomically call inside, and
    each file vsaopt.core.files writes in it directly, as a sweep's tables): on
    success, the files an earlier run listed that this one did not write are removed and
    the manifest lists this run's files; ``protect`` the run's input files, which no write
    may replace (InputError naming the file)."""
    out = Path(os.path.abspath(out_dir))
    session = _Session(out, tuple(_resolved(Path(p)) for p in protect))
    token = _SESSION.set(session)
    noted = WRITTEN.set((_resolved(out), session.names))  # files written in place too
    try:
        yield session.names
    finally:
        WRITTEN.reset(noted)
        _SESSION.reset(token)
    if not session.names or not out.is_dir():
        return
    old = read_manifest(out)
    _remove_stale(out, old - session.names)
    _write_manifest(out, session.names)


def _check_inputs(out_dir: Path, names: set[str], session: _Session | None) -> None:
    if session is None or not session.protect:
        return
    for name in sorted(names):
        target = out_dir / name
        if os.path.lexists(target) and _resolved(target) in session.protect:
            raise InputError(
                f"{target}: an input of this run, never replaced by its output {name} "
                "(give another --out, or move the input)"
            )


def _user_path(exc: OSError, tmp: Path, out_dir: Path) -> OSError:
    """An OSError about a temporary file, re-addressed to the user's output path."""
    name = exc.filename
    if isinstance(name, str) and name.startswith(str(tmp)):
        rel = os.path.relpath(name, tmp)
        exc.filename = str(out_dir if rel == "." else out_dir / rel)
    return exc


def write_atomically(out_dir: Path, writer: Callable[[Path], Any]) -> None:
    """Run writer(tmp_dir) in a new directory beside out_dir, then swap it in whole: a kill
    leaves out_dir as it was or as written, never a mix, and no temporary directory once
    the CLI's signal handler has run (remove_temporaries). Entries of an existing out_dir
    the writer does not make are kept (hard-linked into the new directory first). Where the
    directories cannot be exchanged atomically (not Linux, a mount point, the working
    directory or one above it, a large tree, a parent that cannot be written) the new files
    are moved in one by one. Inside output_session: the names are recorded, and an input
    of the run is never replaced (InputError, before anything is moved)."""
    out_dir = Path(os.path.abspath(out_dir))
    if out_dir.is_symlink() and out_dir.is_dir():  # the user's link to a directory: write there
        out_dir = Path(os.path.realpath(out_dir))
    session = _SESSION.get()
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    beside = _writable(out_dir.parent) or not out_dir.is_dir()
    tmp = _new_dir_in(out_dir.parent if beside else out_dir)
    _LIVE.add(tmp)
    try:
        try:
            writer(tmp)
        except OSError as exc:
            raise _user_path(exc, tmp, out_dir) from None
        names = {f.name for f in tmp.iterdir()}
        _check_inputs(out_dir, names, session)
        if session is not None and _resolved(out_dir) == _resolved(session.out):
            session.names |= names
        if not os.path.lexists(out_dir):
            os.rename(tmp, out_dir)  # nothing there: renaming the new directory is the swap
            return
        cwd = Path.cwd()
        swapped = False
        if beside and out_dir.is_dir() and out_dir != cwd and out_dir not in cwd.parents:
            try:
                swapped = _carry(out_dir, tmp, names) and _exchange(tmp, out_dir)
            except OSError:
                swapped = False
        if swapped:  # tmp now holds the old directory, removed below; keep its mode
            os.chmod(out_dir, stat.S_IMODE(os.stat(tmp).st_mode))
            return
        out_dir.mkdir(parents=True, exist_ok=True)
        for name in sorted(names):  # the fallback: file by file (a link there is replaced)
            os.replace(tmp / name, out_dir / name)
    finally:
        _LIVE.discard(tmp)
        shutil.rmtree(tmp, ignore_errors=True)
