"""liggghts-sinter design (loop/design.py): the optimiser on an analytic densification law whose
least time to the target is closed-form (checked against that and a brute grid), the infeasible
case, the written PROGRAM.toml read back by the dataset's program reader, and the CLI's bad input."""
from __future__ import annotations

import math
import tomllib

import numpy as np
import pandas as pd
import pytest
from scipy import integrate, optimize

from liggghts_sinter.__main__ import main
from liggghts_sinter.loop import dataset
from liggghts_sinter.loop.design import MIN_RATE_K_PER_MIN, Constraints, design, write_design
from liggghts_sinter.loop.schedule import Schedule

R = 8.314462618
# d rho/dt = K0 exp(-Q/RT) (1-rho)^2  ->  1/(1-rho) = 1/(1-RHO0) + int k dt
K0, Q, RHO0 = 1.9e7, 300e3, 0.6
# G^3 - G0^3 = KG0 int exp(-QG/RT) dt [um^3]: grains grow faster than the density with temperature
KG0, QG, G0 = 2.4e16, 600e3, 0.3
T0, TMAX, RMAX, HOLD_MAX = 20.0, 1400.0, 20.0, 600.0


def k(T_C):
    return K0 * np.exp(-Q / (R * (np.asarray(T_C) + 273.15)))


def kg(T_C):
    return KG0 * np.exp(-QG / (R * (np.asarray(T_C) + 273.15)))


def simulate(schedule: Schedule) -> pd.DataFrame:
    """The law along the schedule (the integrals by the trapezoid rule on a fine grid)."""
    tb, _ = schedule.temperature_points
    t = np.union1d(np.linspace(0.0, schedule.end_s, 3001), tb)
    T = schedule.temperature_C(t)
    A = integrate.cumulative_trapezoid(k(T), t, initial=0.0)
    B = integrate.cumulative_trapezoid(kg(T), t, initial=0.0)
    return pd.DataFrame({"time_s": t, "temperature_C": T, "relative_density": 1.0 - 1.0 / (1.0 / (1.0 - RHO0) + A),
                         "grain_size_um": np.cbrt(G0 ** 3 + B)})


def closed_form(rate, T_hold, target):
    """(total time [min], hold [min], grain [um]) of the least hold to target, None if the longest hold
    does not reach it: the ramp's integrals by quadrature, the hold's in closed form."""
    ramp_s = (T_hold - T0) / rate * 60.0
    A_ramp = integrate.quad(k, T0, T_hold, limit=200)[0] * 60.0 / rate
    B_ramp = integrate.quad(kg, T0, T_hold, limit=200)[0] * 60.0 / rate
    need = 1.0 / (1.0 - target) - 1.0 / (1.0 - RHO0)
    hold_s = max(0.0, (need - A_ramp) / k(T_hold))
    if hold_s > HOLD_MAX * 60.0 or need < A_ramp:      # (reached within the ramp: not in these cases)
        return None
    return (ramp_s + hold_s) / 60.0, hold_s / 60.0, float(np.cbrt(G0 ** 3 + B_ramp + kg(T_hold) * hold_s))


def limits(**kw):
    return Constraints(**dict(dict(target_density=0.98, max_temperature_C=TMAX, T_start_C=T0, max_rate_K_per_min=RMAX,
                                   max_hold_min=HOLD_MAX), **kw))


def test_least_time_is_the_hottest_fastest_schedule():
    d = design(simulate, limits(), "time")
    total, hold, _ = closed_form(RMAX, TMAX, 0.98)
    assert d.feasible and d.converged and not d.problems
    assert d.rate_K_per_min == pytest.approx(RMAX) and d.top_C == pytest.approx(TMAX)
    assert d.hold_min == pytest.approx(hold, rel=5e-3) and d.objective_value == pytest.approx(total, rel=5e-3)
    assert d.density_end == pytest.approx(0.98, abs=2e-4)
    assert "T_hold_C" in d.active and "--max-temperature" in d.active["T_hold_C"]
    assert "rate_K_per_min" in d.active and "--max-rate" in d.active["rate_K_per_min"]
    grid = [closed_form(r, T, 0.98) for r in np.linspace(2, RMAX, 7) for T in np.linspace(1250, TMAX, 7)]
    assert min(g[0] for g in grid if g) >= d.objective_value * (1 - 5e-3)


def test_grain_limit_moves_the_optimum_inside():
    """The grain limit binds: the hottest schedule grows grains past it, a cooler one is the
    least time (a brute grid over rate and hold temperature of the closed form)."""
    gmax = 2.0
    d = design(simulate, limits(max_grain_um=gmax), "time")
    assert d.feasible and d.converged
    assert d.grain_end_um <= gmax * 1.002 and "grain size" in d.active
    rates, temps = np.linspace(5, RMAX, 4), np.linspace(1250, TMAX, 151)
    best = min(g[0] for r in rates for T in temps if (g := closed_form(r, T, 0.98)) and g[2] <= gmax)
    assert TMAX - 100 < d.top_C < TMAX - 5
    assert d.objective_value == pytest.approx(best, rel=0.01)
    assert d.objective_value <= best * (1 + 2e-3)        # not worse than the grid


def test_lowest_temperature_is_the_slowest_longest():
    """Without grain limit the ramp densifies too: the lowest hold temperature is the slowest ramp
    with the longest hold; both are search bounds and said so."""
    d = design(simulate, limits(), "temperature")
    need = 1.0 / (1.0 - 0.98) - 1.0 / (1.0 - RHO0)
    gap = lambda T: integrate.quad(k, T0, T)[0] * 60.0 / MIN_RATE_K_PER_MIN + k(T) * HOLD_MAX * 60.0 - need  # noqa: E731
    T_low = optimize.brentq(gap, 900.0, TMAX)
    assert d.feasible
    assert d.objective_value == pytest.approx(T_low, abs=2.0)
    assert "hold_min" in d.active and any("search bound" in p and "hold_min" in p for p in d.problems)


def test_unreachable_target_is_reported_not_numbers():
    d = design(simulate, limits(max_temperature_C=1000.0), "time", maxiter=30)
    # the best the search space can do: the slowest ramp to 1000 C and the longest hold
    A = integrate.quad(k, T0, 1000.0)[0] * 60.0 / MIN_RATE_K_PER_MIN + k(1000.0) * HOLD_MAX * 60.0
    best = 1.0 - 1.0 / (1.0 / (1.0 - RHO0) + A)
    assert not d.feasible and math.isnan(d.objective_value)
    assert d.problems[0].startswith("no schedule of the search space reaches density 0.98")
    assert d.best_density == pytest.approx(best, abs=2e-3) and d.best_density < 0.9


def test_program_toml_reads_back_as_the_same_schedule(tmp_path):
    d = design(simulate, limits(max_pressure_MPa=0.0), "time", maxiter=15)
    paths = write_design(d, tmp_path)
    c = tomllib.loads(paths["program"].read_text())
    s, kind, rate = dataset.curve_program(paths["program"], "program", c, None)
    ramp_s = (d.top_C - T0) / d.rate_K_per_min * 60.0
    hand = Schedule([0.0, ramp_s, ramp_s + d.hold_min * 60.0], [T0, d.top_C, d.top_C])
    assert kind == "segments" and rate == d.rate_K_per_min
    for a, b in zip(s.temperature_points, hand.temperature_points):
        np.testing.assert_allclose(a, b, rtol=1e-12)
    for a, b in zip(s.temperature_points + s.pressure_points, d.schedule.temperature_points + d.schedule.pressure_points):
        np.testing.assert_array_equal(a, b)
    curve = pd.read_csv(paths["curve"])
    assert curve.relative_density.iloc[-1] == pytest.approx(0.98, abs=2e-4)


def _one_error(capsys, argv, *words):
    rc = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith("ERROR:"), err
    for w in words:
        assert w in err[0], err[0]


@pytest.fixture
def cal_file(tmp_path):
    f = tmp_path / "calibration.json"
    f.write_text("{}")
    return str(f)


@pytest.mark.parametrize("value", ["1.0", "0", "-0.2", "1.5", "nan"])
def test_cli_target_density_outside_0_1(capsys, tmp_path, cal_file, value):
    _one_error(capsys, ["design", cal_file, "--target-density", value, "--out", str(tmp_path / "o")], "--target-density")


def test_cli_max_temperature_below_start(capsys, tmp_path, cal_file):
    _one_error(capsys, ["design", cal_file, "--target-density", "0.98", "--max-temperature", "15",
                        "--out", str(tmp_path / "o")], "--max-temperature", "start temperature")


def test_cli_unknown_objective(capsys, tmp_path, cal_file):
    _one_error(capsys, ["design", cal_file, "--target-density", "0.98", "--objective", "cost",
                        "--out", str(tmp_path / "o")], "--objective", "cost")


def test_cli_missing_calibration(capsys, tmp_path):
    _one_error(capsys, ["design", str(tmp_path / "none.json"), "--target-density", "0.98",
                        "--out", str(tmp_path / "o")], "none.json", "no such file")
