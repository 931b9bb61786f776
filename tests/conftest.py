import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
# the repository's own liggghts_sinter (postproc/src), whatever copy pip has installed
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "postproc" / "src"))


@pytest.fixture(scope="session", autouse=True)
def material_includes(tmp_path_factory):
    """The LIGGGHTS includes of examples/materials/*.toml are generated, never committed:
    harness.material_include() writes them into this session folder."""
    import harness
    harness.INCLUDE_DIR = tmp_path_factory.mktemp("materials")
    return harness.INCLUDE_DIR


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long LIGGGHTS runs (still run in CI when time allows)")
    config.addinivalue_line("markers", "mpi: needs mpirun with 2 ranks")
