"""RL Zoo's file formats, read without running code: its YAML files (``OrderedDict`` tags
as dicts, every other Python tag refused) and its Python-literal string entries
(``"dict(net_arch=[64, 64])"``, which RL Zoo evaluates; here parsed as literals).

Used by the agent files (:mod:`gyro_env.agents.learned.saved`: RL Zoo's run folders) and by training
(:mod:`gyro_env.agents.learned.training`: the hyperparameter files); it imports neither."""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Any

from gyro_env._util.optional import require

__all__ = ["read_yaml", "parse_python_literal"]


def _yaml_loader():
    """A safe YAML loader that also reads RL Zoo's ``OrderedDict`` files (as dicts) and
    refuses every other Python tag."""
    yaml = require("yaml", "reading a config file")

    class Loader(yaml.SafeLoader):
        pass

    def ordered(loader, node):
        args = loader.construct_sequence(node, deep=True)
        return dict(args[0]) if args else {}

    Loader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict",
                           ordered)
    return Loader


def read_yaml(path: Path) -> dict:
    """A YAML file (ours or RL Zoo's) as a dict, without running code, bounded in size,
    depth and alias expansion (:func:`gyro_env._util.files.read_yaml`)."""
    from gyro_env._util.files import read_yaml as _read
    data = _read(path, loader=_yaml_loader())
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping, got {type(data).__name__}")
    return data


_NN_NAMES = ("nn", "th.nn", "torch.nn")


def parse_python_literal(text: str) -> Any:
    """RL Zoo's string entries as data, without ``eval``: ``dict(a=1, b=[2, 3])``, lists,
    tuples, dicts, numbers, strings, ``True/False/None`` and ``nn.Tanh``-style names of
    torch activation functions (returned as the classes)."""
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"cannot parse {text!r}: {exc.msg}") from None

    def conv(node):
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return -conv(node.operand)
        if isinstance(node, (ast.List, ast.Tuple)):
            vals = [conv(e) for e in node.elts]
            return vals if isinstance(node, ast.List) else tuple(vals)
        if isinstance(node, ast.Dict):
            return {conv(k): conv(v) for k, v in zip(node.keys, node.values)}
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) \
                and node.func.id == "dict" and not node.args:
            return {kw.arg: conv(kw.value) for kw in node.keywords}
        if isinstance(node, ast.Attribute):
            owner = ast.unparse(node.value)
            if owner in _NN_NAMES:
                nn = require("torch.nn", "an activation function in policy_kwargs")
                cls = getattr(nn, node.attr, None)
                if isinstance(cls, type) and issubclass(cls, nn.Module):
                    return cls
        raise ValueError(f"{ast.unparse(node)!r} in {text!r} is not a literal "
                         "(allowed: dict(...), lists, numbers, strings, nn.<Activation>)")

    return conv(tree.body)
