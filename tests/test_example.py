"""The default example (examples/two_particle/in.sinter_pair) and `liggghts-sinter pair`."""
import math
import subprocess
import sys

import pandas as pd
import pytest

from harness import REPO, liggghts_binary, material_include, material_table, mpi_env


@pytest.mark.slow
def test_default_example_and_pair_figure(tmp_path):
    example = REPO / "examples" / "two_particle"
    subprocess.run([str(liggghts_binary()), "-in", "in.sinter_pair", "-var", "out", str(tmp_path), "-var", "matfile",
                    str(material_include()), "-log", str(tmp_path / "log.liggghts"), "-echo", "none"], cwd=example,
                   env=mpi_env(), check=True, capture_output=True, timeout=300)
    res = subprocess.run([sys.executable, "-m", "liggghts_sinter", "pair", str(tmp_path)], capture_output=True, text=True,
                         env=mpi_env(), timeout=300)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "pair_history.png").stat().st_size > 10000
    df = pd.read_csv(tmp_path / "pair_history.csv")
    # stages: compaction below 683 degC, sintering, bond before cooling ends
    assert {0, 1, 2} <= set(df.state.dropna().astype(int))
    nial = material_table().type("NiAl").values
    first_sinter = df[df.state == 1].T_C.min()
    T_act = nial["Tact"] - 273.15                           # 683 degC; heating 2000 K/s
    assert T_act <= first_sinter <= T_act + 17, first_sinter
    # the bond keeps the neck it had at a_max = r_min(Ts) sin(Psi/2), Eq. (14), radii expanded at Ts
    r, alpha = 2e-6, nial["expansion"]
    a_max = r * (1 + alpha * (1673.15 - 293.15)) * math.sin(math.radians(nial["psi"]) / 2)
    assert df.neck.iloc[-1] == pytest.approx(a_max, rel=0.005)
    assert df.T_C.iloc[-1] == pytest.approx(20.0, abs=1.0)


def test_pair_command_bad_input(tmp_path):
    res = subprocess.run([sys.executable, "-m", "liggghts_sinter", "pair", str(tmp_path / "missing")], capture_output=True,
                         text=True, env=mpi_env(), timeout=60)
    assert res.returncode == 2
    assert res.stderr.startswith("ERROR:") and "missing" in res.stderr


@pytest.mark.slow
def test_run_example_script_on_a_small_specimen(tmp_path):
    """The README's main command end to end (set-up check, specimen, cycle on 1 rank, report),
    on a reduced specimen and a short, cool schedule so that it takes about a minute."""
    env = {**mpi_env(), "NP": "1", "SCALE": "0.1", "SEED": "4", "PYTHON": sys.executable,
           "LIGGGHTS_SINTER_SKIP_PIP": "1", "DENSE": "0",
           "CYCLE_VARS": "-var Ts 800 -var ts 2 -var heat 50 -var cool 50"}
    res = subprocess.run(["bash", str(REPO / "run-example.sh"), str(tmp_path / "out")], env=env, capture_output=True,
                         text=True, timeout=900)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    out = tmp_path / "out"
    assert "cycle finished" in res.stdout and "residual stress" in res.stdout
    for name in ("log.lammps", "particles.dump", "contacts.dump", "stage_5.restart", "in.cycle",
                 "report/report.md", "report/fig08_density.png", "report/fig14_neck_histograms.csv"):
        assert (out / name).stat().st_size > 0, name
