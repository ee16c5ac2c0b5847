"""numba's ``njit`` with an on-disk cache that cannot serve stale, planted or broken code.

*Stale code.* numba's cache checks only the timestamp of the file a function is defined in:
after an edit of a callee in another module (``dynamics.rhs`` called by ``core``'s kernels)
or of a global constant it froze at compile time, the caller's cached machine code -- the
old physics -- would be loaded and run without a word. Every compiled function of the
package is therefore cached in a folder named after the content hash of all of
``gyro_env``'s modules (:func:`cache_dir`): any edit of any of them compiles afresh, and an
unchanged package finds its code again.

*Planted code.* numba reads its cache index and entries with ``pickle``: whoever can write a
file into the cache folder can make the next import run code of theirs. The package's cache
folder is therefore private: created with mode 0700, and used only while it is a folder of
this user that nobody else can write to (nor swap: its parent is this user's and writable by
nobody else, or sticky like ``/tmp``), and nothing inside it is a link, another user's, or
writable by others. A folder that fails this -- shared, another user's, a
file, unwritable -- is not used: a warning says why, and the functions are compiled in a
private temporary folder for this process instead (slower to start, never unsafe). numba's
own fall-backs (``__pycache__`` beside the installed package, keyed by timestamps) are never
used.

*Broken entries.* A cache entry that cannot be read (a truncated or corrupted file) is
compiled afresh and rewritten, with a warning, instead of failing every run.

The folders live under ``NUMBA_CACHE_DIR`` when it is set (numba's own setting;
``scripts/test.sh`` points it at ``.numba_cache/``), else under the user's cache folder
(``$XDG_CACHE_HOME`` or ``~/.cache``, then ``monopile-cmg/numba``); older folders are never
used again and may be deleted. Only the package's own functions are affected.
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import os
import shutil
import stat
import tempfile
import threading
import warnings
from pathlib import Path

import numba
from numba.core import config
from numba.core.caching import (CompileResultCacheImpl, FunctionCache,
                                UserProvidedCacheLocator)

__all__ = ["njit", "cache_dir", "source_key", "active_cache_dir", "CacheWarning"]

_PACKAGE = Path(__file__).resolve().parents[1]       # gyro_env/
_LOCK = threading.Lock()


class CacheWarning(UserWarning):
    """The compiled-code cache could not be used as it is (the package still runs)."""


@functools.lru_cache(maxsize=None)
def source_key(package: Path = _PACKAGE) -> str:
    """16 hex digits of the SHA-256 over the paths and contents of the package's modules (its
    subpackages' too: the kernels live in ``engine/``, what they call in ``physics/`` and ``sea/``)."""
    h = hashlib.sha256()
    for f in sorted(package.rglob("*.py")):
        h.update(f.relative_to(package).as_posix().encode() + b"\0")
        h.update(hashlib.sha256(f.read_bytes()).digest())
    return h.hexdigest()[:16]


def cache_dir() -> Path:
    """Where the package's compiled functions are cached when that folder is fit for it
    (see the module's docstring; :func:`active_cache_dir` is the folder in use)."""
    base = os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = os.path.join(xdg, "monopile-cmg", "numba")
    return Path(base) / f"gyro_env-src-{source_key()}"


def _unfit(folder: Path, *, parent: bool = False) -> str | None:
    """Why ``folder`` may not hold the cache (None: it may)."""
    try:
        st = os.lstat(folder)
    except OSError as exc:
        return f"cannot be read ({exc.strerror})"
    if stat.S_ISLNK(st.st_mode):
        return "is a symbolic link"
    if not stat.S_ISDIR(st.st_mode):
        return "is not a folder"
    sticky = bool(st.st_mode & stat.S_ISVTX)
    if parent and sticky:
        return None                           # /tmp-like: others cannot swap our folder
    if st.st_uid != os.getuid():
        return f"belongs to another user (uid {st.st_uid})"
    if st.st_mode & 0o022:
        return "can be written by other users"
    return None


def _unfit_inside(folder: Path, limit: int = 10_000) -> str | None:
    """Why an entry inside the cache folder makes it unfit (a link, another user's, or
    writable by others: a file planted there, or a folder one could plant in), else None."""
    seen = 0
    for top, dirs, files in os.walk(folder, followlinks=False):
        for name in dirs + files:
            seen += 1
            if seen > limit:
                return f"holds more than {limit} entries"
            p = os.path.join(top, name)
            try:
                st = os.lstat(p)
            except OSError:
                continue
            if stat.S_ISLNK(st.st_mode):
                return f"holds a symbolic link ({p})"
            if st.st_uid != os.getuid():
                return f"holds an entry of another user ({p})"
            if st.st_mode & 0o022:
                return f"holds an entry others can write to ({p})"
    return None


def _prepare(folder: Path) -> str | None:
    """Create ``folder`` private (0700) if missing and check it; None when fit, else why not."""
    try:
        folder.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
        try:
            folder.mkdir(mode=0o700)
        except FileExistsError:
            pass
    except OSError as exc:
        return f"cannot be created ({exc.strerror or exc})"
    why = _unfit(folder)
    if why is None:
        up = _unfit(folder.parent, parent=True)
        why = None if up is None else f"lies in {folder.parent}, which {up}"
    if why is None:
        why = _unfit_inside(folder)
    if why is None and not os.access(folder, os.W_OK | os.X_OK):
        why = "is not writable"
    return why


@functools.lru_cache(maxsize=None)
def active_cache_dir() -> Path:
    """The folder the compiled functions are cached in for this process: :func:`cache_dir`
    when it is fit (private, this user's), else a private temporary folder (with a
    :class:`CacheWarning` naming why)."""
    wanted = cache_dir()
    why = _prepare(wanted)
    if why is None:
        return wanted
    tmp = Path(tempfile.mkdtemp(prefix="monopile-cmg-numba-"))      # 0700, this user's
    atexit.register(shutil.rmtree, tmp, ignore_errors=True)
    warnings.warn(f"the compiled-code cache {wanted} is not used: it {why}; compiling in "
                  f"the private temporary folder {tmp} instead (set NUMBA_CACHE_DIR to a "
                  "folder of your own)", CacheWarning, stacklevel=3)
    return tmp


class _PrivateLocator(UserProvidedCacheLocator):
    """Only the active private folder; never numba's other locations."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = os.path.join(str(active_cache_dir()),
                                        self.get_suitable_cache_subpath(py_file))

    @classmethod
    def from_function(cls, py_func, py_file):
        # the mix-in's: checks that the folder can be made and written
        return super(UserProvidedCacheLocator, cls).from_function(py_func, py_file)


class _PrivateImpl(CompileResultCacheImpl):
    _locator_classes = [_PrivateLocator]


class _PrivateCache(FunctionCache):
    """numba's function cache in the private folder; an unreadable entry is compiled again
    (and its index rewritten) instead of an error."""

    _impl_class = _PrivateImpl

    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception as exc:              # whatever a corrupt pickle raises
            warnings.warn(f"the compiled-code cache entry of {self._name} cannot be read "
                          f"({type(exc).__name__}); compiling it again", CacheWarning,
                          stacklevel=2)
            try:
                os.unlink(self._cache_file._index_path)
            except OSError:
                pass
            return None

    def save_overload(self, sig, data):
        try:
            super().save_overload(sig, data)
        except Exception as exc:
            warnings.warn(f"the compiled code of {self._name} could not be cached "
                          f"({type(exc).__name__}: {exc})", CacheWarning, stacklevel=2)


def njit(*args, **kwargs):
    """``numba.njit``; with ``cache=True`` the cache is the private :func:`active_cache_dir`."""
    if args and callable(args[0]):                # bare @njit
        return njit(**kwargs)(args[0])
    if not kwargs.pop("cache", False):
        return numba.njit(*args, **kwargs)

    def decorate(fn):
        dispatcher = numba.njit(*args, **kwargs)(fn)
        with _LOCK:
            saved = getattr(config, "CACHE_LOCATOR_CLASSES", None)   # a user's locator
            config.CACHE_LOCATOR_CLASSES = None                       # list: not for ours
            try:
                dispatcher._cache = _PrivateCache(fn)
            except RuntimeError as exc:               # no usable folder at all
                warnings.warn(f"compiled code of {fn.__name__} is not cached: {exc}",
                              CacheWarning, stacklevel=2)
            finally:
                config.CACHE_LOCATOR_CLASSES = saved
        return dispatcher

    return decorate
