"""The hot-press cycle script (examples/hot_press/in.cycle) on a reduced specimen (495 particles):
all five stages, densification during sintering only, pressure held by the punch servo,
quasi-static, no lost particles, restart files per stage and resuming, residual stresses of a
free-standing specimen in equilibrium, and the time-scaling check (halving time_scale changes
the final relative density by less than 0.005)."""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import liggghts_sinter
from harness import MATERIALS, REPO, check_finite_thermo, liggghts_binary, material_include, material_table, mpi_env

CYCLE = REPO / "examples" / "hot_press" / "in.cycle"
# reduced process: 1100 degC for 5 min, default heating/cooling 20 degC/min, 30 MPa
PROCESS = {"Ts": 1100, "ts": 5, "p": 30}
P = 30e6
_TABLE = material_table()
T_ON = min(_TABLE.pair("Tact", a.id, b.id) for a in _TABLE.particle_types
           for b in _TABLE.particle_types) - 273.15     # lowest activation temperature [degC]: 683

pytestmark = pytest.mark.slow


def run_cycle(specimen: Path, out: Path, timeout: float = 1200, **variables) -> str:
    cmd = [str(liggghts_binary()), "-in", str(CYCLE), "-var", "specimen", str(specimen), "-var", "out", str(out),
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
    stdout = run_cycle(specimen / "dense.data", out)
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
    # switch-on of sintering at T_act softens all NiAl contacts at once: a short transient there
    err = (th.p_zz / P - 1).abs()
    after_ramp = (th.stage == 1) & (th.time > 5 * 60)
    held = th.stage.isin([2, 3, 4])
    assert err[after_ramp].max() < 0.03, err[after_ramp].max()
    assert err[held].max() < 0.10 and err[held].mean() < 0.01, (err[held].max(), err[held].mean())
    assert err[th.stage == 3].max() < 0.02, err[th.stage == 3].max()
    held = th[held]
    # quasi-static: kinetic << elastic energy while loaded and hot
    assert held.ke_el.max() < 1e-2, held.ke_el.max()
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


def test_halving_the_time_scale(cycle, specimen, tmp_path):
    """Scaling check (A19): time_scale 1000 -> 500, and with it the cold and hot scales (defaults
    10x and 1x time_scale; twice the steps, half the strain rates)."""
    out, _ = cycle
    half = tmp_path / "half"
    run_cycle(specimen / "dense.data", half, time_scale=500)
    a, b = thermo(out).rho_rel.iloc[-1], thermo(half).rho_rel.iloc[-1]
    print(f"final rho_rel: time_scale 1000 {a:.5f}, 500 {b:.5f}, difference {abs(a - b):.5f}")
    assert abs(a - b) < 0.005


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
    np.testing.assert_allclose(pd.read_csv(rep / "fig08_density.csv").rho_rel, series.rho_rel)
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

