import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
# the repository's own liggghts_sinter (postproc/src), whatever copy pip has installed
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "postproc" / "src"))


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long LIGGGHTS runs (still run in CI when time allows)")
    config.addinivalue_line("markers", "mpi: needs mpirun with 2 ranks")
