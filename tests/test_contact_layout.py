"""The one table of contact states and history slots (liggghts_sinter/data/contact_layout.json)
against what reads it: the generated C++ header, the Python column names, docs/styles/pair_gran_sinter.md, and the
contact dumps of the example scripts (their column count)."""
from __future__ import annotations

import re

from harness import REPO
from liggghts_sinter import contact_layout as cl

DOCS = (REPO / "docs" / "styles" / "pair_gran_sinter.md").read_text()


def test_states_and_slots_are_listed_in_the_docs_in_order():
    for s in cl.LAYOUT["states"]:
        assert f"| {s['code']} {s['label']} |" in DOCS, f"state {s['code']} {s['label']} missing in docs/styles/pair_gran_sinter.md"
    rows = re.findall(r"^\| (\d+) \| `(sinter_\w+)` \| (\w+) \|", DOCS, flags=re.M)
    assert [(int(k), n, c) for k, n, c in rows] == [(k + 1, h["name"], h["column"]) for k, h in
                                                     enumerate(cl.LAYOUT["history"])]


def test_state_codes_are_0_to_n_and_columns_unique():
    assert [s["code"] for s in cl.LAYOUT["states"]] == list(range(len(cl.LAYOUT["states"])))
    assert cl.STATE_CODES == {"COMPACTION": 0, "SINTERING": 1, "BOND": 2}
    cols = cl.local_columns(force=True, tangential=True)
    assert len(cols) == len(set(cols)) == 3 + 3 + len(cl.HISTORY_COLUMNS) + 3
    assert cl.local_columns()[:7] == ["id1", "id2", "periodic", "state", "neck", "uv", "pair"]


def test_generated_header_has_the_table(tmp_path):
    """CMake writes the C++ enums from the same JSON (cmake/ContactLayout.cmake)."""
    import subprocess
    out = tmp_path / "layout.h"
    script = tmp_path / "gen.cmake"
    script.write_text(f'include("{REPO}/cmake/ContactLayout.cmake")\n'
                      f'sinter_contact_layout("{REPO}/postproc/src/liggghts_sinter/data/contact_layout.json" "{out}")\n')
    subprocess.run(["cmake", "-P", str(script)], check=True, capture_output=True)
    text = out.read_text()
    assert "enum State { COMPACTION = 0, SINTERING = 1, BOND = 2 };" in text
    names = re.findall(r'^  "(sinter_\w+)",$', text, flags=re.M)
    assert names == cl.HISTORY_NAMES
    slots = re.findall(r"HIST_(\w+) = (\d+)", text)
    assert [(s, int(k)) for s, k in slots] == [(h["slot"], k) for k, h in enumerate(cl.LAYOUT["history"])]


def _dumped_columns(script_text: str, dump_id: str) -> int:
    text = script_text.replace("&\n", " ")
    line = next(line for line in text.splitlines() if line.startswith(f"dump {dump_id} "))
    return len(re.findall(r"c_cpgl\[\d+\]", line))


def test_example_contact_dumps_write_every_slot():
    cycle = (REPO / "examples" / "hot_press" / "in.cycle").read_text()
    assert _dumped_columns(cycle, "contacts") == len(cl.local_columns(force=True))
    pair = (REPO / "examples" / "two_particle" / "in.sinter_pair").read_text()
    assert _dumped_columns(pair, "dl") == len(cl.local_columns())
