"""Measured data as it comes (issue 26): an isothermal curve, a three-segment program with a
pressure step, a measured non-constant furnace record, a raw dilatometer log and a single curve,
each calibrated by one command on data made here (the true curve from the reduced model on a
program built here by hand; the dilatometer's length change by this file's own conversion)."""
import numpy as np
import pandas as pd
import pytest

from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.loop.dataset import load_dataset
from liggghts_sinter.loop.reduced import ReducedSystem, simulate_reduced
from liggghts_sinter.loop.schedule import Schedule

from hidden_effects import ALUMINA, truth_values

HEAD = ('[dataset]\nname = "t"\nsource = "test"\nmaterial = "' + ALUMINA.as_posix() + '"\ntypes = [1]\n'
        'diameters_um = [0.3]\ngreen_density = 0.587\nnoise = 0.003\nkind = "{kind}"\n\n')
QUICK = ["--max-effects", "0", "--max-nfev", "80", "--dem-confirm", "0"]


def system():
    return ReducedSystem.from_material_table(ALUMINA, types=(1,), diameters_um=[0.3], green_density=0.587)


def write_curve(path, t, T, rho, seed=1, noise=0.003, p=None):
    rng = np.random.default_rng(seed)
    df = pd.DataFrame({"time_s": t, "temperature_C": T, "relative_density": np.clip(rho + rng.normal(0, noise, t.size), 0.01, 1)})
    if p is not None:
        df["pressure_MPa"] = p
    df.to_csv(path, index=False)


def run(tmp_path, capsys, toml, *args):
    d = tmp_path / "dataset.toml"
    d.write_text(toml)
    code = cli(["loop", str(d), "--out", str(tmp_path / "out"), *args])
    io = capsys.readouterr()
    return code, io.out, io.err, (tmp_path / "out" / "report.md")


def test_isothermal_curve(tmp_path, capsys):
    hold = Schedule([0.0, 7200.0], [1350.0, 1350.0])
    values = truth_values(system(), hold, end_density=0.92)
    t = np.linspace(60, 7200, 40)
    write_curve(tmp_path / "iso.csv", t, np.full(t.size, 1350.0), simulate_reduced(hold, system(), values, times_s=t).relative_density)
    code, out, err, report = run(tmp_path, capsys, HEAD.format(kind="model") + '[[curve]]\nfile = "iso.csv"\n'
                                 'T_start_C = 1350.0\nhold_min = 120.0\n', *QUICK)
    assert code == 0, err
    text = report.read_text()
    assert "| iso | fitted | hold | 40 |" in text and "each of 3 blocks" in text


def test_three_segment_program_with_a_pressure_step(tmp_path, capsys):
    """10 K/min to 1300 C, 30 min hold, 5 K/min to 1450 C with 30 MPa from the third segment: the
    program read from the segments equals the one built here by hand, and the loop calibrates
    the curve made on it back to the truth."""
    t_ramp1, t_hold = (1300 - 1000) / 10 * 60, 30 * 60
    t_end = t_ramp1 + t_hold + (1450 - 1300) / 5 * 60
    by_hand = Schedule([0, t_ramp1, t_ramp1 + t_hold, t_end], [1000, 1300, 1300, 1450],
                       pressure_points=[(0, 0), (t_ramp1 + t_hold, 0), (t_ramp1 + t_hold + 10, 30), (t_end, 30)])
    values = truth_values(system(), by_hand, end_density=0.93)
    t = np.linspace(30, t_end, 45)
    write_curve(tmp_path / "seg.csv", t, by_hand.temperature_C(t), simulate_reduced(by_hand, system(), values, times_s=t).relative_density,
                p=by_hand.pressure_MPa(t))
    toml = HEAD.format(kind="model") + ('[[curve]]\nfile = "seg.csv"\nlabel = "three segments"\nT_start_C = 1000.0\n'
                                        'segments = [{to_C = 1300, rate_K_per_min = 10}, {hold_min = 30},\n'
                                        '            {to_C = 1450, rate_K_per_min = 5, pressure_MPa = 30}]\n')
    (tmp_path / "dataset.toml").write_text(toml)
    c = load_dataset(tmp_path / "dataset.toml").curves[0]
    fine = np.linspace(0, t_end, 2001)
    assert np.allclose(c.schedule.temperature_C(fine), by_hand.temperature_C(fine), atol=1e-9)
    assert np.allclose(c.schedule.pressure_MPa(fine), by_hand.pressure_MPa(fine), atol=1e-9)
    code, out, err, report = run(tmp_path, capsys, toml, *QUICK)
    assert code == 0, err
    fitted = pd.read_csv(tmp_path / "out" / "before_after.csv")
    assert fitted.rmse_before.iloc[0] < 0.006, fitted


def test_measured_furnace_record(tmp_path, capsys):
    """A furnace that slows from 15 to 5 K/min in an hour (T = 1000 + 15 t - t^2 / 12, t in min),
    recorded every 10 s with 0.3 K of thermocouple noise: the record is the program (within its
    tolerance, no noise taken for a cooling), and the loop fits the curve made on the true one."""
    t = np.arange(0.0, 3600.0, 10.0)
    tm = t / 60.0
    T_true = 1000 + 15 * tm - tm ** 2 / 12
    true = Schedule(t, T_true)
    values = truth_values(system(), true, end_density=0.9)
    rng = np.random.default_rng(5)
    T_rec = T_true + rng.normal(0, 0.3, t.size)
    rho = simulate_reduced(true, system(), values, times_s=t).relative_density.to_numpy()
    write_curve(tmp_path / "furnace.csv", t, T_rec, rho)
    toml = HEAD.format(kind="model") + '[[curve]]\nfile = "furnace.csv"\nprogram = "measured"\n'
    (tmp_path / "dataset.toml").write_text(toml)
    c = load_dataset(tmp_path / "dataset.toml").curves[0]
    tol = c.schedule.record_tolerance_K
    assert 0.5 <= tol < 5 and np.max(np.abs(c.schedule.temperature_C(t) - T_true)) < 2 * tol + 1.5
    assert np.all(np.diff(c.schedule.temperature_points[1]) >= 0)      # the noise made no cooling
    code, out, err, report = run(tmp_path, capsys, toml, "--max-effects", "0", "--dem-confirm", "0", "--params",
                                 "log10_dD0_ref,green_density")
    assert code == 0, err
    text = report.read_text()
    assert "program: the measured record, followed within" in text
    points = pd.read_csv(tmp_path / "out" / "points.csv")
    assert np.sqrt(np.mean(points.residual_after ** 2)) < 0.005


L0_MM, ALPHA = 12.0, 8e-6


def dilatometer_log(path, t_s, T, rho, rho0=0.587, alpha=ALPHA):
    """The push-rod record of a specimen of density rho: its sintering length L0 (rho0 / rho)^(1/3)
    expanded by its thermal expansion, times (1 + alpha (T - T0)); dL in um, time in min,
    semicolons, an instrument preamble."""
    L0 = L0_MM * 1000.0
    L = L0 * (rho0 / rho) ** (1 / 3) * (1 + alpha * (T - T[0]))
    lines = ["# instrument: push-rod dilatometer (test)", "# specimen: alumina, L0 12 mm",
             "time_min;temperature_C;dL_um;force_N"]
    lines += [f"{ti / 60:.6f};{Ti:.4f};{Li - L0:.6f};0.2" for ti, Ti, Li in zip(t_s, T, L)]
    path.write_text("\n".join(lines) + "\n")


def test_raw_dilatometer_log(tmp_path, capsys):
    s = Schedule.constant_rate(1000, 1500, 10)
    values = truth_values(system(), s, end_density=0.9)
    t = np.linspace(0, s.end_s, 300)
    rho = simulate_reduced(s, system(), values, times_s=t).relative_density.to_numpy()
    dilatometer_log(tmp_path / "run1.csv", t, s.temperature_C(t), rho)
    toml = HEAD.format(kind="dilatometer").replace("noise = 0.003\n", "") + (
        '[[curve]]\nfile = "run1.csv"\nT_start_C = 1000.0\nT_end_C = 1500.0\nrate_K_per_min = 10.0\n'
        f'dilatometer = {{L0_mm = {L0_MM}, alpha_per_K = {ALPHA}}}\n')
    (tmp_path / "dataset.toml").write_text(toml)
    ds = load_dataset(tmp_path / "dataset.toml")
    c = ds.curves[0]
    assert np.allclose(c.data.relative_density, rho, rtol=0, atol=1e-8)      # the conversion (the log keeps 1e-6 um)
    assert ds.noise_source == "estimated from the records' rows" and ds.sigma < 1e-4
    code, out, err, report = run(tmp_path, capsys, toml, *QUICK)
    assert code == 0, err
    assert "density from the dilatometer's dL (L0 12 mm" in report.read_text()
    # no correction declared: the expansion stays in the density, for the loop to find
    (tmp_path / "d2.toml").write_text(toml.replace(f", alpha_per_K = {ALPHA}", ""))
    left_in = load_dataset(tmp_path / "d2.toml").curves[0].data.relative_density.to_numpy()
    L_over_L0 = (0.587 / rho) ** (1 / 3) * (1 + ALPHA * (s.temperature_C(t) - 1000.0))
    assert np.allclose(left_in, 0.587 / L_over_L0 ** 3, rtol=0, atol=1e-8)


@pytest.mark.parametrize("body, line, words", [
    ("time_min;temperature_C;dL_um\n0;1000;0\n2;1020;-1\n1;1030;-2\n", 4, "time_min does not increase"),
    ("time_min;temperature_C\n0;1000\n1;1020\n", 1, "needs one length-change column"),
    ("time_min;temperature_C;dL_um\n0;1000;0\n1;abc;-1\n", 3, "temperature_C is not a number"),
    ("time_min;temperature_C;dL_mm\n0;1000;0\n1;1020;-5\n", 3, "above 1.02"),
])
def test_bad_dilatometer_records_name_file_and_line(tmp_path, capsys, body, line, words):
    (tmp_path / "bad.csv").write_text(body)
    toml = HEAD.format(kind="dilatometer") + '[[curve]]\nfile = "bad.csv"\ndilatometer = {L0_mm = 12.0}\n'
    code, out, err, _ = run(tmp_path, capsys, toml, *QUICK)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("ERROR: ") and f"bad.csv, line {line}: " in lines[0] \
        and words in lines[0], lines


def test_dilatometer_L0_must_be_positive(tmp_path, capsys):
    (tmp_path / "d.csv").write_text("time_s,temperature_C,dL_um\n0,1000,0\n60,1010,-1\n")
    code, out, err, _ = run(tmp_path, capsys, HEAD.format(kind="dilatometer") + '[[curve]]\nfile = "d.csv"\n'
                            'dilatometer = {L0_mm = 0.0}\n', *QUICK)
    assert code == 2 and "dilatometer.L0_mm = 0.0 is outside (0, 1000] mm" in err and len(err.strip().splitlines()) == 1


def test_one_curve_fit_only_says_nothing_was_held_out(tmp_path, capsys):
    s = Schedule.constant_rate(1000, 1500, 10)
    values = truth_values(system(), s)
    t = np.linspace(30, s.end_s, 30)
    write_curve(tmp_path / "one.csv", t, s.temperature_C(t), simulate_reduced(s, system(), values, times_s=t).relative_density)
    toml = HEAD.format(kind="model") + '[[curve]]\nfile = "one.csv"\nT_start_C = 1000.0\nT_end_C = 1500.0\nrate_K_per_min = 10.0\n'
    code, out, err, report = run(tmp_path, capsys, toml, "--validate-blocks", "0", "--max-effects", "1",
                                 "--effects", "theoretical_density", "--dem-confirm", "0")
    assert code == 0, err
    text = report.read_text()
    assert "Nothing was held out: the choice of an effect rests on BIC alone" in text


def test_curves_by_label_where_rates_repeat(tmp_path, capsys):
    s = Schedule.constant_rate(1000, 1500, 5)
    t = np.linspace(30, s.end_s, 10)
    for name in ("a", "b"):
        write_curve(tmp_path / f"{name}.csv", t, s.temperature_C(t), np.linspace(0.587, 0.8, t.size))
    curve = 'T_start_C = 1000.0\nT_end_C = 1500.0\nrate_K_per_min = 5.0\n'
    toml = HEAD.format(kind="model") + f'[[curve]]\nfile = "a.csv"\n{curve}\n[[curve]]\nfile = "b.csv"\n{curve}'
    code, out, err, _ = run(tmp_path, capsys, toml, "--fit", "5", *QUICK)
    assert code == 2 and "2 curves have the rate 5 K/min ('a', 'b'): name the curve by its label" in err
    code, out, err, _ = run(tmp_path, capsys, toml, "--fit", "a", "--validate", "a", *QUICK)
    assert code == 2 and "both fitted (--fit) and held out (--validate)" in err


def test_a_green_density_per_curve(tmp_path, capsys):
    """Two curves pressed to different green densities: each curve's model starts at its own."""
    s = Schedule.constant_rate(1000, 1500, 10)
    t = np.linspace(0, s.end_s, 20)
    for name, g in (("low", 0.55), ("high", 0.62)):
        sysg = ReducedSystem.from_material_table(ALUMINA, types=(1,), diameters_um=[0.3], green_density=g)
        write_curve(tmp_path / f"{name}.csv", t, s.temperature_C(t), simulate_reduced(s, sysg, times_s=t).relative_density)
    curve = 'T_start_C = 1000.0\nT_end_C = 1500.0\nrate_K_per_min = 10.0\n'
    toml = HEAD.format(kind="model") + (f'[[curve]]\nfile = "low.csv"\ngreen_density = 0.55\n{curve}\n'
                                        f'[[curve]]\nfile = "high.csv"\ngreen_density = 0.62\n{curve}')
    (tmp_path / "dataset.toml").write_text(toml)
    ds = load_dataset(tmp_path / "dataset.toml")
    from liggghts_sinter.loop.calibrate import predict
    for c, g in zip(ds.curves, (0.55, 0.62)):
        assert predict(c, ds.system(), {"green_density": ds.green_density}, {}).relative_density.iloc[0] == pytest.approx(g)


from hypothesis import given, settings, strategies as st   # noqa: E402

CELL = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.text(max_size=6),
                 st.sampled_from(["", "nan", "-0", "1e400", "#x"]))


@settings(max_examples=150, deadline=None, derandomize=True)
@given(header=st.lists(st.sampled_from(["time_s", "time_min", "temperature_C", "temperature_K", "dL_um", "dL_mm",
                                        "dL_percent", "pressure_MPa", "x", ""]), min_size=0, max_size=5),
       rows=st.lists(st.lists(CELL, min_size=0, max_size=6), max_size=8),
       sep=st.sampled_from([",", ";", "\t"]), L0=st.floats(-1, 50), green=st.floats(-0.5, 1.5))
def test_dilatometer_reader_fuzzed(tmp_path_factory, header, rows, sep, L0, green):
    """Any text: a curve of finite densities in (0, 1.02], or a ReadError naming the file."""
    from liggghts_sinter.readers import ReadError, read_dilatometer
    path = tmp_path_factory.mktemp("fz") / "r.csv"
    path.write_text("\n".join([sep.join(header)] + [sep.join(r) for r in rows]) + "\n")
    try:
        d = read_dilatometer(path, L0, green)
    except ReadError as exc:
        assert str(path) in str(exc)
        return
    rho = d.relative_density.to_numpy()
    assert np.all(np.isfinite(rho)) and np.all((rho > 0) & (rho <= 1.02)) and np.all(np.diff(d.time_s) > 0)


@pytest.mark.slow
def test_the_report_names_a_table_input(tmp_path, capsys):
    """Curves made with T_act 150 K below the table's (the data rise where the model cannot): the
    report names T_act first; calibrating it (--params ...,T_act) brings it back within 3 sigma."""
    from test_loop_reduced import one_type_table
    (tmp_path / "true").mkdir()
    true_tab = one_type_table(tmp_path / "true", D0=9.751, dH=389e3, gamma=1.28, psi=127.0, Tact=1172.15 - 150.0)
    sys_true = ReducedSystem.from_material_table(true_tab, types=(1,), diameters_um=[0.3], green_density=0.587)
    table = one_type_table(tmp_path, D0=9.751, dH=389e3, gamma=1.28, psi=127.0, Tact=1172.15)
    lines = [HEAD.format(kind="model").replace(ALUMINA.as_posix(), table.as_posix())]
    for rate in (5.0, 10.0, 20.0):
        s = Schedule.constant_rate(600, 1100, rate)
        t = np.linspace(30, s.end_s, 30)
        rho = simulate_reduced(s, sys_true, {"log10_dD0_ref_11": -23.0, "T_ref_K": 1300.0}, times_s=t).relative_density
        write_curve(tmp_path / f"c{rate:g}.csv", t, s.temperature_C(t), rho, seed=int(rate))
        lines.append(f'[[curve]]\nfile = "c{rate:g}.csv"\nT_start_C = 600.0\nT_end_C = 1100.0\nrate_K_per_min = {rate}\n')
    toml = "\n".join(lines)
    code, out, err, report = run(tmp_path, capsys, toml, "--fit", "5,10,20", *QUICK)
    assert code == 0, err
    text = report.read_text()
    assert "T_act (899 degC, the table's) is the first suspect" in text, text[:3000]
    code, out, err, report = run(tmp_path, capsys, toml, "--fit", "5,10,20", "--params",
                                 "dH_gb,log10_dD0_ref,green_density,T_act", "--max-effects", "0", "--max-nfev", "400",
                                 "--dem-confirm", "0")
    assert code == 0, err
    values = pd.read_csv(tmp_path / "out" / "points.csv")
    assert np.sqrt(np.mean(values.residual_after ** 2)) < 0.006
    text = report.read_text()
    row = next(line for line in text.splitlines() if line.startswith("| T_act_11 |"))
    value, sigma = float(row.split("|")[2]), row.split("|")[5].strip()
    assert sigma != "not identifiable" and abs(value - (1172.15 - 150.0)) <= 3 * float(sigma) + 5.0, row
