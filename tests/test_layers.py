"""The import layers: params -> physics -> control design -> engine -> envs and runs -> the
bound -> agents -> scripts/cli. A module imports only from its own layer or below -- at the top or lazily
inside a function, both count -- and no set of modules imports itself round in a circle.

Every module of the package must have a layer here: a new module is placed on purpose. The
back-arrows and circles that are known and not yet removed are listed with the work that
removes them; each must still exist (so that the list shrinks when one is fixed)."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = {"gyro_env": "gyro_env", "agents": "gyro_env.agents", "scripts": "gyro_env.scripts"}

UTILITY, PHYSICS, CONTROL, ENGINE, ENVS, BOUND, AGENTS, COMMANDS = range(8)
LAYER_NAMES = ["utility and parameters", "physics", "control design", "engine",
               "envs and runs", "the clairvoyant bound", "agents", "scripts and cli"]
# a module's layer is its longest prefix here: the subpackages are the layers, with two
# documented exceptions (the ids' registration, which imports nothing and which the
# package's __init__ calls; the bound, which runs whole runs)
LAYERS = {
    # parameters, defaults, seeds and the private utilities: import nothing above them
    "gyro_env._util": UTILITY, "gyro_env.params": UTILITY, "gyro_env.defaults": UTILITY,
    "gyro_env.seeds": UTILITY, "gyro_env.envs.registration": UTILITY,
    # physics: the models of the pile, the CMG and the loads; the sea and its sensors
    "gyro_env.physics": PHYSICS, "gyro_env.sea": PHYSICS,
    # control design on the linear models (PD tuning, ring gains, the MPC's QP): below the
    # engine, which never imports it (gains reach it as numbers), and the envs, which ask it
    # for default gains only
    "gyro_env.control": CONTROL,
    "gyro_env.engine": ENGINE,
    "gyro_env.envs": ENVS, "gyro_env.runs": ENVS,
    "gyro_env.runs.bound": BOUND,
    "gyro_env.agents": AGENTS,                                   # baselines, learned, studies
    "gyro_env.scripts": COMMANDS, "gyro_env.cli": COMMANDS,
}
# the top of gyro_env/ holds only these modules; everything else is in a layer's subpackage
TOP_LEVEL = {"__init__", "params", "defaults", "seeds", "cli"}

# (importer, imported): known back-arrows, each with the work that removes it
KNOWN_BACK_ARROWS: dict[tuple, str] = {}
# known circles (as sorted module tuples)
KNOWN_CIRCLES: dict[tuple, str] = {}


def _modules() -> dict[str, Path]:
    mods = {}
    for folder, package in FOLDERS.items():
        for f in sorted((ROOT / folder).rglob("*.py")):
            parts = f.relative_to(ROOT / folder).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            mods[".".join((package, *parts))] = f
    return mods


MODULES = _modules()


def _layer(module: str) -> int:
    if module == "gyro_env":     # the package's __init__: re-exports params and dynamics,
        return PHYSICS           # registers the envs by name (nothing imports it for more)
    prefixes = [p for p in LAYERS if module == p or module.startswith(p + ".")]
    return LAYERS[max(prefixes, key=len)]


def _imports(module: str) -> set[str]:
    """The package's modules that ``module`` imports, anywhere in its code."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            names = [target] + [f"{target}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        found |= {n for n in names if n in MODULES and n not in (module, "gyro_env")}
    return found


GRAPH = {m: _imports(m) for m in MODULES}


def test_every_module_has_a_layer():
    missing = [m for m in MODULES if m != "gyro_env"
               and not any(m == p or m.startswith(p + ".") for p in LAYERS)]
    assert not missing, f"place these modules in a layer of tests/test_layers.py: {missing}"


def test_the_top_level_holds_only_the_parameters_and_the_cli():
    """Breaks if a module is added beside params.py instead of in its layer's subpackage."""
    top = {f.stem for f in (ROOT / "gyro_env").glob("*.py")}
    assert top == TOP_LEVEL, sorted(top ^ TOP_LEVEL)
    assert not list((ROOT / "agents").glob("*.py")) or {f.stem for f in (ROOT / "agents").glob("*.py")} \
        == {"__init__", "_pool", "episodes", "registry"}


def test_the_parser_sees_lazy_and_top_level_imports():
    """Breaks if the graph missed imports inside functions or at the top (the test would
    then pass vacuously)."""
    assert "gyro_env.control.linear" in GRAPH["gyro_env.envs.monopile"]               # lazy
    assert "gyro_env.physics.hydro" in GRAPH["gyro_env.engine.engine"]               # top
    assert "gyro_env.agents.studies.evaluation" in GRAPH["gyro_env.agents.studies.workability"]


def test_no_new_back_arrow():
    back = {(m, t) for m, targets in GRAPH.items() for t in targets if _layer(t) > _layer(m)}
    new = sorted(back - set(KNOWN_BACK_ARROWS))
    assert not new, "imports against the layers:\n" + "\n".join(
        f"  {m} ({LAYER_NAMES[_layer(m)]}) imports {t} ({LAYER_NAMES[_layer(t)]})"
        for m, t in new)
    gone = sorted(set(KNOWN_BACK_ARROWS) - back)
    assert not gone, f"fixed: remove from KNOWN_BACK_ARROWS: {gone}"


def _circles() -> set[tuple]:
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), set()

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.add(tuple(sorted(comp)))

    for v in GRAPH:
        if v not in index:
            visit(v)
    return out


def test_no_new_import_circle():
    circles = _circles()
    new = sorted(circles - set(KNOWN_CIRCLES))
    assert not new, f"modules that import each other round in a circle: {new}"
    gone = sorted(set(KNOWN_CIRCLES) - circles)
    assert not gone, f"fixed: remove from KNOWN_CIRCLES: {gone}"


@pytest.mark.parametrize("module", ["gyro_env.engine.engine", "gyro_env.engine.kernels2d", "gyro_env.engine.kernels3d", "gyro_env.physics.dynamics",
                                    "gyro_env.physics.model3d",
                                    "gyro_env.sea.synthesis", "gyro_env.engine.observation",
                                    "gyro_env.physics.hydro"])
def test_no_compiled_module_imports_control_design(module):
    """The compiled modules take gains as numbers: none imports control design or the bound
    (a tuning inside the engine would run at every reset and tie the kernels to SciPy and
    python-control)."""
    assert not {t for t in GRAPH[module] if _layer(t) in (CONTROL, BOUND)
                or _layer(t) > ENGINE}


def test_no_script_imports_a_script():
    """Commands are thin: what two commands share lives in the library (a report writer,
    a cache, a formatter), and a command that runs another goes through the dispatcher."""
    bad = [(m, d) for m, deps in GRAPH.items() if m.startswith("gyro_env.scripts.")
           for d in deps if d.startswith("gyro_env.scripts.") and d != m]
    assert not bad, bad


GENERATED = {"gyro_env.physics._eom3d"}     # the 3-D equations, written by physics/derive3d.py


def test_no_module_over_600_lines_and_no_function_over_120():
    """Breaks when a module grows past 600 lines or a function past 120 (split by what they
    hold, as engine/config.py and learned/agent_file.py were); the generated 3-D equations
    are exempt."""
    long_modules, long_functions = [], []
    for module, path in MODULES.items():
        if module in GENERATED:
            continue
        text = path.read_text()
        if len(text.splitlines()) > 600:
            long_modules.append((module, len(text.splitlines())))
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) \
                    and node.end_lineno - node.lineno + 1 > 120:
                long_functions.append((module, node.name, node.end_lineno - node.lineno + 1))
    assert not long_modules and not long_functions, (long_modules, long_functions)
