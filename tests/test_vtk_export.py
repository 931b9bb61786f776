"""VTK export (liggghts_sinter.vtk_export, CLI vtk): files parsed back by an independent reader of the
legacy ASCII PolyData format."""
import numpy as np
import pandas as pd
import pytest

from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.vtk_export import write_contacts_vtk, write_particles_vtk
from test_cycle_postproc import POS, SINTERED, TYPE, write_cycle_run


def parse_vtk(path):
    """{'points': (n,3), 'VERTICES'/'LINES': list of index lists, 'POINT_DATA'/'CELL_DATA': {name: array}}."""
    words = path.read_text().split("\n", 2)
    assert words[0] == "# vtk DataFile Version 3.0"
    tok = words[2].split()
    out = {"POINT_DATA": {}, "CELL_DATA": {}, "title": words[1]}
    i, section = 0, None
    assert tok[0:3] == ["ASCII", "DATASET", "POLYDATA"]
    i = 3
    while i < len(tok):
        kw = tok[i]
        if kw == "POINTS":
            n = int(tok[i + 1])
            out["points"] = np.array(tok[i + 3:i + 3 + 3 * n], float).reshape(n, 3)
            i += 3 + 3 * n
        elif kw in ("VERTICES", "LINES"):
            n, size = int(tok[i + 1]), int(tok[i + 2])
            vals = list(map(int, tok[i + 3:i + 3 + size]))
            cells, k = [], 0
            while k < size:
                cells.append(vals[k + 1:k + 1 + vals[k]])
                k += 1 + vals[k]
            assert len(cells) == n
            out[kw] = cells
            i += 3 + size
        elif kw in ("POINT_DATA", "CELL_DATA"):
            section, count = kw, int(tok[i + 1])
            out[kw + "_n"] = count
            i += 2
        elif kw == "SCALARS":
            name = tok[i + 1]
            assert tok[i + 3:i + 5] == ["1", "LOOKUP_TABLE"]
            i += 6
            out[section][name] = np.array(tok[i:i + count], float)
            i += count
        elif kw == "VECTORS":
            out[section][tok[i + 1]] = np.array(tok[i + 3:i + 3 + 3 * count], float).reshape(count, 3)
            i += 3 + 3 * count
        elif kw == "TENSORS":
            out[section][tok[i + 1]] = np.array(tok[i + 3:i + 3 + 9 * count], float).reshape(count, 3, 3)
            i += 3 + 9 * count
        else:
            raise AssertionError(f"unexpected token {kw!r} at {i}")
    return out


def test_hand_built_three_contacts(tmp_path):
    atoms = pd.DataFrame({"id": [30, 10, 20, 40], "type": [2, 1, 1, 2], "x": [3e-6, 1e-6, 2e-6, 9e-6],
                          "y": [0.0, 0, 0, 0], "z": [0.5e-6, 0, 0, 0], "radius": [0.5e-6, 1e-6, 1e-6, 0.5e-6]})
    contacts = pd.DataFrame({"id1": [10, 20, 30, 20], "id2": [20, 30, 40, 10], "periodic": [0, 0, 0, 0],
                             "state": [2, 1, 0, 2], "neck": [0.5e-6, 0.2e-6, 0.0, 0.5e-6], "pair": [101, 102, 202, 101]})
    box = {"xlo": 0, "xhi": 10e-6, "ylo": 0, "yhi": 10e-6, "zlo": 0, "zhi": 10e-6}
    # (30, 40): |dx| = 6 um > half box 5 um -> across the periodic boundary, left out; (20, 10) a duplicate
    path, m, skipped = write_contacts_vtk(tmp_path / "c.vtk", atoms, contacts, box)
    assert (m, skipped) == (2, 1)
    v = parse_vtk(path)
    # points sorted by id: 10, 20, 30, 40 -> indices 0..3
    assert v["points"].shape == (4, 3)
    assert v["points"][2] == pytest.approx([3e-6, 0, 0.5e-6])
    assert v["LINES"] == [[0, 1], [1, 2]]
    assert v["CELL_DATA"]["pair"].tolist() == [101, 102]
    assert v["CELL_DATA"]["pair_index"].tolist() == [0, 2]
    assert v["CELL_DATA"]["state"].tolist() == [2, 1]
    assert v["CELL_DATA"]["neck_over_rmin"] == pytest.approx([0.5, 0.4])
    assert v["POINT_DATA"]["id"].tolist() == [10, 20, 30, 40]
    assert v["POINT_DATA"]["type"].tolist() == [1, 1, 2, 2]
    # no box: only the flag counts, all three unique contacts written
    path, m, skipped = write_contacts_vtk(tmp_path / "c2.vtk", atoms, contacts)
    assert (m, skipped) == (3, 0) and parse_vtk(path)["LINES"] == [[0, 1], [1, 2], [2, 3]]
    contacts.loc[1, "id2"] = 99
    with pytest.raises(ValueError, match="not in the particle dump"):
        write_contacts_vtk(tmp_path / "c3.vtk", atoms, contacts)


def test_particles_vtk_stress_and_vectors(tmp_path):
    r = np.array([1e-6, 2e-6])
    vol = 4 / 3 * np.pi * r ** 3
    atoms = pd.DataFrame({"id": [2, 1], "type": [1, 2], "x": [1e-6, 4e-6], "y": [2e-6, 5e-6], "z": [3e-6, 6e-6],
                          "radius": r, "vx": [1.0, 2.0], "vy": [0.0, 0.0], "vz": [0.0, -1.0],
                          **{f"c_stress[{k}]": (k * 1e6 * vol) for k in range(1, 7)}})
    v = parse_vtk(write_particles_vtk(tmp_path / "p.vtk", atoms))
    assert v["points"][0] == pytest.approx([4e-6, 5e-6, 6e-6])        # id 1 first
    assert v["VERTICES"] == [[0], [1]]
    pd_ = v["POINT_DATA"]
    assert pd_["id"].tolist() == [1, 2] and pd_["radius"] == pytest.approx([2e-6, 1e-6])
    assert pd_["velocity"][0] == pytest.approx([2, 0, -1])
    assert pd_["sxx"] == pytest.approx([1e6, 1e6]) and pd_["syz"] == pytest.approx([6e6, 6e6])
    assert pd_["hydrostatic"] == pytest.approx([2e6, 2e6])
    assert pd_["stress"][0] == pytest.approx(np.array([[1, 4, 5], [4, 2, 6], [5, 6, 3]]) * 1e6)


def test_cli_vtk_steps(tmp_path):
    run = write_cycle_run(tmp_path / "run")
    out = tmp_path / "vtk"
    assert cli(["vtk", str(run), "--last", "--out", str(out)]) == 0
    p = parse_vtk(out / "particles_5000.vtk")
    assert len(p["points"]) == len(POS)
    assert p["points"][0] == pytest.approx(np.array(POS[1]) * 1e-6)
    assert p["POINT_DATA"]["type"].tolist() == [TYPE[i] for i in sorted(POS)]
    c = parse_vtk(out / "contacts_5000.vtk")
    assert len(c["LINES"]) == len(SINTERED) - 1           # (1, 5) spans more than half the box
    assert [1 + a for a in c["LINES"][0]] == [1, 2]                  # ids 1..8 -> indices 0..7
    assert cli(["vtk", str(run), "--step", "1000", "--step", "0", "--out", str(out)]) == 0
    c = parse_vtk(out / "contacts_1000.vtk")
    assert len(c["LINES"]) == 6 and "1 periodic contacts left out" in c["title"]
    assert (out / "particles_0.vtk").is_file()
    assert cli(["vtk", str(run), "--all", "--out", str(tmp_path / "all")]) == 0
    assert len(list((tmp_path / "all").glob("particles_*.vtk"))) == 7
