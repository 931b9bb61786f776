"""Specimen generator of Sec. 3.1 / Table 1 (liggghts_sinter.specimen, its package data lammps/in.generate):
size sampling, loose packing, data file, the isotropy / uniformity helpers, and the LIGGGHTS
compaction end to end."""
import json
import math

import numpy as np
import pandas as pd
import pytest
from scipy import integrate
from scipy.spatial import cKDTree

import liggghts_sinter
from liggghts_sinter import specimen as sp
from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.readers import read_data_box
from harness import MATERIALS, liggghts_binary, material_table

PHASES = {p["name"]: p for p in sp.TABLE1_PHASES}
TABLE = MATERIALS / "nial_al2o3.toml"
COMPOSITE = sp.table1_phases(material_table())     # Table 1 phases with the table's constants


def _liggghts() -> dict:
    """What the compaction needs, passed in: the binary (the material table is an argument)."""
    return {"liggghts": liggghts_binary()}


# --- (a) sizes from the Table 1 statistics ------------------------------------------------------

@pytest.mark.parametrize("name", ["NiAl", "Al2O3"])
def test_truncated_lognormal_fit_has_table1_moments(name):
    """The fitted (mu, sigma), integrated independently (quad over [min, max]), give Table 1's mean and std."""
    p = PHASES[name]
    mu, s = sp.fit_truncated_lognormal(p["mean"], p["std"], p["min"], p["max"])
    pdf = lambda d: math.exp(-(math.log(d) - mu) ** 2 / (2 * s * s)) / (d * s * math.sqrt(2 * math.pi))
    z = integrate.quad(pdf, p["min"], p["max"])[0]
    m1 = integrate.quad(lambda d: d * pdf(d), p["min"], p["max"])[0] / z
    m2 = integrate.quad(lambda d: d * d * pdf(d), p["min"], p["max"])[0] / z
    assert m1 == pytest.approx(p["mean"], rel=1e-6)
    assert math.sqrt(m2 - m1 * m1) == pytest.approx(p["std"], rel=1e-6)
    # uncorrected large sample: the draw itself follows that distribution
    d = sp.sample_sizes(p["mean"], p["std"], p["min"], p["max"], 400000, np.random.default_rng(5), correct=False)
    assert d.mean() == pytest.approx(p["mean"], rel=0.005) and d.std() == pytest.approx(p["std"], rel=0.01)
    assert p["min"] <= d.min() and d.max() <= p["max"]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_table1_sample_statistics(seed):
    df = sp.generate_sizes(seed=seed)
    st = sp.size_statistics(df)
    for name, p in PHASES.items():
        row = st.loc[name]
        assert row["count"] == p["count"]
        assert row["mean"] == pytest.approx(p["mean"], rel=0.03)
        assert row["std"] == pytest.approx(p["std"], rel=0.03)
        assert p["min"] <= row["min"] and row["max"] <= p["max"]
        assert abs(row["volume_fraction"] - p["volume_fraction"]) <= 0.01     # 80/20 by volume
    assert len(df) == 4952 and list(df.id) == list(range(1, 4953))
    # the mixture row reproduces Table 1's mixture column (not imposed anywhere)
    assert st.loc["mixture", "mean"] == pytest.approx(3.01, rel=0.01)
    assert st.loc["mixture", "std"] == pytest.approx(1.80, rel=0.01)


def test_same_seed_same_specimen_different_seed_differs(tmp_path):
    a, b, c = (sp.make_loose(tmp_path / n, COMPOSITE, seed=s, scale=0.1) for n, s in (("a", 7), ("b", 7), ("c", 8)))
    assert (tmp_path / "a" / "loose.data").read_bytes() == (tmp_path / "b" / "loose.data").read_bytes()
    assert np.array_equal(a["sizes"].diameter_um, b["sizes"].diameter_um)
    assert not np.array_equal(a["sizes"].diameter_um, c["sizes"].diameter_um)
    assert not np.array_equal(a["positions"], c["positions"])


def test_scale_rounds_counts():
    df = sp.generate_sizes(scale=0.05, seed=3)
    assert (df.type == 1).sum() == round(0.05 * 1751) and (df.type == 2).sum() == round(0.05 * 3201)
    assert sp.scaled_count(3, 0.01) == 1


def test_impossible_volume_split_is_a_clear_error():
    phases = [dict(p, volume_fraction=0.5) for p in sp.TABLE1_PHASES]
    with pytest.raises(RuntimeError, match="volume fraction off"):
        sp.generate_sizes(phases, seed=1, max_tries=20)


# --- (b) measured sizes from a file -------------------------------------------------------------

def test_size_file_input(tmp_path):
    rng = np.random.default_rng(0)
    measured = np.round(rng.uniform(1.25, 5.0, 300), 4)
    path = tmp_path / "al2o3.txt"
    path.write_text("# Al2O3 diameters [um]\n" + "\n".join(map(str, measured)) + "\n")
    al2o3 = {k: v for k, v in PHASES["Al2O3"].items() if k in ("type", "name", *sp.MATERIAL_CONSTANTS)}
    phases = [PHASES["NiAl"], dict(al2o3, file=str(path))]
    df = sp.generate_sizes(phases, seed=2)
    np.testing.assert_array_equal(df[df.type == 2].diameter_um.to_numpy(), measured)
    assert (df.type == 1).sum() == 1751
    sub = sp.generate_sizes(phases, scale=0.5, seed=2)
    d2 = sub[sub.type == 2].diameter_um.to_numpy()
    assert len(d2) == 150 and set(d2) <= set(measured) and len(set(d2)) == 150
    with pytest.raises(ValueError, match=r"bad.txt, line 2: diameter_um -2.0 is outside \[0.001, 10000\] um"):
        (tmp_path / "bad.txt").write_text("1.0\n-2.0\n")
        liggghts_sinter.readers.read_diameters(tmp_path / "bad.txt")


@pytest.mark.slow
def test_cli_size_file_no_compact(tmp_path, capsys):
    """Measured Al2O3 sizes (here: a Table 1 draw) from a file; the 80/20 check still applies."""
    measured = sp.generate_sizes(seed=5).query("type == 2").diameter_um.to_numpy()
    path = tmp_path / "al2o3.txt"
    path.write_text("\n".join(f"{d:.6f}" for d in measured))
    assert cli(["generate", "--out", str(tmp_path / "o"), "--size-file", f"2={path}", "--scale", "0.2",
                "--no-compact"]) == 0
    sizes = pd.read_csv(tmp_path / "o" / "sizes.csv")
    assert list(sizes.columns) == ["id", "type", "diameter_um"]
    d2 = sizes[sizes.type == 2].diameter_um.to_numpy()
    assert len(d2) == 640 and np.isin(d2, np.round(measured, 6)).all()
    v1, v2 = (np.sum(sizes[sizes.type == t].diameter_um ** 3) for t in (1, 2))
    assert abs(v1 / (v1 + v2) - 0.8) <= 0.01
    assert "Al2O3" in capsys.readouterr().out
    assert json.loads((tmp_path / "o" / "checks.json").read_text())["particles"] == len(sizes)
    # statistics that cannot give 80/20 with these sizes: a clear error, exit code 2
    path.write_text("\n".join(["5.5"] * 50))
    assert cli(["generate", "--out", str(tmp_path / "p"), "--size-file", f"2={path}", "--no-compact"]) == 2
    assert "volume fraction off" in capsys.readouterr().err


# --- (c) loose packing and data file ------------------------------------------------------------

@pytest.mark.slow
def test_loose_packing_full_specimen_no_overlap(tmp_path):
    import time
    df = sp.generate_sizes(seed=1)
    d = df.diameter_um.to_numpy() * 1e-6
    t0 = time.perf_counter()
    L, pos = sp.loose_packing(d, 0.3, np.random.default_rng(1))
    assert time.perf_counter() - t0 < 10
    assert np.sum(np.pi * d ** 3 / 6) / L ** 3 == pytest.approx(0.3, rel=1e-12)
    assert pos.min() >= 0 and pos.max() < L
    tree = cKDTree(pos, boxsize=L)        # independent periodic overlap check
    pairs = tree.query_pairs(d.max(), output_type="ndarray")
    dx = pos[pairs[:, 0]] - pos[pairs[:, 1]]
    dx -= L * np.round(dx / L)
    gap = np.linalg.norm(dx, axis=1) - (d[pairs[:, 0]] + d[pairs[:, 1]]) / 2
    assert len(pairs) > 1000 and gap.min() >= 0
    # the data file carries exactly these atoms; mass_scale multiplies the densities
    rho = {p["type"]: p["density"] for p in COMPOSITE}
    sp.write_data(tmp_path / "x.data", L, pos, d, df.type.to_numpy(), rho, mass_scale=100)
    text = (tmp_path / "x.data").read_text().splitlines()
    assert "4952 atoms" in text and "3 atom types" in text and f"0 {L:.17g} zlo zhi" in text
    atoms = np.loadtxt(text[text.index("Atoms") + 2:])
    np.testing.assert_array_equal(atoms[:, 0], np.arange(1, 4953))
    np.testing.assert_array_equal(atoms[:, 2], d)
    np.testing.assert_array_equal(atoms[:, 3], np.where(df.type == 1, 100 * rho[1], 100 * rho[2]))
    np.testing.assert_array_equal(atoms[:, 4:], pos)


def test_loose_packing_rejects_too_large_particle():
    with pytest.raises(ValueError, match="half the box"):
        sp.loose_packing([1.0, 0.1], phi=0.3, rng=np.random.default_rng(0))


# --- (d) isotropy and uniformity helpers ----------------------------------------------------------

def test_fabric_ratio_known_cases():
    axes = np.vstack([np.eye(3), -np.eye(3)])
    assert sp.fabric_anisotropy(axes) == pytest.approx(1.0)
    assert sp.fabric_anisotropy([[0, 0, 1.0], [0, 0, -2.0]] * 5) == pytest.approx(0.0, abs=1e-12)      # all along z
    assert sp.fabric_anisotropy([[1, 0, 0], [0, 2, 0], [-3, 0, 0], [0, -1, 0]]) == pytest.approx(0.0, abs=1e-12)
    # 2:1 weight of z vs x, y: eigenvalues 1/4, 1/4, 1/2
    assert sp.fabric_anisotropy([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, -1]]) == pytest.approx(0.5)
    n = np.random.default_rng(0).normal(size=(20000, 3))
    assert sp.fabric_anisotropy(n) > 0.95


def test_contact_pairs_across_periodic_boundary():
    L = 10.0
    pos = [[0.2, 5, 5], [9.9, 5, 5], [5, 5, 5]]
    pairs, normals = sp.contact_pairs(pos, [0.2, 0.2, 0.2], L)
    assert pairs.tolist() == [[0, 1]]
    np.testing.assert_allclose(normals[0], [-1, 0, 0])
    assert len(sp.contact_pairs(pos, [0.1, 0.1, 0.1], L)[0]) == 0
    assert len(sp.contact_pairs(pos, [0.1, 0.1, 0.1], L, gap=0.6)[0]) == 1


def test_ceramic_uniformity_lattice():
    g = (np.arange(6) + 0.5)
    pos = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T    # 6^3 sites, 8 per cell
    ijk = np.floor(pos).astype(int)
    # checkerboard of particles, ceramic volume 1, NiAl volume 3: every cell 4 * 1 / (4 * 1 + 4 * 3)
    cer = ijk.sum(axis=1) % 2 == 0
    u = sp.ceramic_uniformity(pos, np.where(cer, 1.0, 3.0), cer, 6.0, ncell=3)
    np.testing.assert_allclose(u["fractions"], 0.25)
    assert u["std"] == pytest.approx(0, abs=1e-15) and u["mean"] == pytest.approx(0.25)
    # ceramic only in the first layer of cells along x: fractions 1 there, 0 elsewhere
    cer = ijk[:, 0] < 2
    u = sp.ceramic_uniformity(pos - 3.0, np.ones(len(pos)), cer, [(-3, 3)] * 3, ncell=3)
    f = u["fractions"].reshape(3, 3, 3)
    assert (f[0] == 1).all() and (f[1:] == 0).all() and (u["min"], u["max"]) == (0.0, 1.0)
    assert u["mean"] == pytest.approx(1 / 3)
    # a random mixture of equal particles: expected std ~ sqrt(p(1-p)/n_per_cell)
    vol = np.ones(27 * 400)
    spread = sp.random_mixture_spread(vol, np.arange(len(vol)) % 5 == 0, ncell=3, repeats=100)
    assert spread == pytest.approx(math.sqrt(0.2 * 0.8 / 400), rel=0.1)


def test_script_defaults_follow_the_python_rules(tmp_path):
    """in.generate's documented defaults of dt and gamma are the CLI's rules for the full specimen."""
    import re
    text = sp.GENERATE_SCRIPT.read_text()
    default = {k: float(re.search(rf"^variable {k} +index (\S+)", text, re.M).group(1)) for k in ("dt", "gamma", "phi")}
    loose = sp.make_loose(tmp_path, COMPOSITE, seed=1)
    assert default["dt"] == pytest.approx(loose["dt"], rel=0.03)
    assert default["gamma"] == pytest.approx(loose["gamma"], rel=0.03)
    assert default["phi"] == 0.60
    assert re.search(r"^variable mu_pp +index 0", text, re.M)      # frictionless generation
    assert text.index("variable mu_pp") < text.index("include ${matfile}")
    al2o3 = next(p for p in COMPOSITE if p["name"] == "Al2O3")   # documented default: smallest Al2O3 of Table 1
    assert sp.rayleigh_time(al2o3["min"] * 1e-6, al2o3["density"], al2o3["E"], al2o3["nu"]) == pytest.approx(3.34e-10, rel=0.01)


# --- (d2) dilution of a jammed specimen (A69) ------------------------------------------------------

def _lattice_specimen(folder, n=12, a=1e-6, ceramic_every=5):
    """A simple cubic lattice of touching spheres (diameter a) in its periodic box: packing fraction
    pi/6 and coordination 6 exactly; every ``ceramic_every``-th site type 2, the rest type 1."""
    g = (np.arange(n) + 0.5) * a
    pos = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T
    types = np.where(np.arange(len(pos)) % ceramic_every == 0, 2, 1)
    folder.mkdir(parents=True, exist_ok=True)
    box = [(0.0, n * a)] * 3
    sp.write_data(folder / "dense.data", box, pos, np.full(len(pos), a), types, {1: 5900.0, 2: 3970.0})
    mass = np.pi / 6 * a ** 3 * np.where(types == 2, 3970.0, 5900.0)
    sp.write_dump(folder / "dense.dump", 7, box, pd.DataFrame({"type": types, "x": pos[:, 0], "y": pos[:, 1],
                                                               "z": pos[:, 2], "radius": a / 2, "mass": mass}))
    (folder / "dense.restart").write_text("stale")
    return pos, types


def test_dilution_of_a_lattice_hits_the_target_and_keeps_the_fractions(tmp_path):
    """Sites kept at random with probability p keep on average 6 p of their 6 touching neighbours
    (hand calculation); the packing fraction lands within one sphere of the target, each type's
    volume share stays."""
    from liggghts_sinter.specimen.dilution import dilute_specimen
    pos, types = _lattice_specimen(tmp_path)
    phi_jam, phi = np.pi / 6, 0.30
    res = dilute_specimen(tmp_path, phi, seed=3)
    assert res["jammed_phi"] == pytest.approx(phi_jam, rel=1e-9)
    _, _, kept = liggghts_sinter.read_dump_last(tmp_path / "dense.dump")
    box = read_data_box(tmp_path / "dense.data")
    sphere = np.pi / 6 * 1e-18 / np.prod(box[:, 1] - box[:, 0])       # one sphere's share of the box
    checks = sp.analyse_specimen(tmp_path / "dense.dump", box)
    assert abs(checks["packing_fraction"] - phi) <= sphere
    assert len(kept) == res["kept"] and res["kept"] + res["removed"] == len(pos)
    share = lambda t: np.mean(t == 2)                                  # noqa: E731  equal spheres: volume share = count share
    assert share(kept.type.to_numpy()) == pytest.approx(share(types), abs=2 / len(kept))
    p = phi / phi_jam
    assert checks["coordination"] == pytest.approx(6 * p, abs=0.15)   # std of the mean ~0.03 here
    assert (tmp_path / "jammed.dump").exists() and (tmp_path / "jammed.restart").exists()
    assert not (tmp_path / "dense.restart").exists(), "the jammed restart must not pass as the diluted specimen"
    # the kept particles did not move
    jam = {tuple(np.round(x, 12)) for x in pos}
    assert all(tuple(np.round(x, 12)) in jam for x in kept[["x", "y", "z"]].to_numpy())


def test_dilution_refuses_a_denser_target(tmp_path):
    from liggghts_sinter.specimen.dilution import dilute_specimen
    _lattice_specimen(tmp_path, n=4)
    with pytest.raises(ValueError, match="phi 0.6 must be in"):
        dilute_specimen(tmp_path, 0.6, seed=1)
    assert (tmp_path / "dense.restart").exists(), "a refused dilution leaves the specimen alone"


@pytest.mark.parametrize("args", [["--dilute"], ["--dilute", "--dense", "--phi", "0.4"]])
def test_cli_dilute_needs_phi(tmp_path, capsys, args):
    assert cli(["generate", "--out", str(tmp_path / "s"), "--materials", str(TABLE), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ERROR:") and "--dilute needs --phi" in err[0]


# --- (e) LIGGGHTS compaction end to end -----------------------------------------------------------

def _check_dense(folder, res, loose_sizes, phi=0.60):
    assert res["relaxed"] and res["atoms_lost"] == 0
    assert abs(res["packing_fraction"] - phi) <= 0.02
    assert res["fabric_ratio"] >= 0.8 and res["isotropic"]
    assert res["coordination"] > 2.0, "hardly any (near) contacts: not compacted"
    # the dump holds the loose specimen's particles, unchanged (room temperature: no expansion)
    _, _, atoms = liggghts_sinter.read_dump_last(folder / "dense.dump")
    atoms = atoms.sort_values("id")
    np.testing.assert_allclose(2e6 * atoms.radius.to_numpy(), loose_sizes.diameter_um.to_numpy(), rtol=1e-12)
    np.testing.assert_array_equal(atoms.type.to_numpy(), loose_sizes.type.to_numpy())
    # the relative density LIGGGHTS printed (compute sinter/density) agrees, and it ran at 293.15 K
    thermo = pd.concat(liggghts_sinter.read_log(folder / "log.liggghts"))
    assert thermo["dens[1]"].iloc[-1] == pytest.approx(res["packing_fraction"], rel=1e-6)
    assert thermo["dens[1]"].iloc[0] == pytest.approx(res["phi_loose"], rel=1e-9)
    for name in ("dense.restart", "dense.data", "checks.json"):
        assert (folder / name).exists()


def test_reduced_specimen_compaction(tmp_path):
    res = sp.generate(tmp_path, TABLE, scale=0.04, seed=4, log=lambda *a: None, rho_max=0, **_liggghts())  # generated only (A25)
    assert res["particles"] == 198
    _check_dense(tmp_path, res, pd.read_csv(tmp_path / "sizes.csv"))
    assert json.loads((tmp_path / "checks.json").read_text())["fabric_ratio"] == res["fabric_ratio"]


@pytest.mark.mpi
@pytest.mark.slow
def test_reduced_specimen_compaction_two_ranks_mass_scaled(tmp_path):
    res = sp.generate(tmp_path, TABLE, scale=0.05, seed=3, nprocs=2, mass_scale=100, log=lambda *a: None, rho_max=0,
                      **_liggghts())
    assert res["dt"] == pytest.approx(10 * sp.time_step(pd.read_csv(tmp_path / "sizes.csv"), COMPOSITE), rel=1e-9)
    _check_dense(tmp_path, res, pd.read_csv(tmp_path / "sizes.csv"))


@pytest.mark.slow
def test_diluted_specimen_holds_together(tmp_path):
    """generate(dilute=True) below DILUTE_BELOW_PHI (Table 1 Al2O3): on target, connected
    (coordination well above the contracted gas's ~2), safe in its box pressed to rho_max."""
    al2o3 = [dict(PHASES["Al2O3"], volume_fraction=1.0)]
    res = sp.generate(tmp_path, TABLE, al2o3, scale=0.05, seed=4, phi=0.45, log=lambda *a: None, dilute=True, **_liggghts())
    assert res["ok"] and abs(res["packing_fraction"] - 0.45) <= sp.DILUTE_TOLERANCE
    assert res["dilution"]["jammed_phi"] > 0.62 and res["coordination"] > 3.0
    _, _, atoms = liggghts_sinter.read_dump_last(tmp_path / "dense.dump")
    box = read_data_box(tmp_path / "dense.data")
    L = box[:, 1] - box[:, 0]
    solid = float(np.sum(4 / 3 * np.pi * atoms.radius.to_numpy() ** 3))
    r1, r2 = np.sort(atoms.radius.to_numpy())[-2:]
    chk = sp.box_safety.periodic_image_check(L, solid, r1, r2, expansion=res["periodic_images"]["expansion"])
    assert chk["safe"], chk


@pytest.mark.slow
def test_full_table1_specimen(tmp_path):
    res = sp.generate(tmp_path, TABLE, seed=1, log=lambda *a: None, **_liggghts())
    assert res["particles"] == 4952
    _check_dense(tmp_path, res, pd.read_csv(tmp_path / "sizes.csv"))
    assert res["fabric_ratio_overlaps"] >= 0.8, "strictly overlapping pairs (gap 0) are isotropic too"
    # uniformity at 3^3 sub-cells: no more dispersed than a random mixture (its std ~0.064 here)
    assert res["uniform"], (res["cell_fraction_std"], res["random_mixture_std"], res["cell_max_deviation"])
    assert 0.04 < res["random_mixture_std"] < 0.09
    assert res["cell_fraction_std"] <= 1.5 * res["random_mixture_std"]
    assert res["ok"]


def test_cli_phases_and_what_the_compaction_needs(tmp_path, capsys, monkeypatch):
    """--phases 1 is pure NiAl with its Table 1 count; bad phases, a missing material file or binary,
    and a usage error are one ERROR line with exit code 2, before anything is written."""
    table = ["--materials", str(TABLE)]
    assert cli(["generate", "--out", str(tmp_path / "ni"), *table, "--phases", "1", "--scale", "0.5", "--no-compact"]) == 0
    sizes = pd.read_csv(tmp_path / "ni" / "sizes.csv")
    assert set(sizes.type) == {1} and len(sizes) == round(0.5 * 1751)
    capsys.readouterr()
    monkeypatch.setenv("LIGGGHTS_BIN", str(liggghts_binary()))
    for argv, words in ((["--phases", "1,3"], "give distinct types from [1, 2]"),
                        (["--phases", "2,2"], "give distinct types"),
                        (["--materials", str(tmp_path / "nope.toml")], "nope.toml"),
                        (["--liggghts", str(tmp_path / "nobin")], "nobin"),
                        (["--phases", "x"], "--phases")):
        assert cli(["generate", "--out", str(tmp_path / "bad"), "--scale", "0.1", *table, *argv]) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("ERROR:") and err.count("\n") == 1 and words in err, (argv, err)
    assert not (tmp_path / "bad").exists()
