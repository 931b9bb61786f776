"""Truncated or mixed-up run files given to every post-processing command that reads them: one
`ERROR:` line naming the file and exit code 2, or (a dump or log whose last frame or block is cut
off, as while a cycle is still running) a warning naming the file and the complete frames used;
never a traceback. On the hand-built cycle run of test_cycle_postproc.py."""
import warnings

import pytest

from liggghts_sinter.__main__ import main as cli
from test_cycle_postproc import write_cycle_run


def _cut_in_second_header(path):
    text = path.read_text()
    second = text.index("ITEM: TIMESTEP", 10)
    path.write_text(text[:text.index("ITEM: BOX", second) - 3])


def _cut_in_last_rows(path):
    text = path.read_text()
    path.write_text(text[:int(len(text) * 0.97)])


def _swap(a, b):
    ta, tb = a.read_text(), b.read_text()
    a.write_text(tb)
    b.write_text(ta)


# defect id -> (edit of the run folder, is it an error (True) or a truncation warning (False))
DEFECTS = {
    "particles-cut-in-header": (lambda r: _cut_in_second_header(r / "particles.dump"), False),
    "contacts-cut-in-header": (lambda r: _cut_in_second_header(r / "contacts.dump"), False),
    "particles-cut-in-rows": (lambda r: _cut_in_last_rows(r / "particles.dump"), False),
    "contacts-cut-in-rows": (lambda r: _cut_in_last_rows(r / "contacts.dump"), False),
    "log-cut": (lambda r: _cut_in_last_rows(r / "log.lammps"), False),
    "dumps-swapped": (lambda r: _swap(r / "particles.dump", r / "contacts.dump"), True),
    "log-is-a-dump": (lambda r: (r / "log.lammps").write_text((r / "particles.dump").read_text()), True),
    "contacts-empty": (lambda r: (r / "contacts.dump").write_text(""), True),
}
# command -> argv for a run folder and an output folder; the files each command reads
COMMANDS = {
    "report": (lambda r, o: ["report", str(r), "--out", str(o)], {"log", "particles", "contacts"}),
    "fig": (lambda r, o: ["fig", str(r), "fig12a", "--out", str(o)], {"log", "particles", "contacts"}),
    "compare": (lambda r, o: ["compare", str(r), str(r), "--labels", "a", "b", "--out", str(o)], {"log"}),
    "vtk": (lambda r, o: ["vtk", str(r), "--last", "--out", str(o)], {"particles", "contacts"}),
}
def _reads(defect: str, files: set) -> bool:
    return any(f in defect for f in files) or defect == "dumps-swapped" and files & {"particles", "contacts"}


# every command on the files that are errors; the truncations (which go on to plot) on the cheapest
# command reading the file
PAIRS = [(d, c) for d, (_, is_error) in DEFECTS.items() if is_error for c in COMMANDS if _reads(d, COMMANDS[c][1])] + \
        [(d, c) for d, (_, is_error) in DEFECTS.items() if not is_error and not d.startswith("log")
         for c in ("fig", "vtk")] + [("log-cut", "compare")]


@pytest.mark.parametrize("defect,command", PAIRS, ids=[f"{d}-{c}" for d, c in PAIRS])
def test_bad_run_files(tmp_path, capsys, defect, command):
    edit, is_error = DEFECTS[defect]
    argv, _ = COMMANDS[command]
    run = write_cycle_run(tmp_path / "run")
    edit(run)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code = cli(argv(run, tmp_path / "out"))
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    if is_error:
        assert code == 2 and len(err) == 1 and err[0].startswith("ERROR: "), (code, err)
        assert str(run) in err[0], err[0]
        return
    if code == 2:                              # too little left to work on: one ERROR line
        assert len(err) == 1 and err[0].startswith("ERROR: ") and str(run) in err[0], err
    else:
        assert code == 0, (code, err)
        messages = [str(w.message) for w in caught]
        assert any("truncated" in m or "incomplete" in m for m in messages), messages
        assert all(str(run) in m for m in messages if "truncated" in m or "incomplete" in m), messages


SIZES = "id,type,diameter_um\n" + "".join(f"{i},{1 + i % 2},{2.0 + 0.1 * i}\n" for i in range(1, 21))


@pytest.mark.parametrize("text,words", [
    (SIZES[:-3], ["line 21", "cut off"]),                              # cut inside the last row
    (SIZES.replace("5,2,2.5\n", "5,2\n"), ["line 6", "2 fields, the header has 3"]),  # a short row
    ("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\n", ["missing column(s) type, diameter_um"]),  # a dump
], ids=["cut-off", "short-row", "a-dump"])
def test_bad_sizes_csv(tmp_path, capsys, text, words):
    path = tmp_path / "sizes.csv"
    path.write_text(text)
    assert cli(["sizes", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"ERROR: {path}"), err
    for w in words:
        assert w in err[0], (w, err[0])


def test_pair_given_a_cycle_run(tmp_path, capsys):
    """`pair` reads a two-particle run; the files of a cycle run are refused, naming the file."""
    run = write_cycle_run(tmp_path / "run")
    (run / "log.liggghts").write_text((run / "log.lammps").read_text())
    assert cli(["pair", str(run), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"ERROR: {run}"), err          # names the run's file
