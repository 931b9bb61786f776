"""The densely packed specimen of Sec. 3.1 (`liggghts-sinter generate --dense`, A32): frictionless
contraction to the jam, one step back, relaxed. Checked independently of LIGGGHTS' computes: the
specimen's Hertz virial pressure from its overlaps (Eq. 1-3, Eq. 2 moduli of the material table),
and what it is for: the loading of the cycle (stage 1, 30 MPa with friction) reaches a density
the loose start (phi 0.60: 0.689 on the full specimen) cannot."""
import json
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

import liggghts_sinter
from liggghts_sinter import specimen as sp
from liggghts_sinter.readers import read_data_box, read_dump_last
from harness import MATERIALS, after_loading, liggghts_binary, material_table

pytestmark = pytest.mark.slow
# measured (scale 0.1 seed 4, 495 particles): after loading rho_rel 0.666 from phi 0.60 (441 contacts),
# 0.709 from the jam (0.705) one step back; half the density gain is required
DENSER_BY = 0.02
MORE_CONTACTS_BY = 1.3


@pytest.fixture(scope="module")
def dense(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dense")
    res = sp.generate(out, MATERIALS / "nial_al2o3.toml", scale=0.1, seed=4, mass_scale=1e10,
                      phi=sp.DENSE_PHI_MAX, jam_pressure=sp.JAM_PRESSURE, liggghts=liggghts_binary())
    assert res["ok"], res
    return out


def hertz_virial_pressure(folder: Path) -> float:
    """-(1/3V) sum over overlapping pairs of F_n |d| with the Hertz force 4/3 E sqrt(R*) u^1.5 [Pa]."""
    _, _, atoms = read_dump_last(folder / "dense.dump")
    box = np.array([hi - lo for lo, hi in read_data_box(folder / "dense.data")])
    lo = np.array([lo for lo, _ in read_data_box(folder / "dense.data")])
    x = np.mod(atoms[["x", "y", "z"]].to_numpy() - lo, box)
    r = atoms.radius.to_numpy()
    t = atoms.type.to_numpy()
    table = material_table()
    tree = cKDTree(x, boxsize=box)
    virial = 0.0
    for i, j in tree.query_pairs(2 * r.max()):
        d = x[j] - x[i]
        d -= box * np.round(d / box)
        dist = np.linalg.norm(d)
        u = r[i] + r[j] - dist
        if u > 0:
            reff = r[i] * r[j] / (r[i] + r[j])
            virial += 4 / 3 * table.effective_modulus(int(t[i]), int(t[j])) * np.sqrt(reff) * u ** 1.5 * dist
    return virial / (3 * np.prod(box))


def test_dense_specimen_is_one_step_below_its_jam_and_stress_free(dense):
    res = json.loads((dense / "checks.json").read_text())
    log = (dense / "log.liggghts").read_text()
    settled = [(float(a), float(b)) for a, b in
               re.findall(r"^densify: packing fraction (\S+) pressure (\S+) Pa", log, re.M)]
    assert len(settled) >= 2, "the densification took no step"
    *before, (phi_jam, p_jam) = settled
    # the protocol: every step before the last settled below the jam pressure, the last above it
    assert all(p < sp.JAM_PRESSURE for _, p in before) and p_jam >= sp.JAM_PRESSURE
    assert res["jammed_at"] == pytest.approx(phi_jam)
    assert sp.DENSE_PHI_START < phi_jam <= sp.DENSE_PHI_MAX
    assert res["packing_fraction"] == pytest.approx(phi_jam - sp.JAM_DPHI, abs=1e-9)
    # stress free, from the overlaps alone: far below the jam pressure (1 MPa)
    assert hertz_virial_pressure(dense) < 0.01 * sp.JAM_PRESSURE


def test_loading_the_dense_specimen_beats_the_loose_start(dense, tmp_path):
    """The same sizes and seed from phi 0.60 (the default) and from the jam, loaded to 30 MPa at the
    fixed time scale 1000 (time_scale_adapt 0: this compares the packings; the adaptive loading's
    overshoot of the punch at the end of stage 1, up to +4.3 % on a dense specimen, is A70's)."""
    loose = tmp_path / "loose"
    assert sp.generate(loose, MATERIALS / "nial_al2o3.toml", scale=0.1, seed=4, mass_scale=1e10,
                       liggghts=liggghts_binary())["ok"]
    a, b = after_loading(loose, tmp_path / "a", time_scale_adapt=0), after_loading(dense, tmp_path / "b", time_scale_adapt=0)
    assert a["p_zz"] == pytest.approx(30e6, rel=0.02) and b["p_zz"] == pytest.approx(30e6, rel=0.02)
    # denser, and more contacts per particle: the start the paper's sintering begins from
    assert b["rho_rel"] > a["rho_rel"] + DENSER_BY
    contacts = lambda row: sum(row[c] for c in ("n_11", "n_12", "n_22"))   # noqa: E731
    assert contacts(b) > MORE_CONTACTS_BY * contacts(a)
