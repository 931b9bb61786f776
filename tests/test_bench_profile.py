"""bench/profile_cycle.py's own parts: the stage cut of in.cycle, the perf report line, the groups."""
from __future__ import annotations

import importlib.util
import sys

from harness import REPO

BENCH = REPO / "bench"


def load():
    sys.path.insert(0, str(BENCH))          # profile_cycle imports bench/run.py as `run`
    try:
        spec = importlib.util.spec_from_file_location("profile_cycle", BENCH / "profile_cycle.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod
    finally:
        sys.path.remove(str(BENCH))


def test_stage_input_runs_the_stage_of_in_cycle_and_stops():
    prof = load()
    text = (REPO / "examples" / "hot_press" / "in.cycle").read_text()
    for stage in range(1, 6):
        cut = prof.stage_input(text, stage, 1234)
        assert cut.endswith("run 1234\n")
        assert f"label after_stage_{stage - 1}\n" in cut and f"label after_stage_{stage}\n" not in cut
        # in.cycle's own set-up (fixes, computes, the resume jump) comes before the cut
        assert "fix restart_forces all sinter/restart_forces" in cut
        assert ("fix_modify press lateral free" in cut) == (stage == 5)


def test_perf_report_lines_and_groups():
    prof = load()
    lines = ["    22.49%  liggghts  liggghts                 [.] LIGGGHTS::PairStyles::Granular<X>::compute_force    -      -  ",
             "     1.30%  liggghts  libopen-pal.so.40.30.2   [.] 0x00000000000878b5",
             "     0.65%  liggghts  [kernel.kallsyms]        [k] follow_page_pte",
             "    15.45%  liggghts  liggghts                 [.] SinterLaw::advance_contact",
             "# Samples: 20K of event 'cpu-clock'"]
    parsed = [row for row in map(prof.perf_line, lines) if row]
    assert [p for p, _ in parsed] == [22.49, 1.30, 0.65, 15.45]
    assert parsed[0][1] == "liggghts LIGGGHTS::PairStyles::Granular<X>::compute_force"   # perf's empty columns dropped
    groups = [prof.group_of(s) for _, s in parsed]
    assert groups[0].startswith("LIGGGHTS contact loop")
    assert groups[1] == groups[2] == "ghost communication"
    assert groups[3].startswith("sinter law")
    assert prof.group_of("libc.so.6 __memset_avx512_unaligned_erms") == "other"


def test_compare_weights_the_stages_by_the_runs_own_steps(tmp_path):
    """--compare-bin's cycle estimate: each measured stage weighted by the finished run's steps in it,
    the heating's counted as the hold's when stage 2 is not measured (its hot part sinters)."""
    prof = load()
    rows = []
    for stage, steps in ((1, 100), (2, 700), (3, 300), (4, 50), (5, 20)):
        rows += ["    Step          stage", f"  {steps * stage}  {stage}",
                 f"Loop time of {steps / 1000} on 2 procs for {steps} steps with 10 atoms"]
    (tmp_path / "log.lammps").write_text("\n".join(rows) + "\n")
    assert prof.cycle_stage_steps(tmp_path, [1, 3, 4, 5]) == {1: 100, 3: 1000, 4: 50, 5: 20}
    assert prof.cycle_stage_steps(tmp_path, [2, 3]) == {2: 700, 3: 300}


def test_compare_names_each_builds_flags(tmp_path):
    prof = load()
    (tmp_path / "bin").mkdir()
    binary = tmp_path / "bin" / "liggghts"
    binary.write_text("")
    assert prof.build_flags(binary) == ""                       # not in a CMake build folder
    (tmp_path / "CMakeCache.txt").write_text("CMAKE_BUILD_TYPE:STRING=Release\n"
                                             "CMAKE_CXX_FLAGS_RELEASE:STRING=-O3 -march=native\n")
    assert prof.build_flags(binary) == "-O3 -march=native"
