"""Inputs at their limits: files that are not files, files that are too big, too deep, not
UTF-8 or bombs, values that pass one check and break later, and counts that would take
days or gigabytes. Each must be refused at once with one line naming the file or the
argument -- never a traceback, a hang, or the file's contents in the message.

The bugs each test would catch: reading a FIFO (``open`` blocks for ever); listing a
config file's keys (a system file's lines) in an error; a YAML alias bomb expanded; deep JSON
raising RecursionError; a value accepted that overflows at reset; a radar configuration that
allocates gigabytes before it is refused; a count on the command line that runs for days."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from gyro_env import cli
from gyro_env._util.files import InputFileError, read_json, read_yaml

REPO = Path(__file__).resolve().parents[1]

BOMB = textwrap.dedent("""\
    a: &a [x, x, x, x, x, x, x, x, x]
    b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]
    c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]
    d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c]
    e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d]
    f: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e]
    g: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f]
    """)


def status_and_err(argv, capsys) -> tuple[int, str]:
    try:
        code = cli.main(argv)
    except SystemExit as e:
        code = e.code
    return code, capsys.readouterr().err


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert "Traceback" not in err and len(lines) == 1, err
    return lines[0]


# ---------------------------------------------------------------- the reading layer

def test_files_that_are_not_regular_files_are_refused_without_opening(tmp_path):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    t = time.perf_counter()
    for reader in (read_json, read_yaml):
        with pytest.raises(InputFileError, match="is a pipe"):
            reader(fifo)
        with pytest.raises(InputFileError, match="is a folder"):
            reader(tmp_path)
    assert time.perf_counter() - t < 2.0


def test_json_too_deep_too_big_not_utf8_or_with_nan_is_refused(tmp_path):
    f = tmp_path / "x.json"
    f.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(InputFileError, match="nested deeper than 32"):
        read_json(f)
    f.write_text(json.dumps({"a": [[[[1]]]]}))
    with pytest.raises(InputFileError, match="nested deeper than 3"):
        read_json(f, max_depth=3)
    f.write_text("x" * 2000)
    with pytest.raises(InputFileError, match="larger than the 1 KiB limit"):
        read_json(f, max_bytes=1024)
    f.write_bytes(b'{"a": "\xff"}')
    with pytest.raises(InputFileError, match="not UTF-8"):
        read_json(f)
    f.write_text('{"mpm": NaN}')
    with pytest.raises(InputFileError, match="NaN is not a JSON number"):
        read_json(f)


def test_a_yaml_bomb_is_refused_before_it_is_expanded(tmp_path):
    f = tmp_path / "bomb.yml"
    f.write_text(BOMB)
    t = time.perf_counter()
    with pytest.raises(InputFileError, match="once its aliases are expanded"):
        read_yaml(f)
    (tmp_path / "loop.yml").write_text("a: &a [*a]\n")
    with pytest.raises(InputFileError, match="nested deeper"):
        read_yaml(tmp_path / "loop.yml")
    assert time.perf_counter() - t < 2.0


# ---------------------------------------------------------------- the commands

@pytest.fixture
def secret_file(tmp_path) -> Path:
    """A readable file that is not the project's (as a system file would be): YAML-shaped,
    so a parser finds keys in it, each a 'secret' that no error may echo."""
    f = tmp_path / "shadow"
    f.write_text("".join(f"SECRET-{k}: x{k}\n" for k in range(50)))
    return f


def test_a_config_file_that_is_someone_elses_file_is_named_not_echoed(secret_file, tmp_path,
                                                                     monkeypatch, capsys):
    pytest.importorskip("yaml")
    monkeypatch.chdir(tmp_path)
    code, err = status_and_err(["train", "--algo", "ppo", "--conf-file", str(secret_file),
                                "--timesteps", "64", "--out", str(tmp_path / "r")], capsys)
    line = one_line(err)
    assert code == 2 and str(secret_file) in line and "SECRET" not in err, err
    camp = tmp_path / "c.yml"
    camp.write_text("configs:\n  a:\n    algo: ppo\n    conf_file: " + str(secret_file) + "\n")
    code, err = status_and_err(["campaign", "--file", str(camp), "--root",
                                str(tmp_path / "root"), "--no-progress"], capsys)
    assert code == 2 and "SECRET" not in err, err
    one_line(err)
    assert not (tmp_path / "root").exists()
    code, err = status_and_err(["campaign", "--file", str(secret_file), "--root",
                                str(tmp_path / "root2"), "--dry-run"], capsys)
    assert code == 2 and "SECRET" not in err, err


@pytest.mark.parametrize("argv", [
    ["operability", "--from-results", "{fifo}"],
    ["fair-benchmark", "--merge", "{fifo}", "{fifo}"],
    ["operability", "--cache", "{fifo}", "--controllers", "PD", "--tps", "6", "7",
     "--seeds", "2"],
], ids=["from-results", "merge", "cache"])
def test_a_fifo_given_as_an_input_is_refused_at_once(argv, tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    argv = [a.replace("{fifo}", str(fifo)) for a in argv] + ["--out", str(tmp_path / "o")]
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "gyro_env.cli", *argv], env=env, cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert "pipe" in one_line(r.stderr) or "regular file" in r.stderr, r.stderr
    assert time.perf_counter() - t < 60
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("kind", ["bomb", "deep", "binary"])
def test_malformed_campaign_files_get_one_line(kind, tmp_path, capsys):
    pytest.importorskip("yaml")
    f = tmp_path / "c.yml"
    if kind == "bomb":
        f.write_text(BOMB)
    elif kind == "deep":
        f.write_text("configs: " + "[" * 200 + "]" * 200 + "\n")
    else:
        f.write_bytes(b"configs: \xff\xfe\n")
    code, err = status_and_err(["campaign", "--file", str(f), "--root", str(tmp_path / "r"),
                                "--dry-run"], capsys)
    assert code == 2 and str(f) in one_line(err), err


def test_edited_earlier_results_are_checked_like_the_flags(tmp_path, capsys):
    """The bug: an operability results.json edited to a negative limit (the root search
    inverted: 6.14 m reported for 1.17 m), or a merged benchmark with negative MPMs."""
    doc = json.loads((REPO / "docs/results/operability/results.json").read_text())
    doc["settings"]["limit"] = -2.0
    f = tmp_path / "results.json"
    f.write_text(json.dumps(doc))
    code, err = status_and_err(["operability", "--from-results", str(f), "--out",
                                str(tmp_path / "o")], capsys)
    assert code == 2 and "settings.limit = -2.0 is not a valid --limit" in one_line(err), err
    bench = json.loads((REPO / "docs/results/fair_benchmark/results.json").read_text())
    task = next(iter(bench["raw"]["tasks"].values()))
    task["controllers"][0]["cases"][0]["mpm_wire_deg"] = -1.0
    g = tmp_path / "bench.json"
    g.write_text(json.dumps(bench))
    code, err = status_and_err(["fair-benchmark", "--merge", str(g), str(g), "--out",
                                str(tmp_path / "b")], capsys)
    assert code == 2 and "must be a finite number >= 0; got -1.0" in one_line(err), err
    task["controllers"][0]["cases"][0]["mpm_wire_deg"] = 1.0
    task["controllers"][0]["label"] = "<script>x</script>"
    g.write_text(json.dumps(bench))
    code, err = status_and_err(["fair-benchmark", "--merge", str(g), str(g), "--out",
                                str(tmp_path / "b")], capsys)
    assert code == 2 and "no markup" in one_line(err), err
    assert not (tmp_path / "o").exists() and not (tmp_path / "b").exists()


# ---------------------------------------------------------------- bounded resources

_BOUNDED = textwrap.dedent("""
    import resource, sys, time
    resource.setrlimit(resource.RLIMIT_AS, (__CAP__, __CAP__))
    from gyro_env.sea.prediction import RadarConfig, BuoyConfig
    import gymnasium as gym
    import gyro_env
    cases = {
        "cells": lambda: RadarConfig(cell_m=2e-6),
        "scans": lambda: RadarConfig(n_scans=200),
        "buoys": lambda: BuoyConfig(distances_m=tuple(range(1, 200)), record_s=3600.0),
        "coherent": lambda: RadarConfig(coherent_std=1e200),
        "no preview": lambda: gym.make("MonopileCMG-v1", wave_sensor="radar"),
        "episode": lambda: gym.make("MonopileCMG-v1", episode_s=1e12),
        "components": lambda: gym.make("MonopileCMG-v1", n_wave_components=10 ** 9),
        "vector": lambda: gym.make_vec("MonopileCMG-v1", num_envs=10 ** 9),
    }
    for name, make in cases.items():
        t = time.perf_counter()
        try:
            make()
            print(name, "ACCEPTED", sep="|")
        except (ValueError, TypeError) as exc:
            print(name, "refused", round(time.perf_counter() - t, 3), str(exc)[:80], sep="|")
        except MemoryError:
            print(name, "MEMORY", sep="|")
""")


def test_bounded_inputs_are_refused_fast_under_a_memory_cap(tmp_path):
    """Under a 3 GiB address-space cap every input whose work is bounded must be refused in
    under two seconds (not a MemoryError after allocating, not minutes)."""
    limit = 3 << 30
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    r = subprocess.run([sys.executable, "-c", _BOUNDED.replace("__CAP__", str(limit))],
                       env=env, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    rows = [line.split("|") for line in r.stdout.splitlines()]
    assert len(rows) == 8, r.stdout
    for row in rows:
        assert row[1] == "refused", row
        assert float(row[2]) < 2.0, row


@pytest.mark.parametrize("command", sorted(__import__("gyro_env.cli", fromlist=["COMMANDS"]).COMMANDS))
def test_every_command_answers_help(command, capsys):
    # a command whose module fails at parse time (a name it never imported) answers
    # --help with a traceback: the whole command is unusable
    from gyro_env import cli
    try:
        rc = cli.main([command, "--help"])
    except SystemExit as exc:
        rc = exc.code
    out = capsys.readouterr()
    assert rc in (0, None), out.err[-500:]
    assert "usage" in out.out.lower() and "Traceback" not in out.err


# ------------------------------------------------- the second adversarial review's cases

def test_a_radar_cell_next_to_zero_is_refused_not_overflowed():
    # 580 m / 5e-324 is inf: int() of it raised OverflowError before the cap was checked
    from gyro_env.sea.sensors import RadarConfig
    for cell in (5e-324, 1e-300):
        with pytest.raises(ValueError, match="over a billion range cells"):
            RadarConfig(cell_m=cell)


def test_command_line_json_is_bounded_like_every_json_input():
    for text, msg in (("[" * 100_000, "nested deeper"), ('{"a": 1e400}', "beyond the range"),
                      ('{"a": NaN}', "not a JSON number"), ("[1]", "must be a JSON object")):
        with pytest.raises(ValueError, match=msg):
            cli.json_object(text, "--env-kwargs")


OPERABILITY = Path(__file__).resolve().parents[1] / "docs" / "results" / "operability" / \
    "results.json"


def _edited(tmp_path, edit) -> Path:
    doc = json.loads(OPERABILITY.read_text())
    edit(doc)
    f = tmp_path / "edited.json"
    f.write_text(json.dumps(doc))
    return f


def _set_all(field, value):
    def edit(doc):
        for c in doc["controllers"].values():
            c[field] = value
    return edit


@pytest.mark.parametrize("edit, msg", [
    (_set_all("power", "x"), r"controllers\['locked'\]\.power = 'x' must be"),
    (_set_all("censored_low", 5), r"\.censored_low = 5 must be a list of 12"),
    (_set_all("spin_momentum_scale", -1), r"\.spin_momentum_scale = -1 must be a number"),
    (lambda d: d.__setitem__("from_results", {"command": "ok", "added": ["x"]}),
     r"from_results\.added = \['x'\] must be a list"),
    (lambda d: d.__setitem__("command", ["not", "text"]), r"command = \['not', 'text'\]"),
])
def test_an_edited_results_file_is_refused_naming_the_field(tmp_path, edit, msg, capsys):
    # these values passed the file's first checks and failed deep in the report with
    # "string indices must be integers" or a parameter's internal name
    f = _edited(tmp_path, edit)
    rc = cli.main(["operability", "--from-results", str(f), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and str(f) in err and len(err.strip().splitlines()) == 1, err
    import re
    assert re.search(msg, err), err
    assert not (tmp_path / "o").exists()


def test_a_command_line_from_a_file_cannot_break_out_of_its_code_span(tmp_path, capsys):
    evil = "x` <img src=x onerror=alert(1)> **bold** `y"

    def edit(doc):
        doc["command"], doc["from_results"] = evil, None
    f = _edited(tmp_path, edit)
    assert cli.main(["operability", "--from-results", str(f), "--out", str(tmp_path / "o")]) == 0
    report = (tmp_path / "o" / "report.md").read_text()
    line = next(x for x in report.splitlines() if "onerror" in x)
    # fenced by more backticks than it holds: the span holds the whole text
    assert f"`` {evil} ``" in line
    from gyro_env._util.files import md_code
    assert md_code("a ``` b") == "```` a ``` b ````" and md_code("plain") == "`plain`"


def test_the_campaign_simulation_is_bounded_in_work(tmp_path, capsys):
    t0 = time.perf_counter()
    try:
        rc = cli.main(["operability", "--from-results", str(OPERABILITY), "--piles", "10000",
                       "--starts", "100000", "--out", str(tmp_path / "o")])
    except SystemExit as exc:                 # argparse's error: status 2, one line
        rc = exc.code
    assert rc == 2 and "pile-starts, more than" in capsys.readouterr().err
    assert time.perf_counter() - t0 < 5.0


def test_a_manifest_listing_a_string_proves_nothing(tmp_path):
    from gyro_env._util.output_folders import MANIFEST, OutputError, check_output_dir
    out = tmp_path / "out"
    out.mkdir()
    (out / "a").write_text("user's")
    (out / "b").write_text("user's")
    (out / MANIFEST).write_text(json.dumps({"command": "evaluate", "complete": True,
                                            "files": "ab"}))
    with pytest.raises(OutputError, match="cannot tell|did not write"):
        check_output_dir(out, command="evaluate", overwrite=True)
    assert (out / "a").read_text() == "user's"
