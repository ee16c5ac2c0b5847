"""``monopile-cmg``: the package's command line, one command with subcommands.

    monopile-cmg evaluate --agent ppo_thesis_cmg --bound     # baselines vs agents (+ bound)
    monopile-cmg train --algo ppo --name my_run               # PPO / SAC from the shipped YAMLs
    monopile-cmg campaign --campaign benchmark                # configurations x training seeds
    monopile-cmg fair-benchmark --campaign-root results/campaign  # learned vs classical, tasks
    monopile-cmg workability --sizing                         # workable Hs, CMG sizing
    monopile-cmg reproduce-thesis                             # the thesis' chapter-4 sweep
    monopile-cmg analyze                                      # the thesis' linear analysis
    monopile-cmg agent-analysis ppo_thesis_cmg                # what an agent does differently
    monopile-cmg env-figures                                  # the environment's figures
    monopile-cmg study3d                                      # the 3-D CMG configurations
    monopile-cmg benchmark                                    # speed
    monopile-cmg agents                                       # the shipped agents

Errors in the arguments or inputs print one line and exit with status 2; ``--debug`` (before
or after the subcommand) or ``MONOPILE_CMG_DEBUG=1`` shows the traceback instead. SIGTERM
is handled like Ctrl-C: worker processes are stopped and no half-written output folder is
left in place.

This module also holds what the commands share: :func:`run` (the error handling),
:func:`atomic_output_dir` (outputs appear complete or not at all) and argparse types that
reject bad numbers at parse time.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import math
import os
import re
import shutil
import signal
import sys
import tempfile
from pathlib import Path
from typing import Callable, Iterator

__all__ = ["main", "run", "atomic_output_dir", "positive_float", "positive_int",
           "finite_float", "nonnegative_float", "nonnegative_int", "plain_name", "COMMANDS"]

# subcommand -> (module with main(argv), one-line description)
COMMANDS = {
    "evaluate": ("gyro_env.scripts.evaluate",
                 "baselines and agents on shared held-out wave seeds; report, JSON, plots"),
    "train": ("gyro_env.scripts.train", "train a PPO / SAC gimbal controller (SB3)"),
    "campaign": ("gyro_env.scripts.campaign",
                 "train configurations x seeds (local processes or Ray; resumable)"),
    "fair-benchmark": ("gyro_env.scripts.fair_benchmark",
                       "learned vs classical control with the same wave information, on tasks"),
    "workability": ("gyro_env.scripts.workability",
                    "workable Hs per Tp and controller; CMG sizing"),
    "reproduce-thesis": ("gyro_env.scripts.reproduce_thesis",
                         "the thesis' experiment (chapter 4) with the simulator"),
    "analyze": ("gyro_env.scripts.analyze", "the thesis' linear analysis (chapter 3)"),
    "agent-analysis": ("gyro_env.scripts.agent_analysis",
                       "what a trained agent does differently from the PD"),
    "env-figures": ("gyro_env.scripts.env_figures", "the environment's README figures"),
    "study3d": ("gyro_env.scripts.study3d",
                "the 3-D model: does one CMG disturb the other axes, what a second ring buys"),
    "benchmark": ("gyro_env.scripts.benchmark", "speed of the simulator and the environment"),
    "agents": ("gyro_env.cli", "list the shipped agents"),
}

# what counts as a user's error (one line, exit 2) rather than a bug (traceback)
USER_ERRORS = (ValueError, TypeError, FileNotFoundError, NotADirectoryError,
               PermissionError, ImportError, ConnectionError)


def _debug(argv: list[str]) -> tuple[bool, list[str]]:
    debug = os.environ.get("MONOPILE_CMG_DEBUG", "") not in ("", "0")
    if "--debug" in argv:
        debug = True
        argv = [a for a in argv if a != "--debug"]
    return debug, argv


def _sigterm_as_interrupt():
    """SIGTERM raises KeyboardInterrupt (so that ``finally`` blocks stop worker pools and
    remove partial outputs); returns the previous handler, or None off the main thread."""
    def handler(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")
    try:
        return signal.signal(signal.SIGTERM, handler)
    except ValueError:                             # not in the main thread: leave it
        return None


def run(main_fn: Callable[[list[str]], object], argv: list[str] | None = None,
        prog: str = "monopile-cmg") -> int:
    """Call ``main_fn(argv)`` with the commands' error handling; returns the exit status."""
    debug, argv = _debug(list(sys.argv[1:] if argv is None else argv))
    previous = _sigterm_as_interrupt()
    try:
        return _run(main_fn, argv, prog, debug)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _run(main_fn, argv, prog, debug) -> int:
    try:
        main_fn(argv)
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except USER_ERRORS as exc:
        if debug:
            raise
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        print(f"{prog}: error: {msg}", file=sys.stderr)
        return 2
    return 0


def _list_agents(argv: list[str]) -> None:
    ap = argparse.ArgumentParser(prog="monopile-cmg agents", description="the shipped agents")
    ap.parse_args(argv)
    from gyro_env.agents.saved import agent_folder, shipped_agents
    for name in shipped_agents():
        print(f"{name}\t{agent_folder(name)}")


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    debug, argv = _debug(argv)
    ap = argparse.ArgumentParser(
        prog="monopile-cmg", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="MonopileCMG: a CMG-stabilized monopile in the waves -- simulator, "
                    "Gymnasium environment, baselines, agents.",
        epilog="commands:\n" + "\n".join(f"  {k:<17} {v[1]}" for k, v in COMMANDS.items())
        + "\n\nmonopile-cmg COMMAND --help for each command's options; --debug shows "
          "tracebacks.")
    ap.add_argument("command", choices=list(COMMANDS), metavar="COMMAND")
    ap.add_argument("args", nargs=argparse.REMAINDER)
    if not argv or argv[0] in ("-h", "--help"):
        ap.print_help()
        return 0 if argv else 2
    ns = ap.parse_args(argv[:1])
    rest = argv[1:]
    if ns.command == "agents":
        fn = _list_agents
    else:
        module = importlib.import_module(COMMANDS[ns.command][0])
        fn = module.main
    prog = f"monopile-cmg {ns.command}"
    if debug:
        os.environ["MONOPILE_CMG_DEBUG"] = "1"
    return run(lambda a: fn(a), rest, prog=prog)


def script_main(main_fn: Callable[[list[str]], object]) -> None:
    """``if __name__ == "__main__"`` of the scripts: :func:`run` and exit with its status."""
    sys.exit(run(main_fn, prog=Path(sys.argv[0]).name))


# ---------------------------------------------------------------- outputs

@contextlib.contextmanager
def atomic_output_dir(out: str | Path) -> Iterator[Path]:
    """A fresh temporary folder beside ``out``, moved into place as ``out`` when the block
    completes; removed (and ``out`` left as it was) if it fails or is interrupted. An
    unwritable location is a ``PermissionError`` naming it, before any work is done."""
    out = Path(out)
    parent = out.resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=parent))
    except OSError as exc:
        raise PermissionError(f"cannot write the output folder {out}: "
                              f"{exc.strerror or exc}") from None
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = None
    if out.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=parent))
        os.replace(out, old / out.name)
    os.replace(tmp, out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


# ---------------------------------------------------------------- argparse types

def _number(kind: type, text: str) -> float:
    try:
        v = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not {'an integer' if kind is int else 'a number'}") from None
    if kind is float and not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not finite")
    return v


def finite_float(text: str) -> float:
    return _number(float, text)


def _bounded(kind: type, ok, requirement: str, name: str):
    """An argparse type: a ``kind`` number for which ``ok(value)``, else "must be ..."."""
    def parse(text: str):
        v = _number(kind, text)
        if not ok(v):
            raise argparse.ArgumentTypeError(f"{text!r} must be {requirement}")
        return v
    parse.__name__ = name
    return parse


positive_float = _bounded(float, lambda v: v > 0, "> 0", "positive_float")
nonnegative_float = _bounded(float, lambda v: v >= 0, ">= 0", "nonnegative_float")
positive_int = _bounded(int, lambda v: v > 0, "a positive integer", "positive_int")
nonnegative_int = _bounded(int, lambda v: v >= 0, "a non-negative integer", "nonnegative_int")


def timesteps(text: str) -> int:
    """A step count, also written as a float (``2e6``): a positive whole number."""
    v = _number(float, text)
    if v <= 0 or v != int(v):
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive whole number of steps")
    return int(v)


_PLAIN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


def plain_name(text: str) -> str:
    """A name for a folder: letters, digits, ``_ . -``; no path separators or ``..``."""
    if not _PLAIN.match(text) or ".." in text:
        raise argparse.ArgumentTypeError(
            f"{text!r} must be a plain name (letters, digits, '_', '.', '-'; no '/' or '..')")
    return text


if __name__ == "__main__":
    sys.exit(main())
