"""Cycle-run post-processing (liggghts_sinter.cycle, .compute.statistics, .plotting.cycle_figures): a hand-built run folder in the
cycle output contract (log.lammps, particles.dump, contacts.dump) with known answers.

:func:`write_cycle_run` is also used by test_report.py and test_vtk_export.py.
"""
import warnings

import numpy as np
import pandas as pd
import pytest

from harness import MEASURED, patch
from liggghts_sinter import cycle
from liggghts_sinter import readers
from liggghts_sinter.compute import statistics as stats
from liggghts_sinter.plotting import cycle_figures as cf
from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.plotting.common import write_figure
from liggghts_sinter.readers import ReadError

THERMO_HEADER = ("Step v_stage v_time v_T_C v_p_set v_p_zz v_rho_rel v_rho_theo v_Lz v_n_11 v_n_12 v_n_22 "
                 "v_eq_11 v_eq_12 v_eq_22 v_ke_el v_progress CPULeft")
DT = 0.6                 # process time per step [s]
STEP_END = {1: 1000, 2: 2000, 3: 3000, 4: 4000, 5: 5000}
KE_MAX = {1: 0.05, 2: 0.002, 3: 0.001, 4: 0.003, 5: 0.02}
BOX = 20e-6
# particles: 1-5 NiAl (type 1), 6-8 Al2O3 (type 2); positions [um], radii [um]
POS = {1: (2, 2, 2), 2: (5, 2, 2), 3: (8, 2, 2), 4: (2, 5, 2), 5: (18, 2, 2), 6: (5, 5, 2), 7: (8, 5, 2), 8: (5, 8, 2)}
TYPE = {1: 1, 2: 1, 3: 1, 4: 1, 5: 1, 6: 2, 7: 2, 8: 2}
RAD = {1: 2, 2: 2, 3: 2, 4: 2, 5: 1.5, 6: 1, 7: 1, 8: 1}
STRESS_MPA = {1: -10.0, 2: 20.0}      # sxx per phase in the last snapshot (per volume)

# contacts (id1, id2, periodic, state, neck [um]) per snapshot
LOADED = [(1, 2, 0, 0, 0.1), (2, 3, 0, 0, 0), (1, 4, 0, 0, 0), (2, 6, 0, 0, 0.05), (3, 7, 0, 0, 0),
          (6, 7, 0, 0, 0), (1, 5, 1, 0, 0), (6, 2, 0, 0, 0.05)]     # last row: (2, 6) from another rank
SINTERED = [(1, 2, 0, 2, 1.0), (2, 3, 0, 2, 0.8), (1, 4, 0, 1, 0.4), (2, 6, 0, 2, 0.6), (3, 7, 0, 1, 0.3),
            (6, 7, 0, 1, 0.4), (1, 5, 0, 1, 0.6), (4, 8, 0, 2, 0.5), (6, 8, 0, 1, 0.2), (2, 4, 0, 2, 0.9)]
CONTACTS = {0: [(1, 2, 0, 0, 0.0)], 1000: LOADED, 1550: LOADED,
            2000: [(a, b, p, 1, n) for a, b, p, _, n in LOADED], 3000: SINTERED, 4000: SINTERED, 5000: SINTERED}
SNAP_STEPS = sorted(CONTACTS)


def rho_of(step):
    if step <= 1000:
        return 0.6 + 0.15 * step / 1000
    if step <= 1500:
        return 0.75
    if step <= 2000:
        return 0.75 + 0.12 * (step - 1500) / 500
    if step <= 3000:
        return 0.87 + 0.12 * (step - 2000) / 1000
    return 0.99


def T_of(step):
    if step <= 1000:
        return 20.0
    if step <= 2000:
        return 20 + 1380 * (step - 1000) / 1000
    if step <= 3000:
        return 1400.0
    if step <= 4000:
        return 1400 - 1380 * (step - 3000) / 1000
    return 20.0


def _thermo_row(step, stage):
    rho = round(rho_of(step), 6)
    ke = KE_MAX[stage] if step == STEP_END[stage] - 500 else KE_MAX[stage] / 10
    vals = [step, stage, step * DT, T_of(step), 30e6, -29.5e6, rho, 5000.0, 20e-6, 4, 2, 1, 0, 0, 0, ke,
            step / 5000, 0]
    return " ".join(str(v) if isinstance(v, int) else f"{v:.10g}" for v in vals)


def write_log(path):
    lines = ["LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)", "units si", "thermo_style custom ..."]
    start = 0
    for stage in range(1, 6):
        lines += [f"WARNING: stage {stage}", "Setting up run ...", THERMO_HEADER]
        for step in range(start, STEP_END[stage] + 1, 100):
            lines.append(_thermo_row(step, stage))
        lines.append(f"Loop time of 1.5 on 1 procs for {STEP_END[stage] - start} steps with 8 atoms")
        lines.append("")
        start = STEP_END[stage]
    lines.append("Total wall time: 0:00:09")
    path.write_text("\n".join(lines) + "\n")


def _box():
    return f"ITEM: BOX BOUNDS pp pp pp\n0 {BOX:.6e}\n0 {BOX:.6e}\n0 {BOX:.6e}\n"


def write_particles(path, steps=SNAP_STEPS):
    out = []
    for step in steps:
        out.append(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(POS)}\n{_box()}"
                   "ITEM: ATOMS id type x y z radius vx vy vz fx fy fz " +
                   " ".join(f"c_stress[{k}]" for k in range(1, 7)) + "\n")
        for i in sorted(POS, reverse=True):       # not sorted by id, as a real dump
            r = RAD[i] * 1e-6
            vol = 4 / 3 * np.pi * r ** 3
            s = [STRESS_MPA[TYPE[i]] * 1e6 * vol if step == SNAP_STEPS[-1] else 0.0, 2e6 * vol, 0, 0, 0, 0]
            x, y, z = (c * 1e-6 for c in POS[i])
            out.append(f"{i} {TYPE[i]} {x:.9e} {y:.9e} {z:.9e} {r:.9e} {0.1 * i:.6e} 0 0 {1e-6 * i:.6e} 0 0 "
                       + " ".join(f"{v:.9e}" for v in s) + "\n")
    path.write_text("".join(out))


def write_contacts(path, contacts=CONTACTS):
    out = []
    for step, rows in contacts.items():
        out.append(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ENTRIES\n{len(rows)}\n{_box()}ITEM: ENTRIES "
                   + " ".join(f"c_cpgl[{k}]" for k in range(1, len(cycle.CYCLE_CONTACT_COLUMNS) + 1)) + "\n")
        for a, b, per, state, neck in rows:
            pair = 100 * min(TYPE[a], TYPE[b]) + max(TYPE[a], TYPE[b])
            out.append(f"{a} {b} {per} 1e-3 0 0 {state} {neck * 1e-6:.6e} 0 {pair} 0 0 {step}\n")   # .. uv pair u_prev u_ref step
    path.write_text("".join(out))


def write_cycle_run(folder):
    """A complete hand-built cycle run folder; returns it."""
    folder.mkdir(parents=True, exist_ok=True)
    write_log(folder / "log.lammps")
    write_particles(folder / "particles.dump")
    write_contacts(folder / "contacts.dump")
    return folder


@pytest.fixture
def run(tmp_path):
    return write_cycle_run(tmp_path / "run")


# --- thermo -------------------------------------------------------------------------------------

def test_thermo_friendly_names_and_series(run):
    th = cycle.read_cycle_thermo(run)
    assert {"step", "stage", "time", "T_C", "p_set", "p_zz", "rho_rel", "rho_theo", "Lz", "n_11", "n_12",
            "n_22", "eq_11", "eq_12", "eq_22", "ke_el", "progress", "cpu_left", "time_min", "run"} <= set(th.columns)
    assert len(th) == 11 + 4 * 11               # each block repeats the boundary step
    assert th.attrs["units"]["eq_12"] == "1" and th.attrs["units"]["rho_theo"] == "kg/m^3"
    # a table of three types: the counts of every pair are found, with their unit
    names = ["n_11", "n_13", "eq_33", "n_x", "neck", "rho_rel"]
    assert cycle.contact_count_columns(names) == ["n_11", "n_13"]
    assert cycle.pair_count_columns(names) == ["n_11", "n_13", "eq_33"]
    s = cycle.thermo_series(th)
    assert len(s) == 51 and s.step.is_monotonic_increasing
    assert s.set_index("step").stage[1000] == 1    # boundary step belongs to the stage that ended there
    assert s.set_index("step").time_min[2500] == pytest.approx(2500 * DT / 60)
    assert cycle.stage_end_steps(th) == STEP_END
    w = cycle.wall_time(run)
    assert w["loop_s"] == pytest.approx(7.5) and w["procs"] == 1 and w["total_s"] == 9


def test_friendly_thermo_missing_column():
    df = pd.DataFrame({"Step": [0], "v_stage": [1]})
    with pytest.raises(ReadError, match="missing thermo column.*time"):
        cycle.friendly_thermo(df, "log.lammps")


# --- micromechanics table --------------------------------------------------------------------------

def test_micromechanics_table_known_values(run):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        t = stats.micromechanics_table(run)
    assert t.step.tolist() == SNAP_STEPS
    row = t.set_index("step")
    # rho from the thermo row of the same step; 1550 is between thermo rows 1500 and 1600
    assert row.rho_rel[1000] == pytest.approx(0.75) and row.thermo_exact[1000]
    assert not row.thermo_exact[1550]
    assert row.rho_rel[1550] == pytest.approx((0.75 + round(rho_of(1600), 6)) / 2)
    assert row.stage[1000] == 1 and row.stage[1550] == 2 and row.stage[5000] == 5
    # after loading: NiAl-NiAl (1,2) (2,3) (1,4) (1,5) = 4; Al2O3-Al2O3 (6,7) = 1; mixed (2,6) (3,7) = 2
    r = row.loc[1000]
    assert (r["contacts_NiAl-NiAl"], r["contacts_Al2O3-Al2O3"], r["contacts_NiAl-Al2O3"], r.contacts_all) == (4, 1, 2, 7)
    # Eq. (18): NiAl (2*4 + 2) / 5 = 2; Al2O3 (2*1 + 2) / 3; Eq. (17) 2*7/8
    assert r.coord_NiAl == pytest.approx(2.0)
    assert r.coord_Al2O3 == pytest.approx(4 / 3)
    assert r.coord_all == pytest.approx(14 / 8)
    # a/r_min: (1,2) 0.1/2, (2,6) 0.05/1, the rest 0
    assert r["neck_NiAl-NiAl"] == pytest.approx(0.05 / 4)
    assert r["neck_NiAl-Al2O3"] == pytest.approx(0.05 / 2)
    assert r.neck_all == pytest.approx(0.1 / 7)
    assert r.eq_all == 0
    # after sintering: 5 NiAl-NiAl of which 3 bonds, 3 mixed of which 2 bonds, 2 Al2O3-Al2O3 no bond
    r = row.loc[3000]
    assert (r["contacts_NiAl-NiAl"], r["contacts_Al2O3-Al2O3"], r["contacts_NiAl-Al2O3"]) == (5, 2, 3)
    assert r["eq_NiAl-NiAl"] == pytest.approx(0.6)
    assert r["eq_NiAl-Al2O3"] == pytest.approx(2 / 3)
    assert r["eq_Al2O3-Al2O3"] == 0
    assert r.eq_all == pytest.approx(5 / 10)
    assert r.coord_NiAl == pytest.approx((2 * 5 + 3) / 5)
    assert r.np_NiAl == 5 and r.np_Al2O3 == 3
    vol = sum(4 / 3 * np.pi * (RAD[i] * 1e-6) ** 3 for i in RAD)
    assert r.packing_fraction == pytest.approx(vol / BOX ** 3, rel=1e-6)


def test_micromechanics_table_every_and_neck_states(run):
    t = stats.micromechanics_table(run, every=2)
    assert t.step.tolist() == SNAP_STEPS[::2]
    t = stats.micromechanics_table(run, neck_states=(2,))
    r = t.set_index("step").loc[3000]
    # bonds only: (1,2) 1.0/2, (2,3) 0.8/2, (2,4) 0.9/2 -> NiAl-NiAl mean 0.45
    assert r["neck_NiAl-NiAl"] == pytest.approx((0.5 + 0.4 + 0.45) / 3)
    assert np.isnan(r["neck_Al2O3-Al2O3"])


def test_micromechanics_table_skips_step_missing_in_contacts(run):
    c = dict(CONTACTS)
    del c[1550]
    write_contacts(run / "contacts.dump", c)
    with pytest.warns(UserWarning, match="1550"):
        t = stats.micromechanics_table(run)
    assert 1550 not in t.step.tolist() and len(t) == len(SNAP_STEPS) - 1


def test_choose_snapshots():
    rho = np.array([0.6, 0.75, 0.76, 0.87, 0.99, 0.99, 0.99])
    assert stats.choose_snapshots(rho) == [1, 3, 4]            # 0.995 never reached: densest, first of ties
    assert stats.choose_snapshots(rho, (0.7, 0.8, 0.5)) == [1, 3, 0]
    assert stats.choose_snapshots([np.nan, 0.8, 0.7], (0.75, 0.9)) == [1, 1]
    with pytest.raises(ValueError):
        stats.choose_snapshots([np.nan], (0.75,))


def test_read_snapshot_and_errors(run, tmp_path):
    step, box, atoms, contacts = cycle.read_snapshot(run)
    assert step == 5000 and len(atoms) == 8 and list(contacts.columns) == cycle.CYCLE_CONTACT_COLUMNS
    step, _, _, contacts = cycle.read_snapshot(run, 1000)
    assert step == 1000 and len(contacts) == len(LOADED)
    with pytest.raises(ReadError, match="no snapshot at step 1234"):
        cycle.read_snapshot(run, 1234)
    with pytest.raises(ReadError, match="no such run folder"):
        cycle.read_cycle_thermo(tmp_path / "nowhere")
    (run / "contacts.dump").unlink()
    with pytest.raises(ReadError, match="contacts.dump.*missing file"):
        stats.micromechanics_table(run)


def test_wrong_particle_columns(run):
    text = patch((run / "particles.dump").read_text(), "c_stress[6]", "c_other")
    (run / "particles.dump").write_text(text)
    with pytest.raises(ReadError, match=r"missing column.*c_stress\[6\]"):
        stats.micromechanics_table(run)


# --- densification rate -----------------------------------------------------------------------------

def test_densification_rate_of_analytic_curve():
    tau = 600.0
    t = np.arange(0, 3600.0 + 1, 10.0)
    rho = 0.75 + 0.2 * (1 - np.exp(-t / tau))
    d = stats.densification_rate(t, rho, window_s=60.0)
    exact = 0.2 / tau * np.exp(-d.time_s / tau)
    # 7-point order-2 Savitzky-Golay of a smooth curve: error ~ (w dt)^2 rho''' / 6, far below 0.5 %
    assert np.allclose(d.rate_per_s, exact, rtol=5e-3, atol=0)
    assert d.window_s.iloc[0] == pytest.approx(70.0) and d.dt_s.iloc[0] == pytest.approx(10.0)
    assert np.allclose(d.rho_rel_smooth, 0.75 + 0.2 * (1 - np.exp(-d.time_s / tau)), atol=1e-5)


def test_densification_rate_uneven_and_repeated_times():
    tau = 300.0
    t = np.r_[np.linspace(0, 600, 31), 600.0, np.linspace(605, 1800, 240)]  # repeated boundary time
    rho = 0.6 + 0.3 * (1 - np.exp(-t / tau))
    d = stats.densification_rate(t, rho, dt=5.0, window_s=50.0)
    assert d.dt_s.iloc[0] == 5.0 and len(d) == 361
    interior = (d.time_s > 60) & (d.time_s < 1740)
    exact = 0.3 / tau * np.exp(-d.time_s / tau)
    assert np.allclose(d.rate_per_s[interior], exact[interior], rtol=0.02)
    with pytest.raises(ValueError, match="time must increase"):
        stats.densification_rate([0, 2, 1, 3, 4, 5], np.arange(6.0))
    with pytest.raises(ValueError, match="at least"):
        stats.densification_rate([0, 1], [0.5, 0.6])


# --- measured data ---------------------------------------------------------------------------------

def test_read_measured_time_and_temperature(tmp_path):
    p = tmp_path / "m.csv"
    pd.DataFrame({"time_min": [1.0, 2.0], "relative_density": [0.8, 0.9],
                  "relative_density_err": [0.01, 0.02]}).to_csv(p, index=False)
    m = readers.read_measured(p)
    assert m.time_s.tolist() == [60.0, 120.0] and m.rho_rel_err.tolist() == [0.01, 0.02]
    # the repository's measured alumina curve (pressureless, NOT the composite): temperature -> time
    src = MEASURED / "alumina" / "alumina_5Cpm.csv"
    raw = pd.read_csv(src)
    m = readers.read_measured(src, heating_rate_C_per_min=5.0, T_start_C=20.0, t_heat_start_s=600.0)
    assert m.time_s.iloc[0] == pytest.approx(600 + (raw.temperature_C.iloc[0] - 20) / 5 * 60)
    assert (m.rho_rel_err == 0.005).all() and len(m) == len(raw)
    with pytest.raises(ValueError, match="heating rate"):
        readers.read_measured(src)
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(ReadError, match="relative_density"):
        readers.read_measured(bad)


# --- figures: tables equal their sources, PNG written ------------------------------------------------

def _png_ok(path):
    return path.is_file() and path.stat().st_size > 5000 and path.read_bytes()[:4] == b"\x89PNG"


def test_vs_density_tables_and_plots(run, tmp_path):
    t = stats.micromechanics_table(run)
    for kind, name in (("contacts", "fig12a"), ("coord", "fig12b"), ("neck", "fig13"), ("eq", "fig15")):
        table = cf.vs_density_table(t, kind, stages=None)
        csv, png = write_figure(table, tmp_path, name, cf.plot_vs_density)
        assert _png_ok(png)
        back = pd.read_csv(csv)
        for lab in table.attrs["labels"]:
            col = stats.column(kind, lab)
            assert np.allclose(back[col], t[col], equal_nan=True)
        assert np.allclose(back.rho_rel, t.rho_rel)
    # default: loading and sintering only (snapshots 0 .. 3000)
    table = cf.vs_density_table(t, "eq")
    assert table.step.tolist() == [0, 1000, 1550, 2000, 3000]
    assert table["eq_NiAl-NiAl"].tolist() == pytest.approx([0, 0, 0, 0, 0.6])


def test_density_and_rate_figures(run, tmp_path):
    s = cycle.thermo_series(cycle.read_cycle_thermo(run))
    table = cf.density_table(s)
    csv, png = write_figure(table, tmp_path, "fig08", cf.plot_density)
    assert _png_ok(png)
    back = pd.read_csv(csv)
    assert np.allclose(back.rho_rel, s.rho_rel) and np.allclose(back.T_C, s.T_C)
    runs = {"composite": s, "other": s.assign(rho_rel=s.rho_rel * 0.9)}
    rt = cf.rate_table(runs, window_s=300)
    csv, png = write_figure(rt, tmp_path, "fig09b", cf.plot_rate)
    assert _png_ok(png)
    # rho rises 0.12 per 500 steps = 300 s in the middle of heating: 4e-4 1/s
    mid = rt[(rt.label == "composite") & (rt.time_s >= 1020) & (rt.time_s <= 1080)]   # window 900 .. 1200 s
    assert len(mid) == 2 and np.allclose(mid.rate_per_s, 0.12 / 300, rtol=1e-6)
    sint = cf.sintering_table(runs)
    sim = sint[(sint.label == "composite")]
    assert sim.time_min.iloc[0] == 0 and len(sim) == 21      # end of loading + 10 heating + 10 hold rows
    assert sim.T_C.iloc[0] == 20 and sim.time_min.iloc[-1] == pytest.approx(2000 * DT / 60)


def test_network_table_skips_periodic(run):
    step, box, atoms, contacts = cycle.read_snapshot(run, 1000)
    net = cf.network_table(atoms, contacts, box)
    # 7 unique contacts; (1,5) has the periodic flag (and |dx| = 16 um > 10 um): not drawn
    assert len(net) == 6 and net.attrs["skipped_periodic"] == 1
    row = net[(net.id1 == 2) & (net.id2 == 6)].iloc[0]
    assert (row.x1_um, row.y1_um, row.x2_um, row.y2_um) == pytest.approx((5, 2, 5, 5))
    # without the flag the half-box rule still catches it
    contacts.loc[contacts.periodic == 1, "periodic"] = 0
    assert cf.network_table(atoms, contacts, box).attrs["skipped_periodic"] == 1


def test_specimen_table_section(run):
    step, box, atoms, _ = cycle.read_snapshot(run, 0)
    t = cf.specimen_table(atoms, box)
    assert len(t) == 8 and set(t.phase) == {"NiAl", "Al2O3"}
    # mid plane z = 10 um; all centres at z = 2 um, radius <= 2 um: none cut
    assert not t.in_section.any()
    t = cf.specimen_table(atoms, box, section_axis="y")      # y = 10: none either (max y 8 + 1)
    assert not t.in_section.any()
    atoms.loc[atoms.id == 8, "y"] = 9.5e-6
    t = cf.specimen_table(atoms, box, section_axis="y")
    assert t.in_section.sum() == 1
    assert t.loc[t.id == 8, "section_radius_um"].item() == pytest.approx(np.sqrt(1 - 0.25))


def test_residual_stress_table(run):
    _, _, atoms, _ = cycle.read_snapshot(run)
    t = cf.residual_stress_table(atoms, step=5000, stage=5).set_index("phase")
    assert t.xx_MPa["NiAl"] == pytest.approx(-10) and t.xx_MPa["Al2O3"] == pytest.approx(20)
    v = atoms.radius.to_numpy() ** 3                     # volume weights (the 4/3 pi cancels)
    sxx = np.where(atoms.type.to_numpy() == 1, -10.0, 20.0)
    assert t.xx_MPa["all"] == pytest.approx((sxx * v).sum() / v.sum())   # volume average
    assert t.yy_MPa["all"] == pytest.approx(2) and t.hydrostatic_MPa["NiAl"] == pytest.approx(-8 / 3)


def test_thermo_header_without_v_prefix_and_extra_column(run):
    # LIGGGHTS prints "stage" for v_stage; newer runs add rho_lens after rho_theo
    lines = []
    for line in (run / "log.lammps").read_text().splitlines():
        if line.startswith("Step "):
            words = [w[2:] if w.startswith("v_") else w for w in line.split()]
            line = " ".join(words[:8] + ["rho_lens"] + words[8:])
        elif line[:1].isdigit():
            words = line.split()
            line = " ".join(words[:8] + ["0.5"] + words[8:])
        lines.append(line)
    (run / "log.lammps").write_text("\n".join(lines) + "\n")
    th = cycle.read_cycle_thermo(run)
    assert (th.rho_lens == 0.5).all()
    s = cycle.thermo_series(th).set_index("step")
    assert s.rho_rel[2000] == pytest.approx(0.87) and s.stage[2000] == 2 and s.T_C[2000] == 1400


def test_network_figure_of_a_pure_powder(run, tmp_path):
    """Only NiAl-NiAl contacts (a pure NiAl run): the other pair types are simply absent."""
    step, box, atoms, contacts = cycle.read_snapshot(run, 1000)
    nial = atoms[atoms.type == 1]
    keep = contacts.id1.isin(nial.id) & contacts.id2.isin(nial.id)
    net = cf.network_table(nial, contacts[keep], box)
    assert len(net) > 0 and set(net.pair_type) == {"NiAl-NiAl"}
    cf.plot_network(net, tmp_path / "net.png")
    assert (tmp_path / "net.png").stat().st_size > 5000


def test_density_table_places_the_solid_fraction_by_step(tmp_path):
    s = pd.DataFrame({"step": [0, 100, 200], "stage": [1, 2, 3], "time_min": [0.0, 1.0, 3.0],
                      "rho_rel": [0.7, 0.8, 1.01], "T_C": [20.0, 120.0, 220.0]})
    solid = pd.DataFrame({"step": [0, 150, 200], "solid_fraction": [0.7, 0.79, 0.9],
                          "solid_fraction_err": [1e-3, 1e-3, 1e-3]})
    table = cf.density_table(s, label="x", solid=solid)
    assert table.columns.tolist() == cf.DENSITY_COLUMNS
    sf = table[table.series == cf.solid_fraction_series_label("x")]
    # step 150 is between the thermo rows: time and T interpolated, the stage of the row before
    assert sf.time_min.tolist() == [0.0, 2.0, 3.0] and sf.T_C.tolist() == [20.0, 170.0, 220.0]
    assert sf.stage.tolist() == [1, 2, 3] and sf.rho_rel.isna().all()
    assert table[table.series == "x"].solid_fraction.isna().all()
    csv, png = write_figure(table, tmp_path, "fig08", cf.plot_density)
    assert png.stat().st_size > 5000
