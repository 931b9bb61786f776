"""Tests of liggghts_sinter.readers on small synthetic LIGGGHTS/LAMMPS files."""

import pickle
import warnings

import numpy as np
import pandas as pd
import pytest

from liggghts_sinter import (
    UNITS,
    ReadError,
    TruncatedWarning,
    frame_index,
    read_dump,
    read_dump_frame,
    read_dump_frames,
    read_dump_last,
    read_dump_local,
    read_dump_local_frame,
    read_dump_local_frames,
    read_dump_local_last,
    read_dump_local_step,
    read_dump_step,
    read_log,
    read_thermo,
    require_columns,
)


@pytest.fixture
def write(tmp_path):
    """Write text to a file in tmp_path and return its path."""
    def _write(name, text):
        path = tmp_path / name
        path.write_text(text)
        return path
    return _write


LOG = """\
LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)
units si
Memory usage per processor = 4.2 Mbytes
Step Atoms KinEng c_1 v_rho
       0        2            0            0          0.5
WARNING: Particle insertion: less insertions than requested (../fix_insert.cpp:802)
     100        2    1.5e-12    3.0e-9   0.55
INFO: particle insertion done
     200        2    2.5e-12    4.0e-9   0.60
Loop time of 0.12 on 1 procs for 200 steps with 2 atoms

thermo_style custom step atoms ke f_T
Step Atoms KinEng f_T
     200        2    2.5e-12   300
     300        3    3.5e-12   310.5
Loop time of 0.05 on 1 procs for 100 steps with 3 atoms
"""


def test_read_log_multi_run_skips_warning_lines(write):
    blocks = read_log(write("log.liggghts", LOG))
    assert len(blocks) == 2
    first, second = blocks
    assert list(first.columns) == ["Step", "Atoms", "KinEng", "c_1", "v_rho"]
    assert first["Step"].tolist() == [0, 100, 200]
    assert first["Step"].dtype == np.int64
    assert first["KinEng"].dtype == np.float64
    assert first["v_rho"].tolist() == [0.5, 0.55, 0.60]
    assert list(second.columns) == ["Step", "Atoms", "KinEng", "f_T"]
    assert second["f_T"].tolist() == [300.0, 310.5]
    assert first.attrs["units"] == {"Step": "1", "Atoms": "1", "KinEng": "J"}


def test_read_thermo_concatenates_with_run_and_nan(write):
    df = read_thermo(write("log.liggghts", LOG))
    assert len(df) == 5
    assert df["run"].tolist() == [0, 0, 0, 1, 1]
    assert df["run"].dtype == np.int64
    assert df["Step"].tolist() == [0, 100, 200, 200, 300]  # boundary step kept twice
    assert df["f_T"].isna().sum() == 3
    assert df["v_rho"].isna().sum() == 2
    assert df.loc[4, "f_T"] == 310.5
    assert df.attrs["units"]["Step"] == "1"


def test_read_log_truncated_block_warns_and_keeps_complete_rows(write):
    text = LOG.split("Loop time of 0.05")[0] + "     400        3    4.5e-1"  # cut mid-row
    path = write("log.crash", text)
    with pytest.warns(TruncatedWarning, match="incomplete") as record:
        blocks = read_log(path)
    assert str(path) in str(record[0].message)
    assert len(blocks) == 2
    assert blocks[1]["Step"].tolist() == [200, 300]


def test_read_log_truncated_last_line_same_width_is_dropped(write):
    # the cut leaves 4 words but the last number may be partial: no trailing newline
    text = LOG.split("Loop time of 0.05")[0] + "     400        3    4.5e-12   32"
    with pytest.warns(TruncatedWarning):
        blocks = read_log(write("log.crash", text))
    assert blocks[1]["Step"].tolist() == [200, 300]


def test_read_log_without_thermo_block(write):
    path = write("log.none", "LIGGGHTS (Version 3.8.0)\nunits si\nERROR: bad input\n")
    with pytest.raises(ReadError, match="no thermo block") as err:
        read_log(path)
    assert str(path) in str(err.value)


def atoms_frame(timestep, rows, box="ITEM: BOX BOUNDS pp pp ff\n-1.0e-5 1.0e-5\n-1.0e-5 1.0e-5\n0 2e-5\n",
                columns="id type x y z radius vx vy vz fx fy fz c_n[1]"):
    lines = [f"ITEM: TIMESTEP\n{timestep}\nITEM: NUMBER OF ATOMS\n{len(rows)}\n", box,
             f"ITEM: ATOMS {columns}\n"]
    lines += [row + "\n" for row in rows]
    return "".join(lines)


ROWS = ["1 1 0.0 0.0 1e-6 2e-6 0 0 0 0 0 0 1.5",
        "2 2 3e-6 0.0 1e-6 2.5e-6 0.1 0 -0.2 1e-9 0 0 2.5"]
TRICLINIC = ("ITEM: BOX BOUNDS xy xz yz pp pp pp\n"
             "-1.5e-5 1.5e-5 5e-6\n-1.0e-5 1.0e-5 0.0\n0 2e-5 -1e-6\n")


def test_read_dump_frames_orthogonal_and_triclinic(write):
    path = write("dump.sinter", atoms_frame(1000, ROWS)
                 + atoms_frame(2000, ROWS, box=TRICLINIC)
                 + atoms_frame(3000, ROWS[:1]))
    frames = list(read_dump(path))
    assert [t for t, _, _ in frames] == [1000, 2000, 3000]

    t, box, atoms = frames[0]
    assert box["triclinic"] is False
    assert box["boundary"] == ("pp", "pp", "ff")
    assert (box["xlo"], box["xhi"], box["zlo"], box["zhi"]) == (-1e-5, 1e-5, 0.0, 2e-5)
    assert box["xy"] == 0.0
    assert list(atoms.columns)[-1] == "c_n[1]"
    assert atoms["id"].dtype == np.int64 and atoms["type"].dtype == np.int64
    assert atoms["type"].tolist() == [1, 2]
    assert atoms["radius"].tolist() == [2e-6, 2.5e-6]
    assert atoms["vz"].iloc[1] == -0.2
    assert atoms.attrs["units"]["radius"] == "m"
    assert atoms.attrs["units"]["fx"] == "N"
    assert "c_n[1]" not in atoms.attrs["units"]
    assert atoms.attrs["timestep"] == 1000

    _, tbox, _ = frames[1]
    assert tbox["triclinic"] is True
    assert tbox["boundary"] == ("pp", "pp", "pp")
    assert (tbox["xlo"], tbox["xhi"]) == (-1.5e-5, 1.5e-5)
    assert (tbox["xy"], tbox["xz"], tbox["yz"]) == (5e-6, 0.0, -1e-6)
    assert len(frames[2][2]) == 1

    every2 = read_dump_frames(path, every=2)
    assert sorted(every2) == [1000, 3000]
    t, _, last = read_dump_last(path)
    assert t == 3000 and last["id"].tolist() == [1]


def test_read_dump_truncated_last_frame_warns_and_yields_complete(write):
    text = atoms_frame(1000, ROWS) + atoms_frame(2000, ROWS + ["3 1 0 0 0 2e-6 0 0 0 0 0 0 1"])
    text = text[: text.rindex("2 2 3e-6")] + "2 2 3e-6 0.0"  # frame 2000: 1 of 3 rows, then a cut row
    path = write("dump.crash", text)
    with pytest.warns(TruncatedWarning) as record:
        frames = read_dump_frames(path)
    assert list(frames) == [1000]
    message = str(record[0].message)
    assert str(path) in message
    assert "timestep 2000" in message
    assert "1 of 3 rows" in message


def test_read_dump_truncated_in_header(write):
    text = atoms_frame(1000, ROWS) + "ITEM: TIMESTEP\n2000\nITEM: NUMBER OF ATOMS\n"
    with pytest.warns(TruncatedWarning, match="timestep 2000 truncated"):
        t, _, atoms = read_dump_last(write("dump.crash", text))
    assert t == 1000 and len(atoms) == 2


def test_read_dump_malformed_row_names_line(write):
    bad = ROWS[1].replace("3e-6", "3e-6x")
    path = write("dump.bad", atoms_frame(1000, ROWS) + atoms_frame(2000, [ROWS[0], bad]))
    with pytest.raises(ReadError, match="line 22") as err:  # (9 header lines + 2 rows) x 2
        list(read_dump(path))
    assert str(path) in str(err.value)
    assert "3e-6x" in str(err.value)
    assert err.value.line == 22


def test_read_dump_wrong_column_count_names_line(write):
    path = write("dump.bad", atoms_frame(1000, [ROWS[0], "2 2 0 0", ROWS[1]]))
    with pytest.raises(ReadError) as err:
        read_dump_frames(path)
    assert err.value.line == 11
    assert "line 11: expected 13 values, found 4" in str(err.value)


def test_read_dump_missing_item_header(write):
    text = atoms_frame(1000, ROWS).replace("ITEM: BOX BOUNDS", "BOX BOUNDS")
    with pytest.raises(ReadError, match="line 5: expected 'ITEM: BOX BOUNDS'"):
        list(read_dump(write("dump.bad", text)))


LOCAL = """\
ITEM: TIMESTEP
1000
ITEM: NUMBER OF ENTRIES
3
ITEM: BOX BOUNDS ff ff ff
-1e-5 1e-5
-1e-5 1e-5
0 2e-5
ITEM: ENTRIES c_cpgl[1] c_cpgl[2] c_cpgl[3]
1.000000e+00 2.000000e+00 5.000000e-01
1.000000e+00 3.000000e+00 2.500000e-01
2.000000e+00 3.000000e+00 1.250000e-01
ITEM: TIMESTEP
2000
ITEM: NUMBER OF ENTRIES
1
ITEM: BOX BOUNDS ff ff ff
-1e-5 1e-5
-1e-5 1e-5
0 2e-5
ITEM: ENTRIES c_cpgl[1] c_cpgl[2] c_cpgl[3]
4.000000e+00 5.000000e+00 7.500000e-01
"""


def test_read_dump_local_float_ids_to_int(write):
    path = write("dump.local", LOCAL)
    frames = read_dump_local_frames(path, columns=["id1", "id2", "area"], int_columns=["id1", "id2"])
    assert sorted(frames) == [1000, 2000]
    df = frames[1000]
    assert list(df.columns) == ["id1", "id2", "area"]
    assert df["id1"].dtype == np.int64 and df["id2"].dtype == np.int64
    assert df["id2"].tolist() == [2, 3, 3]
    assert df["area"].tolist() == [0.5, 0.25, 0.125]

    raw = next(iter(read_dump_local(path)))[2]
    assert list(raw.columns) == ["c_cpgl[1]", "c_cpgl[2]", "c_cpgl[3]"]
    assert raw["c_cpgl[1]"].dtype == np.float64

    t, box, last = read_dump_local_last(path, int_columns=["c_cpgl[1]"])
    assert t == 2000 and last["c_cpgl[1]"].tolist() == [4]
    assert box["boundary"] == ("ff", "ff", "ff")


def test_read_dump_local_non_integral_int_column(write):
    path = write("dump.local", LOCAL)
    with pytest.raises(ReadError, match="line 9: column 'c_cpgl\\[3\\]' has non-integer values"):
        read_dump_local_frames(path, int_columns=["c_cpgl[3]"])


def test_read_dump_local_wrong_rename_count(write):
    path = write("dump.local", LOCAL)
    with pytest.raises(ReadError, match="line 9: columns= gives 2 name") as err:
        read_dump_local_frames(path, columns=["id1", "id2"])
    assert str(path) in str(err.value)


def test_read_dump_local_unknown_int_column(write):
    with pytest.raises(ReadError, match="missing column\\(s\\) idx"):
        read_dump_local_frames(write("dump.local", LOCAL), int_columns=["idx"])


@pytest.mark.parametrize("reader", [read_log, read_thermo, read_dump, read_dump_local, read_dump_last])
def test_missing_file(tmp_path, reader):
    path = tmp_path / "nope.txt"
    with pytest.raises(FileNotFoundError, match="nope.txt"):
        reader(path)


@pytest.mark.parametrize("reader", [read_log, read_dump, read_dump_local, read_dump_frames])
def test_empty_file(write, reader):
    path = write("empty.txt", "")
    with pytest.raises(ReadError, match="line 1: file is empty") as err:
        reader(path)
    assert str(path) in str(err.value)


def test_blank_only_dump_is_empty(write):
    with pytest.raises(ReadError, match="empty"):
        read_dump_frames(write("blank.txt", "\n\n  \n"))


def test_require_columns_lists_missing():
    df = pd.DataFrame({"x": [1.0], "y": [2.0]})
    require_columns(df, ["x"], "dump.sinter")
    with pytest.raises(ReadError) as err:
        require_columns(df, ["x", "radius", "vx"], "dump.sinter")
    assert str(err.value).startswith("dump.sinter: missing column(s) radius, vx")


def test_read_error_is_value_error_and_picklable():
    err = ReadError("dump.sinter", 12, "bad value")
    assert isinstance(err, ValueError)
    again = pickle.loads(pickle.dumps(err))
    assert str(again) == "dump.sinter, line 12: bad value" and again.line == 12


def test_units_table():
    assert UNITS["vx"] == "m/s" and UNITS["mass"] == "kg" and UNITS["Time"] == "s"


def test_progress_bar_on_stderr_same_frames(write, capsys):
    """progress=True draws a tqdm bar (stderr, over the file's bytes) and reads the same frames."""
    path = write("dump.sinter", atoms_frame(5, ROWS) + atoms_frame(6, ROWS))
    with_bar = read_dump_frames(path, progress=True)
    err = capsys.readouterr().err
    assert "dump.sinter" in err and "100%" in err
    plain = read_dump_frames(path)
    assert list(with_bar) == list(plain) == [5, 6]
    pd.testing.assert_frame_equal(with_bar[6], plain[6])


# --- frame index: one frame by a seek ------------------------------------------------------------

def _rows(step, n):
    """n atom rows whose values depend on step and row (so frames differ)."""
    return [f"{i + 1} {1 + i % 2} {step * 1e-9 + i * 1e-7:.9e} {i * 2e-7:.9e} 0 1e-6 {step:.1f} 0 0 0 0 0 {i}"
            for i in range(n)]


def _dump(steps, n=7):
    return "".join(atoms_frame(s, _rows(s, n + s // 100 % 3)) for s in steps)     # frames of different sizes


def test_frame_k_by_seek_equals_full_scan(write):
    steps = [0, 100, 200, 300, 400, 500, 600]
    path = write("dump.sinter", _dump(steps))
    scan = list(read_dump(path))
    index = frame_index(path)
    assert list(index.steps) == steps and len(index) == len(scan)
    text = path.read_bytes()
    for k, (step, box, atoms) in enumerate(scan):
        # the offsets point at the ITEM: TIMESTEP lines, the line numbers count from 1
        assert text[index.offsets[k]:].startswith(b"ITEM: TIMESTEP\n%d\n" % step)
        assert text[:index.offsets[k]].count(b"\n") + 1 == index.lines[k]
        got_step, got_box, got = read_dump_frame(path, k)
        assert got_step == step and got_box == box
        pd.testing.assert_frame_equal(got, atoms)
        assert got.attrs == atoms.attrs
        pd.testing.assert_frame_equal(read_dump_step(path, step)[2], atoms)
    pd.testing.assert_frame_equal(read_dump_frame(path, -1)[2], scan[-1][2])
    pd.testing.assert_frame_equal(read_dump_last(path)[2], scan[-1][2])
    with pytest.raises(IndexError, match="out of range"):
        read_dump_frame(path, len(steps))
    with pytest.raises(ReadError, match="no complete frame at timestep 250; timesteps: 0, 100"):
        read_dump_step(path, 250)


def test_frame_index_is_cached_and_rebuilt_when_the_file_grows(write, monkeypatch):
    import liggghts_sinter.readers.dump as dump
    path = write("dump.sinter", _dump([0, 100]))
    builds = []
    real = dump._build_index
    monkeypatch.setattr(dump, "_build_index", lambda *a: builds.append(1) or real(*a))
    first = frame_index(path)
    assert frame_index(path) is first and len(builds) == 1         # cached: same size and mtime
    assert read_dump_last(path)[0] == 100 and len(builds) == 1
    with open(path, "a") as f:                                      # the run writes another frame
        f.write(_dump([200]))
    grown = frame_index(path)
    assert len(builds) == 2 and list(grown.steps) == [0, 100, 200]
    t, _, atoms = read_dump_last(path)
    assert t == 200
    pd.testing.assert_frame_equal(atoms, list(read_dump(path))[-1][2])


def test_seek_keeps_error_lines_and_truncation(write):
    bad = _rows(200, 3)
    bad[1] = bad[1].replace("0 1e-6", "0 1e-6x")
    path = write("dump.bad", _dump([0, 100]) + atoms_frame(200, bad))
    index = frame_index(path)
    with pytest.raises(ReadError, match=f"line {index.lines[2] + 10}") as err:    # 9 header lines + row 2
        read_dump_frame(path, 2)
    assert str(path) in str(err.value)
    with pytest.raises(ReadError, match=f"line {index.lines[2] + 10}"):           # same line as a full scan
        list(read_dump(path))
    cut = write("dump.crash", _dump([0, 100, 200])[:-25])
    with pytest.warns(TruncatedWarning, match="timestep 200 truncated"):
        assert read_dump_frame(cut, 2) is None
    with pytest.warns(TruncatedWarning):
        assert read_dump_last(cut)[0] == 100


def test_dump_local_frame_by_seek(write):
    path = write("dump.local", LOCAL)
    scan = read_dump_local_frames(path, int_columns=["c_cpgl[1]"])
    for k, step in enumerate([1000, 2000]):
        t, _, df = read_dump_local_frame(path, k, int_columns=["c_cpgl[1]"])
        assert t == step
        pd.testing.assert_frame_equal(df, scan[step])
        pd.testing.assert_frame_equal(read_dump_local_step(path, step, int_columns=["c_cpgl[1]"])[2], scan[step])
