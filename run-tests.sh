#!/usr/bin/env bash
# The whole test suite: sets up the machine and builds first when needed (scripts/setup.sh).
#   ./run-tests.sh [pytest args]     e.g. ./run-tests.sh -m "not slow"
# The test files run on TEST_WORKERS pytest-xdist workers (default 2, one per core of the machine
# the suite is sized for; a file stays on one worker, so its module fixtures are made once, except
# the files tests/conftest.py spreads);
# TEST_WORKERS=0 runs them in this process.
set -euo pipefail
repo=$(cd "$(dirname "$0")" && pwd)
bash "$repo/scripts/setup.sh"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# two workers and a test's 2 MPI ranks share the cores: a rank waiting for another yields its core
# instead of spinning on it
export OMPI_MCA_mpi_yield_when_idle=1
# compiled modules are cached (in build/, out of git) even where PYTHONDONTWRITEBYTECODE is set: the
# workers and the tests' many `python -m liggghts_sinter` runs then do not compile the package and
# rewrite the test modules again each time (a collection takes 7 s instead of 20)
unset PYTHONDONTWRITEBYTECODE
export PYTHONPYCACHEPREFIX="${PYTHONPYCACHEPREFIX:-$repo/build/pycache}"
cd "$repo"
workers=${TEST_WORKERS:-2}
xdist=()
[ "$workers" != 0 ] && xdist=(-n "$workers" --dist loadgroup)
exec "${PYTHON:-python3}" -m pytest "${xdist[@]}" tests "$@"
