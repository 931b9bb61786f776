"""The documentation's result files (docs/_ext/results.py), checked without a Sphinx run: every
``{results-table} PATH`` of docs/**/*.md names a file that exists or that docs/results/README.md
lists with the command that makes it; every existing one has a command and a date (a JSON file
that names no command gets it from the page's ``:command:``) and holds the rows and columns the
page asks for."""
from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from harness import REPO

DOCS = REPO / "docs"
sys.path.insert(0, str(DOCS / "_ext"))
import results  # noqa: E402  (the Sphinx extension: the same reader the build uses)

FENCE = re.compile(r"^(`{3,}|:{3,})\{results-table\}\s+(\S+)\s*$")
OPTION = re.compile(r"^:([\w-]+):\s*(.*)$")
LISTED = re.compile(r"^\|\s*`([^`]+)`\s*\|\s*`([^`]+)`\s*\|\s*$")


def directives(text: str) -> list[tuple[str, dict]]:
    """(path, options) of every results-table directive of a MyST page."""
    out, lines = [], text.splitlines()
    for i, line in enumerate(lines):
        m = FENCE.match(line.strip())
        if not m:
            continue
        options = {}
        for opt in lines[i + 1:]:
            o = OPTION.match(opt.strip())
            if not o:
                break
            options[o.group(1)] = o.group(2).strip()
        out.append((m.group(2), options))
    return out


def listed(readme: Path) -> dict[str, str]:
    """{path: command} of the table of docs/results/README.md."""
    return {m.group(1): m.group(2) for m in map(LISTED.match, readme.read_text().splitlines()) if m}


def uses() -> list[tuple[str, str, dict]]:
    return [(str(page.relative_to(REPO)), path, options) for page in sorted(DOCS.rglob("*.md"))
            if "_build" not in page.parts for path, options in directives(page.read_text())]


def unresolved(uses_, made_by: dict[str, str]) -> list[str]:
    """The pages' result files that neither exist nor are listed with a command."""
    return sorted({f"{page}: {path}" for page, path, _ in uses_
                   if not (REPO / path).is_file() and not made_by.get(path, "").strip()})


def test_the_pages_render_result_files():
    assert uses(), "no {results-table} in docs/ (the parser does not see them?)"


def test_every_named_result_file_exists_or_is_listed():
    missing = unresolved(uses(), listed(DOCS / "results" / "README.md"))
    assert not missing, f"result files neither in the repository nor in docs/results/README.md: {missing}"


def test_an_unlisted_missing_file_fails():
    fake = [("docs/x.md", "docs/results/no_such_file.csv", {})]
    assert unresolved(fake, {}) == ["docs/x.md: docs/results/no_such_file.csv"]
    assert unresolved(fake, {"docs/results/no_such_file.csv": "python3 scripts/make.py"}) == []
    page = "text\n\n```{results-table} docs/results/a.csv\n:columns: a,b\n:digits: 6\n```\n"
    assert directives(page) == [("docs/results/a.csv", {"columns": "a,b", "digits": "6"})]


@pytest.mark.parametrize("page,path,options", [u for u in uses() if (REPO / u[1]).is_file()],
                         ids=lambda x: x if isinstance(x, str) else None)
def test_each_existing_result_file_names_its_command_and_date(page, path, options):
    cols, rows, meta = results._records(REPO / path, options.get("rows"), options.get("key-column", "case"))
    assert meta.get("date"), f"{path} (rendered by {page}) has no date"
    assert meta.get("command") or options.get("command"), f"{path} (rendered by {page}) names no command"
    assert not (meta.get("command") and options.get("command")), f"{page}: {path} names its own command"
    assert rows, f"{path}: no rows"
    wanted = [c.strip() for c in options.get("columns", "").split(",") if c.strip()]
    assert not set(wanted) - set(cols), f"{page}: {path} has no column {sorted(set(wanted) - set(cols))}"
