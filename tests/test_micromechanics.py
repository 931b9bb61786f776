"""Micromechanics of Sec. 3.4 (liggghts_sinter.compute.micromechanics: Eq. 17-18, Fig. 12-15, residual stresses)
and the size-distribution figure of Fig. 4/5 (liggghts_sinter.plotting.size_figures, CLI ``sizes``), on hand-built data."""
import numpy as np
import pandas as pd
import pytest

from liggghts_sinter.compute import micromechanics as mm
from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.plotting.common import write_figure
from liggghts_sinter.plotting.size_figures import plot_size_distribution, size_distribution
from liggghts_sinter.pair_history import CONTACT_COLUMNS

# Particles: 1, 2, 3, 7 NiAl (7 has no contact), 4, 5 Al2O3, 6 a wall particle (type 3).
TYPES = pd.Series({1: 1, 2: 1, 3: 1, 4: 2, 5: 2, 6: 3, 7: 1})
RADII = pd.Series({1: 2e-6, 2: 3e-6, 3: 4e-6, 4: 1e-6, 5: 1.5e-6, 6: 10e-6, 7: 2e-6})
# id1 id2 periodic state neck[m] uv pair                 r_min   a/r_min
ROWS = [
    (1, 2, 0, 2, 1.04e-6, 0, 101),  # A NiAl-NiAl    2e-6    0.52  bond
    (2, 3, 0, 1, 0.66e-6, 0, 101),  # B NiAl-NiAl    3e-6    0.22  sintering
    (1, 4, 0, 2, 0.82e-6, 0, 102),  # C mixed        1e-6    0.82  bond
    (3, 5, 1, 0, 0.0, 0, 102),      # D mixed        1.5e-6  0.00  compaction (periodic)
    (2, 1, 0, 0, 0.0, 0, 101),      # duplicate of A from another rank, ids swapped: dropped
    (4, 5, 0, 1, 0.47e-6, 0, 202),  # E Al2O3-Al2O3  1e-6    0.47  sintering
    (3, 6, 0, 2, 5e-6, 0, 103),     # wall contact: ignored
    (2, 4, 0, 1, 0.32e-6, 0, 102),  # H mixed        1e-6    0.32  sintering
]
LABELS = ["NiAl-NiAl", "Al2O3-Al2O3", "NiAl-Al2O3"]


@pytest.fixture
def contacts():
    return pd.DataFrame(ROWS, columns=CONTACT_COLUMNS[:7])   # id1 .. pair; u_prev, u_ref not needed here


def test_unique_contacts_keeps_first_of_each_unordered_pair(contacts):
    u = mm.unique_contacts(contacts)
    assert len(u) == 7                                  # 8 rows, one duplicate
    assert not ((u.id1 == 2) & (u.id2 == 1)).any()
    assert u.loc[(u.id1 == 1) & (u.id2 == 2), "state"].item() == 2     # the first row, not the copy


def test_contact_counts(contacts):
    # NiAl-NiAl: A, B = 2; Al2O3-Al2O3: E = 1; mixed: C, D, H = 3 (duplicate and wall contact left out)
    n = mm.contact_counts(contacts, TYPES)
    assert list(n.index) == LABELS
    assert n.to_dict() == {"NiAl-NiAl": 2, "Al2O3-Al2O3": 1, "NiAl-Al2O3": 3}


def test_coordination_numbers_eq17_eq18(contacts):
    n = mm.coordination_numbers(contacts, TYPES)
    # Eq. (17): N_c = 2 + 1 + 3 = 6 contacts, N_p = 6 phase particles (1, 2, 3, 7 NiAl; 4, 5 Al2O3)
    assert n["all"] == pytest.approx(2 * 6 / 6)                 # 2.0
    # Eq. (18): NiAl  (2 N_NiAl-NiAl + N_mixed) / N_p^NiAl  = (2*2 + 3) / 4 = 7/4
    assert n["NiAl"] == pytest.approx(7 / 4)
    #           Al2O3 (2 N_Al2O3-Al2O3 + N_mixed) / N_p^Al2O3 = (2*1 + 3) / 2 = 5/2
    assert n["Al2O3"] == pytest.approx(5 / 2)
    # sum_k N_p^k n_c^k = 2 N_c
    assert 4 * n["NiAl"] + 2 * n["Al2O3"] == pytest.approx(2 * 6)


def test_coordination_three_phases():
    """Generalised Eq. (18): phase 3 included as a phase; one contact of each of 1-1, 1-3, 2-3."""
    c = pd.DataFrame({"id1": [1, 1, 2], "id2": [2, 3, 3]})
    types = pd.Series({1: 1, 2: 1, 3: 3, 4: 2})
    n = mm.coordination_numbers(c, types, {1: "A", 2: "B", 3: "C"})
    # A: (2*1 + 2 mixed A-C) / 2 = 2; B: 0 / 1 = 0; C: (0 + 2) / 1 = 2; all: 2*3 / 4 = 1.5
    assert n.to_dict() == pytest.approx({"all": 1.5, "A": 2.0, "B": 0.0, "C": 2.0})


@pytest.mark.parametrize("types", [TYPES, None], ids=["atom_types", "pair_column"])
def test_normalized_neck_and_mean_by_pair(contacts, types):
    n = mm.normalized_neck(contacts, RADII, types)
    assert len(n) == 6
    row = n[(n.id1 == 3) & (n.id2 == 5)].iloc[0]
    assert (row.pair_type, row.r_min) == ("NiAl-Al2O3", 1.5e-6)
    m = mm.mean_normalized_neck_by_pair(contacts, RADII, types)
    assert m["NiAl-NiAl"] == pytest.approx((0.52 + 0.22) / 2)             # 0.37
    assert m["NiAl-Al2O3"] == pytest.approx((0.82 + 0.0 + 0.32) / 3)      # 0.38
    assert m["Al2O3-Al2O3"] == pytest.approx(0.47)
    assert m["all"] == pytest.approx((0.52 + 0.22 + 0.82 + 0.0 + 0.32 + 0.47) / 6)
    # only sintering necks and bonds (states 1, 2): D (0.0) drops out of the mixed mean
    m12 = mm.mean_normalized_neck_by_pair(contacts, RADII, types, states=(1, 2))
    assert m12["NiAl-Al2O3"] == pytest.approx((0.82 + 0.32) / 2)


@pytest.mark.parametrize("types", [TYPES, None], ids=["atom_types", "pair_column"])
def test_equilibrium_fraction(contacts, types):
    f = mm.equilibrium_fraction(contacts, types)
    # state 2: NiAl-NiAl A of (A, B); mixed C of (C, D, H); Al2O3 none of (E); all 2 of 6
    assert f.to_dict() == pytest.approx({"NiAl-NiAl": 1 / 2, "Al2O3-Al2O3": 0.0, "NiAl-Al2O3": 1 / 3,
                                         "all": 2 / 6})


def test_neck_histograms(contacts):
    h = mm.neck_histograms(contacts, RADII, TYPES)
    assert len(h) == 20 and h.bin_lo.iloc[10] == pytest.approx(0.5)
    # bins of width 0.05: 0.52 -> 10, 0.22 -> 4, 0.82 -> 16, 0.0 -> 0, 0.32 -> 6, 0.47 -> 9
    def nonzero(col):
        return {i: int(v) for i, v in enumerate(h[col]) if v}
    assert nonzero("NiAl-NiAl") == {4: 1, 10: 1}
    assert nonzero("NiAl-Al2O3") == {0: 1, 6: 1, 16: 1}
    assert nonzero("Al2O3-Al2O3") == {9: 1}
    assert nonzero("all") == {0: 1, 4: 1, 6: 1, 9: 1, 10: 1, 16: 1}
    assert h.attrs["outside"]["all"] == 0
    h2 = mm.neck_histograms(contacts, RADII, TYPES, bins=[0.0, 0.5])   # 0.52, 0.82 fall outside
    assert h2["all"].tolist() == [4] and h2.attrs["outside"]["all"] == 2


def test_residual_stress_by_phase():
    r = np.array([1e-6, 2e-6, 1e-6, 5e-6])
    vol = 4 / 3 * np.pi * r ** 3
    sigma = np.array([[100e6, 0, 0, 10e6, 0, 0],        # NiAl
                      [200e6, 30e6, 0, 0, 0, 0],        # NiAl
                      [-300e6, -300e6, -300e6, 0, 0, 0],  # Al2O3
                      [1e9, 1e9, 1e9, 1e9, 1e9, 1e9]])   # wall: ignored
    atoms = pd.DataFrame(sigma * vol[:, None], columns=[f"c_s[{i}]" for i in range(1, 7)])
    atoms["type"], atoms["radius"], atoms["id"] = [1, 1, 2, 3], r, [1, 2, 3, 4]
    v = mm.residual_stress_by_phase(atoms)             # c_s[1..6] found by itself; volume average
    assert v.loc["NiAl", "xx"] == pytest.approx((100e6 * vol[0] + 200e6 * vol[1]) / (vol[0] + vol[1]))
    assert v.loc["all", "xx"] == pytest.approx((100e6 * vol[0] + 200e6 * vol[1] - 300e6 * vol[2]) / vol[:3].sum())
    assert v.loc["Al2O3", "hydrostatic"] == pytest.approx(-300e6)
    with pytest.raises(ValueError, match="weighting"):
        mm.residual_stress_by_phase(atoms, weighting="mass")
    s = mm.residual_stress_by_phase(atoms, weighting="particle")
    assert s.loc["NiAl", "xx"] == pytest.approx(150e6)
    assert s.loc["NiAl", "yy"] == pytest.approx(15e6)
    assert s.loc["NiAl", "xy"] == pytest.approx(5e6)
    assert s.loc["Al2O3", "hydrostatic"] == pytest.approx(-300e6)
    assert s.loc["all", "xx"] == pytest.approx(0.0, abs=1e-3)   # (100 + 200 - 300) / 3
    assert s["count"].to_dict() == {"NiAl": 2, "Al2O3": 1, "all": 3}
    raw = mm.residual_stress_by_phase(atoms, per_volume=False, columns=[f"c_s[{i}]" for i in range(1, 7)])
    assert raw.loc["Al2O3", "xx"] == pytest.approx(-300e6 * vol[2])


def test_missing_columns_and_ids_are_clear_errors(contacts):
    with pytest.raises(ValueError, match="neck"):
        mm.normalized_neck(contacts.drop(columns="neck"), RADII, TYPES)
    with pytest.raises(ValueError, match="id2"):
        mm.contact_counts(contacts.drop(columns="id2"), TYPES)
    with pytest.raises(ValueError, match="state"):
        mm.equilibrium_fraction(contacts.drop(columns="state"), TYPES)
    with pytest.raises(ValueError, match="pair"):          # no atom_types: the pair code is needed
        mm.equilibrium_fraction(contacts.drop(columns="pair"))
    with pytest.raises(ValueError, match="id.*8"):
        mm.contact_counts(pd.concat([contacts, pd.DataFrame([(7, 8, 0, 0, 0, 0, 101)], columns=CONTACT_COLUMNS[:7])]),
                          TYPES)
    atoms = pd.DataFrame({"type": [1], "sxx": [1.0], "syy": [1.0], "szz": [1.0],
                          "sxy": [0.0], "sxz": [0.0], "syz": [0.0]})
    with pytest.raises(ValueError, match="radius"):
        mm.residual_stress_by_phase(atoms)
    with pytest.raises(ValueError, match="syz"):
        mm.residual_stress_by_phase(atoms.drop(columns="syz"), per_volume=False)
    with pytest.raises(ValueError, match="diameter_um"):
        size_distribution(pd.DataFrame({"type": [1], "d": [1.0]}))


# --- Fig. 4 / 5 -------------------------------------------------------------------------------

def test_size_distribution_hand_example():
    t = size_distribution(pd.DataFrame({"type": [1, 1, 1], "diameter_um": [1.0, 1.0, 2.0]}))
    assert t.bin_lo_um.tolist() == [1.0, 2.0] and t.bin_hi_um.tolist() == [2.0, 3.0]
    assert t.NiAl_number.tolist() == [2 / 3, 1 / 3]
    assert t.NiAl_volume.tolist() == [2 / 10, 8 / 10]        # 1 + 1 of 1 + 1 + 8 (d^3)
    assert t.mixture_volume.tolist() == [2 / 10, 8 / 10]


def test_size_distribution_sums_to_one_per_phase():
    rng = np.random.default_rng(3)
    d = np.concatenate([rng.uniform(1.5, 18, 50), rng.uniform(1.25, 5.9, 80)])
    sizes = pd.DataFrame({"type": [1] * 50 + [2] * 80, "diameter_um": d})
    t = size_distribution(sizes, bins=np.arange(1, 20, 0.5))
    for g in ("NiAl", "Al2O3", "mixture"):
        for kind in ("number", "volume"):
            assert t[f"{g}_{kind}"].sum() == pytest.approx(1.0)
    assert t.Al2O3_number[t.bin_lo_um >= 6].sum() == 0
    # the mixture is the count-weighted combination of the phases
    assert np.allclose(t.mixture_number, (50 * t.NiAl_number + 80 * t.Al2O3_number) / 130)
    with pytest.raises(ValueError, match="within"):
        size_distribution(sizes, bins=[2, 10, 20])


def test_write_figure(tmp_path):
    t = size_distribution(pd.DataFrame({"type": [1, 2, 2], "diameter_um": [3.0, 1.5, 2.5]}))
    csv, png = write_figure(t, tmp_path, "sd", plot_size_distribution)
    pd.testing.assert_frame_equal(pd.read_csv(csv), t, check_exact=True)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000


def test_cli_sizes(tmp_path, capsys):
    rng = np.random.default_rng(1)
    sizes = pd.DataFrame({"id": range(1, 31), "type": [1] * 10 + [2] * 20,
                          "diameter_um": np.concatenate([rng.uniform(1.5, 9, 10), rng.uniform(1.25, 5.8, 20)])})
    path = tmp_path / "sizes.csv"
    sizes.to_csv(path, index=False)
    assert cli(["sizes", str(path), "--out", str(tmp_path / "fig")]) == 0
    out = capsys.readouterr().out
    assert "NiAl" in out and "Al2O3" in out and "mixture" in out and "(3.97)" in out
    png = tmp_path / "fig" / "fig04_05_size_distribution.png"
    assert png.stat().st_size > 5000
    table = pd.read_csv(tmp_path / "fig" / "fig04_05_size_distribution.csv")
    pd.testing.assert_frame_equal(table, size_distribution(pd.read_csv(path)), check_exact=True)
    assert table.NiAl_number.sum() == pytest.approx(1) and table.Al2O3_volume.sum() == pytest.approx(1)


def test_cli_sizes_missing_column(tmp_path, capsys):
    path = tmp_path / "sizes.csv"
    pd.DataFrame({"id": [1], "type": [1], "d": [2.0]}).to_csv(path, index=False)
    assert cli(["sizes", str(path)]) == 2
    assert "diameter_um" in capsys.readouterr().err
    assert not (tmp_path / "fig04_05_size_distribution.png").exists()
