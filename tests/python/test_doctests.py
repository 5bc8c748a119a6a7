"""The examples run: every ``>>>`` example in the package's docstrings, and every ```pycon block
of README.md and docs/*.md, checked against the output they show.

They run in a scratch folder that sees the repository's ``scenarios/`` and ``studies/`` and
holds ``runs/paper-wall`` (the run the picture examples read), so nothing is written into
the repository.
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil
import re
from pathlib import Path

import pytest

import swarmnav

REPO = Path(__file__).resolve().parents[2]
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
MODULES = sorted(m.name for m in pkgutil.walk_packages(swarmnav.__path__, "swarmnav.") if m.name not in ("swarmnav._core", "swarmnav.__main__"))
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
PYCON = re.compile(r"^```pycon\n(.*?)^```", re.S | re.M)


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    """A folder like the repository root for the examples, with ``runs/paper-wall`` in it."""
    root = tmp_path_factory.mktemp("examples")
    for name in ("scenarios", "studies"):
        (root / name).symlink_to(REPO / name)
    scenario = swarmnav.load_scenario(REPO / "scenarios" / "paper-wall.yaml")
    swarmnav.run(scenario, introspection=True, progress=False).save(root / "runs" / "paper-wall")
    return root


@pytest.fixture
def in_scratch(scratch, monkeypatch):
    monkeypatch.chdir(scratch)
    yield scratch
    import matplotlib.pyplot as plt

    plt.close("all")


def _run(test: doctest.DocTest) -> doctest.TestResults:
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    runner.run(test, clear_globs=False)  # a page's next block goes on with these names
    return runner.summarize(verbose=False)


def test_every_module_is_found():
    assert {"swarmnav.engine", "swarmnav.scenario.loading", "swarmnav.sweeps.runner",
            "swarmnav.pictures.plot", "swarmnav.cli"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name, in_scratch):
    module = importlib.import_module(name)
    for test in doctest.DocTestFinder(exclude_empty=True).find(module, name):
        assert _run(test).failed == 0, f"{test.name}: see the output above"


def test_the_pages_have_examples():
    assert sum(len(PYCON.findall(p.read_text(encoding="utf-8"))) for p in PAGES) >= 4


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_page_examples(page, in_scratch):
    text = page.read_text(encoding="utf-8")
    globs: dict = {}  # the blocks of one page share a session, as a reader would run them
    parser = doctest.DocTestParser()
    for block in PYCON.finditer(text):
        line = text.count("\n", 0, block.start(1))
        test = parser.get_doctest(block.group(1), globs, f"{page.name}:{line + 1}", str(page), line)
        assert _run(test).failed == 0, f"{test.name}: see the output above"
        globs.update(test.globs)  # a DocTest works on a copy of the names it is given
