import fcntl
import sys
import tempfile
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
    config.addinivalue_line("markers", "slow: more than ~8 s each (long LIGGGHTS runs, the loop's battery of fits, "
                            "the docs build); the whole suite, as CI runs it, includes them")
    config.addinivalue_line("markers", "mpi: needs mpirun with 2 ranks")


# Under pytest-xdist (./run-tests.sh, --dist loadgroup) a file's tests stay on one worker, so its
# module fixtures are made once; the files of independent long tests are spread over the workers.
SPREAD_FILES = {"test_loop_battery"}     # no module fixtures; one file of ~8 min on one worker otherwise


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.path.stem not in SPREAD_FILES:
            item.add_marker(pytest.mark.xdist_group(item.path.stem))


# Under pytest-xdist the workers share the machine's cores: a test that runs
# LIGGGHTS on several MPI ranks holds the cores alone (an exclusive lock), the others share them
# (a shared lock). Ranks that wait for a rank descheduled by another worker slow a run many times.
MULTI_RANK_FIXTURES = {"rank_runs"}      # module fixtures that run LIGGGHTS on 2 and 4 ranks


def multi_rank(item) -> bool:
    """The test (its setup included) runs LIGGGHTS on more than one rank."""
    if item.get_closest_marker("mpi"):
        return True
    params = getattr(getattr(item, "callspec", None), "params", {})
    ranks = [params.get("nprocs")] + [getattr(v, "nprocs", None) for v in params.values()]
    if any(isinstance(n, int) and not isinstance(n, bool) and n > 1 for n in ranks):
        return True
    return bool(MULTI_RANK_FIXTURES & set(getattr(item, "fixturenames", ())))


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    workerinput = getattr(item.config, "workerinput", None)
    if workerinput is None:
        yield
        return
    path = Path(tempfile.gettempdir()) / f"liggghts-sinter-tests-{workerinput['testrunuid']}.lock"
    with open(path, "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX if multi_rank(item) else fcntl.LOCK_SH)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
