"""The documentation: the Sphinx site builds with warnings as errors (offline: a broken
cross-reference, a missing page, a failing autodoc or a missing result file fails), README.md is
a guide of at most 250 lines, and every command README.md and the getting-started page show
exists and prints its --help."""
import re
import shlex
import subprocess
import sys

import pytest

from harness import REPO

# README shows every subcommand (~20 s of --help runs): the fast suite checks getting-started only
DOC_PAGES = [pytest.param(REPO / "README.md", marks=pytest.mark.slow), REPO / "docs" / "getting-started.md"]


@pytest.mark.slow
def test_docs_build_without_warnings(tmp_path):
    pytest.importorskip("sphinx")
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                           str(REPO / "docs"), str(tmp_path / "html")], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-6000:]
    for page in ("index", "getting-started", "loop-tutorial", "loop-data", "api", "assumptions"):
        assert (tmp_path / "html" / f"{page}.html").is_file(), page


def test_readme_is_a_guide():
    text = (REPO / "README.md").read_text()
    assert len(text.splitlines()) <= 250
    for word in ("session", "tried", "earlier default"):
        assert word not in text.lower(), word
    assert not re.search(r"\b20\d\d-\d\d-\d\d\b", text), "a dated measurement in README.md"


def _commands(path) -> list[list[str]]:
    """The command lines of the page's code blocks (continuation lines joined)."""
    out, block = [], False
    lines = path.read_text().splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.strip().startswith("```"):
            block = not block
        elif block:
            cmd = line.strip()
            while cmd.endswith("\\") and i + 1 < len(lines):
                i += 1
                cmd = cmd[:-1] + " " + lines[i].strip()
            cmd = cmd.split("  #")[0].strip()
            if cmd and not cmd.startswith("#") and "=" not in cmd.split()[0]:
                try:
                    out.append(shlex.split(cmd))
                except ValueError:
                    pass
        i += 1
    return out


@pytest.mark.parametrize("page", DOC_PAGES, ids=lambda p: p.name)
def test_every_command_shown_exists(page):
    seen = 0
    for words in _commands(page):
        prog = words[0]
        if prog == "liggghts-sinter":
            proc = subprocess.run([sys.executable, "-m", "liggghts_sinter", words[1], "--help"], capture_output=True,
                                  text=True, timeout=60, cwd=REPO)
            assert proc.returncode == 0 and "usage:" in proc.stdout, (words, proc.stderr)
            seen += 1
        elif prog.startswith("./"):
            assert (REPO / prog[2:]).is_file() and (REPO / prog[2:]).stat().st_mode & 0o111, prog
            seen += 1
        elif prog == "mpirun":
            assert (REPO / words[words.index("-np") + 2]).name == "liggghts", words
            assert (REPO / "examples" / "hot_press" / "in.cycle").is_file()
            seen += 1
        elif prog in ("python3", "git", "cp", "export"):
            continue
        elif "=" not in prog:
            pytest.fail(f"{page.name}: a command the test does not know: {' '.join(words)}")
    assert seen >= 2, seen


def test_readme_paper_table_is_the_result_file():
    """README's table against the paper quotes rows of docs/results/paper_comparison.csv exactly."""
    import csv
    rows = {r["quantity"]: (r["paper"], r["this run"]) for r in
            csv.DictReader(line for line in (REPO / "docs/results/paper_comparison.csv").read_text().splitlines()
                           if not line.startswith("#"))}
    text = (REPO / "README.md").read_text()
    section = text.split("## Against the paper", 1)[1].split("\n## ", 1)[0]
    quoted = [[c.strip() for c in line.strip().strip("|").split("|")] for line in section.splitlines()
              if line.startswith("| ") and not line.startswith("| quantity")]
    assert len(quoted) >= 3, "README's table against the paper has fewer than 3 rows"
    for quantity, paper, ours in quoted:
        assert rows.get(quantity) == (paper, ours), f"README row {quantity!r} is not the result file's"
