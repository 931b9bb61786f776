"""docs/assumptions.md: every A-number cited in code comments and docs has its entry, and every
entry is a short reference: a target ``(a<n>)=``, a heading ``## A<n>: title``, a **Statement**
and a **Reason** of at most three sentences each, and a **Where** naming equations or files that
exist. Fast: reads text files only."""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "assumptions.md"

# where A-numbers are cited (docs/assumptions.md itself is checked separately: its headings would
# cite every entry, and its list of unused numbers names numbers without an entry)
SOURCES = ("src_plugin/**/*.h", "src_plugin/**/*.cpp", "postproc/src/**/*.py",
           "postproc/src/liggghts_sinter/data/*.toml", "postproc/src/liggghts_sinter/lammps/*",
           "examples/**/*.toml", "examples/**/in.*", "docs/**/*.md")
# "A12", "(A12)", "A12,", "A53-A54": no false positives in the tree (a hex digit string or a
# word like "0xA1" has no word boundary before the A); a range cites every number in it
CITATION = re.compile(r"\bA(\d{1,3})\b")
RANGE = re.compile(r"\bA(\d{1,3})\s?[-–]\s?A(\d{1,3})\b")
MIN_CITED = 60

TARGET = re.compile(r"^\(a(\d+)\)=\s*$")
HEADING = re.compile(r"^## A(\d+): (\S.*)$")
UNUSED = re.compile(r"^- A(\d+): not used\.\s*$")
PARTS = ("Statement", "Reason", "Where")
MAX_SENTENCES = 3
# abbreviations whose dot ends no sentence
ABBREVIATIONS = re.compile(r"\b(?:Eqs?|Secs?|Figs?|Refs?|Tab|vs|cf|etc|approx|No|al)\.|\b(?:e\.g|i\.e)\.")
PATH_PREFIXES = ("src_plugin/", "postproc/", "examples/", "docs/", "tests/", "cmake/")


def cited_numbers(text: str) -> set[int]:
    nums = {int(m) for m in CITATION.findall(text)}
    for a, b in RANGE.findall(text):
        a, b = int(a), int(b)
        if a < b:
            nums.update(range(a, b + 1))
    return nums


def source_files() -> list[Path]:
    files = set()
    for pattern in SOURCES:
        for p in ROOT.glob(pattern):
            rel = p.relative_to(ROOT)
            if p.is_file() and "_build" not in rel.parts and p != PAGE:
                files.add(p)
    return sorted(files)


def citations() -> dict[int, list[str]]:
    """A-number -> files that cite it."""
    out: dict[int, list[str]] = {}
    for p in source_files():
        for n in cited_numbers(p.read_text(encoding="utf-8", errors="replace")):
            out.setdefault(n, []).append(str(p.relative_to(ROOT)))
    return out


def parse_page() -> tuple[dict[int, dict], set[int]]:
    """(number -> entry {title, parts: {Statement, Reason, Where}, text}, unused numbers)."""
    lines = PAGE.read_text(encoding="utf-8").splitlines()
    entries, unused = {}, set()
    i = 0
    while i < len(lines):
        m = TARGET.match(lines[i])
        u = UNUSED.match(lines[i])
        if u:
            unused.add(int(u.group(1)))
        if not m:
            i += 1
            continue
        n = int(m.group(1))
        assert n not in entries, f"A{n}: two entries"
        j = i + 1
        while j < len(lines) and not lines[j].strip():
            j += 1
        h = HEADING.match(lines[j]) if j < len(lines) else None
        assert h and int(h.group(1)) == n, f"target (a{n})= is not followed by its heading '## A{n}: ...'"
        k = j + 1
        while k < len(lines) and not lines[k].startswith("## ") and not TARGET.match(lines[k]):
            k += 1
        body = lines[j + 1:k]
        text = "\n".join(body)
        paras = [" ".join(x.split()) for x in re.split(r"\n\s*\n", text) if x.strip()]
        parts = {}
        for para in paras:
            pm = re.match(r"\*\*(\w+)\.\*\*\s*(.*)$", para)
            if pm and pm.group(1) in PARTS:
                assert pm.group(1) not in parts, f"A{n}: two {pm.group(1)} paragraphs"
                parts[pm.group(1)] = pm.group(2)
        entries[n] = dict(title=h.group(2), parts=parts, text=text)
        i = k
    return entries, unused


def sentences(text: str) -> int:
    """Sentences of a paragraph: ends at '.', '!' or '?' followed by white space, after taking out
    inline code, math and the dots of abbreviations (Eq., e.g., Sec., et al., ...)."""
    t = re.sub(r"`[^`]*`", "CODE", text)
    t = re.sub(r"\$[^$]*\$", "MATH", t)
    t = ABBREVIATIONS.sub(lambda m: m.group(0).replace(".", ""), t)
    return len([s for s in re.split(r"(?<=[.!?])[\"')\]]*\s+", t.strip()) if s.strip()])


ENTRIES, UNUSED_NUMBERS = parse_page()


def test_sentence_counter():
    assert sentences("One. Two, see Eq. (3) and Sec. 2.3, e.g. here. Three (A4).") == 3
    assert sentences("Only one: a = 0.5 · `in.cycle`, Fig. 13, et al. 1985, i.e. fine.") == 1


def test_the_page_has_entries():
    assert len(ENTRIES) >= 60, f"only {len(ENTRIES)} entries parsed from {PAGE}"


def test_every_cited_number_has_an_entry():
    cited = citations()
    assert len(cited) >= MIN_CITED, f"only {len(cited)} distinct A-numbers cited: the search found too little"
    missing = {f"A{n}": files for n, files in sorted(cited.items()) if n not in ENTRIES}
    assert not missing, f"cited without an entry in docs/assumptions.md: {missing}"


def test_entries_cite_only_entries():
    for n, e in sorted(ENTRIES.items()):
        bad = sorted(k for k in cited_numbers(e["text"]) if k not in ENTRIES)
        assert not bad, f"A{n} cites {', '.join(f'A{k}' for k in bad)}, which have no entry"


def test_every_number_is_an_entry_or_declared_unused():
    assert not (set(ENTRIES) & UNUSED_NUMBERS), "a number is both an entry and unused"
    top = max(ENTRIES)
    gaps = sorted(set(range(1, top + 1)) - set(ENTRIES) - UNUSED_NUMBERS)
    assert not gaps, f"numbers neither an entry nor declared unused: {gaps}"
    assert list(ENTRIES) == sorted(ENTRIES), "entries are not in numerical order"


@pytest.mark.parametrize("n", sorted(ENTRIES))
def test_entry_is_short_and_complete(n):
    e = ENTRIES[n]
    missing = [p for p in PARTS if not e["parts"].get(p)]
    assert not missing, f"A{n}: no {', '.join(missing)}"
    for part in ("Statement", "Reason"):
        k = sentences(e["parts"][part])
        assert k <= MAX_SENTENCES, f"A{n}: {part} has {k} sentences (at most {MAX_SENTENCES})"
    where = e["parts"]["Where"]
    paths = [p for p in re.findall(r"`([^`\s]+)`", where) if p.startswith(PATH_PREFIXES)]
    assert paths or re.search(r"Eq\. \(\d+\)", where), f"A{n}: Where names no equation and no file"
    absent = [p for p in paths if not (ROOT / p).exists()]
    assert not absent, f"A{n}: Where names files that do not exist: {absent}"


@pytest.mark.parametrize("n", sorted(ENTRIES))
def test_entry_has_no_history(n):
    text = ENTRIES[n]["text"].lower()
    for word in ("session", "earlier default", "before the patch", "not adopted", "2025-", "2026-"):
        assert word not in text, f"A{n}: '{word}' is history, not a reference (design notes: docs/design-notes.md)"
