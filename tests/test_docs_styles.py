"""Every style the plugin registers has its page in docs/styles/ (LIGGGHTS' doc layout): the
FixStyle/ComputeStyle/PairStyle registrations of src_plugin/*.h and the normal model of
pair_style gran (NORMAL_MODEL in src_plugin/normal_model_sinter.h), each with the page whose first
heading names it and which has the sections of a LIGGGHTS command page. Reads files only (no
LIGGGHTS run)."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "src_plugin"
PAGES = REPO / "docs" / "styles"

# the sections every page has, in this order (Restart/output info sits between Description and
# Restrictions where it applies)
SECTIONS = ["Syntax", "Examples", "Description", "Restrictions", "Related commands", "Default"]
# the registrations the plugin has now: the test must find at least these
KNOWN = {("fix", "sinter/press"), ("fix", "sinter/restart_forces"), ("fix", "sinter/temperature"),
         ("compute", "sinter/contacts"), ("compute", "sinter/density"), ("gran model", "sinter")}

REGISTRATION = re.compile(r"^\s*(FixStyle|ComputeStyle|PairStyle)\(\s*([^,\s)]+)\s*,", re.M)
NORMAL_MODEL = re.compile(r"^\s*NORMAL_MODEL\(\s*\w+\s*,\s*([^,\s)]+)\s*,", re.M)
KINDS = {"FixStyle": "fix", "ComputeStyle": "compute", "PairStyle": "pair_style"}


def registered_styles() -> list[tuple[str, str]]:
    """(kind, name) of every style registered in src_plugin/*.h: kind fix, compute, pair_style,
    or "gran model" for a normal model of pair_style gran"""
    found = set()
    for header in sorted(SRC.glob("*.h")):
        text = header.read_text()
        found |= {(KINDS[macro], name) for macro, name in REGISTRATION.findall(text)}
        found |= {("gran model", name) for name in NORMAL_MODEL.findall(text)}
    return sorted(found)


def page_of(kind: str, name: str) -> Path:
    """docs/styles/<page>.md of a style, named as LIGGGHTS names its doc files"""
    slug = name.replace("/", "_")
    stem = {"fix": f"fix_{slug}", "compute": f"compute_{slug}", "pair_style": f"pair_{slug}",
            "gran model": f"pair_gran_{slug}"}[kind]
    return PAGES / f"{stem}.md"


def title_words(kind: str, name: str) -> str:
    """what the page's first heading must contain"""
    return {"fix": f"fix {name}", "compute": f"compute {name}", "pair_style": f"pair_style {name}",
            "gran model": f"pair_style gran model {name}"}[kind]


def headings(text: str) -> list[tuple[int, str]]:
    """(level, title) of the Markdown headings outside code blocks"""
    out, fence = [], False
    for line in text.splitlines():
        if line.lstrip().startswith(("```", "~~~", ":::")):
            fence = not fence
            continue
        m = re.match(r"^(#{1,6})\s+(.*?)\s*#*\s*$", line)
        if m and not fence:
            out.append((len(m.group(1)), m.group(2)))
    return out


STYLES = registered_styles()


def test_registrations_found():
    """not vacuous: the five fix/compute registrations and the gran normal model are found"""
    assert KNOWN <= set(STYLES), f"registrations not found in src_plugin/*.h: {sorted(KNOWN - set(STYLES))}"
    assert len(STYLES) >= 6


@pytest.mark.parametrize("kind,name", STYLES, ids=[f"{k} {n}" for k, n in STYLES])
def test_style_has_its_page(kind, name):
    page = page_of(kind, name)
    assert page.is_file(), f"{kind} {name} is registered in src_plugin/ but has no page {page.relative_to(REPO)}"
    heads = headings(page.read_text())
    assert heads, f"{page.name}: no heading"
    level, title = heads[0]
    assert level == 1, f"{page.name}: the first heading is not a page title: {title!r}"
    assert title_words(kind, name) in title, f"{page.name}: first heading {title!r} does not name {title_words(kind, name)!r}"
    sections = [t for lvl, t in heads if lvl == 2]
    positions = []
    for s in SECTIONS:
        hits = [i for i, t in enumerate(sections) if t == s]
        assert hits, f"{page.name}: no section '## {s}' (sections: {sections})"
        positions.append(hits[0])
    assert positions == sorted(positions), f"{page.name}: sections not in the order {SECTIONS}: {sections}"


def test_every_page_is_a_registered_style_and_in_the_toctree():
    pages = {p.name for p in PAGES.glob("*.md")} - {"index.md"}
    expected = {page_of(k, n).name for k, n in STYLES}
    assert pages == expected, f"pages without a style: {sorted(pages - expected)}; styles without a page: {sorted(expected - pages)}"
    index = (PAGES / "index.md").read_text()
    toctree = re.search(r"```\{toctree\}(.*?)```", index, flags=re.S)
    assert toctree, "docs/styles/index.md has no toctree"
    entries = {line.strip() for line in toctree.group(1).splitlines() if line.strip() and not line.strip().startswith(":")}
    assert entries == {Path(p).stem for p in expected}, entries
