"""``monopile-cmg``: the package's command line, one command with subcommands.

    monopile-cmg evaluate --agent ppo_thesis_cmg --bound     # baselines vs agents (+ bound)
    monopile-cmg train --algo ppo --name my_run               # PPO / SAC from the shipped YAMLs
    monopile-cmg campaign --campaign benchmark                # configurations x training seeds
    monopile-cmg fair-benchmark --campaign-root results/campaign  # learned vs classical, tasks
    monopile-cmg workability --sizing                         # workable Hs, CMG sizing
    monopile-cmg prediction                                   # the wave sensors' prediction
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
:func:`output_dir` (outputs appear complete or not at all, and only where nothing of the
user's is lost: :mod:`gyro_env._util.output_folders`) and argparse types that
reject bad numbers at parse time.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import re
import signal
import sys
from pathlib import Path
from typing import Callable

from gyro_env.params import MAX_NUM_ENVS

__all__ = ["main", "run", "output_dir", "add_output_args", "check_out", "positive_float", "positive_int",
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
    "operability": ("gyro_env.scripts.operability",
                    "operability at a site, weather windows, campaign days and cost; CMG power"),
    "prediction": ("gyro_env.scripts.prediction",
                   "the radar's and buoys' wave prediction against the truth and the literature"),
    "reproduce-thesis": ("gyro_env.scripts.reproduce_thesis",
                         "the thesis' experiment (chapter 4) with the simulator"),
    "analyze": ("gyro_env.scripts.analyze", "the thesis' linear analysis (chapter 3)"),
    "agent-analysis": ("gyro_env.scripts.agent_analysis",
                       "what a trained agent does differently from the PD"),
    "env-figures": ("gyro_env.scripts.env_figures", "the environment figures of the docs (docs/img)"),
    "study3d": ("gyro_env.scripts.study3d",
                "the 3-D model: does one CMG disturb the other axes, what a second ring buys"),
    "export-dataset": ("gyro_env.scripts.export_dataset",
                       "the MPC's and the PD's episodes as Minari datasets (offline RL)"),
    "floating-study": ("gyro_env.scripts.floating_study",
                       "jack-up against floating installation: CMG and compensated gripper"),
    "vessel-raos": ("gyro_env.scripts.vessel_raos",
                    "the installation vessel's RAO table by BEM (Capytaine)"),
    "benchmark": ("gyro_env.scripts.benchmark", "speed of the simulator and the environment"),
    "agents": ("gyro_env.cli", "list the shipped agents"),
}

# what counts as a user's error (one line, exit 2) rather than a bug (traceback)
MAX_MESSAGE = 600                 #: characters of an error's one line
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
        if len(msg) > MAX_MESSAGE:               # an unbounded value never floods the terminal
            msg = msg[:MAX_MESSAGE - 3] + "..."
        print(f"{prog}: error: {msg}", file=sys.stderr)
        return 2
    return 0


def _list_agents(argv: list[str]) -> None:
    ap = ArgumentParser(prog="monopile-cmg agents", description="the shipped agents")
    ap.parse_args(argv)
    from gyro_env.agents.learned.saved import shipped_agents, shipped_folder
    for name in shipped_agents():
        print(f"{name}\t{shipped_folder(name)}")


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    debug, argv = _debug(argv)
    ap = ArgumentParser(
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

def add_output_args(ap: argparse.ArgumentParser, default: str | None,
                    what: str = "output folder") -> None:
    """``--out`` and ``--overwrite``, the same for every command (see :mod:`gyro_env._util.output_folders`:
    an existing folder is replaced only if it is a previous output of monopile-cmg holding
    nothing else; one of another command only with --overwrite)."""
    ap.add_argument("--out", default=default,
                    help=f"{what} (default: {default}); written whole when the command "
                         "completes; an existing folder is replaced only if it is a previous "
                         "monopile-cmg output")
    ap.add_argument("--overwrite", action="store_true",
                    help="replace --out also where it is another command's output (never a "
                         "folder monopile-cmg did not write, nor one with files added to it)")


def output_dir(args: argparse.Namespace, command: str, out: str | Path | None = None):
    """:func:`gyro_env._util.output_folders.output_dir` for a command's parsed ``args``."""
    from gyro_env._util.output_folders import output_dir as _output_dir
    return _output_dir(args.out if out is None else out, command,
                       overwrite=getattr(args, "overwrite", False))


def check_sea_state(ap: argparse.ArgumentParser, hs: float, tp: float) -> None:
    """``--hs``/``--tp`` against the environment's own sea-state ranges (Hs in (0, 10] m, Tp
    not breaking-steep): an argparse error naming the flags, before any work."""
    import numpy as np

    from gyro_env.engine.config import draw_episode
    try:
        draw_episode(np.random.default_rng(0), (hs, hs), (0.0, 0.0), {"hs": hs, "tp": tp})
    except ValueError as exc:
        ap.error(f"--hs {hs:g} --tp {tp:g}: {exc}")


def check_out(args: argparse.Namespace, out: str | Path | None = None, *,
              command: str | None = None) -> None:
    """Refuse an output location before any work (the same rules as :func:`output_dir`)."""
    from gyro_env._util.output_folders import check_output_dir
    check_output_dir(args.out if out is None else out,
                     overwrite=getattr(args, "overwrite", False), command=command)


class ArgumentParser(argparse.ArgumentParser):
    """argparse's parser whose refusals are one line, ``prog: error: message (--help for the
    usage)``, with status 2: the same shape as the commands' other errors."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (--help for the usage)\n")


MAX_LIST = 64                 #: values of one list argument (--tp, --tps, --scales, ...)


class BoundedList(argparse.Action):
    """``nargs="+"`` with at most :data:`MAX_LIST` values (a pasted sequence of thousands of
    periods is refused at once, naming the flag)."""

    def __call__(self, parser, namespace, values, option_string=None):
        if len(values) > MAX_LIST:
            parser.error(f"{option_string} takes at most {MAX_LIST} values; got {len(values)}")
        setattr(namespace, self.dest, values)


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


# Caps on counts and durations: no command line the package accepts may ask for days of
# compute or gigabytes of memory by a typo (docs/development.md lists them)
MAX_SEEDS = 1000              #: wave seeds per sea state
MAX_DURATION_S = 6 * 3600.0   #: one simulated record (s)
MAX_TIMESTEPS = 10 ** 9       #: a training's environment steps
MAX_ENVS = MAX_NUM_ENVS       #: parallel environments of a training (a vector env's cap)
MAX_PILES = 10_000            #: piles of an installation campaign
MAX_YEARS = 1000.0            #: years of a synthetic sea-state series
MAX_STARTS = 100_000          #: campaign start dates sampled
MAX_PERSISTENCE_H = 8760.0    #: e-folding time of a sea-state series (a year)
MAX_OPERATION_H = 720.0       #: one operation's planned period (a month)
MAX_DAY_RATE = 1e9            #: a vessel's day rate (USD)

seeds_count = _bounded(int, lambda v: 0 < v <= MAX_SEEDS, f"an integer in [1, {MAX_SEEDS}]",
                       "seeds_count")
duration_s = _bounded(float, lambda v: 0 < v <= MAX_DURATION_S,
                      f"in (0, {MAX_DURATION_S:g}] s", "duration_s")
n_envs = _bounded(int, lambda v: 0 < v <= MAX_ENVS, f"an integer in [1, {MAX_ENVS}]", "n_envs")
piles = _bounded(int, lambda v: 0 < v <= MAX_PILES, f"an integer in [1, {MAX_PILES}]", "piles")
years = _bounded(float, lambda v: 0 < v <= MAX_YEARS, f"in (0, {MAX_YEARS:g}] years", "years")
starts = _bounded(int, lambda v: 0 < v <= MAX_STARTS, f"an integer in [1, {MAX_STARTS}]",
                  "starts")
persistence_h = _bounded(float, lambda v: 0 < v <= MAX_PERSISTENCE_H,
                         f"in (0, {MAX_PERSISTENCE_H:g}] hours", "persistence_h")
operation_h = _bounded(float, lambda v: 0 < v <= MAX_OPERATION_H,
                       f"in (0, {MAX_OPERATION_H:g}] hours", "operation_h")
day_rate = _bounded(float, lambda v: 0 <= v <= MAX_DAY_RATE, f"in [0, {MAX_DAY_RATE:g}] USD",
                    "day_rate")


def timesteps(text: str) -> int:
    """A step count, also written as a float (``2e6``): a whole number in [1, 1e9]."""
    v = _number(float, text)
    if v <= 0 or v != int(v) or v > MAX_TIMESTEPS:
        raise argparse.ArgumentTypeError(f"{text!r} must be a whole number of steps in "
                                         f"[1, {MAX_TIMESTEPS:g}]")
    return int(v)


def seed(text: str) -> int:
    """A random seed: a whole number in [0, 2**32) (numpy's and torch's common range)."""
    v = _number(int, text)
    if not 0 <= v < 2 ** 32:
        raise argparse.ArgumentTypeError(f"{text!r} must be within [0, 2**32)")
    return v


def torch_device(text: str) -> str:
    """A torch device that this machine has: ``cpu``, ``auto`` (SB3: the GPU if any),
    ``cuda``/``cuda:N``, ``mps``; checked without importing torch where the name is wrong."""
    m = re.fullmatch(r"(cpu|auto|mps|cuda)(?::(\d+))?", text)
    if not m or (m.group(2) is not None and m.group(1) in ("cpu", "auto")):
        raise argparse.ArgumentTypeError(f"{text!r} is not a torch device (cpu, cuda, cuda:N, "
                                         "mps or auto)")
    if m.group(1) in ("cuda", "mps"):
        try:
            import torch
        except ImportError:
            return text                                   # training names the missing extra
        if m.group(1) == "cuda" and (not torch.cuda.is_available() or
                                     int(m.group(2) or 0) >= torch.cuda.device_count()):
            raise argparse.ArgumentTypeError(f"{text!r}: no such CUDA device on this machine "
                                             f"({torch.cuda.device_count()} found)")
        if m.group(1) == "mps" and not torch.backends.mps.is_available():
            raise argparse.ArgumentTypeError(f"{text!r}: MPS is not available on this machine")
    return text


def json_object(text: str | None, flag: str) -> dict:
    """A command line's JSON dict (``--env-kwargs``): ``{}`` for none, else a ``ValueError``
    naming ``flag`` for text that is not a JSON object."""
    from gyro_env._util.files import InputFileError, read_json
    if not text:
        return {}
    try:                       # bounded as every JSON input: size, depth, finite numbers
        kw = read_json(flag, data=text.encode("utf-8", "surrogatepass"),
                       max_bytes=1 << 20)
    except InputFileError as exc:
        raise ValueError(str(exc)) from None
    if not isinstance(kw, dict):
        raise ValueError(f"{flag} must be a JSON object (a dict of arguments)")
    return kw


def import_plugins(modules) -> None:
    """Import the user's modules named by ``--plugin`` (each registers its controllers or
    spectra at import): dotted Python names only, a module that cannot be imported is a
    one-line ``ValueError``. This runs the user's own code, by the user's explicit choice."""
    import importlib
    import re
    for name in modules or ():
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*", name) \
                or len(name) > 200:
            raise ValueError(f"--plugin takes a module's dotted name (my_package.controllers); "
                             f"got {name[:60]!r}")
        try:
            importlib.import_module(name)
        except ImportError as exc:
            raise ValueError(f"--plugin {name}: cannot import it ({type(exc).__name__}: "
                             f"{str(exc)[:120]})") from None


def plain_name(text: str) -> str:
    """A name for a folder: letters, digits, ``_ . -``; no path separators or ``..``."""
    from gyro_env._util.output_folders import check_plain_name
    try:
        return check_plain_name(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def env_id(text: str) -> str:
    """A registered 2-D env id (``MonopileCMG-v1``, ``MonopileCMG-v0``, optionally with the
    ``gyro_env/`` namespace), returned without the namespace."""
    from gyro_env.envs.registration import canonical_env_id
    try:
        return canonical_env_id(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


if __name__ == "__main__":
    sys.exit(main())
