"""The documentation site and the README: the site builds with every warning an error, every
registered environment has a card generated from its class's docstring, and the README stays
a short front page whose commands are the ones CI runs.

The bugs these catch: a page linking to a file or an anchor that does not exist (mkdocs
strict mode; the link check in test_package.py covers the same without mkdocs), a docstring
that mkdocstrings cannot render, an env registered without a card or a card pointing at
another class, an env card that renders empty, a snippet on a page that is not Python, and a
README that grows back into the manual.

The build needs the ``docs`` extra (``pip install -e ".[docs]"``; ``scripts/setup.sh``
installs it); without it that test is skipped, saying so."""

import ast
import html
import importlib
import importlib.util
import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
DOCS_EXTRA = ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python")


def _missing_docs_extra() -> list[str]:
    missing = []
    for name in DOCS_EXTRA:
        try:
            found = importlib.util.find_spec(name) is not None
        except ModuleNotFoundError:        # a parent package is missing
            found = False
        if not found:
            missing.append(name)
    return missing


def _card_page(env_id: str) -> Path:
    """``MonopileCMG-v1`` -> docs/envs/monopile-cmg-v1.md (and 3D-v0 -> monopile-cmg3d-v0)."""
    return DOCS / "envs" / (env_id.lower().replace("monopilecmg", "monopile-cmg") + ".md")


def _registered_envs() -> dict[str, str]:
    """Every id the package registers (without the ``gyro_env/`` namespace) -> its class as
    ``module.Class``."""
    import gymnasium as gym

    import gyro_env  # noqa: F401  (registers the ids)
    out = {}
    for env_id, spec in gym.registry.items():
        if isinstance(spec.entry_point, str) and spec.entry_point.startswith("gyro_env."):
            out[env_id.removeprefix("gyro_env/")] = spec.entry_point.replace(":", ".")
    return out


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    missing = _missing_docs_extra()
    if missing:
        pytest.skip(f"the docs extra is not installed (no {', '.join(missing)}): "
                    f"pip install -e \".[docs]\" to build the site")
    out = tmp_path_factory.mktemp("site")
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir",
                        str(out)], cwd=ROOT, capture_output=True, text=True, timeout=300,
                       env={"NO_MKDOCS_2_WARNING": "1", **_env()})
    assert r.returncode == 0, (r.stdout + r.stderr)[-5000:]
    return out


def _env() -> dict:
    import os
    return {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}


def test_the_site_builds_strictly(site):
    """``mkdocs build --strict``: every page, link, anchor and image resolves and every
    docstring renders; the pages of the nav are all there."""
    for page in ("index.html", "getting-started/index.html", "model/index.html",
                 "api/index.html", "development/index.html", "changelog/index.html"):
        assert (site / page).is_file(), page
    changelog = (site / "changelog" / "index.html").read_text()
    assert "0.2.0" in changelog and "Unreleased" in changelog     # CHANGELOG.md, included


def test_every_registered_env_has_a_card_generated_from_its_docstring(site):
    """A card per registered id, and each is its class's docstring through mkdocstrings —
    not a copy that could drift: the page names the class, and the built page carries the
    docstring's text, its Version History included."""
    envs = _registered_envs()
    assert {"MonopileCMG-v1", "MonopileCMG-v0", "MonopileCMG3D-v0"} <= set(envs), envs
    for env_id, cls_path in envs.items():
        page = _card_page(env_id)
        assert page.is_file(), f"{env_id} has no card: write {page.relative_to(ROOT)}"
        src = page.read_text()
        assert re.search(rf"^::: {re.escape(cls_path)}\s*$", src, re.M), (
            f"{page.name} must generate its card from {cls_path} (::: {cls_path})")
        module, name = cls_path.rsplit(".", 1)
        doc = inspect.getdoc(getattr(importlib.import_module(module), name))
        built = (site / "envs" / page.stem / "index.html").read_text()
        text = re.sub(r"\s+", " ", html.unescape(re.sub(r"<[^>]+>", " ", built)))
        assert doc.splitlines()[0] in text, (env_id, doc.splitlines()[0])
        for heading in re.findall(r"^## (.+)$", doc, re.M):   # the card's sections
            assert heading.strip() in text, (env_id, heading)


def test_the_pages_python_snippets_are_python():
    """Every ```python block on the site parses (they are run by hand, not by the suite)."""
    for page in DOCS.rglob("*.md"):
        if DOCS / "results" in page.parents:
            continue
        for i, block in enumerate(re.findall(r"```python\n(.*?)```", page.read_text(), re.S)):
            try:
                ast.parse(block)
            except SyntaxError as e:
                pytest.fail(f"{page.relative_to(ROOT)}, python block {i + 1}: {e}")


def test_the_readme_is_a_front_page():
    """At most 250 lines; the two commands as CI runs them; links into the site."""
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 250, len(text.splitlines())
    assert "bash scripts/main.sh" in text and "bash scripts/test.sh" in text
    assert "bash scripts/test.sh" in (ROOT / ".ci" / "run").read_text()
    assert "docs/index.md" in text and "CHANGELOG.md" in text
    assert 'gym.make("MonopileCMG-v1")' in text


def test_the_readme_lists_every_command():
    """The README's table of commands is the one `monopile-cmg --help` prints."""
    from gyro_env.cli import COMMANDS
    text = (ROOT / "README.md").read_text()
    missing = [c for c in COMMANDS if f"| `monopile-cmg {c}` |" not in text]
    assert not missing, f"README's table of commands lacks {missing}"


def test_headline_numbers_come_from_one_file_and_agree_everywhere():
    """The README and the front page state the same headline numbers, each as the results
    it comes from give it (README 0.99 deg and the front page 0.96 deg for the same twist
    once): a page that drifts, or a results file regenerated without its headline, fails."""
    import json
    root = Path(__file__).resolve().parents[1]
    doc = json.loads((root / "docs" / "results" / "headlines.json").read_text())
    assert len(doc["headlines"]) >= 8
    for h in doc["headlines"]:
        if "source" in h:
            v = json.loads((root / h["source"]).read_text())
            for k in h["path"]:
                v = v[k]
            assert f"{v:.{h['digits']}f}" == h["text"], (h["what"], v)
        for page in h["pages"]:
            assert h["text"] in (root / page).read_text(), (h["text"], page)
