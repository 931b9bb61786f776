#!/usr/bin/env bash
# The main job: set-up and build if needed (scripts/setup.sh), then run the default example and
# write its results and figures into an output folder (default out/two_particle).
#   ./run-example.sh [OUTPUT_DIR]
# Until the hot-press cycle exists, the default example is the smallest real one the plugin has:
# two NiAl particles pressed together through heating, sintering at 1400 degC and cooling.
set -euo pipefail
repo=$(cd "$(dirname "$0")" && pwd)
out=$(realpath -m "${1:-$repo/out/two_particle}")
bash "$repo/scripts/setup.sh"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$out"
echo "== running examples/two_particle/in.sinter_pair -> $out"
cd "$repo/examples/two_particle"
if ! "$repo/build/bin/liggghts" -in in.sinter_pair -var out "$out" -log "$out/log.liggghts" -echo none > "$out/screen.txt" 2>&1; then
  echo "ERROR: the example run failed; last lines of $out/log.liggghts:" >&2
  tail -15 "$out/log.liggghts" >&2
  exit 1
fi
"${PYTHON:-python3}" -m postproc pair "$out"
echo "== results in $out (log.liggghts, particles.dump, contacts.dump, pair_history.csv, pair_history.png)"
