#!/usr/bin/env bash
# Contact-law cost per particle-step against stock `model hertz tangential history`, on the same
# compacted packing, measured in one invocation (ratios, not seconds: this machine is noisy).
#   bench/contact_cost.sh [SCALE=0.2] [STEPS=4000] [REPEATS=3]
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
scale=${1:-0.2}; steps=${2:-4000}; repeats=${3:-3}
work=$(mktemp -d)
bin=$repo/build/bin/liggghts
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
liggghts-sinter generate --out "$work" --scale "$scale" --seed 2 \
  --materials "$repo/examples/materials/nial_al2o3.toml" --liggghts "$bin" >/dev/null
# press the dense specimen to 30 MPa (real masses) so every particle has contacts
cat > "$work/in.press" <<EOS
atom_style granular
atom_modify map array
boundary p p p
newton off
communicate single vel yes
units si
read_data $work/dense.data
neighbor 5e-7 bin
neigh_modify delay 0
include $work/materials.in
pair_style gran model sinter tangential history
pair_coeff * *
fix temp all sinter/temperature start 293.15 hold 1
fix integr all nve/sphere
fix press all sinter/press start 0 ramp 30e6 time 1e-5 hold 2e-6 rate_max 3e4 gain 0.1
timestep 5e-11
thermo 20000
run 240000
write_data $work/pressed.data
EOS
(cd "$work" && "$bin" -in in.press -echo none -log none > press.txt)
loop() {  # prints the loop time of a run
  (cd "$repo/bench" && "$bin" -in in.contact_cost -var data "$work/pressed.data" -var matfile "$work/materials.in" -var n "$steps" "$@" -echo none -log none) \
    | awk '/^Loop time/ {print $4}'
}
printf "%-34s %s\n" "case" "time / hertz (median of $repeats)"
declare -A t
for r in $(seq "$repeats"); do
  t[hertz]+="$(loop -var model hertz) "
  t[sinter_compaction]+="$(loop -var model sinter -var T 293.15) "
  t[sinter_sintering]+="$(loop -var model sinter -var T 1673.15) "
done
median() { tr ' ' '\n' | grep . | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
h=$(echo "${t[hertz]}" | median)
for k in hertz sinter_compaction sinter_sintering; do
  m=$(echo "${t[$k]}" | median)
  printf "%-34s %.3f   (%s s)\n" "$k" "$(python3 -c "print($m / $h)")" "$m"
done
natoms=$(awk '/atoms/ {print $1; exit}' "$work/dense.data")
echo "particles: $natoms, steps per run: $steps, work folder: $work"
