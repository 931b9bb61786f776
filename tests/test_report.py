"""Report and comparison of cycle runs (liggghts_sinter.report; CLI report, fig, compare) on the hand-built
run of test_cycle_postproc.py, plus the real sample cycle output when it exists."""
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from harness import MEASURED as MEASURED_DIR, patch
from liggghts_sinter import cycle
from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.report import SINGLE_FIGURES, CycleRun, key_numbers
from test_cycle_postproc import (DT, KE_MAX, LOADED, SINTERED, write_contacts, write_cycle_run, T_of)

MEASURED = str(MEASURED_DIR / "alumina" / "alumina_5Cpm.csv")   # pressureless alumina: test input only
def _png_ok(path):
    return path.is_file() and path.stat().st_size > 5000 and path.read_bytes()[:4] == b"\x89PNG"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return write_cycle_run(tmp_path_factory.mktemp("cycle") / "run")


@pytest.fixture(scope="module")
def report(run, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    assert cli(["report", str(run), "--out", str(out), "--measured", MEASURED, "--heating-rate", "80",
                "--measured-label", "alumina (test data)"]) == 0
    return out


def test_key_numbers(run):
    k = key_numbers(CycleRun(run))
    assert k["rho_after_loading"] == pytest.approx(0.75)
    assert k["rho_after_sintering"] == pytest.approx(0.99) and k["rho_final"] == pytest.approx(0.99)
    assert k["snapshot_step_loading"] == 1000 and k["snapshot_step_sintering"] == 3000
    assert k["mixed_share_after_loading"] == pytest.approx(2 / 7)
    assert k["coord_ratio_after_loading"] == pytest.approx(2.0 / (4 / 3))
    assert (k["coord_NiAl_start_sintering"], k["coord_NiAl_end_sintering"]) == pytest.approx((2.0, 13 / 5))
    assert k["contact_growth_all"] == pytest.approx(10 / 7)
    assert k["contact_growth_Al2O3-Al2O3"] == pytest.approx(2.0)
    assert k["neck_mean_after_loading"] == pytest.approx(0.1 / 7)
    # rho is 0.75 up to step 1500, 0.774 at 1600 (> 0.752): first densification at step 1600
    assert k["first_densification_step"] == 1600
    assert k["first_densification_T_C"] == pytest.approx(T_of(1600))
    assert k["first_densification_time_min"] == pytest.approx(1600 * DT / 60)
    assert k["ke_el_max_by_stage"] == pytest.approx(KE_MAX)
    assert k["wall_loop_s"] == pytest.approx(7.5) and k["wall_total_s"] == 9
    # the union of the 8 spheres by hand: three lenses of two r = 2 um spheres 3 um apart,
    # pi (4r + d)(2r - d)^2 / 12 each; every other pair touches or is apart
    union = 4 / 3 * np.pi * (4 * 8 + 1.5 ** 3 + 3 * 1) - 3 * np.pi * (8 + 3) * 1 / 12
    for key, step in (("after_loading", 1000), ("after_sintering", 3000), ("final", 5000)):
        assert k[f"solid_step_{key}"] == step
        assert abs(k[f"solid_{key}"] - union / 20 ** 3) < 4 * k[f"solid_err_{key}"] < 2e-3


def test_report_writes_all_figures_and_numbers(report):
    for fname, _ in SINGLE_FIGURES.values():
        assert _png_ok(report / f"{fname}.png"), fname
        assert (report / f"{fname}.csv").stat().st_size > 0
    md = (report / "report.md").read_text()
    for fname, _ in SINGLE_FIGURES.values():
        assert f"]({fname}.png)" in md
    assert "| ρ_rel after loading (end of stage 1, step 1000) | 0.7500 |" in md
    assert "| share of mixed contacts after loading | 0.286 |" in md
    assert "848 °C" in md
    k = json.loads((report / "key_numbers.json").read_text())
    assert k["mixed_share_after_loading"] == pytest.approx(2 / 7)


def test_report_csvs_match_their_sources(run, report):
    r = CycleRun(run)
    t = r.table
    assert np.allclose(pd.read_csv(report / "micromechanics.csv").coord_NiAl, t.coord_NiAl)
    f12 = pd.read_csv(report / "fig12a_contacts.csv")
    assert f12["contacts_NiAl-Al2O3"].tolist() == t["contacts_NiAl-Al2O3"][t.stage <= 3].tolist()
    assert f12.step.tolist() == [0, 1000, 1550, 2000, 3000]
    f8 = pd.read_csv(report / "fig08_density.csv")
    sim = f8[f8.series == "run"]
    assert np.allclose(sim.rho_rel, r.series.rho_rel) and np.allclose(sim.time_min, r.series.time_min)
    meas = f8[f8.series == "alumina (test data)"]
    raw = pd.read_csv(MEASURED)
    # heating starts at step 1000 (t = 600 s) from 20 degC; 80 degC/min
    assert np.allclose(meas.time_min, 10 + (raw.temperature_C - 20) / 80)
    assert np.allclose(meas.rho_rel, raw.relative_density) and (meas.rho_rel_err == 0.005).all()
    # Fig. 14: targets 0.75, 0.87, 0.995 -> steps 1000, 2000 and (never reached) the densest, 3000
    f14 = pd.read_csv(report / "fig14_neck_histograms.csv")
    assert f14.groupby("moment").step.first().tolist() == [1000, 2000, 3000]
    c = f14[f14.moment == "c"]
    assert c["all"].sum() == len(SINTERED) and c["NiAl-NiAl"].sum() == 5
    a = f14[f14.moment == "a"]
    assert a["all"].sum() == len(LOADED) - 1          # duplicate row counted once
    s = pd.read_csv(report / "residual_stress.csv").set_index("phase")
    assert s.xx_MPa["NiAl"] == pytest.approx(-10) and s.step["all"] == 5000
    net = pd.read_csv(report / "fig11_network.csv")   # snapshot at the end of the hold: step 3000
    assert len(net) == len(SINTERED) - 1              # (1, 5): no flag, but |dx| = 16 um > half box


@pytest.mark.slow
def test_fig_subcommand_each_figure(run, tmp_path):
    for name, (fname, _) in SINGLE_FIGURES.items():
        assert cli(["fig", str(run), name, "--out", str(tmp_path), "--network-step", "1000",
                    "--specimen-step", "0"]) == 0
        assert _png_ok(tmp_path / f"{fname}.png") and (tmp_path / f"{fname}.csv").stat().st_size > 0
    assert len(pd.read_csv(tmp_path / "fig11_network.csv")) == 6       # step 1000: periodic (1,5) left out
    assert cli(["fig", str(run), "fig14", "--out", str(tmp_path), "--neck-targets", "0.6,0.8"]) == 0
    f14 = pd.read_csv(tmp_path / "fig14_neck_histograms.csv")
    assert f14.groupby("moment").step.first().tolist() == [0, 2000]


def test_compare(run, tmp_path):
    other = write_cycle_run(tmp_path / "pure")
    m = tmp_path / "m.csv"
    pd.DataFrame({"time_min": [12.0, 20.0], "relative_density": [0.76, 0.86],
                  "relative_density_err": [0.01, 0.02]}).to_csv(m, index=False)
    out = tmp_path / "cmp"
    assert cli(["compare", str(run), str(other), "--labels", "composite", "NiAl", "--out", str(out),
                "--measured", f"2={m}", "--rate-window", "600"]) == 0
    for name in ("fig09a_density", "fig09b_rate", "fig10_sintering"):
        assert _png_ok(out / f"{name}.png") and (out / f"{name}.csv").stat().st_size > 0
    f10 = pd.read_csv(out / "fig10_sintering.csv")
    meas = f10[f10.series == "measured"]
    assert meas.label.unique().tolist() == ["NiAl"]
    assert meas.time_min.tolist() == pytest.approx([2.0, 10.0])      # minus the start of heating, 10 min
    assert meas.rho_rel_err.tolist() == [0.01, 0.02]
    rate = pd.read_csv(out / "fig09b_rate.csv")
    assert set(rate.label) == {"composite", "NiAl"} and (rate.window_s == 660).all()   # 600 s / 60 s -> 11 points (odd)


def test_cli_errors(run, tmp_path, capsys):
    cases = [
        ["report", str(tmp_path / "missing"), "--out", str(tmp_path / "o")],
        ["vtk", str(run), "--step", "777", "--out", str(tmp_path / "v")],
        ["compare", str(run), "--labels", "a", "b", "--out", str(tmp_path / "c")],
        ["fig", str(run), "fig08", "--out", str(tmp_path / "f"), "--measured", str(tmp_path / "nofile.csv")],
    ]
    for argv in cases:
        assert cli(argv) == 2, argv
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("ERROR: "), (argv, err)
    bad = write_cycle_run(tmp_path / "bad")
    (bad / "contacts.dump").write_text("")
    assert cli(["fig", str(bad), "fig12a", "--out", str(tmp_path / "f")]) == 2
    assert "file is empty" in capsys.readouterr().err
    (bad / "log.lammps").write_text(patch((bad / "log.lammps").read_text(), "v_rho_rel", "v_rho"))
    assert cli(["report", str(bad), "--out", str(tmp_path / "f")]) == 2
    assert "missing thermo column(s) rho_rel" in capsys.readouterr().err


def test_fig08_has_the_solid_fraction_of_the_snapshots(run, report):
    from liggghts_sinter.compute.solid_fraction import union_volume_fraction
    from liggghts_sinter.plotting.cycle_figures import DENSITY_COLUMNS
    from liggghts_sinter.readers.dump import read_dump
    f8 = pd.read_csv(report / "fig08_density.csv")
    assert f8.columns.tolist() == DENSITY_COLUMNS
    sf = f8[f8.series == "run (solid fraction)"]
    frames = list(read_dump(run / cycle.PARTICLES))
    assert len(sf) == len(frames) and sf.rho_rel.isna().all()
    assert f8[f8.series != "run (solid fraction)"].solid_fraction.isna().all()
    for (step, box, atoms), (_, row) in zip(frames, sf.iterrows()):
        est = union_volume_fraction(atoms[["x", "y", "z"]].to_numpy(), atoms.radius.to_numpy(), box)
        assert row.solid_fraction == pytest.approx(est.fraction) and row.solid_fraction_err == pytest.approx(est.stderr)
        # the union never exceeds Eq. (15)'s sum of the sphere volumes
        lengths = [box[a + "hi"] - box[a + "lo"] for a in "xyz"]
        assert row.solid_fraction <= (4 / 3 * np.pi * atoms.radius ** 3).sum() / np.prod(lengths) + 4 * row.solid_fraction_err
    series = CycleRun(run).series
    assert np.allclose(sf.time_min, np.interp([f[0] for f in frames], series.step, series.time_min))


def test_solid_fraction_snapshots_are_bounded(run, tmp_path):
    # 7 snapshots, at most 3: the first, the middle and the last frame
    assert CycleRun(run).solid_fractions(3).step.tolist() == [0, 2000, 5000]
    assert CycleRun(run).solid_fractions(0).empty
    from liggghts_sinter.report import write_single_figures
    t = write_single_figures(CycleRun(run), tmp_path, ["fig08"], solid_fraction_snapshots=0)["fig08"][2]
    assert t.solid_fraction.isna().all() and (t.series == "run").all()


def test_phase_names_come_from_the_runs_material_include(run, tmp_path):
    """A run of another material system is labelled with its own phases (the include in the run
    folder, as run-example.sh and the README put it there); without one, the paper's names."""
    import shutil
    from liggghts_sinter.materials import write_include
    from harness import MATERIALS as TABLES
    assert CycleRun(run).phase_names == {1: "NiAl", 2: "Al2O3"}
    other = tmp_path / "run"
    shutil.copytree(run, other)
    write_include(TABLES / "alumina.toml", other / cycle.MATERIALS)
    r = CycleRun(other)
    assert r.phase_names == {1: "Al2O3"} and r.phase_source == str(other / cycle.MATERIALS)
    k = key_numbers(r)
    assert not any("NiAl" in key for key in k)
    # the hand-built run's type 1 is the one phase now, type 2 is outside it: after loading its 5
    # particles have the like contacts 1-2, 2-3, 1-4, 1-5 (the NiAl coordination 2.0 counted 2-6, 3-7 too)
    assert k["coord_Al2O3_start_sintering"] == pytest.approx(8 / 5)
    assert "contacts_Al2O3-Al2O3_start_sintering" in k and "mixed_share_after_loading" in k
    assert cli(["report", str(other), "--out", str(tmp_path / "rep")]) == 0
    md = (tmp_path / "rep" / "report.md").read_text()
    assert "NiAl" not in md and "Phases (atom types): 1 Al2O3, from" in md
