"""Reading the files a user hands the package, with bounds, and errors that name the file and
what is wrong with it -- never its contents.

Every input file (JSON results and caches, agent files, campaign and hyperparameter YAML,
CSV tables) is read through these functions:

* it must be a regular file (a FIFO, a device or a folder is refused before it is opened for
  reading, so nothing blocks forever) of at most ``max_bytes`` (:data:`MAX_INPUT_BYTES` by
  default), read in one bounded call;
* its text must be UTF-8;
* JSON: standard JSON only (``NaN``/``Infinity`` are refused), at most :data:`MAX_DEPTH`
  levels deep (checked without recursion);
* YAML: the safe loader, at most :data:`MAX_DEPTH` levels deep and at most
  :data:`MAX_YAML_NODES` nodes *with aliases expanded* (a "billion laughs" file is refused
  before anything is built from it).

A refusal is an :class:`InputFileError` (a ``ValueError``; the commands print its one line and
exit with status 2) that starts with the file's path and says what is wrong; the message
quotes at most a short, cut, ``repr`` of a value (:func:`show`), never lines of the file.
"""

from __future__ import annotations

import json
import math
import os
import re
import reprlib
import stat
from pathlib import Path

__all__ = ["InputFileError", "MAX_INPUT_BYTES", "MAX_DEPTH", "MAX_YAML_NODES", "MAX_LABEL",
           "read_bytes", "read_text", "read_json", "read_yaml", "check_depth", "show",
           "regular_file", "check_label", "md_text"]

MAX_INPUT_BYTES = 64 << 20          #: the largest input file read (results, caches, tables)
MAX_DEPTH = 32                      #: nesting of JSON/YAML objects and lists
MAX_YAML_NODES = 100_000            #: YAML nodes, aliases expanded

_repr = reprlib.Repr()
_repr.maxstring = _repr.maxother = 40
_repr.maxlist = _repr.maxdict = 4
_repr.maxlevel = 2


MAX_LABEL = 80                      #: characters of a name read from a file (reports show it)
_LABEL = re.compile(r"^[A-Za-z0-9][A-Za-z0-9 _.,:;=()+/%'-]*$")
_MD_SPECIAL = re.compile(r"([\\`*_{}\[\]<>()#+!|~])")


def check_label(text, label: str) -> str:
    """A name read from an input (a controller, an agent, a task) that reports will show:
    at most :data:`MAX_LABEL` characters of letters, digits, spaces and ``_ . , : ; = ( ) +
    / % ' -`` (no markdown or HTML), else :class:`InputFileError` naming ``label``."""
    if not isinstance(text, str) or not text or len(text) > MAX_LABEL \
            or not _LABEL.match(text):
        raise InputFileError(f"{label}: the name {show(text)} must be 1-{MAX_LABEL} letters, "
                             "digits, spaces or _.,:;=()+/%'- (no markup)")
    return text


def md_text(text: str, max_len: int = 300) -> str:
    """Free text from an input as plain markdown: cut to ``max_len`` characters, one line,
    markdown's and HTML's special characters escaped."""
    one = " ".join(str(text).split())
    if len(one) > max_len:
        one = one[:max_len - 3] + "..."
    return _MD_SPECIAL.sub(r"\\\1", one)


def md_code(text, max_len: int = 600) -> str:
    """Text from an input (a command line, a file name) as one markdown code span: one line,
    cut to ``max_len`` characters, fenced by more backticks than it holds in a row, so that
    nothing in it ends the span or renders as markdown or HTML."""
    one = " ".join(str(text).split())
    if len(one) > max_len:
        one = one[:max_len - 3] + "..."
    run = max((len(m) for m in re.findall(r"`+", one)), default=0)
    fence = "`" * (run + 1)
    pad = " " if run or not one else ""
    return f"{fence}{pad}{one}{pad}{fence}"


def show(value) -> str:
    """A short, cut ``repr`` of ``value`` for a message (at most about 60 characters)."""
    return _repr.repr(value)


class InputFileError(ValueError):
    """A file that cannot be used as the input it was given as (a user's error)."""


def regular_file(path: str | Path, what: str = "") -> Path:
    """``path`` if it is a regular file (links followed), else :class:`InputFileError`."""
    p = Path(path)
    label = f"{what} {p}" if what else str(p)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise InputFileError(f"{label}: no such file") from None
    except OSError as exc:
        raise InputFileError(f"{label}: cannot be read ({exc.strerror})") from None
    if not stat.S_ISREG(st.st_mode):
        kind = "a folder" if stat.S_ISDIR(st.st_mode) else \
            "a pipe" if stat.S_ISFIFO(st.st_mode) else "not a regular file"
        raise InputFileError(f"{label}: is {kind}; give a regular file")
    return p


def read_bytes(path: str | Path, what: str = "", *, max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of a regular file of at most ``max_bytes``."""
    p = regular_file(path, what)
    label = f"{what} {p}" if what else str(p)
    try:
        # O_NONBLOCK: a file swapped for a FIFO after the check still cannot block the open
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as exc:
        raise InputFileError(f"{label}: cannot be read ({exc.strerror})") from None
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
            raise InputFileError(f"{label}: is not a regular file")
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise InputFileError(f"{label}: larger than the {_size(max_bytes)} limit of this input")
    return data


def _size(n: int) -> str:
    return f"{n >> 20} MiB" if n >= 1 << 20 else f"{n >> 10} KiB"


def read_text(path: str | Path, what: str = "", *, max_bytes: int = MAX_INPUT_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``max_bytes``."""
    data = read_bytes(path, what, max_bytes=max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        label = f"{what} {path}" if what else str(path)
        raise InputFileError(f"{label}: not UTF-8 text (byte {exc.start})") from None


def check_depth(doc, label: str, max_depth: int = MAX_DEPTH) -> None:
    """Refuse lists/objects nested deeper than ``max_depth`` (iterative: no recursion)."""
    stack = [(doc, 1)]
    while stack:
        v, level = stack.pop()
        if isinstance(v, (dict, list, tuple)):
            if level > max_depth:
                raise InputFileError(f"{label}: nested deeper than {max_depth} levels")
            stack += [(x, level + 1) for x in (v.values() if isinstance(v, dict) else v)]


def _no_constant(name: str):
    raise ValueError(f"{name} is not a JSON number")


def _finite_float(text: str) -> float:
    v = float(text)
    if not math.isfinite(v):                   # 1e400 reads as inf
        raise ValueError("a number beyond the range of a double")
    return v


def read_json(path: str | Path, what: str = "", *, max_bytes: int = MAX_INPUT_BYTES,
              max_depth: int = MAX_DEPTH, data: bytes | None = None,
              allow_nan: bool = False):
    """The JSON document in a regular file (or ``data`` read from it), bounded as the module
    says; ``NaN`` and ``Infinity`` are refused unless ``allow_nan`` (for a schema that
    checks each field and names the one that holds them)."""
    label = f"{what} {path}" if what else str(path)
    if data is None:
        data = read_bytes(path, what, max_bytes=max_bytes)
    elif len(data) > max_bytes:
        raise InputFileError(f"{label}: larger than the {_size(max_bytes)} limit of this input")
    try:
        text = data.decode("utf-8") if isinstance(data, bytes) else data
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{label}: not valid JSON (not UTF-8 text at byte "
                             f"{exc.start})") from None
    try:
        doc = json.loads(text, parse_constant=None if allow_nan else _no_constant,
                         parse_float=float if allow_nan else _finite_float)
    except RecursionError:
        raise InputFileError(f"{label}: nested deeper than {max_depth} levels") from None
    except json.JSONDecodeError as exc:
        raise InputFileError(f"{label}: not valid JSON ({exc.msg} at line {exc.lineno}, "
                             f"column {exc.colno})") from None
    except ValueError as exc:
        raise InputFileError(f"{label}: not valid JSON ({exc})") from None
    check_depth(doc, label, max_depth)
    return doc


def read_yaml(path: str | Path, what: str = "", *, loader=None,
              max_bytes: int = 1 << 20, max_depth: int = MAX_DEPTH,
              max_nodes: int = MAX_YAML_NODES):
    """The YAML document in a regular file, with the safe loader (or ``loader``, a subclass
    of it), bounded as the module says."""
    from gyro_env._util.optional import require
    yaml = require("yaml", "reading a config file")
    label = f"{what} {path}" if what else str(path)
    text = read_text(path, what, max_bytes=max_bytes)
    cls = loader or yaml.SafeLoader
    ld = cls(text)
    try:
        try:
            node = ld.get_single_node()
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
            problem = getattr(exc, "problem", None) or type(exc).__name__
            raise InputFileError(f"{label}: not valid YAML ({problem}{where})") from None
        except RecursionError:
            raise InputFileError(f"{label}: nested deeper than {max_depth} levels") from None
        if node is None:
            return None
        _check_nodes(node, label, max_depth, max_nodes)
        try:
            return ld.construct_document(node)
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f" at line {mark.line + 1}" if mark else ""
            problem = getattr(exc, "problem", None) or type(exc).__name__
            raise InputFileError(f"{label}: refused YAML ({problem}{where})") from None
        except (ValueError, OverflowError, TypeError) as exc:    # e.g. a 10^5-digit number
            raise InputFileError(f"{label}: a value YAML cannot build "
                                 f"({type(exc).__name__})") from None
    finally:
        ld.dispose()


def _check_nodes(root, label: str, max_depth: int, max_nodes: int) -> None:
    """Depth and the node count with aliases expanded (a post-order walk memoized per node, so
    a bomb is counted in linear time without being expanded; a recursive alias runs into the
    depth limit)."""
    memo: dict[int, int] = {}
    stack = [(root, 1, False)]
    while stack:
        node, level, ready = stack.pop()
        if id(node) in memo:
            continue
        if level > max_depth:
            raise InputFileError(f"{label}: nested deeper than {max_depth} levels")
        kids = _children(node)
        if not ready:
            stack.append((node, level, True))
            stack += [(c, level + 1, False) for c in kids if id(c) not in memo]
            continue
        total = 1 + sum(memo[id(c)] for c in kids)
        if total > max_nodes:
            raise InputFileError(f"{label}: more than {max_nodes} values once its aliases are "
                                 "expanded")
        memo[id(node)] = total


def _children(node) -> list:
    v = node.value
    if isinstance(v, list):
        out = []
        for x in v:
            out += list(x) if isinstance(x, tuple) else [x]
        return out
    return []
