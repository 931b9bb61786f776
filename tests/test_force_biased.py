"""The force-biased packing (liggghts_sinter.specimen.force_biased): jammed states checked
independently of the module (brute force and own KD-tree passes for overlaps, contacts, fabric)
against physical facts: equal spheres jam in the random-close-packing range 0.62-0.66 (Berryman
1983; force-biased packings ~0.64), a broad mixture packs denser, the contact network of a random
packing is isotropic. The kernel library and numpy: no LIGGGHTS."""
import json

import numpy as np
import pytest
from scipy.spatial import cKDTree

from liggghts_sinter import specimen as sp
from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.readers import read_data_box, read_dump_last
from liggghts_sinter.specimen.force_biased import force_biased_packing
from harness import MATERIALS

OVERLAP_TOL = 1e-4      # largest overlap allowed in the final state / the smaller radius
GAP = 0.01              # contacts: gap < GAP (r_i + r_j), as analyse_specimen
TABLE = MATERIALS / "nial_al2o3.toml"


def _box_for(radii, phi):
    """Cube edge at packing fraction phi (the packer keeps the box and scales the radii)."""
    return (np.sum(4 / 3 * np.pi * radii ** 3) / phi) ** (1 / 3)


def _separations(x, r, L, reach):
    """(i, j, distance) of pairs closer than reach (r_i + r_j) by an own periodic KD-tree pass."""
    tree = cKDTree(np.mod(x, L), boxsize=np.full(3, L))
    p = tree.query_pairs(2 * reach * r.max(), output_type="ndarray")
    d = x[p[:, 1]] - x[p[:, 0]]
    d -= L * np.round(d / L)
    dist = np.linalg.norm(d, axis=1)
    keep = dist < reach * (r[p[:, 0]] + r[p[:, 1]])
    return p[keep, 0], p[keep, 1], dist[keep], d[keep]


def _brute_force_worst_overlap(x, r, L):
    """Largest overlap / the smaller radius over all pairs (minimum image), row by row."""
    worst = -np.inf
    for k in range(len(r) - 1):
        d = x[k + 1:] - x[k]
        d -= L * np.round(d / L)
        u = (r[k] + r[k + 1:] - np.linalg.norm(d, axis=1)) / np.minimum(r[k], r[k + 1:])
        worst = max(worst, u.max())
    return worst


def _fabric_ratio(normals):
    w = np.linalg.eigvalsh(normals.T @ normals / len(normals))
    return w[0] / w[-1]


@pytest.fixture(scope="module")
def monodisperse():
    r = np.full(1000, 1e-6)
    L = _box_for(r, 0.3)
    x, scale, info = force_biased_packing(r, L, seed=1)
    return r, L, x, scale, info


@pytest.fixture(scope="module")
def mixture():
    """Table 1's distributions at scale 0.4 (1980 particles; seed 2: its two largest fit the box)."""
    sizes = sp.generate_sizes(sp.TABLE1_PHASES, scale=0.4, seed=2)
    r = sizes.diameter_um.to_numpy() * 0.5e-6
    L = _box_for(r, 0.3)
    x, scale, info = force_biased_packing(r, L, seed=1)
    return r, L, x, scale, info, sizes.type.to_numpy()


def test_equal_spheres_jam_at_random_close_packing_without_overlap(monodisperse):
    r, L, x, scale, info = monodisperse
    assert info["jammed"] and info["stopped"] == "jammed"
    phi = np.sum(4 / 3 * np.pi * (scale * r) ** 3) / L ** 3
    assert phi == pytest.approx(info["packing_fraction"], rel=1e-12)
    assert 0.62 <= phi <= 0.66, phi
    assert _brute_force_worst_overlap(x, scale * r, L) <= OVERLAP_TOL
    assert np.all((x >= 0) & (x < L))
    # jammed, not merely overlap-free: the near-contact network is about isostatic (2 x 3 = 6)
    i, j, _, _ = _separations(x, scale * r, L, 1 + GAP)
    assert 5.0 <= 2 * len(i) / len(r) <= 8.0


def test_table1_mixture_jams_denser_isotropic_and_without_overlap(mixture, monodisperse):
    r, L, x, scale, info, types = mixture
    assert info["jammed"]
    rs = scale * r
    phi = np.sum(4 / 3 * np.pi * rs ** 3) / L ** 3
    assert phi == pytest.approx(info["packing_fraction"], rel=1e-12)
    assert phi > monodisperse[4]["packing_fraction"] + 0.03, "a broad mixture packs denser than equal spheres"
    assert phi < 0.80
    i, j, dist, d = _separations(x, rs, L, 1.0)
    worst = np.max((rs[i] + rs[j] - dist) / np.minimum(rs[i], rs[j]), initial=0.0)
    assert worst <= OVERLAP_TOL
    assert info["max_overlap"] <= OVERLAP_TOL
    i, j, dist, d = _separations(x, rs, L, 1 + GAP)
    assert _fabric_ratio(d / dist[:, None]) >= sp.FABRIC_MIN
    z = np.bincount(np.r_[i, j], minlength=len(r))
    # the large NiAl particles touch many small ones; every phase is in the network
    assert z[types == 1].mean() > z[types == 2].mean() > 2.0


def test_deterministic_for_a_seed():
    r = np.random.default_rng(5).uniform(0.5e-6, 1.5e-6, 300)
    L = _box_for(r, 0.3)
    a = force_biased_packing(r, L, seed=3)
    b = force_biased_packing(r, L, seed=3)
    c = force_biased_packing(r, L, seed=4)
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1] == b[1] and a[2]["iterations"] == b[2]["iterations"]
    assert not np.allclose(a[0], c[0])


def test_stops_at_the_iteration_cap_and_says_so():
    r = np.full(200, 1e-6)
    x, scale, info = force_biased_packing(r, _box_for(r, 0.3), seed=1, max_iterations=20)
    assert not info["jammed"] and info["stopped"] == "max_iterations" and info["iterations"] == 20
    # the inner radii do not overlap even so: scale is the largest factor without overlap
    assert _brute_force_worst_overlap(x, scale * r, _box_for(r, 0.3)) <= OVERLAP_TOL


def test_a_box_of_given_lengths_from_given_start_positions():
    r = np.full(400, 1e-6)
    lengths = np.array([1.0, 1.0, 1.5]) * _box_for(r, 0.3 * 1.5)      # packing fraction 0.3
    start = np.random.default_rng(2).uniform(0, 1, (400, 3)) * lengths
    x, scale, info = force_biased_packing(r, lengths, positions=start)
    assert info["jammed"] and np.all((x >= 0) & (x < lengths))
    assert info["packing_fraction"] == pytest.approx(np.sum(4 / 3 * np.pi * (scale * r) ** 3) / np.prod(lengths))


@pytest.mark.parametrize("radii,box,match", [
    (np.array([1.0, -1.0, 1.0]), 10.0, "radii must be positive"),
    (np.array([1.0, np.nan, 1.0]), 10.0, "radii must be positive"),
    (np.array([1.0]), 10.0, "at least 2 radii"),
    (np.ones(10), 0.0, "box lengths must be positive"),
    (np.ones(10), [10.0, -1.0, 10.0], "box lengths must be positive"),
    (np.ones(10), 30.0, "reach half the shortest box length"),     # 10 spheres: always too few
])
def test_bad_input_raises_naming_it(radii, box, match):
    with pytest.raises(ValueError, match=match):
        force_biased_packing(radii, box)


def test_bad_positions_and_parameters_raise():
    with pytest.raises(ValueError, match="positions"):
        force_biased_packing(np.ones(100), 50.0, positions=np.zeros((99, 3)))
    with pytest.raises(ValueError, match="max_iterations"):
        force_biased_packing(np.ones(100), 50.0, max_iterations=0)


def test_generate_with_the_force_biased_packer_keeps_the_sizes(tmp_path):
    """generate(packer="force-biased"): no LIGGGHTS; the box is scaled, the Table 1 sizes kept."""
    # seed 1: at 495 particles one 18 um NiAl can fill a uniformity sub-cell (seed 4 fails that check)
    res = sp.generate(tmp_path, TABLE, scale=0.1, seed=1, phi=sp.DENSE_PHI_MAX, log=lambda *a: None,
                      rho_max=0, packer="force-biased")
    assert res["packer"] == "force-biased" and res["relaxed"] is None and res["packing"]["jammed"]
    assert res["ok"], {k: res[k] for k in ("isotropic", "uniform", "packing_fraction", "atoms_lost")}
    sizes = np.loadtxt(tmp_path / "sizes.csv", delimiter=",", skiprows=1)
    _, _, atoms = read_dump_last(tmp_path / "dense.dump")
    np.testing.assert_allclose(2e6 * atoms.sort_values("id").radius.to_numpy(), sizes[:, 2], rtol=1e-12)
    box = read_data_box(tmp_path / "dense.data")
    L = box[:, 1] - box[:, 0]
    assert res["packing_fraction"] == pytest.approx(np.sum(4 / 3 * np.pi * atoms.radius ** 3) / np.prod(L))
    assert res["packing_fraction"] == pytest.approx(res["packing"]["packing_fraction"], rel=1e-9)
    assert (tmp_path / "packed.data").read_text() == (tmp_path / "dense.data").read_text()
    assert json.loads((tmp_path / "checks.json").read_text())["ok"]


def test_cli_packer_flag(tmp_path, capsys):
    assert cli(["generate", "--out", str(tmp_path / "s"), "--materials", str(TABLE), "--scale", "0.1",
                "--rho-max", "0", "--packer", "force-biased"]) == 0
    assert "force-biased packing:" in capsys.readouterr().out
    assert cli(["generate", "--out", str(tmp_path / "t"), "--materials", str(TABLE), "--packer", "nope"]) == 2
    assert "invalid choice: 'nope'" in capsys.readouterr().err
