"""liggghts_sinter.loop.schedule.Schedule: values by hand, the program files the fixes read, errors."""
import numpy as np
import pytest

from liggghts_sinter.loop.schedule import Schedule


def test_constant_rate_by_hand():
    s = Schedule.constant_rate(1000, 1525, 10, hold_min=30, pressure_MPa=5)
    assert s.end_s == pytest.approx(52.5 * 60 + 30 * 60)
    assert s.temperature_C(26.25 * 60) == pytest.approx(1262.5)
    assert np.allclose(s.temperature_C([0, 52.5 * 60, 70 * 60, 1e9]), [1000, 1525, 1525, 1525])
    assert np.all(s.pressure_MPa([0, 100, 5000]) == 5)
    assert [(g.quantity, g.v0, g.v1) for g in s.segments][:2] == [("temperature_C", 1000, 1525), ("temperature_C", 1525, 1525)]
    cool = Schedule.constant_rate(1400, 20, 20)
    assert cool.end_s == pytest.approx(69 * 60) and cool.pressureless


def test_breakpoints_and_separate_pressure():
    s = Schedule([0, 600, 1200], [20, 20, 1020], pressure_points=[(0, 0), (300, 30), (1200, 30)])
    assert s.pressure_MPa(150) == pytest.approx(15) and s.temperature_C(900) == pytest.approx(520)
    assert not s.pressureless


def test_program_files_in_process_units(tmp_path):
    s = Schedule([0, 600, 1200], [20, 20, 1020], pressure_points=[(0, 0), (300, 30)])
    paths = s.write_liggghts_programs(tmp_path)
    T = np.loadtxt(paths["temperature"])
    p = np.loadtxt(paths["pressure"])
    assert np.allclose(T, [[0, 20], [10, 20], [20, 1020]])          # time_min T_C
    assert np.allclose(p, [[0, 0], [5, 30], [20, 30]])              # extended to the temperature's end


@pytest.mark.parametrize("args, match", [
    (([0, 0], [20, 30]), "time must increase strictly"),
    (([1, 2], [20, 30]), "first breakpoint must be at time 0"),
    (([0, 10], [20, -300]), "must be > -273.15"),
    (([0, 10], [20, 30], -1.0), "pressure program: value -1"),
    (([0], [20]), "at least two breakpoints"),
    (([0, 10, 20], [20, 30]), "3 times but 2 values"),
])
def test_bad_schedules_are_named(args, match):
    with pytest.raises(ValueError, match=match):
        Schedule(*args)


def test_bad_constant_rate():
    with pytest.raises(ValueError, match="rate_K_per_min must be > 0"):
        Schedule.constant_rate(20, 1000, 0)
    with pytest.raises(ValueError, match="equals T_start_C"):
        Schedule.constant_rate(20, 20, 10)
