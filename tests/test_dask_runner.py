"""loop/runner.py: the DEM stage's runs on the local pool and on Dask (a LocalCluster of 2 workers;
the Slurm / PBS job scripts dask-jobqueue writes from a config file), each run's outcome matched to
its task, a failed run or a lost worker reported per run without losing the others; the stage fails
after its batch, naming each failed run; the CLI's --dask refuses a bad target with one ERROR line."""
import os
import pickle
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("distributed")

from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.loop import runner
from liggghts_sinter.loop.dataset import load_dataset

from harness import REPO, liggghts_binary

ALUMINA_DS = REPO / "examples" / "measured" / "alumina" / "dataset.toml"


@dataclass(frozen=True)
class Square:
    """A cheap stand-in task: x squared after ``delay`` s; ``fail`` raises, ``die`` kills its process."""
    x: int
    delay: float = 0.0
    fail: bool = False
    die: bool = False

    @property
    def name(self) -> str:
        return f"square{self.x}"

    def run(self):
        time.sleep(self.delay)
        if self.die:
            os._exit(3)
        if self.fail:
            raise RuntimeError(f"square {self.x} refused")
        return self.x * self.x


@pytest.fixture(scope="module")
def threads_cluster():
    """A LocalCluster of 2 single-threaded workers in this process (cheap: no pickling, no spawn)."""
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp",
                                      dashboard_address=":0") as cluster, Client(cluster, set_as_default=False) as client:
        yield client


def _tasks():
    # the first tasks sleep longest: they finish last, so the outcomes' order is not the completion order
    return [Square(x, delay=0.3 - 0.05 * x, fail=(x == 2)) for x in range(6)]


@pytest.mark.parametrize("where", ["pool", "dask"])
def test_outcomes_come_back_in_task_order_with_the_failure_named(where, threads_cluster):
    engine = runner.Engine(2) if where == "pool" else runner.Engine(2, threads_cluster, "test cluster")
    tasks = _tasks()
    said = []
    outcomes = engine.run(tasks, log=said.append)
    assert [o.task for o in outcomes] == tasks
    assert [o.ok for o in outcomes] == [x != 2 for x in range(6)]
    assert [o.value for o in outcomes if o.ok] == [0, 1, 9, 16, 25]          # x^2 of 0, 1, 3, 4, 5
    assert outcomes[2].error == "RuntimeError: square 2 refused" and outcomes[2].value is None
    assert said == ["dem: square2 failed: RuntimeError: square 2 refused"]
    assert engine.run([], log=said.append) == []


@pytest.mark.slow
def test_a_lost_worker_fails_its_task_only(tmp_path):
    """A task that kills its worker process (after the others finished on both workers): that task
    fails (KilledWorker, no retries here), the others' results, fetched when each finished, stay."""
    import dask
    from distributed import Client, LocalCluster
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            Client(cluster, set_as_default=False) as client:
        tasks = [Square(x, delay=0.1) for x in range(4)] + [Square(9, delay=1.5, die=True)]
        outcomes = runner.Engine(2, client).run(tasks, log=lambda s: None)
    assert [o.value for o in outcomes[:4]] == [0, 1, 4, 9]
    assert not outcomes[4].ok and outcomes[4].error.startswith("KilledWorker"), outcomes[4].error


# --- the DEM stage's own tasks ----------------------------------------------------------------------------

def _dem_tasks(tmp_path, spec, time_scale=1e5):
    """The alumina 10 and 20 C/min curves on a tiny specimen, fixed time scale (cheap, not
    quasi-static: only the engines' agreement is checked)."""
    from liggghts_sinter import materials
    from liggghts_sinter.loop import confirm
    from liggghts_sinter.loop.calibrate import start_values
    from harness import liggghts_binary
    ds = load_dataset(ALUMINA_DS)
    values = start_values(ds, 1500.0)
    table = materials.load(ds.material)
    return [confirm.DemTask("before", "run", ds.curve(label), "fitted", values, {}, spec, tmp_path / f"run_{label[:2]}",
                            time_scale, 0.0, 0.6, table, confirm.dem_powder(ds), str(liggghts_binary()))
            for label in ("10 C/min", "20 C/min")]


@pytest.fixture(scope="module")
def tiny_specimen(tmp_path_factory):
    from liggghts_sinter.loop import confirm
    from harness import liggghts_binary
    ds = load_dataset(ALUMINA_DS)
    folder = tmp_path_factory.mktemp("dask_dem") / "specimen"
    return confirm._specimen(folder, ds, confirm.dem_powder(ds), 0.6, 0.05, 4, str(liggghts_binary()))


def test_dem_task_pickles_whole(tmp_path):
    (task, _) = _dem_tasks(tmp_path, tmp_path / "specimen")
    back = pickle.loads(pickle.dumps(task))
    assert back.curve.label == "10 C/min" and back.values == task.values and back.out == task.out
    assert back.material.types == task.material.types and back.powder == task.powder
    np.testing.assert_array_equal(back.curve.data.time_s, task.curve.data.time_s)


@pytest.mark.slow
def test_dem_runs_on_a_local_cluster_equal_the_local_pool(tmp_path, tiny_specimen):
    """The same two DEM runs through the local pool and through a LocalCluster of 2 worker
    processes (the tasks pickled, run in other processes): the same curves, step for step; a task
    with a missing specimen fails alone, naming its folder."""
    pool_tasks = _dem_tasks(tmp_path / "pool", tiny_specimen)
    dask_tasks = _dem_tasks(tmp_path / "dask", tiny_specimen)
    from dataclasses import replace
    broken = replace(dask_tasks[0], specimen=tmp_path / "none", out=tmp_path / "dask" / "broken")
    pool = runner.Engine(2).run(pool_tasks, log=lambda s: None)
    with runner.open_engine("local", jobs=2) as engine:
        assert engine.description == "on a Dask LocalCluster of 2 workers"
        on_dask = engine.run(dask_tasks + [broken], log=lambda s: None)
    assert all(o.ok for o in pool + on_dask[:2]), [o.error for o in pool + on_dask]
    for a, b, task in zip(pool, on_dask, dask_tasks):
        df_a, ke_a, _, steps_a = a.value
        df_b, ke_b, _, steps_b = b.value
        assert steps_a == steps_b > 0 and ke_a == ke_b
        np.testing.assert_array_equal(df_a.relative_density, df_b.relative_density)
        np.testing.assert_array_equal(df_b.time_s, task.curve.data.time_s)      # at the data's times
        assert df_b.relative_density.iloc[-1] > df_b.relative_density.iloc[0] + 0.05   # it sintered
        assert (task.out / "log.lammps").is_file()                             # each run in its own folder
    assert not on_dask[2].ok and str(tmp_path / "none") in on_dask[2].error and "no dense.data" in on_dask[2].error


def test_dem_stage_fails_after_its_batch_naming_each_failed_run(monkeypatch, tmp_path):
    """A stand-in DEM (the reduced model) that fails on one curve: every run of the batch is
    tried, then the stage raises DemRunsFailed naming the failed run, its folder and its error."""
    from types import SimpleNamespace
    from liggghts_sinter.loop import confirm
    from liggghts_sinter.loop.calibrate import predict, start_values
    import liggghts_sinter.specimen.generator as generator
    ds = load_dataset(ALUMINA_DS)
    curves = ds.curves
    tried = []

    def fake_dem(task):
        tried.append(task.curve.label)
        if task.curve.label == "10 C/min":
            raise RuntimeError(f"LIGGGHTS failed (exit 1) in {task.out}: ERROR: lost atoms")
        return predict(task.curve, ds.system(), task.values, task.effects)[["time_s", "relative_density"]], 0.0, 0.0, 0

    monkeypatch.setattr(confirm, "_run_dem", fake_dem)
    monkeypatch.setattr(confirm, "_specimen", lambda folder, *a, **k: Path(folder))
    monkeypatch.setattr(generator, "liggghts_binary", lambda *a, **k: tmp_path)
    fit = SimpleNamespace(values=start_values(ds, 1500.0), effects=lambda: {})
    points = pd.concat([pd.DataFrame({"curve": c.label, "time_s": c.data.time_s, "measured": 0.7, "role": "fitted"})
                        for c in curves], ignore_index=True)
    result = SimpleNamespace(dataset=ds, fit_labels=[c.label for c in curves], validate_labels=[],
                             baseline=fit, final=fit, chosen=[], points=points)
    with pytest.raises(confirm.DemRunsFailed) as info:
        confirm.dem_confirm(result, 0.1, tmp_path, iterations=1, refits=0, seeds=1, log=lambda s: None)
    assert sorted(tried) == sorted(c.label for c in curves)                  # the batch ran to its end
    (failed,) = info.value.failed
    folder = tmp_path.resolve() / "dem" / "before" / "map_10_C_min"
    assert failed.task.out == folder
    assert str(info.value) == (f"1 of 3 DEM runs failed (the others finished; each run's folder kept): before map "
                               f"'10 C/min' in {folder}: RuntimeError: LIGGGHTS failed (exit 1) in {folder}: "
                               "ERROR: lost atoms")


# --- the cluster config file and the CLI ----------------------------------------------------------------

CONFIG = """[cluster]
kind = "{kind}"
cores = 4
memory = "16GB"
walltime = "02:00:00"
queue = "normal"
account = "proj42"
jobs = 3
job_extra_directives = ["--constraint=cpu"]
job_script_prologue = ["module load openmpi"]
"""


def test_slurm_and_pbs_job_scripts_from_a_config_file(tmp_path):
    """16 GB: 16e9 B = 14.90 GiB, rounded up to 15 GiB for Slurm's --mem (15G) and PBS's mem (15GB);
    the worker's own limit 14.90GiB."""
    import math
    scripts = {}
    for kind in ("slurm", "pbs"):
        path = tmp_path / f"{kind}.toml"
        path.write_text(CONFIG.format(kind=kind))
        config = runner.read_cluster_config(path)
        assert config["jobs"] == 3 and config["cores"] == 4
        cluster = runner.jobqueue_cluster(config)
        try:
            scripts[kind] = cluster.job_script()
        finally:
            cluster.close()
    gib = 16e9 / 2 ** 30
    slurm = scripts["slurm"].splitlines()
    for line in ("#SBATCH -p normal", "#SBATCH -A proj42", "#SBATCH --cpus-per-task=4",
                 f"#SBATCH --mem={math.ceil(gib)}G", "#SBATCH -t 02:00:00", "#SBATCH --constraint=cpu",
                 "module load openmpi"):
        assert line in slurm, (line, scripts["slurm"])
    worker = next(x for x in slurm if "distributed.cli.dask_worker" in x)
    assert "--nthreads 4" in worker and f"--memory-limit {gib:.2f}GiB" in worker and "--nanny" in worker, worker
    pbs = scripts["pbs"]
    assert f"#PBS -l select=1:ncpus=4:mem={math.ceil(gib)}GB" in pbs and "#PBS -l walltime=02:00:00" in pbs, pbs
    assert "#PBS -q normal" in pbs and "#PBS -A proj42" in pbs and "--nthreads 4" in pbs


@pytest.mark.parametrize("text, words", [
    ('kind = "sge"', "[cluster] kind = 'sge': must be 'slurm' or 'pbs'"),
    ("cores = 0", "[cluster] cores = 0 is outside [1, 4096] (cores of one batch job)"),
    ('memory = "lots"', "[cluster] memory = 'lots' must be a size such as"),
    ('walltime = "2h"', "[cluster] walltime = '2h' must be a time limit"),
    ("nodes = 2", "[cluster] unknown key 'nodes'"),
    ("processes = 8", "processes = 8 exceeds cores = 4"),
])
def test_bad_cluster_config_gives_one_error_line(tmp_path, capsys, text, words):
    lines = CONFIG.format(kind="slurm").splitlines()
    key = text.split(" =")[0]
    lines = [x for x in lines if not x.startswith(key + " ")] + [text]
    path = tmp_path / "cluster.toml"
    path.write_text("\n".join(lines) + "\n")
    assert cli(["loop", str(ALUMINA_DS), "--out", str(tmp_path / "o"), "--dask", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ERROR: ") and words in err[0] and str(path) in err[0], err


@pytest.mark.parametrize("target, words", [
    ("lokal", "expected local, a scheduler address (tcp://HOST:PORT) or a cluster config file (.toml)"),
    ("tcp://head-node", "is not a scheduler address"),
    ("http://head-node:8786", "is not a scheduler address"),
    ("tcp://head-node:99999", "is not a scheduler address"),
    ("missing.toml", "no such file; expected the cluster config"),
])
def test_bad_dask_target_gives_one_error_line(tmp_path, capsys, target, words):
    assert cli(["loop", str(ALUMINA_DS), "--out", str(tmp_path / "o"), "--dask", target]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ERROR: liggghts-sinter loop: argument --dask: ") and words in err[0], err


def test_unreachable_scheduler_fails_in_bounded_time(tmp_path, capsys, monkeypatch):
    """A port nobody listens on: one ERROR line within the connect timeout (here 1 s), before the
    loop's search; --dask without the DEM stage, --dem-jobs with a scheduler are refused."""
    monkeypatch.setattr(runner, "CONNECT_TIMEOUT_S", 1.0)
    t0 = time.perf_counter()
    assert cli(["loop", str(ALUMINA_DS), "--out", str(tmp_path / "o"), "--dask", "tcp://127.0.0.1:9",
                "--liggghts", str(liggghts_binary())]) == 2
    assert time.perf_counter() - t0 < 10
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ERROR: no Dask scheduler answered at tcp://127.0.0.1:9 "
                                               "(connect timeout 1 s)"), err
    assert not (tmp_path / "o" / "report.md").exists()
    assert cli(["loop", str(ALUMINA_DS), "--out", str(tmp_path / "o"), "--dem-confirm", "0", "--dask", "local"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--dask applies to the DEM stage, which --dem-confirm 0 leaves out" in err[0], err
    assert cli(["loop", str(ALUMINA_DS), "--out", str(tmp_path / "o"), "--dem-jobs", "4", "--dask", "tcp://127.0.0.1:9"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["ERROR: --dem-jobs does not apply with --dask tcp://127.0.0.1:9: the cluster's workers set how many "
                   "DEM runs go at a time (docs/cluster.md)"], err


def test_a_running_scheduler_answers_the_check(threads_cluster):
    address = threads_cluster.scheduler_info()["address"]
    assert address.startswith("tcp://")
    assert runner.parse_target(address) == address
    runner.check_target(address)


def test_cli_marks_the_report_and_names_each_failed_run(monkeypatch, tmp_path, capsys):
    """The loop's CLI with a stand-in DEM (the reduced model) failing on the 10 C/min curve: exit 2,
    one ERROR line naming the failed run; report.md says the DEM stage failed, listing the run with
    its folder and error, and keeps the reduced model's numbers."""
    from liggghts_sinter.loop import confirm
    from liggghts_sinter.loop.calibrate import predict

    def fake_dem(task):
        if task.curve.label == "10 C/min":
            raise RuntimeError("LIGGGHTS failed (exit 1): ERROR: lost atoms")
        system = load_dataset(ALUMINA_DS).system()
        return predict(task.curve, system, task.values, task.effects)[["time_s", "relative_density"]], 0.0, 0.0, 0

    monkeypatch.setattr(confirm, "_run_dem", fake_dem)
    monkeypatch.setattr(confirm, "_specimen", lambda folder, *a, **k: Path(folder))
    out = tmp_path / "loop"
    assert cli(["loop", str(ALUMINA_DS), "--out", str(out), "--fit", "5,10", "--validate", "20", "--max-nfev", "40",
                "--max-effects", "0", "--validate-blocks", "0", "--dem-refit", "0", "--dem-seeds", "1",
                "--liggghts", str(liggghts_binary())]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    folder = out / "dem" / "before" / "map_10_C_min"
    assert len(err) == 1 and err[0].startswith("ERROR: the loop's DEM stage failed") and \
        f"1 of 2 DEM runs failed" in err[0] and str(folder) in err[0], err
    text = (out / "report.md").read_text()
    assert "## DEM stage failed" in text and "The numbers of this report are the reduced model's." in text
    assert f"- before map '10 C/min' (`{folder}`): `RuntimeError: LIGGGHTS failed (exit 1): ERROR: lost atoms`" in text


@pytest.mark.parametrize("kind", ["slurm", "pbs"])
def test_example_cluster_files_and_the_docs_name_every_key(kind):
    """examples/cluster/*.toml are valid configs whose job script asks for their cores and
    walltime, and docs/cluster.md's table has a row for every key of the [cluster] table."""
    path = REPO / "examples" / "cluster" / f"{kind}.toml"
    config = runner.read_cluster_config(path)
    cluster = runner.jobqueue_cluster(config)
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    assert f"--nthreads {config['cores']}" in script and config["walltime"] in script
    assert all(line in script for line in config["job_script_prologue"])
    rows = [line for line in (REPO / "docs" / "cluster.md").read_text().splitlines() if line.startswith("| `")]
    documented = {line.split("`")[1] for line in rows}
    assert documented >= set(runner.CLUSTER_KEYS), set(runner.CLUSTER_KEYS) - documented
