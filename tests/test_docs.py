"""The docs point at things that exist: every repository path that README.md and docs/ name, and
every `python -m wallfriction <command>` they show. Found by hand before this test: a plot path
the command never wrote, and tags and layouts that were not there (issue 45)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# the reference pages (all of docs/: the dated records that were in docs/notes/ are cited at
# the commit that last held them)
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("**/*.md"))]
TOP = "src|tests|benchmarks|docs|rules|archive|envs|scenes|\\.ci|profiles"
PATH = re.compile(rf"(?<![\w./-])((?:{TOP})/[\w./-]*\w)")
# a path kept only at a git tag is cited as "<path> at tag <name>" (or "... at the git tag")
AT_TAG = re.compile(r"^[^\n]{0,40}?\bat (?:the git )?tag\b")
# and one kept only in git history as "<path> at commit <hash>"
AT_COMMIT = re.compile(r"^ at commit ([0-9a-f]{7,40})\b")
COMMAND = re.compile(r"python -m wallfriction(?: --threads \S+)? ([a-z][a-z-]+)")


def _git(*args) -> subprocess.CompletedProcess:
    return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)


def _at_commit(path: str, commit: str) -> bool:
    """Whether ``path`` is in the history at ``commit`` (True in a shallow clone that lacks it)."""
    if _git("cat-file", "-e", f"{commit}:{path}").returncode == 0:
        return True
    return _git("rev-parse", "--is-shallow-repository").stdout.strip() == "true"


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
        at = AT_COMMIT.match(text[m.end():])
        if at:
            if not _at_commit(path, at.group(1)):
                missing.append(f"{path} at commit {at.group(1)}")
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


HISTORY_CITE = re.compile(rf"(?<![\w./-])((?:{TOP})/[\w./-]*\w) at commit ([0-9a-f]{{7,40}})\b")


def test_every_record_cited_from_history_is_there_and_docs_notes_is_cited_only_so():
    """Code, config and pages cite the dated records that left docs/notes/ as "<path> at commit
    <hash>": each must be in git at that commit, and no tracked file may name docs/notes/ as if
    it were still in the tree."""
    files = _git("ls-files").stdout.split()
    bad, loose = [], []
    for name in files:
        path = ROOT / name
        if (path.suffix not in (".md", ".py", ".yaml", ".smk", ".txt") and path.name != "Snakefile"
                or path == Path(__file__)):
            continue
        text = path.read_text(errors="ignore")
        for m in HISTORY_CITE.finditer(text):
            if not _at_commit(m.group(1), m.group(2)):
                bad.append(f"{name}: {m.group(1)} at commit {m.group(2)}")
        for m in PATH.finditer(text):
            if m.group(1).startswith("docs/notes/") and not AT_COMMIT.match(text[m.end():]):
                loose.append(f"{name}: {m.group(1)}")
    assert not bad, f"records cited at a commit that does not hold them: {bad}"
    assert not loose, f"docs/notes/ named as if in the tree: {loose}"
    assert (ROOT / "docs" / "notes").exists() is False
    # the check can fail: a path that never was at that commit
    if _git("rev-parse", "--is-shallow-repository").stdout.strip() != "true":
        assert not _at_commit("docs/notes/no-such-record.md", "2276497")


def test_the_config_reference_is_the_schema_printed():
    """docs/config.md is generated from the config schema; regenerate it with
    `python -m wallfriction config-reference -o docs/config.md` after a change of the schema or
    of settings.py. Every key of config.yaml and studies.yaml has its row."""
    import yaml

    from wallfriction import workflow as wf
    from wallfriction.config_reference import markdown, rows, setting_keys
    from wallfriction.studies.plan import studies_schema

    page = (ROOT / "docs" / "config.md").read_text()
    pipeline, studies = wf.config_schema(), studies_schema()
    assert page == markdown(pipeline, studies), "docs/config.md is stale: regenerate it (docstring)"
    overrides = setting_keys(pipeline)
    keys = {r[0] for schema in (pipeline, studies) for r in rows(schema, overrides=overrides)}
    config = {**yaml.safe_load((ROOT / "config.yaml").read_text()),
              **yaml.safe_load((ROOT / "studies.yaml").read_text())}

    def paths(node, prefix=""):
        for k, v in node.items():
            named = f"{prefix}.NAME" if prefix else k  # a map of any names (accuracy_paper.settings)
            key = named if named in keys else (f"{prefix}.{k}" if prefix else k)
            yield key
            # into an object whose keys the schema lists (not a case's settings, nor
            # accuracy.reduce, "keys as in reduce")
            if isinstance(v, dict) and any(r.startswith(key + ".") for r in keys):
                yield from paths(v, key)
    missing = [k for k in paths(config) if k not in keys]
    assert not missing, f"config.yaml keys without a row in docs/config.md: {missing}"
    # and a key the schema does not have is not in the page
    assert "| `no_such_key` |" not in page and "| `simulate.tol` |" not in page  # tol is a solver key
    assert "| `solver.tol` |" in page
