"""Output folders that never cost the user a file: written whole or not at all, and put in
place only where nothing of the user's is lost.

Every command with ``--out`` writes through :func:`output_dir`:

* the work goes into a hidden partial folder beside the target,
  ``.<name>.partial-<pid>-<random>``, which carries a manifest (:data:`MANIFEST`, a small JSON
  file naming the command, its arguments, the process, its owner and the package version);
* when the block completes, the manifest lists every file written, and the partial folder
  takes the target's place in one atomic step (``renameat2(RENAME_EXCHANGE)`` where the
  kernel has it) under a lock on the parent folder, so two runs into one target end with one
  complete output and no strays; the previous output is then removed;
* if the block fails or is interrupted, the partial folder is removed and the target is left
  as it was. A partial folder left by a run that was killed (SIGKILL leaves no chance to clean
  up) is removed by the next run of the same command into the same place -- only if its
  manifest proves it: written by this package, for this target (names are compared
  literally, never as patterns), by a process of this user that is gone. A training run asked
  to resume (``resume=True``) takes such a folder over instead, checkpoints and all.

What may be replaced, whatever ``overwrite`` says: a target that does not exist, an empty
folder, or a *complete* output of a ``monopile-cmg`` command that holds nothing but what its
manifest lists (a folder the user added a file to is the user's again). An output of another
command is replaced only with ``overwrite=True`` (``--overwrite``); a campaign's root (its
trained runs accumulate in it) never. Never a folder without a manifest (a home folder, a
repository), a regular file or a link, and never the working directory or a folder that
contains it. A refusal is an :class:`OutputError` (a ``ValueError``: one line and status 2
from the commands), raised before any work is done.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import fcntl
import json
import os
import re
import secrets
import shutil
import signal
import stat
import sys
import time
from pathlib import Path
from typing import Iterator

__all__ = ["MANIFEST", "MAX_OUTPUT_ENTRIES", "OutputError", "check_output_dir", "check_writable",
           "check_plain_name", "output_dir", "read_manifest", "write_manifest"]

MANIFEST = ".monopile-cmg.json"


class OutputError(ValueError):
    """An output location that may not be written (a user's error: status 2)."""


_PLAIN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


def check_plain_name(text: str) -> str:
    """A name for a folder: letters, digits, ``_ . -``; no path separators or ``..``."""
    if not isinstance(text, str) or not _PLAIN.match(text) or ".." in text:
        raise ValueError(f"{text!r} must be a plain name (letters, digits, '_', '.', '-'; "
                         "no '/' or '..')")
    return text


def _home() -> Path | None:
    try:
        return Path.home().resolve()
    except (RuntimeError, KeyError, OSError):
        return None


def read_manifest(folder: str | Path) -> dict | None:
    """The manifest of an output folder, or None where it has none (or not a readable one:
    a link, another kind of file, too large, not JSON)."""
    f = Path(folder) / MANIFEST
    try:
        st = f.lstat()
        if not stat.S_ISREG(st.st_mode) or st.st_size > 1 << 20:
            return None
        doc = json.loads(f.read_text())
    except (OSError, ValueError):
        return None
    return doc if isinstance(doc, dict) and isinstance(doc.get("command"), str) else None


def write_manifest(folder: str | Path, command: str, **fields) -> dict:
    """Mark ``folder`` as an output of ``monopile-cmg <command>`` (atomically)."""
    from gyro_env import __version__
    doc = {"command": command, "version": __version__, **fields}
    f = Path(folder) / MANIFEST
    tmp = f.with_name(f.name + ".tmp")
    tmp.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, f)
    return doc


def _is_empty_dir(p: Path) -> bool:
    with os.scandir(p) as it:
        return next(it, None) is None


#: entries looked at when proving that a folder holds only what its manifest lists
MAX_OUTPUT_ENTRIES = 100_000
#: commands whose folders collect work over many calls and are never replaced as a whole
NEVER_REPLACED = ("campaign",)


def _unlisted(folder: Path, files: list) -> list[str] | None:
    """The entries of ``folder`` that its manifest's ``files`` do not account for (their
    parent folders count as listed); ``None`` where the folder is too large to tell."""
    listed = {MANIFEST}
    if not isinstance(files, list):              # a string would be read letter by letter
        return None
    for f in files:
        if not isinstance(f, str):
            return None
        parts = Path(f).parts
        listed.update(str(Path(*parts[:k])) for k in range(1, len(parts) + 1))
    extra, seen = [], 0
    stack = [folder]
    while stack:
        d = stack.pop()
        try:
            it = os.scandir(d)
        except OSError:
            return None
        with it:
            for e in it:
                seen += 1
                if seen > MAX_OUTPUT_ENTRIES:
                    return None
                rel = str(Path(e.path).relative_to(folder))
                if rel not in listed:
                    extra.append(rel)
                elif e.is_dir(follow_symlinks=False):
                    stack.append(Path(e.path))
    return sorted(extra)


def check_output_dir(out: str | Path, *, overwrite: bool = False, flag: str = "--out",
                     command: str | None = None) -> Path:
    """Raise :class:`OutputError` unless ``out`` may be written by ``monopile-cmg
    <command>`` (see the module's rules); returns it as an absolute path (symbolic links in
    its parents resolved)."""
    if str(out).strip() == "":
        raise OutputError(f"{flag} is empty: name an output folder")
    p = Path(out).expanduser()
    target = p.parent.resolve() / p.name if p.name not in ("", ".", "..") else p.resolve()
    cwd = Path.cwd().resolve()
    if target == cwd or target in cwd.parents:
        raise OutputError(f"{flag} {out}: that is the working directory or a folder that "
                          "contains it; name a folder of its own")
    home = _home()
    if home is not None and (target == home or target in home.parents):
        raise OutputError(f"{flag} {out}: that is the home folder or a folder that contains "
                          "it; name a folder of its own")
    if target.is_symlink():
        raise OutputError(f"{flag} {out} is a symbolic link; name the folder itself")
    if target.exists() and not target.is_dir():
        raise OutputError(f"{flag} {out} exists and is not a folder; it is left as it is")
    if target.is_dir() and os.path.ismount(target):
        raise OutputError(f"{flag} {out} is a mount point: an output takes its folder's place "
                          "in one rename, which a mount point cannot; name a folder in it")
    check_writable(target.parent, flag, out)
    if not target.is_dir() or _is_empty_dir(target):
        return target
    m = read_manifest(target)
    if m is None:
        raise OutputError(f"{flag} {out} exists and is not an output of monopile-cmg (no "
                          f"{MANIFEST} in it): choose another folder (--overwrite replaces "
                          "only monopile-cmg outputs)")
    if m["command"] in NEVER_REPLACED:
        raise OutputError(f"{flag} {out} is the root of a training campaign (its runs are "
                          "in it): monopile-cmg never replaces it; choose another folder")
    if m.get("complete") is not True:
        raise OutputError(f"{flag} {out} is an unfinished monopile-cmg output; choose another "
                          "folder")
    extra = _unlisted(target, m.get("files") or [])
    if extra is None:
        raise OutputError(f"{flag} {out}: cannot tell that it holds only a monopile-cmg "
                          "output (too many entries, or unreadable); choose another folder")
    if extra:
        shown = ", ".join(extra[:3]) + (f" and {len(extra) - 3} more" if len(extra) > 3 else "")
        raise OutputError(f"{flag} {out} holds files monopile-cmg did not write ({shown}): "
                          "choose another folder, or move them away first")
    if command is not None and m["command"] != command and not overwrite:
        raise OutputError(f"{flag} {out} is an output of 'monopile-cmg {m['command']}', not of "
                          f"'{command}': pass --overwrite to replace it")
    return target


def check_writable(folder: str | Path, flag: str, shown=None) -> Path:
    """Refuse (:class:`OutputError`, before any work) a location whose nearest existing folder
    cannot be written: ``folder`` itself or, if it does not exist yet, its first existing
    parent (where it would be created)."""
    p = Path(folder)
    while not p.exists() and p != p.parent:
        p = p.parent
    if not p.is_dir() or not os.access(p, os.W_OK | os.X_OK):
        raise OutputError(f"{flag} {shown if shown is not None else folder}: cannot write the "
                          f"output folder there ({p} is not a writable folder; checked before "
                          "any work)")
    return p


# ---------------------------------------------------------------- processes

def _start_ticks(pid: int) -> int | None:
    """The process' start time (clock ticks since boot), where /proc tells it."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        return int(stat.rsplit(")", 1)[1].split()[19])
    except (OSError, ValueError, IndexError):
        return None


def _alive(pid: object, start: object) -> bool:
    """Whether the process that wrote a manifest (``pid``, started at ``start``) still runs."""
    if not isinstance(pid, int) or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    now = _start_ticks(pid)
    return now is None or start is None or now == start      # a reused pid is not the writer

def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _ours(path: Path) -> bool:
    """Owned by this user and writable by nobody else (a folder whose contents we may trust
    or remove)."""
    try:
        st = path.lstat()
    except OSError:
        return False
    return st.st_uid == os.getuid() and not st.st_mode & 0o022


def _leftovers(parent: Path, name: str) -> list[Path]:
    """The folders beside ``parent/name`` that a run into it may have left: their names
    start with ``.<name>.partial-`` or ``.<name>.old-``, compared literally."""
    prefixes = (f".{name}.partial-", f".{name}.old-")
    try:
        with os.scandir(parent) as it:
            found = [Path(e.path) for e in it if e.name.startswith(prefixes)
                     and e.is_dir(follow_symlinks=False)]
    except OSError:
        return []
    return sorted(found)


def _dead_run(p: Path, name: str) -> dict | None:
    """The manifest of ``p`` if it proves that this package made ``p`` for the target
    ``name`` in a run of this user that has ended; else None."""
    m = read_manifest(p)
    if m is None or not _ours(p) or not _ours(p / MANIFEST) or m.get("uid") != os.getuid() \
            or m.get("target") != name:
        return None
    if _alive(m.get("pid"), m.get("start_ticks")):
        return None
    return m


def _clean_stale(parent: Path, name: str, command: str, keep: Path | None = None) -> None:
    """Remove partial (and replaced) folders left beside ``parent/name`` by runs of the same
    command that have ended (their manifests say so); report, and leave, those of other
    commands; never touch a folder without such a manifest (nor ``keep``)."""
    for p in _leftovers(parent, name):
        m = None if p == keep else _dead_run(p, name)
        if m is None:
            continue
        if m.get("command") != command:
            print(f"note: {p} was left by a killed 'monopile-cmg {m.get('command')}' run; "
                  "remove it when you no longer need it", file=sys.stderr)
            continue
        shutil.rmtree(p, ignore_errors=True)
        print(f"note: removed {p}, left by a killed run", file=sys.stderr)


def _resumable(parent: Path, name: str, command: str, identity: list[str]) -> Path | None:
    """The newest partial folder of an ended run of the same command with the same
    identity (its arguments, or what the command says identifies them) into the same
    target (a run to continue), or None."""
    best = None
    for p in _leftovers(parent, name):
        if not p.name.startswith(f".{name}.partial-"):
            continue
        m = _dead_run(p, name)
        if m is None or m.get("command") != command or m.get("complete") is not False \
                or m.get("identity", m.get("argv")) != identity:
            continue
        try:
            t = p.stat().st_mtime
        except OSError:
            continue
        if best is None or t > best[0]:
            best = (t, p)
    return None if best is None else best[1]


# ---------------------------------------------------------------- the swap

_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _libc():
    try:
        lib = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        return lib if hasattr(lib, "renameat2") else None
    except OSError:
        return None


_LIBC = _libc() if sys.platform.startswith("linux") else None


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically; False where the system cannot (then nothing happened)."""
    if _LIBC is None:
        return False
    rc = _LIBC.renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    if rc == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


@contextlib.contextmanager
def _locked(folder: Path) -> Iterator[None]:
    """An exclusive lock on ``folder`` (held by an open descriptor: freed if the holder dies);
    SIGINT/SIGTERM wait until it is released, so the swap is never cut in half."""
    fd = os.open(folder, os.O_RDONLY)
    blocked = {signal.SIGINT, signal.SIGTERM}
    old = signal.pthread_sigmask(signal.SIG_BLOCK, blocked)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _put_in_place(tmp: Path, target: Path, overwrite: bool, command: str) -> None:
    with _locked(target.parent):
        if target.is_symlink() or target.exists():
            check_output_dir(target, overwrite=overwrite, command=command)   # it may have
            # appeared, or been changed, meanwhile
            try:
                swapped = _exchange(tmp, target)
            except OSError as exc:
                raise OutputError(f"cannot put the output in place as {target}: "
                                  f"{exc.strerror}") from None
            if swapped:
                shutil.rmtree(tmp, ignore_errors=True)         # tmp now holds the old output
                return
            old = target.with_name(f".{target.name}.old-{os.getpid()}-{secrets.token_hex(4)}")
            try:
                os.rename(target, old)
            except OSError as exc:
                raise OutputError(f"cannot put the output in place as {target}: "
                                  f"{exc.strerror}") from None
            os.rename(tmp, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(tmp, target)


@contextlib.contextmanager
def output_dir(out: str | Path, command: str, *, overwrite: bool = False,
               argv: list[str] | None = None, resume: bool = False,
               identity: list[str] | None = None) -> Iterator[Path]:
    """A fresh partial folder for ``monopile-cmg <command>``'s output, put in place as ``out``
    when the block completes (see the module's rules); removed, and ``out`` left as it was,
    if the block fails or is interrupted (a ``resume`` run that is interrupted keeps it, for
    the same command to continue). Refusals (:class:`OutputError`) and an unwritable
    location (``PermissionError``) come before the block runs. ``resume``: continue in the
    partial folder of an ended run with the same command and arguments, if there is one (its
    files are there; the manifest's ``resumed`` counts the takeovers); ``identity``: what
    makes two runs the same for that, where the arguments alone would not (a file named by
    its content instead of its path: the same run from another checkout); default
    ``argv``."""
    target = check_output_dir(out, overwrite=overwrite, command=command)
    parent = target.parent
    argv = list(sys.argv[1:] if argv is None else argv)
    identity = list(argv if identity is None else identity)
    resumed = 0
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = parent / f".{target.name}.partial-{os.getpid()}-{secrets.token_hex(4)}"
        earlier = _resumable(parent, target.name, command, identity) if resume else None
        if earlier is not None:
            resumed = int((read_manifest(earlier) or {}).get("resumed", 0)) + 1
            os.rename(earlier, tmp)
            print(f"note: continuing the run left in {earlier}", file=sys.stderr)
        _clean_stale(parent, target.name, command, keep=tmp)
        if earlier is None:
            tmp.mkdir(mode=0o700)          # private while in progress (resume trusts it)
    except OSError as exc:
        raise PermissionError(f"cannot write the output folder {out}: "
                              f"{exc.strerror or exc}") from None
    try:
        fields = {"argv": argv, "identity": identity, "pid": os.getpid(), "start_ticks": _start_ticks(os.getpid()),
                  "uid": os.getuid(), "target": target.name, "resumed": resumed,
                  "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        write_manifest(tmp, command, complete=False, **fields)
        yield tmp
        files = sorted(str(f.relative_to(tmp)) for f in tmp.rglob("*")
                       if f.is_file() and f.name != MANIFEST)
        write_manifest(tmp, command, complete=True, files=files,
                       finished=time.strftime("%Y-%m-%dT%H:%M:%S%z"), **fields)
        tmp.chmod(0o777 & ~_umask())       # the finished output: as any folder the user makes
        _put_in_place(tmp, target, overwrite, command)
    except BaseException as exc:
        if resume and isinstance(exc, KeyboardInterrupt) and tmp.is_dir():
            # an interrupted resumable run (Ctrl-C, SIGTERM: a session's end) keeps its
            # partial folder, checkpoints and all: the same command continues it
            print(f"note: the interrupted run is kept in {tmp}; the same command continues "
                  "it", file=sys.stderr)
        else:
            shutil.rmtree(tmp, ignore_errors=True)
        raise
