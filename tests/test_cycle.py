"""The hot-press cycle script (examples/hot_press/in.cycle) on a reduced specimen (495 particles):
all five stages, densification during sintering only, pressure held by the punch servo,
quasi-static, no lost particles, restart files per stage and resuming, residual stresses of a
free-standing specimen in equilibrium, and the time-scaling check (halving the adaptive scale's
target rate moves the final relative density, the adaptive loading against half the fixed scale
the one after loading, by less than 0.005). The cycle
runs its default path: the adaptive time scale (A70, time_scale_adapt 0.8); one test compares
it with the fixed scales (time_scale_adapt 0)."""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import liggghts_sinter
from liggghts_sinter.loop.dem import QUASI_STATIC_KE_EL
from harness import MATERIALS, REDUCED_PROCESS, REDUCED_RESTART_EVERY, REDUCED_RESUME_STEP, REPO, after_loading, check_finite_thermo, \
    cycle_rows, unique_pairs, liggghts_binary, material_include, material_table, mpi_env, precise_cycle

CYCLE = REPO / "examples" / "hot_press" / "in.cycle"
PROCESS = REDUCED_PROCESS
P = 30e6
_TABLE = material_table()
T_ON = min(_TABLE.pair("Tact", a.id, b.id) for a in _TABLE.particle_types
           for b in _TABLE.particle_types) - 273.15     # lowest activation temperature [degC]: 683

pytestmark = pytest.mark.slow
RESTART_EVERY, RESUME_STEP = REDUCED_RESTART_EVERY, REDUCED_RESUME_STEP    # the fixture's cycle.STEP.restart


def run_cycle(specimen: Path, out: Path, timeout: float = 1200, **variables) -> str:
    out.parent.mkdir(parents=True, exist_ok=True)
    script = precise_cycle(out.parent)
    cmd = [str(liggghts_binary()), "-in", str(script), "-var", "specimen", str(specimen), "-var", "out", str(out),
           "-var", "matfile", str(material_include()), "-log", "none", "-echo", "none"]
    for k, v in {**PROCESS, **variables}.items():
        cmd += ["-var", k, str(v)]
    proc = subprocess.run(cmd, cwd=out.parent, env=mpi_env(), capture_output=True, text=True, errors="replace",
                          timeout=timeout)
    errors = [line for line in proc.stdout.splitlines() if line.startswith("ERROR")]
    assert proc.returncode == 0 and not errors, (errors, proc.stdout[-3000:])
    # no NaN in the thermo output; a lost particle is an ERROR line (in.cycle: thermo_modify lost error)
    check_finite_thermo(liggghts_sinter.read_log(out / "log.lammps"), out)
    return proc.stdout


def thermo(out: Path) -> pd.DataFrame:
    """All thermo rows of the cycle's stages (the residual-stress block has no 'time' column)."""
    blocks = [b for b in liggghts_sinter.read_log(out / "log.lammps") if "time" in b]
    return pd.concat(blocks, ignore_index=True)


def residual_stress(stdout: str) -> dict:
    m = re.search(r"residual stress \[MPa\] \(xx yy zz\): NiAl (\S+) (\S+) (\S+); Al2O3 (\S+) (\S+) (\S+)", stdout)
    assert m, "no residual stress line"
    v = [float(x) for x in m.groups()]
    return {"NiAl": np.array(v[:3]), "Al2O3": np.array(v[3:])}


@pytest.fixture(scope="module")
def specimen(tmp_path_factory) -> Path:
    from liggghts_sinter import specimen as spec
    out = tmp_path_factory.mktemp("specimen")
    res = spec.generate(out, MATERIALS / "nial_al2o3.toml", scale=0.1, seed=4, mass_scale=1e10,
                        liggghts=liggghts_binary())
    assert res["ok"]
    return out


@pytest.fixture(scope="module")
def cycle(specimen, tmp_path_factory):
    out = tmp_path_factory.mktemp("cycle") / "run"
    stdout = run_cycle(specimen / "dense.data", out, restart_every=RESTART_EVERY)
    return out, stdout


def test_cycle_stages_densification_pressure(cycle, specimen):
    out, stdout = cycle
    th = thermo(out)
    assert set(th.stage.astype(int)) == {1, 2, 3, 4, 5}
    for k in range(1, 6):
        assert (out / f"stage_{k}.restart").stat().st_size > 0
    assert "cycle finished" in stdout
    # no lost particles (thermo_modify lost error would have stopped the run; the dumps agree)
    n0 = len(pd.read_csv(specimen / "sizes.csv"))
    frames = liggghts_sinter.read_dump_frames(out / "particles.dump")
    assert all(len(f) == n0 for f in frames.values())
    assert len(frames) >= 20

    # time: real process time, 5 + 1 + (1080/20) + 5 + (1080/20) + 1 min
    assert th.time.iloc[-1] == pytest.approx((6 + 1080 / 20 + 5 + 1080 / 20 + 1) * 60, rel=1e-3)

    hot = th[(th.stage == 3) | ((th.stage == 2) & (th.T_C >= T_ON))]
    cold = th[(th.stage == 2) & (th.T_C < T_ON - 10)]
    rho = hot.rho_rel.to_numpy()
    assert rho[-1] - rho[0] > 0.03, "no densification during sintering"
    assert np.all(np.diff(rho) > -1e-3), "rho_rel not rising through sintering"
    assert cold.rho_rel.max() - cold.rho_rel.min() < 0.01, "densification below the activation temperature"

    # punch pressure held: after the ramp (5 min) of stage 1, through heating, hold and cooling; the
    # switch-on of sintering at T_act softens all NiAl contacts at once: a short transient there.
    # The adaptive scale (A70) runs the punch up to the edge of its integral band (5 %: the scale
    # falls only outside it): measured max 5.4 %, mean 1.7 %, hold 0.8 %, after the loading's ramp 3.3 %
    # (the fixed scales: test_adaptive_against_the_fixed_time_scales)
    err = (th.p_zz / P - 1).abs()
    after_ramp = (th.stage == 1) & (th.time > 5 * 60)
    held = th.stage.isin([2, 3, 4])
    assert err[after_ramp].max() < 0.05, err[after_ramp].max()   # measured 1.4 %, 3.8 % on an AMD EPYC machine
    assert err[held].max() < 0.10 and err[held].mean() < 0.025, (err[held].max(), err[held].mean())
    assert err[th.stage == 3].max() < 0.06, err[th.stage == 3].max()
    held = th[held]
    # quasi-static: kinetic << elastic energy while loaded and hot, below the DEM runs' bound (A68).
    # ke_el grows about as the square of the strain rate in simulated time (A70): at the default target
    # 0.8 1/s measured 0.027, at 790-910 degC where this loose packing densifies by rearrangement; that
    # it does not move the result is what test_tightening_the_adaptive_rate and the fixed path's
    # comparison check
    assert held.ke_el.max() < QUASI_STATIC_KE_EL, held.ke_el.max()
    # unloaded at the end
    assert abs(th.p_zz.iloc[-1]) < 0.01 * P
    # Eq. (16): rho_theo back at its room-temperature value after cooling
    assert th.rho_theo.iloc[-1] == pytest.approx(th.rho_theo.iloc[0], rel=1e-9)


def test_residual_stress_of_free_specimen(cycle, specimen):
    """Ejected specimen: the phase averages balance (sum over phases of V_p sigma_p = V sigma_box = 0),
    NiAl (larger expansion coefficient) in tension, Al2O3 in compression."""
    out, stdout = cycle
    s = residual_stress(stdout)
    sizes = pd.read_csv(specimen / "sizes.csv")
    v = sizes.groupby("type").diameter_um.apply(lambda d: (d ** 3).sum())
    f1, f2 = v[1] / v.sum(), v[2] / v.sum()
    mean = f1 * s["NiAl"] + f2 * s["Al2O3"]
    assert np.all(np.abs(mean) < 0.05 * np.abs(s["Al2O3"])), (mean, s)
    assert np.all(s["NiAl"] > 1.0) and np.all(s["Al2O3"] < -1.0), s


def test_resume_from_stage_restart(cycle, tmp_path):
    """resume 3: stages 4-5 from stage_3.restart reach the same end state."""
    out, stdout = cycle
    again = tmp_path / "run"
    again.mkdir()
    shutil.copy(out / "stage_3.restart", again / "stage_3.restart")
    stdout2 = run_cycle(Path("unused"), again, resume=3)
    th, th2 = thermo(out), thermo(again)
    assert set(th2.stage.astype(int)) == {4, 5}
    assert th2.Step.iloc[0] == th[th.stage == 3].Step.max()
    assert th2.time.iloc[-1] == pytest.approx(th.time.iloc[-1], rel=1e-9)
    assert th2.rho_rel.iloc[-1] == pytest.approx(th.rho_rel.iloc[-1], abs=1e-3)
    for phase, v in residual_stress(stdout2).items():
        np.testing.assert_allclose(v, residual_stress(stdout)[phase], atol=2.0)


def test_resume_mid_sintering_from_a_periodic_restart(cycle, tmp_path):
    """restart_every writes cycle.STEP.restart during the run; cycle.70000.restart (in the hold,
    not a stage end) resumed in a new process with resume_step (and the same restart_every) completes
    the hold, cools, unloads, and continues the uninterrupted run exactly (A67): the same program
    (stage ends, process time), rho_rel within 1e-6 at every thermo row to the end, the same contact
    states, every neck (sintering and bonds) within 1e-9 at every snapshot (measured: identical)."""
    out, _ = cycle
    again = tmp_path / "run"
    again.mkdir()
    shutil.copy(out / f"cycle.{RESUME_STEP}.restart", again)
    run_cycle(Path("unused"), again, resume_step=RESUME_STEP, restart_every=RESTART_EVERY)
    th, th2 = cycle_rows(out), cycle_rows(again)
    assert th2.index[0] == RESUME_STEP and th2.stage.iloc[0] == 3 and set(th2.stage.astype(int)) == {3, 4, 5}
    common = th2.index.intersection(th.index)
    assert len(common) > 30 and common[-1] == th.index[-1]
    for k in (3, 4):     # stage ends: the last step of each stage is the same
        assert th2[th2.stage == k].index.max() == th[th.stage == k].index.max()
    np.testing.assert_allclose(th2.time.loc[common], th.time.loc[common], rtol=1e-12)
    np.testing.assert_allclose(th2.p_set.loc[common], th.p_set.loc[common], rtol=1e-12, atol=1e-3)
    drho = (th2.rho_rel.loc[common] - th.rho_rel.loc[common]).abs()
    print(f"rho_rel after the resume: max difference {drho.max():.2e} over {common[-1] - RESUME_STEP} steps, "
          f"{drho.iloc[-1]:.2e} at the end")
    assert drho.max() < 1e-6
    from liggghts_sinter import cycle as cyc
    snapshots = sorted(s for s in set(liggghts_sinter.frame_index(again / "particles.dump").steps) if s > RESUME_STEP)
    assert len(snapshots) >= 5
    for step in snapshots:
        _, _, _, c = cyc.read_snapshot(out, step)
        _, _, _, c2 = cyc.read_snapshot(again, step)
        a, b = unique_pairs(c), unique_pairs(c2)
        both = a.index.intersection(b.index)
        assert len(both) > 0.99 * len(a)
        assert (a.state.loc[both] == b.state.loc[both]).all(), f"contact states differ at step {step}"
        sintered = both[(a.state.loc[both] > 0).to_numpy()]
        rel = np.abs(b.neck.loc[sintered] / a.neck.loc[sintered] - 1)
        print(f"step {step}: {len(sintered)} necks, relative difference median {np.median(rel):.1e}, "
              f"max {rel.max():.1e}")
        assert len(sintered) > 0.5 * len(both) and rel.max() < 1e-9, (step, rel.max())


ADAPT_RATE = 0.8     # in.cycle's time_scale_adapt: strain rate in simulated time [1/s] (A70)


def test_tightening_the_adaptive_rate(cycle, specimen, tmp_path):
    """Scaling check of the adaptive pieces (A19, A70): the target strain rate 0.8 -> 0.4 (the
    adaptive tolerance tightened 2x; heating, hold and cooling in about 1.5x the steps, measured)
    moves the final rho_rel by less than 0.005 (the room-temperature holds adapt too; the loading
    alone against the fixed scale: next test)."""
    out, _ = cycle
    half = tmp_path / "half"
    run_cycle(specimen / "dense.data", half, time_scale_adapt=ADAPT_RATE / 2)
    ref, th = cycle_rows(out), cycle_rows(half)
    a, b = ref.rho_rel.iloc[-1], th.rho_rel.iloc[-1]
    print(f"steps {ref.index[-1]} -> {th.index[-1]}; final rho_rel: {a:.5f}, rate halved {b:.5f}, "
          f"difference {abs(a - b):.5f}")
    assert th.index[-1] > 1.3 * ref.index[-1]
    assert abs(a - b) < 0.005


def test_adaptive_loading_against_half_the_fixed_scale(cycle, specimen, tmp_path):
    """Scaling check of the loading (A19, A70): stage 1 (the pressure ramp and the settling hold) on
    the adaptive path ends within 0.005 of the rho_rel after loading of the fixed time_scale 500 (half
    the former default, 144 000 steps; measured on the fixed path: 1000 against 500, 0.0019), in
    fewer steps than the fixed 1000's 72 000, and at the punch pressure within 5 % (the fixed path:
    1 %; measured 1.4 %, on an AMD EPYC machine 3.8 %: the settling hold runs at up to ~30 000, shorter than the servo's integral
    time in simulated time, so the PI's overshoot after the ramp is not yet gone, A70). (The whole cycle from
    another loading moves the final rho_rel of this loose 495-particle packing by more: it starts the
    hot stages from another packing, and the reduced specimen is chaotic at that level, README.)"""
    out, _ = cycle
    ref = thermo(out)
    ref = ref[ref.stage == 1].iloc[-1]
    half = after_loading(specimen, tmp_path / "half", time_scale=500, time_scale_adapt=0)
    print(f"after loading: steps adaptive {ref.Step:.0f}, fixed 500 {half.Step:.0f}; rho_rel {ref.rho_rel:.5f}, "
          f"{half.rho_rel:.5f}; p_zz {ref.p_zz / 1e6:.3f}, {half.p_zz / 1e6:.3f} MPa")
    assert half.Step == pytest.approx(144001, abs=2) and ref.Step < 0.8 * 72001
    assert half.p_zz == pytest.approx(P, rel=0.01) and ref.p_zz == pytest.approx(P, rel=0.05)   # 3.8 % on AMD EPYC
    assert abs(half.rho_rel - ref.rho_rel) < 0.005


def test_adaptive_against_the_fixed_time_scales(cycle, tmp_path):
    """A70: the default cycle's adaptive scale (every piece as fast as the specimen's strain rate
    allows) against the fixed scales (time_scale_adapt 0), both from the cycle's pressed state (its
    stage_1.restart: the loading is checked on its own in the test before, and the cold compaction
    of the loose packing is chaotic at the 0.01 level, README): the same process (each
    stage ends at the same process time), far fewer steps, the final rho_rel within 0.01 of the fixed
    path's. Measured 0.0010 (this loose packing densifies by rearrangement from 0.66 to 0.77 in a
    5-min hold); on the full default specimen the final difference is 0.0007 (docs/performance.md)."""
    out, _ = cycle
    fixed = tmp_path / "fixed"
    fixed.mkdir()
    shutil.copy(out / "stage_1.restart", fixed)
    run_cycle(Path("unused"), fixed, resume=1, time_scale_adapt=0)
    ref, th = cycle_rows(fixed), cycle_rows(out)
    th = th[th.index >= ref.index[0]]
    print(f"steps from the pressed state (step {ref.index[0]}): fixed {ref.index[-1] - ref.index[0]}, adapt {ADAPT_RATE} "
          f"{th.index[-1] - th.index[0]}; final rho_rel {ref.rho_rel.iloc[-1]:.5f} {th.rho_rel.iloc[-1]:.5f}")
    assert th.index[-1] - th.index[0] < 0.5 * (ref.index[-1] - ref.index[0])
    # the stages end at the same process times: the row of stage k's last step (the next stage's
    # first row, printed again at its run's setup) within a second (steps of <= 0.125 s); both start
    # from the same pressed state (the fixed path first completes stage 1 in a few steps of its own
    # scale: the adaptive loading's last step was up to 0.5 s)
    assert ref.time.iloc[0] == th.time.iloc[0]
    for k in range(3, 6):
        end_ref, end = ref[ref.stage == k].time.iloc[0], th[th.stage == k].time.iloc[0]
        assert end == pytest.approx(end_ref, abs=1.0), (k, end, end_ref)
    assert th.time.iloc[-1] == pytest.approx(ref.time.iloc[-1], abs=1.0)
    # the fixed path is quasi-static too (its own thermo rows; ke_el measured 0.012 once, at 622 degC,
    # a collapse of the loose packing below T_on, else below 9e-3), its punch within 1 % on average and
    # 2 % in the hold
    held = ref.stage.isin([2, 3, 4])
    err = (ref.p_zz / P - 1).abs()
    assert ref[held].ke_el.max() < 2e-2
    assert err[held].max() < 0.10 and err[held].mean() < 0.01, (err[held].max(), err[held].mean())
    assert err[ref.stage == 3].max() < 0.02, err[ref.stage == 3].max()
    assert abs(th.rho_rel.iloc[-1] - ref.rho_rel.iloc[-1]) < 0.01


def test_report_figures_and_vtk_on_the_real_cycle(cycle, tmp_path):
    """Issue 6 on real output: every single-run figure and the report from the reduced cycle, the
    CSVs equal to the DataFrames they come from, and a VTK snapshot."""
    from liggghts_sinter import cycle as cyc
    from liggghts_sinter.__main__ import main as cli
    from liggghts_sinter.report import SINGLE_FIGURES
    out, _ = cycle
    rep = tmp_path / "report"
    assert cli(["report", str(out), "--out", str(rep)]) == 0
    for fname, _ in SINGLE_FIGURES.values():
        png = rep / f"{fname}.png"
        assert png.stat().st_size > 5000 and png.read_bytes()[:4] == b"\x89PNG", fname
        assert len(pd.read_csv(rep / f"{fname}.csv")) > 0, fname
    from liggghts_sinter.compute.statistics import micromechanics_table
    table = micromechanics_table(out)
    f12 = pd.read_csv(rep / "fig12b_coordination.csv")
    np.testing.assert_allclose(f12.coord_all, table.coord_all[table.stage <= 3])
    series = cyc.thermo_series(cyc.read_cycle_thermo(out))
    f8 = pd.read_csv(rep / "fig08_density.csv")
    np.testing.assert_allclose(f8[f8.solid_fraction.isna()].rho_rel, series.rho_rel)
    solid = f8[f8.solid_fraction.notna()]       # the union of the spheres: below Eq. (15), never above 1
    assert len(solid) > 1 and (solid.solid_fraction < 1).all()
    key = (rep / "report.md").read_text()
    assert "ρ_rel after loading" in key and "Residual stress per phase" in key
    # thermo contact census (compute sinter/contacts) against the contact dump at the last snapshot
    step, _, atoms, contacts = cyc.read_snapshot(out)
    row = series.set_index("step").loc[step]
    from liggghts_sinter.compute import micromechanics as mm
    counts = mm.contact_counts(contacts, atoms.set_index("id").type)
    assert counts["NiAl-NiAl"] == row.n_11 and counts["NiAl-Al2O3"] == row.n_12 and counts["Al2O3-Al2O3"] == row.n_22
    assert cli(["vtk", str(out), "--last", "--out", str(tmp_path / "vtk")]) == 0
    assert any(p.suffix == ".vtk" and p.stat().st_size > 1000 for p in (tmp_path / "vtk").iterdir())



# --- the press's stress and rho_lens recomputed from the dumps --------------------------------------

def stage_end_snapshot(out: Path, stage: int):
    """(thermo row, atoms indexed by id, contacts, box lengths) at the last step of a stage, where
    both dumps and the thermo output have a row."""
    from liggghts_sinter import cycle as cyc
    th = thermo(out)
    row = th[th.stage == stage].iloc[-1]
    step, _, atoms, contacts = cyc.read_snapshot(out, int(row.Step))
    L = np.array([row.Lx, row.Ly, row.Lz])
    return row, atoms.set_index("id"), contacts, L


def minimum_image(d: np.ndarray, L: np.ndarray) -> np.ndarray:
    return d - L * np.round(d / L)


# tolerance: compute pair/gran/local re-evaluates the forces when the dumps are written, with the
# full-step velocities of velocity Verlet, the step with the half-step ones: the damping forces
# differ (measured 3.3e-5 loaded cold, where the dump's virial equals the next run's setup
# re-evaluation at the same positions and velocities within 1.5e-6); sintering contacts, whose
# elastic overlap is small, differ more, the more the faster they move (measured 3.4e-3 at the end of
# the hold at the default target rate 0.8 1/s, A70)
@pytest.mark.parametrize("stage,tol", [(1, 1e-4), (3, 5e-3)], ids=["loaded-cold", "end-of-hold"])
def test_press_stress_is_the_virial_of_the_contact_dump(cycle, stage, tol):
    """sigma_zz the punch servo measures (thermo p_zz) = (1/V) sum over contacts of r_ij,z F_ij,z, from
    the particle positions and the contact forces of the dumps (each pair once, minimum image)."""
    out, _ = cycle
    row, atoms, contacts, L = stage_end_snapshot(out, stage)
    c = contacts.assign(a=contacts[["id1", "id2"]].min(axis=1), b=contacts[["id1", "id2"]].max(axis=1))
    c = c.drop_duplicates(["a", "b"])
    x = atoms[["x", "y", "z"]]
    r = minimum_image(x.loc[c.id1].to_numpy() - x.loc[c.id2].to_numpy(), L)
    sigma_zz = (r[:, 2] * c.fz.to_numpy()).sum() / L.prod()
    print(f"stage {stage}: sigma_zz from the dumps {sigma_zz:.6e} Pa, thermo {row.p_zz:.6e} Pa")
    assert sigma_zz == pytest.approx(row.p_zz, rel=tol)


def test_rho_lens_from_exact_lens_volumes(cycle):
    """rho_lens (A20) = rho_rel (1 - sum of lens volumes / solid volume): every overlapping pair found
    here from the positions (periodic k-d tree) and its exact lens volume
    V = pi (r1 + r2 - d)^2 (d^2 + 2 d (r1 + r2) - 3 (r1 - r2)^2) / (12 d)."""
    from scipy.spatial import cKDTree
    out, _ = cycle
    for stage in (1, 3, 5):
        row, atoms, _, L = stage_end_snapshot(out, stage)
        pos = atoms[["x", "y", "z"]].to_numpy() % L
        R = atoms.radius.to_numpy()
        pairs = cKDTree(pos, boxsize=L).query_pairs(2 * R.max(), output_type="ndarray")
        r1, r2 = R[pairs[:, 0]], R[pairs[:, 1]]
        d = np.linalg.norm(minimum_image(pos[pairs[:, 0]] - pos[pairs[:, 1]], L), axis=1)
        touch = d < r1 + r2
        r1, r2, d = r1[touch], r2[touch], d[touch]
        lens = np.pi * (r1 + r2 - d) ** 2 * (d ** 2 + 2 * d * (r1 + r2) - 3 * (r1 - r2) ** 2) / (12 * d)
        solid = (4 / 3 * np.pi * R ** 3).sum()
        expected = row.rho_rel * (1 - lens.sum() / solid)
        print(f"stage {stage}: {touch.sum()} overlaps, lens fraction {lens.sum() / solid:.5e}, "
              f"rho_lens {row.rho_lens:.10f}, recomputed {expected:.10f}")
        assert lens.sum() / solid > 1e-5                  # the correction is there to be checked
        # measured: 1e-11 cold, 4.5e-8 hot (the census takes the overlaps of the force step, before
        # the punch's remap); a lens formula off by 1e-3 would move rho_lens by ~1e-5
        assert row.rho_lens == pytest.approx(expected, rel=2e-7)


# --- a run killed with SIGKILL, resumed from its last periodic restart ----------------------------

def test_sigkill_then_resume_from_the_last_restart(specimen, tmp_path):
    """A short cycle (700 degC for 1 min: 72 002 steps) writing cycle.STEP.restart every 10 000 steps,
    killed with SIGKILL as soon as cycle.50000.restart exists, at the end of the hold (40 001-50 001;
    the adaptive loading (A70) ends on 24 841): the dumps written before the kill stay
    readable (a frame cut short at the end is skipped with a warning), and resume_step from the newest
    restart that reads (the newest one may be cut short by the kill) completes the cycle. The whole
    cycle runs in ~12 s on 1 rank, so the kill follows the restart without a pause."""
    import os
    import signal
    import time
    import warnings
    short = {**PROCESS, "Ts": 700, "ts": 1, "restart_every": 10000}
    out = tmp_path / "run"
    out.mkdir()
    cmd = [str(liggghts_binary()), "-in", str(precise_cycle(tmp_path)), "-var", "specimen", str(specimen / "dense.data"),
           "-var", "out", str(out), "-var", "matfile", str(material_include()), "-log", "none", "-echo", "none"]
    for k, v in short.items():
        cmd += ["-var", k, str(v)]
    proc = subprocess.Popen(cmd, cwd=tmp_path, env=mpi_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 900
        while not (out / "cycle.50000.restart").exists():        # the end of the hold (stage 3 from 40 001)
            assert proc.poll() is None, "the cycle ended before it could be killed"
            assert time.time() < deadline, "no cycle.50000.restart after 900 s"
            time.sleep(0.02)
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    # the dumps before the kill: every complete frame readable, all particles in each
    n0 = len(pd.read_csv(specimen / "sizes.csv"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", liggghts_sinter.TruncatedWarning)
        frames = liggghts_sinter.read_dump_frames(out / "particles.dump")
        contacts = liggghts_sinter.read_dump_local_frames(out / "contacts.dump")
        logs = liggghts_sinter.read_log(out / "log.lammps")
    # dumps every 1/40 of the process time and at the stage ends (measured: 0, 21 832, 24 432, 24 841 ...)
    assert len(frames) >= 5 and all(len(f) == n0 for f in frames.values())
    assert len(contacts) >= 5 and max(frames) >= 40001
    assert logs[-1].Step.iloc[-1] >= 40000       # the log's last rows may be lost in its buffer
    restarts = sorted(int(p.name.split(".")[1]) for p in out.glob("cycle.*.restart"))
    assert restarts[-1] < 72002, "the kill came after the end of the cycle"
    assert restarts[:5] == [10000, 20000, 30000, 40000, 50000]
    for step in reversed(restarts):
        proc = subprocess.run(cmd + ["-var", "resume_step", str(step)], cwd=tmp_path, env=mpi_env(),
                              capture_output=True, text=True, errors="replace", timeout=1200)
        if proc.returncode == 0 and "ERROR" not in proc.stdout:
            break
        assert step == restarts[-1], f"the restart before the newest one does not resume:\n{proc.stdout[-2000:]}"
    assert "cycle finished" in proc.stdout
    th = thermo(out)
    assert th.stage.iloc[-1] == 5 and th.time.iloc[-1] == pytest.approx((6 + 680 / 20 + 1 + 680 / 20 + 1) * 60, rel=1e-3)
    assert (out / "stage_5.restart").stat().st_size > 0
    print(f"killed after step {logs[-1].Step.iloc[-1]}, resumed from {step}; final rho_rel {th.rho_rel.iloc[-1]:.4f}")
    # the kill loses nothing but the steps after the restart: the same cycle run without a kill ends
    # on the same step in the same state (measured: identical to the last digit on 1 rank). The same
    # restart_every matters: a restart step forces a neighbour-list rebuild (Neighbor::decide), and the
    # round-off of the new summation order grows in the frictional loading (restart_every 20 000 ends 0.0009 apart, a chaotic
    # packing's spread, not a lost state)
    whole = tmp_path / "whole"
    whole.mkdir()
    uncut = [str(whole) if c == str(out) else c for c in cmd]
    run = subprocess.run(uncut, cwd=tmp_path, env=mpi_env(), capture_output=True, text=True, errors="replace", timeout=1200)
    assert run.returncode == 0 and "cycle finished" in run.stdout, run.stdout[-2000:]
    ref = thermo(whole)
    assert ref.Step.iloc[-1] == th.Step.iloc[-1]
    for col in ("rho_rel", "p_zz", "Lz"):
        assert th[col].iloc[-1] == pytest.approx(ref[col].iloc[-1], rel=1e-12, abs=1e-9), col
    # the whole dump after the resume: the frames up to the kill, then the resumed ones
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", liggghts_sinter.TruncatedWarning)
        after = liggghts_sinter.read_dump_frames(out / "particles.dump")
    assert max(after) == th.Step.iloc[-1] and all(len(f) == n0 for f in after.values())
