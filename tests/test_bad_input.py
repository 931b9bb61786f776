"""Bad input: each case of tests/bad_inputs.py is a real input with one defect, and must end the
run (on every rank) with one ERROR line naming it, no crash, hang or NaN. docs/inputs.md lists
every checked input; it is checked against the cases and against the bounds of the C++ headers."""
import re

import pytest

from bad_inputs import CASES, input_bounds, pair_constants, restart_writer
from harness import REPO, run_liggghts

DOCS = REPO / "docs" / "inputs.md"


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_one_error_line_naming_the_defect(tmp_path, case):
    for name, text in case.files.items():
        (tmp_path / name).write_text(text)
    if case.writer:
        run_liggghts(restart_writer(case.writer), tmp_path)
        if case.keep < 1.0:
            data = (tmp_path / "restart.bin").read_bytes()
            (tmp_path / "restart.bin").write_bytes(data[:int(case.keep * len(data))])
    run = run_liggghts(case.script(), tmp_path, nprocs=case.nprocs, variables=case.variables,
                       expect_fail=True, timeout=120)
    errors = run.error_lines()
    assert len(errors) == 1, (errors, run.tail())
    assert errors[0].startswith("ERROR"), errors[0]
    for w in case.words:
        assert w in errors[0], f"{w!r} not in {errors[0]!r}"
    assert run.returncode != 0


def _doc_rows(section: str) -> list[list[str]]:
    """the table rows (cells) under the heading `section` of docs/inputs.md"""
    text = DOCS.read_text()
    start = text.index(section)
    end = text.find("\n#", start + len(section))
    rows = [line for line in text[start:end if end > 0 else None].splitlines() if line.startswith("|")]
    return [[cell.strip() for cell in row.strip("|").split("|")] for row in rows[2:]]


# every case of the LIGGGHTS runs is listed in docs/inputs.md, and every listed case exists
# (the per-pair constants and the CLI/material cases are their own tables below)
def test_docs_list_every_case():
    listed = {c for row in _doc_rows("## Checked inputs") for c in re.findall(r"`([\w*-]+)`", row[-1])}
    patterns = {c[:-1] for c in listed if c.endswith("*")}          # `above-bound-*`: a family of cases
    listed -= {p + "*" for p in patterns}
    cases = {c.id for c in CASES}
    unlisted = {c for c in cases - listed if not c.startswith(tuple(patterns))}
    assert not unlisted, f"cases missing in docs/inputs.md: {sorted(unlisted)}"
    known = cases | set(_other_test_ids())
    assert listed <= known, f"docs/inputs.md names cases no test has: {sorted(listed - known)}"
    assert all(any(k.startswith(p) for k in known) for p in patterns), patterns


def _other_test_ids() -> list[str]:
    """case ids and test names of the other test files docs/inputs.md refers to"""
    ids = []
    for path in (REPO / "tests").glob("test_*.py"):
        text = path.read_text()
        ids += re.findall(r"^def (test_\w+)", text, flags=re.M)
        ids += re.findall(r'case\("([\w-]+)"', text)                   # test_temperature_fix.py's table
        ids += re.findall(r'^    "([\w-]+)": \(', text, flags=re.M)      # test_bad_cli_input.py's CASES
        for block in re.findall(r"ids=\[([^\]]*)\]", text):
            ids += re.findall(r'"([\w-]+)"', block)
    return ids


def test_docs_bounds_of_pair_constants_match_the_code():
    rows = {row[0].strip("`"): row for row in _doc_rows("## Per-pair constants")}
    specs = pair_constants()
    assert set(rows) == {c.name for c in specs}
    for c in specs:
        allowed = rows[c.name][1]
        expected = "0 or 1" if c.is_switch else f"{'(' if c.lo_open else '['}{c.lo:g}, {c.hi:g}]"
        assert allowed == expected, (c.name, allowed, expected)
    # every constant is tested asymmetric and, unless a switch, above its bound
    ids = {c.id for c in CASES}
    for c in specs:
        assert f"asymmetric-{c.name}" in ids
        assert c.is_switch or f"above-bound-{c.name}" in ids


def test_docs_bounds_of_process_inputs_match_the_code():
    rows = {row[0].strip("`"): row for row in _doc_rows("## Upper bounds of process inputs")}
    bounds = input_bounds()
    assert set(rows) == set(bounds)
    for name, value in bounds.items():
        assert rows[name][1] == f"{value:g}", (name, rows[name][1])
