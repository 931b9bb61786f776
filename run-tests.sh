#!/usr/bin/env bash
# The whole test suite: sets up the machine and builds first when needed (scripts/setup.sh).
#   ./run-tests.sh [pytest args]     e.g. ./run-tests.sh -m "not slow"
set -euo pipefail
repo=$(cd "$(dirname "$0")" && pwd)
bash "$repo/scripts/setup.sh"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
cd "$repo"
exec "${PYTHON:-python3}" -m pytest tests "$@"
