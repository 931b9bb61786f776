#!/usr/bin/env bash
# The main job: set-up and build if needed (scripts/setup.sh), then the default case end to end:
# the Table 1 specimen (4952 particles, NiAl - 20 vol% Al2O3), the whole hot-press cycle at
# 1400 degC / 30 min / 30 MPa (examples/hot_press/in.cycle) on NP MPI ranks, and its report.
#   ./run-example.sh [OUTPUT_DIR]            (default out/hot_press; NP=2, SCALE=1, SEED=1)
#   NP=2 SCALE=0.3 ./run-example.sh out/small   (a reduced specimen: faster, see README)
#   DENSE=0 ./run-example.sh                  (the loose start at 0.60 instead of the dense one, A32)
# Extra cycle variables pass through CYCLE_VARS, e.g. CYCLE_VARS="-var Ts 1350"; LIGGGHTS_BIN another binary.
# The material table is MATERIALS (default examples/materials/nial_al2o3.toml); its include is written to
# OUT/materials.in. While the cycle runs, one line shows its stage, T, rho_rel, elapsed time and ETA
# (liggghts-sinter watch).
set -euo pipefail
repo=$(cd "$(dirname "$0")" && pwd)
out=$(realpath -m "${1:-$repo/out/hot_press}")
np=${NP:-2}
scale=${SCALE:-1}
seed=${SEED:-1}
dense=${DENSE:-1}      # 1: the paper's densely packed start (generate --dense, A32); 0: the loose packing at 0.60
py=${PYTHON:-python3}
materials=$(realpath "${MATERIALS:-$repo/examples/materials/nial_al2o3.toml}")
bash "$repo/scripts/setup.sh"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$out"

liggghts=${LIGGGHTS_BIN:-$repo/build/bin/liggghts}

job_start=$(date +%s)
spec="$out/specimen"
t_specimen=0
if [ ! -f "$spec/dense.data" ]; then
  echo "== specimen (Table 1, scale $scale, seed $seed$([ "$dense" = 1 ] && echo ", dense")) -> $spec"
  packing=(--np "$np" --liggghts "$liggghts")          # the loose start: compacted by LIGGGHTS
  [ "$dense" = 1 ] && packing=(--dense)                 # the force-biased packer, no LIGGGHTS (A77)
  "$py" -m liggghts_sinter generate --out "$spec" --scale "$scale" --seed "$seed" --mass-scale 1e10 \
      --materials "$materials" "${packing[@]}"
  t_specimen=$(( $(date +%s) - job_start ))
fi

echo "== hot-press cycle on $np rank(s) -> $out (screen output: $out/screen.txt)"
start=$(date +%s)
cp "$repo/examples/hot_press/in.cycle" "$out/in.cycle"     # the run reads its own copy (provenance)
"$py" -m liggghts_sinter materials "$materials" --out "$out/materials.in"    # the include, from the table
# in.cycle appends to its log and dumps (for resume): a new run starts from empty files
rm -f "$out/log.lammps" "$out/particles.dump" "$out/contacts.dump"
# the cycle in the background, its progress line in the foreground (liggghts-sinter watch)
# shellcheck disable=SC2086
mpirun -np "$np" "$liggghts" -in "$out/in.cycle" \
  -var specimen "$spec/dense.data" -var out "$out" \
  -var matfile "$out/materials.in" ${CYCLE_VARS:-} \
  -log none -echo none > "$out/screen.txt" 2>&1 &
cycle_pid=$!
trap 'kill "$cycle_pid" 2>/dev/null || true' INT TERM
"$py" -m liggghts_sinter watch "$out/log.lammps" --pid "$cycle_pid" || true
status=0
wait "$cycle_pid" || status=$?
trap - INT TERM
if [ "$status" != 0 ] || grep -q "^ERROR" "$out/screen.txt"; then
  echo "ERROR: the cycle run failed (exit $status); last lines of $out/screen.txt:" >&2
  grep -m1 "^ERROR" "$out/screen.txt" >&2 || tail -15 "$out/screen.txt" >&2
  exit 1
fi
t_cycle=$(( $(date +%s) - start ))
echo "== cycle finished in $t_cycle s wall time"
grep -E "^residual stress|^cycle finished" "$out/screen.txt" || true

echo "== report (key numbers of this run, seed $seed)"
report_start=$(date +%s)
"$py" -m liggghts_sinter report "$out" --out "$out/report"
t_report=$(( $(date +%s) - report_start ))
echo "== results in $out: log.lammps, particles.dump, contacts.dump, stage_*.restart; report: $out/report/report.md"
echo "== main job: specimen ${t_specimen} s$([ "$t_specimen" = 0 ] && echo " (reused)"), cycle ${t_cycle} s, report ${t_report} s; $(( $(date +%s) - job_start )) s in all after the set-up"
