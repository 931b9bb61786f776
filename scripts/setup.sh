#!/usr/bin/env bash
# One-time (idempotent) set-up of this machine and build of liggghts + plugin into build/.
# System packages via apt, Python packages via pip (pinned in requirements.txt).
# Run by run-example.sh and run-tests.sh; safe to run on its own.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${LIGGGHTS_SINTER_BUILD:-$repo/build}

need_apt=()
for cmd_pkg in mpicxx:libopenmpi-dev mpirun:openmpi-bin cmake:cmake g++:g++ make:make ccache:ccache \
               patch:patch xz:xz-utils dpkg-source:dpkg-dev; do
  command -v "${cmd_pkg%%:*}" >/dev/null 2>&1 || need_apt+=("${cmd_pkg#*:}")
done
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "== installing system packages: ${need_apt[*]}"
  if [ "$(id -u)" != 0 ]; then echo "ERROR: need root (or sudo) to apt-get install ${need_apt[*]}" >&2; exit 1; fi
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi

py=${PYTHON:-python3}
if [ "${LIGGGHTS_SINTER_SKIP_PIP:-0}" = 1 ]; then :
elif ! "$py" -c "import liggghts_sinter, scipy, matplotlib, pytest" >/dev/null 2>&1 || \
   [ "$repo/requirements.txt" -nt "$build/.pip.stamp" ]; then
  echo "== installing Python packages (requirements.txt, postproc/ = liggghts_sinter)"
  "$py" -m pip install -q --disable-pip-version-check --root-user-action=ignore -r "$repo/requirements.txt"
  "$py" -m pip install -q --disable-pip-version-check --root-user-action=ignore --no-deps -e "$repo/postproc"
  mkdir -p "$build" && touch "$build/.pip.stamp"
fi

echo "== building liggghts + plugin in $build"
mkdir -p "$build"
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$repo" -B "$build" ${LIGGGHTS_CMAKE_ARGS:-} > "$build/configure.log" 2>&1 || {
    echo "ERROR: configuring the build failed; last lines of $build/configure.log:" >&2
    grep -v '^--' "$build/configure.log" | tail -25 >&2; exit 1; }
fi
if ! cmake --build "$build" -j "$(nproc)" > "$build/build.log" 2>&1; then
  echo "ERROR: the LIGGGHTS build failed; last lines of $build/build.log:" >&2
  tail -30 "$build/build.log" >&2
  exit 1
fi
echo "   $build/bin/liggghts ready"
