"""DEM runs of one program (loop/dem_check.py): ``design --dem-check`` and ``predict --dem``. With the
DEM run faked by a hand-made curve (a straight line from the specimen's green density to a chosen end
density) the wiring is checked: the curve lands in the files, the verdict on the target follows the
hand-made end, a failed run is one ERROR line with the files written and marked, bad values are one
ERROR line and exit 2. Slow: one real tiny DEM check end to end."""
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import liggghts_sinter.specimen.generator as generator
from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.loop import confirm, dem_check, design as design_module
from liggghts_sinter.loop.calibration import load_calibration, program_times, read_program, write_calibration
from liggghts_sinter.loop.dataset import load_dataset
from liggghts_sinter.loop.select import run_loop

from harness import REPO

ALUMINA = REPO / "examples" / "measured" / "alumina"
TARGET = 0.85
DESIGN_ARGS = ["--target-density", str(TARGET), "--max-temperature", "1450"]


@pytest.fixture(scope="module")
def cal_path(tmp_path_factory):
    """The baseline (no effect) on the alumina 5 and 20 C/min curves: seconds."""
    res = run_loop(load_dataset(ALUMINA / "dataset.toml"), fit=["5", "20"], validate=["10"], max_effects=0,
                   log=lambda s: None)
    return str(write_calibration(res, tmp_path_factory.mktemp("cal") / "calibration.json"))


@pytest.fixture(scope="module")
def searched():
    """The design's search, run once for the module (the DEM check's wiring does not need it again)."""
    return {}


def fake_dem(end, fail=()):
    """A stand-in for confirm._run_dem: the straight line from the task's green density to ``end``
    over the program; the runs named in ``fail`` raise. Records the tasks it ran."""
    ran = []

    def run(task):
        ran.append(task)
        if task.model in fail:
            raise RuntimeError(f"LIGGGHTS failed (exit 1) in {task.out}: ERROR: lost atoms")
        t = task.curve.data.time_s.to_numpy()
        e = end[task.model] if isinstance(end, dict) else end
        return pd.DataFrame({"time_s": t, "relative_density": task.phi + (e - task.phi) * t / t[-1]}), 0.01, 2.0, 10
    run.ran = ran
    return run


@pytest.fixture
def faked(monkeypatch, tmp_path, searched):
    """The DEM faked: no LIGGGHTS, a specimen folder per call (its green density recorded), the
    design's search cached."""
    made = []

    def specimen(folder, dataset, powder, phi, scale, seed, liggghts):
        made.append((Path(folder).name, phi, scale, seed))
        return Path(folder)

    monkeypatch.setattr(dem_check, "_specimen", specimen)
    monkeypatch.setattr(generator, "liggghts_binary", lambda *a, **k: tmp_path)
    real = design_module.design

    def cached(simulate, c, objective="time", seed=1, **kw):
        key = (c, objective, seed)
        if key not in searched:     # a short search: these tests check the DEM check's wiring, not the optimum
            searched[key] = real(simulate, c, objective, seed=seed, **{"maxiter": 8, "popsize": 5, **kw})
        return searched[key]

    monkeypatch.setattr(design_module, "design", cached)

    def use(run):
        monkeypatch.setattr(confirm, "_run_dem", run)
        return run
    use.made = made
    return use


def errors(capsys):
    return [x for x in capsys.readouterr().err.splitlines() if x.startswith("ERROR")]


# --- design --dem-check ------------------------------------------------------------------------------

@pytest.mark.parametrize("end, reaches", [(TARGET + 0.02, True), (TARGET - 0.03, False)])
def test_design_dem_check_verdict(cal_path, tmp_path, capsys, faked, end, reaches):
    run = faked(fake_dem(end))
    out = tmp_path / "d"
    assert cli(["design", cal_path, *DESIGN_ARGS, "--out", str(out), "--dem-check", "0.05", "--dem-seed", "7"]) == 0
    said = capsys.readouterr()
    assert not [x for x in said.err.splitlines() if x.startswith("ERROR")], said.err
    (task,) = run.ran
    assert faked.made == [("specimen", task.phi, 0.05, 7)]
    s = json.loads((out / "design.json").read_text())
    c = s["dem_check"]
    assert c["ok"] and c["density_end_dem"] == pytest.approx(end, abs=1e-12)
    assert c["reaches_target"] is reaches and c["density_end_reduced"] == pytest.approx(s["density_end"])
    assert c["dem_minus_reduced"] == pytest.approx(end - s["density_end"])
    assert c["inside_band"] is (c["density_end_p05"] <= end <= c["density_end_p95"])
    assert c["phi"] == pytest.approx(load_calibration(cal_path).values["green_density"])
    curve = pd.read_csv(out / "curve.csv")
    t = curve.time_s.to_numpy()
    np.testing.assert_allclose(curve.relative_density_dem, task.phi + (end - task.phi) * t / t[-1], atol=1e-12)
    verdict = "reaches the target" if reaches else "does NOT reach the target"
    assert f"the DEM run {verdict} {TARGET:g}" in said.out and "raw DEM, no space mapping" in said.out
    md = (out / "design.md").read_text()
    assert "## DEM check" in md and f"| density at the end, DEM | {end:.4f} |" in md
    assert f"| DEM reaches the target {TARGET:g} | {'yes' if reaches else '**no**'} |" in md
    assert task.out == out.resolve() / "dem" / "check"
    # the DEM run's program is the written PROGRAM.toml, at the curve's times
    prog = read_program(out / "PROGRAM.toml")
    np.testing.assert_allclose(task.curve.schedule.temperature_points[1], prog.temperature_points[1])
    np.testing.assert_allclose(task.curve.data.time_s, t)


def test_design_dem_check_failure_marks_the_files(cal_path, tmp_path, capsys, faked):
    faked(fake_dem(0.9, fail=("check",)))
    out = tmp_path / "d"
    assert cli(["design", cal_path, *DESIGN_ARGS, "--out", str(out), "--dem-check", "0.05"]) == 2
    (err,) = errors(capsys)
    assert "the DEM check failed" in err and "lost atoms" in err and str(out.resolve() / "dem" / "check") in err
    c = json.loads((out / "design.json").read_text())["dem_check"]
    assert c["ok"] is False and "lost atoms" in c["error"] and "density_end_dem" not in c
    assert "**The DEM check FAILED**" in (out / "design.md").read_text()
    assert (out / "PROGRAM.toml").is_file() and "relative_density_dem" not in pd.read_csv(out / "curve.csv")


def test_design_without_dem_check_has_none(cal_path, tmp_path, faked):
    run = faked(fake_dem(0.9))
    assert cli(["design", cal_path, *DESIGN_ARGS, "--out", str(tmp_path / "d")]) == 0
    assert run.ran == [] and json.loads((tmp_path / "d" / "design.json").read_text())["dem_check"] is None


# --- predict --dem ---------------------------------------------------------------------------------

PROGRAM = "T_start_C = 20.0\nsegments = [{to_C = 1450.0, rate_K_per_min = 20.0}, {hold_min = 10.0}]\n"


def test_predict_dem_runs_at_the_fit_and_the_draws(cal_path, tmp_path, capsys, faked):
    ends = {"fit": 0.80, "draw1": 0.82, "draw2": 0.78}
    run = faked(fake_dem(ends, fail=("draw1",)))
    prog = tmp_path / "program.toml"
    prog.write_text(PROGRAM)
    out = tmp_path / "p"
    assert cli(["predict", cal_path, "--program", str(prog), "--out", str(out), "--dem", "0.05", "--seed", "3"]) == 2
    said = capsys.readouterr()
    (err,) = [x for x in said.err.splitlines() if x.startswith("ERROR")]
    assert "1 of 3 DEM run(s) failed: draw1 in " in err and "lost atoms" in err
    assert sorted(t.model for t in run.ran) == ["draw1", "draw2", "fit"]
    cal = load_calibration(cal_path)
    draws = cal.parameter_draws(2, 3)                       # the default K = 2, the predict's seed
    for t in run.ran:                                       # each run at its values, in its folder
        want = cal.values if t.model == "fit" else draws[int(t.model[-1]) - 1]
        assert t.values == want and t.out == out.resolve() / "dem" / t.model
        assert abs(t.phi - want["green_density"]) <= confirm.OFFSET_TOLERANCE
    table = pd.read_csv(out / "predict_dem.csv")
    assert list(table) == ["time_s", "temperature_C", "relative_density_dem_fit", "relative_density_reduced_fit",
                           "relative_density_dem_draw2", "relative_density_reduced_draw2"]
    schedule = read_program(prog)
    np.testing.assert_allclose(table.time_s, program_times(schedule))
    t = table.time_s.to_numpy()
    for name, v in (("fit", cal.values), ("draw2", draws[1])):
        phi = next(x.phi for x in run.ran if x.model == name)
        np.testing.assert_allclose(table[f"relative_density_dem_{name}"], phi + (ends[name] - phi) * t / t[-1], atol=1e-12)
        np.testing.assert_allclose(table[f"relative_density_reduced_{name}"],
                                   cal.simulate(schedule, v, t).relative_density, atol=1e-12)
        assert f"DEM {name} (scale 0.05, raw DEM): relative density at the end {ends[name]:.4f}" in said.out
    runs = pd.read_csv(out / "dem" / "runs.csv").set_index("run")
    assert list(runs.ok) == [True, False, True] and "lost atoms" in runs.loc["draw1", "error"]
    assert runs.loc["fit", "density_end_dem"] == pytest.approx(0.80)
    assert (out / "predict.csv").is_file() and (out / "predict.png").is_file()
    # a specimen per green density further apart than the tolerance
    phis = []
    for v in [cal.values] + draws:
        if not any(abs(v["green_density"] - p) <= confirm.OFFSET_TOLERANCE for p in phis):
            phis.append(v["green_density"])
    assert [m[1] for m in faked.made] == pytest.approx(phis)


# --- bad values -------------------------------------------------------------------------------------

@pytest.fixture
def dummy(tmp_path):
    f = tmp_path / "calibration.json"
    f.write_text("{}")
    prog = tmp_path / "program.toml"
    prog.write_text(PROGRAM)
    return str(f), str(prog)


@pytest.mark.parametrize("extra, words", [
    (["--dem-check", "0"], "--dem-check"), (["--dem-check", "-0.1"], "--dem-check"),
    (["--dem-check", "abc"], "--dem-check"), (["--dem-check", "500"], "--dem-check"),
    (["--dem-check", "nan"], "--dem-check"),
    (["--dem-jobs", "2"], "--dem-jobs applies to the DEM runs of --dem-check, which is not given"),
    (["--dask", "local"], "--dask applies to the DEM runs of --dem-check"),
    (["--dem-check", "0.05", "--dem-jobs", "0"], "--dem-jobs"),
    (["--dem-check", "0.05", "--dask", "tcp://head:8786", "--dem-jobs", "3"], "--dem-jobs does not apply with --dask"),
])
def test_design_bad_dem_values(dummy, tmp_path, capsys, extra, words):
    assert cli(["design", dummy[0], "--target-density", "0.9", "--out", str(tmp_path / "o"), *extra]) == 2
    (err,) = [x for x in capsys.readouterr().err.splitlines() if x.strip()]
    assert err.startswith("ERROR: ") and words in err, err


@pytest.mark.parametrize("extra, words", [
    (["--dem", "0"], "--dem"), (["--dem", "x"], "--dem"), (["--dem", "101"], "--dem"),
    (["--dem", "0.05", "--dem-draws", "-1"], "--dem-draws"), (["--dem", "0.05", "--dem-draws", "1.5"], "--dem-draws"),
    (["--dem-draws", "2"], "--dem-draws applies to the DEM runs of --dem, which is not given"),
    (["--dem-seed", "2"], "--dem-seed applies to the DEM runs of --dem"),
])
def test_predict_bad_dem_values(dummy, tmp_path, capsys, extra, words):
    assert cli(["predict", dummy[0], "--program", dummy[1], "--out", str(tmp_path / "o"), *extra]) == 2
    (err,) = [x for x in capsys.readouterr().err.splitlines() if x.strip()]
    assert err.startswith("ERROR: ") and words in err, err


# --- a real tiny DEM check ---------------------------------------------------------------------------

@pytest.mark.slow
def test_design_dem_check_real_run(cal_path, tmp_path, capsys):
    """design --dem-check 0.05 with LIGGGHTS (about 1 min on 2 loaded cores): the run folder has its
    log, the DEM curve starts at the specimen's green density and densifies, the verdict agrees with
    its end."""
    from harness import liggghts_binary
    out = tmp_path / "d"
    rc = cli(["design", cal_path, *DESIGN_ARGS, "--out", str(out), "--dem-check", "0.05", "--dem-jobs", "1",
              "--liggghts", str(liggghts_binary())])
    said = capsys.readouterr()
    assert rc == 0, said.err
    c = json.loads((out / "design.json").read_text())["dem_check"]
    assert c["ok"] and (Path(c["folder"]) / "log.lammps").is_file()
    curve = pd.read_csv(out / "curve.csv")
    assert curve.relative_density_dem.iloc[0] == pytest.approx(c["phi"], abs=0.01)
    assert curve.relative_density_dem.iloc[-1] > curve.relative_density_dem.iloc[0] + 0.05
    assert c["reaches_target"] is bool(curve.relative_density_dem.iloc[-1] >= TARGET)
    assert ("reaches the target" if c["reaches_target"] else "does NOT reach the target") in said.out
