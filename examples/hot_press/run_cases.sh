#!/usr/bin/env bash
# The runs of the paper's Section 3.3 (Fig. 1, 8-10) with examples/hot_press/in.cycle, each in
# OUT/<case>, then the comparison figures (Fig. 9a/9b, Fig. 10) in OUT/compare:
#   composite_1400  composite_1350  composite_1300   (Ts, 30 min, 30 MPa; Fig. 10)
#   composite_1400_10min                             (Fig. 1's conditions)
#   NiAl_1400  Al2O3_1400                            (pure powders, Fig. 9)
#   bash examples/hot_press/run_cases.sh [OUT] [CASE ...]    (default OUT = out/cases, all cases)
# Environment: NP (MPI ranks per run, default 2), SCALE (fraction of Table 1 counts, default 1),
# SEED (default 1). Needs a built tree (./run-example.sh or scripts/setup.sh).
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
out=$(realpath -m "${1:-$repo/out/cases}")
shift || true
np=${NP:-2}
scale=${SCALE:-1}
seed=${SEED:-1}
py=${PYTHON:-python3}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

declare -A phases=([composite]=1,2 [NiAl]=1 [Al2O3]=2)
declare -A vars=(
  [composite_1400]="-var Ts 1400 -var ts 30"
  [composite_1350]="-var Ts 1350 -var ts 30"
  [composite_1300]="-var Ts 1300 -var ts 30"
  [composite_1400_10min]="-var Ts 1400 -var ts 10"
  [NiAl_1400]="-var Ts 1400 -var ts 30"
  [Al2O3_1400]="-var Ts 1400 -var ts 30"
)
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(composite_1400 composite_1350 composite_1300 composite_1400_10min NiAl_1400 Al2O3_1400)

for case in "${cases[@]}"; do
  [ -n "${vars[$case]:-}" ] || { echo "ERROR: unknown case '$case' (known: ${!vars[*]})" >&2; exit 2; }
  material=${case%%_*}
  spec="$out/specimen_$material"
  if [ ! -f "$spec/dense.data" ]; then
    "$py" -m liggghts_sinter generate --out "$spec" --scale "$scale" --seed "$seed" --mass-scale 1e10 \
        --phases "${phases[$material]}" --np "$np" \
        --materials "$repo/examples/materials/nial_al2o3.toml" --liggghts "$repo/build/bin/liggghts"
  fi
  run="$out/$case"
  mkdir -p "$run"
  echo "== $case -> $run"
  cp "$repo/examples/hot_press/in.cycle" "$run/in.cycle"    # the run reads its own copy (provenance)
  "$py" -m liggghts_sinter materials "$repo/examples/materials/nial_al2o3.toml" --out "$run/materials.in"
  # shellcheck disable=SC2086
  if ! mpirun -np "$np" "$repo/build/bin/liggghts" -in "$run/in.cycle" \
       -var specimen "$spec/dense.data" -var out "$run" \
       -var matfile "$run/materials.in" ${vars[$case]} \
       -log none -echo none > "$run/screen.txt" 2>&1; then
    echo "ERROR: $case failed: $(grep -m1 '^ERROR' "$run/screen.txt" || tail -3 "$run/screen.txt")" >&2
    exit 1
  fi
  "$py" -m liggghts_sinter report "$run" --out "$run/report" --label "$case"
done

have() { [ -f "$out/$1/log.lammps" ]; }
if have composite_1400 && have NiAl_1400 && have Al2O3_1400; then
  "$py" -m liggghts_sinter compare "$out/composite_1400" "$out/NiAl_1400" "$out/Al2O3_1400" \
      --labels "NiAl-Al2O3" "NiAl" "Al2O3" --out "$out/compare_fig09"
fi
if have composite_1400 && have composite_1350 && have composite_1300; then
  "$py" -m liggghts_sinter compare "$out/composite_1400" "$out/composite_1350" "$out/composite_1300" \
      --labels "1400 °C" "1350 °C" "1300 °C" --out "$out/compare_fig10"
fi
