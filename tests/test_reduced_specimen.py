"""Reduced specimens that cannot outgrow their pressed box (issue 14, A25-A27): the rule
(box_safety.periodic_image_check and its C++ twin periodic_image_rule.h) against hand calculations
and against each other, the generator's remedies and refusal, the start-of-run check of fix
sinter/press on a hand-built data file, the runtime message on 2 ranks, and the reduced cycle of
the tests on 1 and 2 ranks from the same specimen."""
from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import integrate

import liggghts_sinter
from harness import MATERIALS, REDUCED_PROCESS, REDUCED_RESTART_EVERY, REDUCED_RESUME_STEP, REPO, check_finite_thermo, cycle_rows, unique_pairs, liggghts_binary, material_include, material_table, materials, mpi_env, \
    precise_cycle, preamble, run_liggghts
from liggghts_sinter import specimen as sp
from liggghts_sinter.readers import read_data_box
from liggghts_sinter.specimen import box_safety as bs

TABLE = MATERIALS / "nial_al2o3.toml"
COMPOSITE = sp.table1_phases(material_table())     # Table 1 phases with the table's constants
DENSITY = {p["type"]: p["density"] for p in COMPOSITE}

UM = 1e-6
E_HAND = 1 + 11.5e-6 * 1380          # NiAl radius at 1400 degC / at 20 degC
F_HAND = 1.02                        # bond range (contact_distance_factor)


# --- the rule against hand calculations ----------------------------------------------------------

def test_rule_on_the_issues_numbers():
    """18.61 um and 11.2 um particles, 40 um box pressed to a 25 um height (issue 14)."""
    r1, r2 = 18.61 / 2 * UM, 11.2 / 2 * UM
    volume = 40 * 40 * 25 * 1.02 * UM ** 3               # solid volume that gives H = 25 um at rho 1.02
    chk = bs.periodic_image_check([40 * UM] * 3, volume, r1, r2, expansion=E_HAND)
    assert chk["lengths"] == pytest.approx((40 * UM, 40 * UM, 25 * UM), rel=1e-12)
    assert chk["axis"] == "z" and chk["shortest"] == pytest.approx(25 * UM, rel=1e-12)
    assert chk["required"] == pytest.approx(2 * F_HAND * E_HAND * 14.905 * UM, rel=1e-12)
    assert chk["required"] == pytest.approx(30.888 * UM, abs=1e-3 * UM) and not chk["safe"]
    # the issue's bare geometry (no range, no expansion): 157 fits between two images once r1 + r2 > H / 2
    bare = bs.periodic_image_check([40 * UM] * 3, volume, r1, r2, bond_range=1.0, expansion=1.0)
    assert bare["required"] / 2 == pytest.approx(14.905 * UM) and not bare["safe"]
    # pressed only to 32 um: safe; the lateral lengths of a narrow box decide (x first of equal ones)
    assert bs.periodic_image_check([40 * UM] * 3, 40 * 40 * 32 * 1.02 * UM ** 3, r1, r2, expansion=E_HAND)["safe"]
    narrow = bs.periodic_image_check([30 * UM, 30 * UM, 60 * UM], 30 * 30 * 70 * 1.02 * UM ** 3, r1, r2,
                                    expansion=E_HAND)
    assert narrow["lengths"][2] == pytest.approx(60 * UM) and narrow["axis"] == "x" and not narrow["safe"]
    # rho_max 0 (or below the present density): the present box only
    present = bs.periodic_image_check([40 * UM, 40 * UM, 31 * UM], 1 * UM ** 3, r1, r2, rho_max=0)
    assert present["lengths"][2] == 31 * UM and present["safe"]


CPP_TWIN = r"""
#include "periodic_image_rule.h"
#include <cstdio>
int main() {
  double lx, ly, lz, v, r1, r2, rho, f, e;
  long a, b;
  std::printf("%.17g\n", LIGGGHTS_SINTER::RHO_MAX);
  while (std::scanf("%lf %lf %lf %lf %lf %lf %lf %lf %lf %ld %ld", &lx, &ly, &lz, &v, &r1, &r2, &rho, &f, &e, &a, &b) == 11) {
    LIGGGHTS_SINTER::ImageCheck c = LIGGGHTS_SINTER::periodic_image_check(lx, ly, lz, v, r1, r2, rho, f, e);
    std::printf("%d %d %.17g %.17g %.17g %.17g %.17g\n%s\n", c.safe ? 1 : 0, c.axis, c.shortest, c.required,
                c.lengths[0], c.lengths[1], c.lengths[2], LIGGGHTS_SINTER::image_message(c, a, b, r1, r2).c_str());
  }
}
"""


def test_python_and_cpp_twins_agree(tmp_path):
    """The same inputs through both twins: same verdict, numbers and message; same constants."""
    cxx = shutil.which("g++") or shutil.which("c++")
    src = tmp_path / "twin.cpp"
    src.write_text(CPP_TWIN)
    subprocess.run([cxx, "-O0", "-I", str(REPO / "src_plugin"), str(src), "-o", str(tmp_path / "twin")], check=True)
    rng = np.random.default_rng(14)
    cases = [(40e-6, 40e-6, 40e-6, 40 * 40 * 25 * 1.02e-18, 9.305e-6, 5.6e-6, 1.02, 1.02, E_HAND, 157, 186),
             (30e-6, 30e-6, 60e-6, 30 * 30 * 70 * 1.02e-18, 9.305e-6, 5.6e-6, 1.02, 1.02, E_HAND, 1, 2),
             (40e-6, 40e-6, 31e-6, 1e-18, 9.305e-6, 5.6e-6, 0.0, 1.02, E_HAND, 3, 4)]
    for _ in range(40):
        L = rng.uniform(15e-6, 60e-6, 3)
        cases.append((*L, rng.uniform(0.3, 1.0) * L.prod(), *np.sort(rng.uniform(1e-6, 9.3e-6, 2))[::-1],
                      rng.choice([0.0, 0.7, 1.02]), 1.02, E_HAND, int(rng.integers(1, 5000)), int(rng.integers(1, 5000))))
    text = "\n".join(" ".join(f"{x:.17g}" if isinstance(x, float) else str(x) for x in c) for c in cases)
    out = subprocess.run([str(tmp_path / "twin")], input=text, capture_output=True, text=True, check=True).stdout
    lines = out.splitlines()
    assert float(lines[0]) == bs.RHO_MAX
    verdicts = set()
    for k, c in enumerate(cases):
        nums, msg = lines[1 + 2 * k].split(), lines[2 + 2 * k]
        chk = bs.periodic_image_check(c[:3], c[3], c[4], c[5], rho_max=c[6], bond_range=c[7], expansion=c[8])
        assert bool(int(nums[0])) == chk["safe"] and "xyz"[int(nums[1])] == chk["axis"], c
        np.testing.assert_allclose([float(x) for x in nums[2:]], [chk["shortest"], chk["required"], *chk["lengths"]],
                                   rtol=1e-14)
        assert msg == bs.image_message(chk, c[9], c[10], c[4], c[5])
        verdicts.add((chk["safe"], chk["axis"]))
    assert {True, False} <= {v[0] for v in verdicts} and {"x", "y", "z"} <= {v[1] for v in verdicts}


# --- the generator ----------------------------------------------------------------------------------

def _data(path):
    """(lengths, diameters, ids) of a data file written by write_data."""
    box = read_data_box(path)
    lines = path.read_text().splitlines()
    atoms = np.loadtxt(lines[lines.index("Atoms") + 2:])
    return box[:, 1] - box[:, 0], atoms[:, 2], atoms[:, 0].astype(int)


def test_full_specimen_stays_a_cube_with_table1_sizes(tmp_path):
    """Scale 1, seed 1: the cube is safe (H at rho 1.02 = 40.2 um > 37.5 um), nothing changes."""
    loose = sp.make_loose(tmp_path, COMPOSITE, seed=1)
    assert np.ndim(loose["box"]) == 0
    np.testing.assert_array_equal(loose["sizes"].diameter_um, sp.generate_sizes(COMPOSITE, seed=1).diameter_um)
    rep = loose["safety"]
    assert rep["box_aspect"] == 1.0 and rep["caps"] == {}
    L, d, _ = _data(tmp_path / "loose.data")
    d1, d2 = np.sort(d)[::-1][:2]
    v = np.sum(np.pi / 6 * d ** 3)
    assert L[0] == L[1] == L[2] and v / L.prod() == pytest.approx(0.3)
    h = v / ((v / 0.6) ** (2 / 3) * 1.02)          # the cube at phi 0.6 pressed in z to rho 1.02 [m]
    assert rep["shortest_um"] == pytest.approx(h * 1e6, rel=1e-9) and h > F_HAND * E_HAND * (d1 + d2)


def test_reduced_specimen_of_the_tests_gets_the_pressed_box_and_a_declared_cap(tmp_path):
    """Scale 0.1, seed 4 (the reduced cycle of the tests): even a box that ends cubic is too small for
    Table 1's largest NiAl particles, so their diameters are capped; the report says by how much."""
    loose = sp.make_loose(tmp_path, COMPOSITE, scale=0.1, seed=4)
    rep = loose["safety"]
    L, d, ids = _data(tmp_path / "loose.data")
    phi = 0.6
    v = np.sum(np.pi / 6 * d ** 3)
    aspect = 1.02 / phi                                     # ends cubic at rho 1.02
    assert rep["box_aspect"] == pytest.approx(aspect) and L[2] / L[0] == pytest.approx(aspect)
    assert L[0] == L[1] and v / L.prod() == pytest.approx(0.3)          # the loose packing
    edge_end = (v / 1.02) ** (1 / 3)                        # the cube it is pressed to
    cap = rep["caps"]["NiAl"]["cap_um"]
    assert cap == pytest.approx(edge_end / (2 * F_HAND * E_HAND) * 1e6, rel=0.03)   # two particles of the cap fit
    top = np.sort(d)[::-1][:2]
    assert top.max() * 1e6 <= cap and edge_end > F_HAND * E_HAND * top.sum()
    assert "Al2O3" not in rep["caps"]
    # the capped draw keeps Table 1's mean, std, min and the 80/20 split (size_statistics vs targets)
    st = sp.size_statistics(loose["sizes"], sp.TABLE1_PHASES, 0.1)
    for name in ("NiAl", "Al2O3"):
        row = st.loc[name]
        assert row["mean"] == pytest.approx(row["mean_target"], rel=0.03)
        assert row["std"] == pytest.approx(row["std_target"], rel=0.03)
        assert abs(row["volume_fraction"] - row["volume_fraction_target"]) <= 0.01
        assert row["count"] == row["count_target"]
    # share of Table 1's NiAl volume above the cap, by quadrature of d^3 x the fitted lognormal
    p = sp.TABLE1_PHASES[0]
    mu, s = sp.fit_truncated_lognormal(p["mean"], p["std"], p["min"], p["max"])
    w = lambda x: x ** 2 * math.exp(-(math.log(x) - mu) ** 2 / (2 * s * s))     # d^3 pdf up to a constant
    share = integrate.quad(w, cap, p["max"])[0] / integrate.quad(w, p["min"], p["max"])[0]
    assert rep["caps"]["NiAl"]["table1_volume_above_cap"] == pytest.approx(share, rel=1e-6)


def test_issue_specimen_is_made_safe(tmp_path):
    """Scale 0.2, seed 3 (the issue's 990 particles): pressed box and a cap; the cube of the issue
    (H 25 um at rho 1) would need 36.9 um for its two largest particles."""
    rep = sp.make_loose(tmp_path, COMPOSITE, scale=0.2, seed=3)["safety"]
    assert rep["box_aspect"] == pytest.approx(1.7) and rep["shortest_um"] > rep["required_um"]
    assert 15 < rep["caps"]["NiAl"]["cap_um"] < 18.61


def test_generator_refuses_an_unsafe_scale_naming_the_smallest_safe_one(tmp_path, capsys):
    from liggghts_sinter.__main__ import main as cli
    with pytest.raises(ValueError) as exc:
        sp.make_loose(tmp_path / "a", COMPOSITE, scale=0.04, seed=4)
    m = re.search(r"smallest safe scale for seed 4: ([0-9.]+)", str(exc.value))
    assert m and "touch two periodic images" in str(exc.value)
    smallest = float(m.group(1))
    sp.make_loose(tmp_path / "ok", COMPOSITE, scale=smallest, seed=4)         # that one is made
    for s in np.arange(0.05, smallest - 1e-9, 0.01):                # every one between is refused
        with pytest.raises(ValueError, match="smallest safe scale"):
            sp.make_loose(tmp_path / f"s{s:.2f}", COMPOSITE, scale=round(s, 2), seed=4)
    assert cli(["generate", "--out", str(tmp_path / "cli"), "--materials", str(TABLE), "--scale", "0.04", "--seed", "4",
                "--no-compact"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ERROR: particles ") and f"seed 4: {smallest:g}" in err[0]
    # a process that stays at the generated density: the box at phi decides, and this one passes
    assert cli(["generate", "--out", str(tmp_path / "cold"), "--scale", "0.04", "--seed", "4", "--no-compact",
                "--rho-max", "0"]) == 0
    rep = json.loads((tmp_path / "cold" / "checks.json").read_text())["periodic_images"]
    assert rep["box_aspect"] == 1.0 and rep["caps"] == {} and rep["rho_max"] == 0


# --- fix sinter/press: the start of a run and the runtime check ---------------------------------------

def press_script(data, extra: str = "", steps: int = 0, processors: str = "") -> str:
    return f"""{processors}{preamble()}read_data {data}
neighbor 5e-7 bin
neigh_modify delay 0 every 1 check no
{materials()}pair_style gran model sinter tangential history
pair_coeff * *
fix temp all sinter/temperature start 293.15 ramp 1673.15 time 1 expansion ${{mat_expansion}}
fix integr all nve/sphere
fix press all sinter/press start 1e6 hold 1e-6 rate_max 1e6 pressure_scale 1e6
{extra}timestep 1e-11
thermo 100
run {steps}
"""


@pytest.mark.parametrize("nprocs", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_start_of_run_refuses_a_hand_built_unsafe_data_file(tmp_path, nprocs):
    """The issue's two particles (18.61 and 11.2 um) and small ones (2 um) in a 40 um cube, none
    touching: pressed to rho 1.02 its height would be ~0.2 um; the message is the generator's (the
    Python twin's) word for word."""
    big = np.array([[15e-6, 15e-6, 20e-6], [35e-6, 35e-6, 35e-6]])
    g = (np.arange(8) + 0.5) * 5e-6
    sites = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T
    gap = sites[:, None, :] - big[None]
    gap -= 40e-6 * np.round(gap / 40e-6)
    small = sites[np.all(np.linalg.norm(gap, axis=2) > np.array([9.305e-6, 5.6e-6]) + 1.5e-6, axis=1)]
    pos = np.vstack([big, small])
    d = np.r_[18.61e-6, 11.2e-6, np.full(len(small), 2e-6)]
    types = np.r_[1, 1, np.full(len(small), 2)]
    sp.write_data(tmp_path / "own.data", 40e-6, pos, d, types, DENSITY)
    run = run_liggghts(press_script(tmp_path / "own.data"), tmp_path / "run", nprocs=nprocs, expect_fail=True)
    errors = run.error_lines()
    assert len(errors) == 1, run.tail()
    v = float(np.sum(np.pi / 6 * d ** 3))
    # the fix takes the largest expansion of its temperature program: NiAl at 1400 degC (A15)
    chk = bs.periodic_image_check([40e-6] * 3, v, d[0] / 2, d[1] / 2, expansion=E_HAND)
    assert chk["axis"] == "z" and not chk["safe"]
    assert bs.image_message(chk, 1, 2, d[0] / 2, d[1] / 2) in errors[0], errors[0]
    assert "fix sinter/press" in errors[0] and "rho_max" in errors[0]
    # declared as a run that does not press beyond the present box: 40 um > 30.9 um, it runs
    run_liggghts(press_script(tmp_path / "own.data", "fix_modify press rho_max 0\n"), tmp_path / "ok", nprocs=nprocs)


@pytest.mark.parametrize("nprocs", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_runtime_message_names_the_real_pair(tmp_path, nprocs):
    """Two particles on the z axis (8 um, id 1 at z < 0; 3 um, id 2 at z > 0) in a 12 um box, pressed
    in z: at L_z < 2 x 1.02 x 5.5 um the large one touches both z-images of the small one. On 2 ranks
    (split at z = 0) each rank finds its own side of the pair; the message names (1, 2) with radii."""
    script = f"""processors 1 1 {nprocs}
{preamble()}region box block -6e-6 6e-6 -6e-6 6e-6 -6e-6 6e-6 units box volume_limit 1e-20
create_box 3 box
neighbor 5e-7 bin
neigh_modify delay 0 every 1 check no
{materials()}pair_style gran model sinter tangential history
pair_coeff * *
create_atoms 1 single 0 0 -3e-6 units box
create_atoms 2 single 0 0 3e-6 units box
set atom 1 diameter 8e-6 density {DENSITY[1]}
set atom 2 diameter 3e-6 density {DENSITY[2]}
fix temp all sinter/temperature start 293.15 hold 1
fix integr all nve/sphere
fix press all sinter/press start 1e6 hold 1e-6 rate_max 1e6 pressure_scale 1e6
fix_modify press rho_max 0
timestep 1e-11
thermo 1000
run 20000
"""
    run = run_liggghts(script, tmp_path, nprocs=nprocs, expect_fail=True)
    errors = run.error_lines()
    assert len(errors) == 1, run.tail()
    assert "particle 1 (r 4 um) touches two periodic images of particle 2 (r 1.5 um)" in errors[0], errors[0]
    lz = float(re.search(r"box \S+ x \S+ x (\S+) m", errors[0]).group(1))
    assert 2 * 5.5e-6 < lz < 2 * 1.02 * 5.5e-6                  # stopped within the bond range, not before
    assert "larger specimen" in errors[0]


# --- the reduced cycle of the tests on 1, 2 and 4 ranks ---------------------------------------------

PROCESS = REDUCED_PROCESS                           # tests/test_cycle.py's cycle
RESTART_EVERY, RESUME_STEP = REDUCED_RESTART_EVERY, REDUCED_RESUME_STEP


@pytest.fixture(scope="module")
def reduced_specimen(tmp_path_factory):
    out = tmp_path_factory.mktemp("reduced")
    res = sp.generate(out, TABLE, scale=0.1, seed=4, mass_scale=1e10, log=lambda *a: None, liggghts=liggghts_binary())
    assert res["ok"] and res["particles"] == 495
    return out


def run_reduced_cycle(specimen, out, nprocs: int, **variables) -> str:
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = [str(liggghts_binary()), "-in", str(precise_cycle(out.parent)), "-var", "specimen", str(specimen / "dense.data"),
           "-var", "out", str(out), "-var", "matfile", str(material_include()),
           "-log", "none", "-echo", "none"]
    for k, v in {**PROCESS, **variables}.items():
        cmd += ["-var", k, str(v)]
    if nprocs > 1:
        cmd = [shutil.which("mpirun") or "mpirun", "--oversubscribe", "-np", str(nprocs)] + cmd
    proc = subprocess.run(cmd, cwd=out.parent, env=mpi_env(), capture_output=True, text=True, errors="replace",
                          timeout=2400)
    errors = [line for line in proc.stdout.splitlines() if line.startswith("ERROR")]
    assert proc.returncode == 0 and not errors, (nprocs, errors, proc.stdout[-2000:])
    # no NaN in the thermo output; a lost particle is an ERROR line (in.cycle: thermo_modify lost error)
    check_finite_thermo(liggghts_sinter.read_log(out / "log.lammps"), out)
    return proc.stdout


def last_state(out):
    """(thermo row of the last cycle step, census-like contact counts from the dumps at that step)."""
    import liggghts_sinter
    from liggghts_sinter import cycle as cyc
    th = pd.concat([b for b in liggghts_sinter.read_log(out / "log.lammps") if "time" in b], ignore_index=True)
    row = th.iloc[-1]
    step, _, atoms, contacts = cyc.read_snapshot(out, int(row.Step))
    return row, dump_census(atoms, contacts, np.array([row.Lx, row.Ly, row.Lz]))


def dump_census(atoms, contacts, L) -> dict:
    """Contacts per type pair as compute sinter/contacts defines them (docs/styles/compute_sinter_contacts.md), recounted from
    the dumps: each pair once (a pair on two ranks is in the dump twice), overlapping, or sintered
    (state 1 or 2) and within 1.02 (r1 + r2) (A12); positions and radii from particles.dump."""
    a = atoms.set_index("id")
    c = contacts.assign(i=contacts[["id1", "id2"]].min(axis=1), j=contacts[["id1", "id2"]].max(axis=1))
    c = c.drop_duplicates(["i", "j"])
    d = a.loc[c.i, ["x", "y", "z"]].to_numpy() - a.loc[c.j, ["x", "y", "z"]].to_numpy()
    dist = np.linalg.norm(d - L * np.round(d / L), axis=1)
    radsum = a.radius.loc[c.i].to_numpy() + a.radius.loc[c.j].to_numpy()
    counted = (dist < radsum) | ((c.state.to_numpy() > 0) & (dist < 1.02 * radsum))
    t1, t2 = a.type.loc[c.i].to_numpy(), a.type.loc[c.j].to_numpy()
    pair = [f"{min(x, y)}{max(x, y)}" for x, y in zip(t1[counted], t2[counted])]
    return {k: pair.count(k) for k in ("11", "12", "22")}


@pytest.fixture(scope="module")
def rank_runs(reduced_specimen, tmp_path_factory):
    """The reduced cycle on 1, 2 and 4 ranks (mpirun; 4 ranks oversubscribe the 2 cores); the 2-rank
    run also writes cycle.STEP.restart files."""
    base = tmp_path_factory.mktemp("ranks")
    runs = {}
    for nprocs in (1, 2, 4):
        out = base / f"np{nprocs}" / "run"
        extra = {"restart_every": RESTART_EVERY} if nprocs == 2 else {}
        runs[nprocs] = (out, run_reduced_cycle(reduced_specimen, out, nprocs, **extra))
    return runs


@pytest.mark.slow
@pytest.mark.mpi
def test_reduced_cycle_on_1_2_and_4_ranks(rank_runs):
    """The reduced cycle of tests/test_cycle.py on the tests' 495-particle specimen (pressed box, capped
    NiAl sizes) on 1, 2 and 4 ranks from the loose packing: all five stages on every rank count, the
    thermo census equal to the contacts recounted from the dumps, and the end state within 1.5x the band
    that the chaos of this packing gives on one rank: final rho_rel within 2 %, all contacts within 10 %,
    those of each type within 20 % of the 1-rank run. The band, measured on 1 rank with in.cycle's
    arithmetic perturbed only (periodic restarts every 20 000 or 155 000 steps, the adaptive rate 0.4 or
    0.2, the fixed scales, the halved scales; with A70's first sum rule): final rho_rel 0.7652-0.7743 (1.2 %), all contacts
    1401-1492 (6.5 %), Al2O3-Al2O3 290-332 (14 %). The same state on any rank count:
    test_pressed_state_on_1_2_and_4_ranks and test_restart_written_on_2_ranks_resumed_on_any."""
    final = {}
    for nprocs, (out, stdout) in rank_runs.items():
        m = re.search(r"cycle finished: rho_rel (\S+)", stdout)
        assert m, stdout[-2000:]
        assert (out / "stage_5.restart").stat().st_size > 0
        grid = re.search(r"(\d+) by (\d+) by (\d+) MPI processor grid", stdout)
        assert grid and math.prod(int(g) for g in grid.groups()) == nprocs, nprocs
        row, counted = last_state(out)
        census = {k: int(row[f"n_{k}"]) for k in counted}
        assert census == counted, (nprocs, census, counted)
        final[nprocs] = (float(m.group(1)), census)
    for nprocs, (rho, census) in final.items():
        rho1, census1 = final[1]
        print(f"{nprocs} ranks: final rho_rel {rho:.5f} ({rho / rho1 - 1:+.2%}), contacts {census}")
        assert 0.7 < rho < bs.RHO_MAX          # densified from 0.60, below the bound of the rule
        assert abs(rho / rho1 - 1) < 0.02
        assert abs(sum(census.values()) / sum(census1.values()) - 1) < 0.10, (nprocs, census, census1)
        for k, n in census.items():
            assert abs(n / census1[k] - 1) < 0.20, (nprocs, k, n, census1[k])


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("nprocs", [2, 4])
def test_pressed_state_on_1_2_and_4_ranks(rank_runs, tmp_path, nprocs):
    """The 1-rank run's stage_1.restart (pressed at 30 MPa, the end of the chaotic cold compaction)
    resumed (resume 1) on 2 and 4 ranks: heating, hold, cooling and unloading from the same state
    end as the 1-rank run does: final rho_rel within 0.2 %, the contacts of each type within 5 % (~290
    Al2O3-Al2O3 contacts; measured 7.5e-4 and 6.5e-4, up to 2.1 %: ten times closer than from the
    loose packing), the stages at the same process times."""
    out1, stdout1 = rank_runs[1]
    again = tmp_path / "run"
    again.mkdir()
    shutil.copy(out1 / "stage_1.restart", again)
    stdout = run_reduced_cycle(Path("unused"), again, nprocs, resume=1)
    th1, th = cycle_rows(out1), cycle_rows(again)
    rho1 = float(re.search(r"cycle finished: rho_rel (\S+)", stdout1).group(1))
    rho = float(re.search(r"cycle finished: rho_rel (\S+)", stdout).group(1))
    row1, row = th1.iloc[-1], th.iloc[-1]
    print(f"from the pressed state on {nprocs} ranks: final rho_rel {rho:.5f} against {rho1:.5f} "
          f"({rho / rho1 - 1:+.2e}); contacts " + ", ".join(f"{k} {row[k]:.0f}/{row1[k]:.0f}" for k in ("n_11", "n_12", "n_22")))
    # the last step ends the program within one step of the final piece (0.005 s of process time)
    assert th.stage.iloc[0] == 2 and th.time.iloc[-1] == pytest.approx(th1.time.iloc[-1], abs=0.005)
    for k in range(3, 6):
        assert th[th.stage == k].time.iloc[0] == pytest.approx(th1[th1.stage == k].time.iloc[0], abs=1.0), k
    assert abs(rho / rho1 - 1) < 2e-3
    for k in ("n_11", "n_12", "n_22"):
        assert abs(row[k] / row1[k] - 1) <= 0.05, (k, row[k], row1[k])


@pytest.mark.slow
@pytest.mark.mpi
@pytest.mark.parametrize("nprocs,neck_tol,other_pairs", [(2, 1e-9, 0), (1, 1e-3, 2), (4, 1e-3, 2)])
def test_restart_written_on_2_ranks_resumed_on_any(rank_runs, tmp_path, nprocs, neck_tol, other_pairs):
    """cycle.70000.restart of the 2-rank run (mid-hold) resumed on 1, 2 and 4 ranks (resume_step, the
    same restart_every) follows the 2-rank run from the same state: at every thermo row rho_rel within
    1e-6 (another rank count: 1e-5) and the contacts of each type within 2 % (measured: identical counts, rho_rel within 1e-8);
    at every snapshot the same pairs in the same states, every neck within neck_tol (on 2 ranks the
    run continues exactly, A67; another rank count sums the forces in another order, which the hold
    amplifies, and the adaptive scale (A70) follows the volume those sums give: measured rho_rel within
    8e-8, counts within 0.3 %, necks within 9e-9 on one machine, on an AMD EPYC machine rho_rel within
    2.9e-6 and necks within 7.5e-4 (the largest of ~1480, on 1 and on 4 ranks), and at some snapshots
    one pair at the edge of the bond range on one side only: up to other_pairs of ~1450)."""
    from liggghts_sinter import cycle as cyc
    import liggghts_sinter
    out2, _ = rank_runs[2]
    again = tmp_path / "run"
    again.mkdir()
    shutil.copy(out2 / f"cycle.{RESUME_STEP}.restart", again)
    run_reduced_cycle(Path("unused"), again, nprocs, resume_step=RESUME_STEP, restart_every=RESTART_EVERY)
    th2, th = cycle_rows(out2), cycle_rows(again)
    common = th.index.intersection(th2.index)
    assert th.index[0] == RESUME_STEP and common[-1] == th2.index[-1] and len(common) > 30
    drho = (th.rho_rel.loc[common] - th2.rho_rel.loc[common]).abs()
    print(f"resumed on {nprocs} ranks: rho_rel within {drho.max():.1e} of the 2-rank run")
    assert drho.max() < (1e-6 if nprocs == 2 else 1e-5)     # other rank counts: 2.9e-6 measured on an AMD EPYC machine
    for k in ("n_11", "n_12", "n_22"):
        dn = (th[k].loc[common] - th2[k].loc[common]).abs() / th2[k].loc[common]
        print(f"  {k}: largest relative difference {dn.max():.1e}")
        assert dn.max() <= 0.02, (k, dn.max())
    snapshots = sorted(s for s in set(liggghts_sinter.frame_index(again / "particles.dump").steps) if s > RESUME_STEP)
    assert len(snapshots) >= 5
    for step in snapshots:
        a, b = unique_pairs(cyc.read_snapshot(out2, step)[3]), unique_pairs(cyc.read_snapshot(again, step)[3])
        both = a.index.intersection(b.index)
        assert len(a) - len(both) <= other_pairs and len(b) - len(both) <= other_pairs, f"other pairs at step {step}"
        assert (a.state.loc[both] == b.state.loc[both]).all(), f"contact states differ at step {step}"
        sintered = both[(a.state.loc[both] > 0).to_numpy()]
        rel = np.abs(b.neck.loc[sintered] / a.neck.loc[sintered] - 1)
        print(f"  step {step}: {len(sintered)} necks, largest relative difference {rel.max():.1e}")
        assert len(sintered) > 0.5 * len(a) and rel.max() < neck_tol, (step, rel.max())
