"""The default example (examples/two_particle/in.sinter_pair) and `python -m postproc pair`."""
import math
import subprocess
import sys

import pandas as pd
import pytest

from harness import REPO, liggghts_binary, mpi_env


def test_default_example_and_pair_figure(tmp_path):
    example = REPO / "examples" / "two_particle"
    subprocess.run([str(liggghts_binary()), "-in", "in.sinter_pair", "-var", "out", str(tmp_path), "-log",
                    str(tmp_path / "log.liggghts"), "-echo", "none"], cwd=example, env=mpi_env(), check=True,
                   capture_output=True, timeout=300)
    res = subprocess.run([sys.executable, "-m", "postproc", "pair", str(tmp_path)], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "pair_history.png").stat().st_size > 10000
    df = pd.read_csv(tmp_path / "pair_history.csv")
    # stages: compaction below 683 degC, sintering, bond before cooling ends
    assert {0, 1, 2} <= set(df.state.dropna().astype(int))
    first_sinter = df[df.state == 1].T_C.min()
    assert 683 <= first_sinter <= 700, first_sinter          # T_act(NiAl) = 683 degC, heating 2000 K/s
    # the bond keeps the neck it had at a_max = r_min(Ts) sin(Psi/2), Eq. (14), radii expanded at Ts
    r, alpha = 2e-6, 11.5e-6
    a_max = r * (1 + alpha * (1673.15 - 293.15)) * math.sin(math.radians(147) / 2)
    assert df.neck.iloc[-1] == pytest.approx(a_max, rel=0.005)
    assert df.T_C.iloc[-1] == pytest.approx(20.0, abs=1.0)


def test_pair_command_bad_input(tmp_path):
    res = subprocess.run([sys.executable, "-m", "postproc", "pair", str(tmp_path / "missing")], capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 2
    assert res.stderr.startswith("ERROR:") and "missing" in res.stderr
