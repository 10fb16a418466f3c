"""The docs point at things that exist: every repository path that README.md and docs/ name, and
every `python -m wallfriction <command>` they show. Found by hand before this test: a plot path
the command never wrote, and tags and layouts that were not there (issue 45)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# the reference pages; docs/notes/ holds dated records of what was there on their day
PAGES = [ROOT / "README.md", *sorted(p for p in (ROOT / "docs").glob("**/*.md") if "notes" not in p.parts)]
TOP = "src|tests|benchmarks|docs|rules|archive|envs|scenes|\\.ci|profiles"
PATH = re.compile(rf"(?<![\w./-])((?:{TOP})/[\w./-]*\w)")
# a path kept only at a git tag is cited as "<path> at tag <name>" (or "... at the git tag")
AT_TAG = re.compile(r"^[^\n]{0,40}?\bat (?:the git )?tag\b")
COMMAND = re.compile(r"python -m wallfriction(?: --threads \S+)? ([a-z][a-z-]+)")


def _ignored(path: str) -> bool:
    """Paths that exist only on a machine that ran something (benchmarks/.cache, results/)."""
    return any(subprocess.run(["git", "check-ignore", "-q", p], cwd=ROOT).returncode == 0
               for p in (path, path + "/"))


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_path_a_page_names_exists(page):
    text = page.read_text()
    missing = []
    for m in PATH.finditer(text):
        path = m.group(1)
        if any(c in path for c in "{<*") or AT_TAG.match(text[m.end():]):
            continue
        here = [ROOT / path, ROOT / "src" / "wallfriction" / path, page.parent / path]
        if not any(p.exists() for p in here) and not _ignored(path):
            missing.append(path)
    assert not missing, f"{page.relative_to(ROOT)} names paths that do not exist: {sorted(set(missing))}"


def test_every_command_the_docs_show_is_one_of_the_cli():
    res = subprocess.run([sys.executable, "-m", "wallfriction", "--help"], capture_output=True, text=True,
                         cwd=ROOT)
    assert res.returncode == 0, res.stderr
    known = set(re.search(r"\{([a-z,-]+)\}", res.stdout).group(1).split(","))
    assert {"simulate", "reduce", "figure", "estimate"} <= known, res.stdout
    shown = {(p.relative_to(ROOT), c) for p in PAGES for c in COMMAND.findall(p.read_text())}
    unknown = sorted((str(p), c) for p, c in shown if c not in known)
    assert not unknown, f"commands the docs show that the CLI does not have: {unknown}"
