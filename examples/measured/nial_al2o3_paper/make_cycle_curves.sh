#!/usr/bin/env bash
# The paper's case for the loop: densification curves of the hot-press cycle (examples/hot_press/
# in.cycle) at Ts = 1400, 1350, 1300 C (30 min, 30 MPa, 20 C/min) on a reduced NiAl-20 vol% Al2O3
# specimen, written as "measured" CSVs (time_s from the start of heating, temperature_C,
# relative_density, pressure_MPa; stages 2-3) next to this script. The paper's experimental points
# are not available as numbers; a measured CSV with the same columns replaces any of these files.
#
#   bash examples/measured/nial_al2o3_paper/make_cycle_curves.sh [WORK_DIR] [SCALE] [SEED] [TIME_SCALE]
# (from the repository root; LIGGGHTS_BIN or build/bin/liggghts; one rank per run). TIME_SCALE
# (default 4000, in.cycle's time_scale; in.cycle's own default is 1000) makes a run about 5 min on
# one core; each run prints its kinetic/elastic energy (ke_el) for the quasi-static check (A19).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../../.." && pwd)"
work="${1:-$repo/out/paper_case}"
scale="${2:-0.1}"
seed="${3:-4}"
time_scale="${4:-4000}"
bin="${LIGGGHTS_BIN:-$repo/build/bin/liggghts}"
export PYTHONPATH="$repo/postproc/src${PYTHONPATH:+:$PYTHONPATH}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$work"
python3 -m liggghts_sinter materials "$repo/examples/materials/nial_al2o3.toml" --out "$work/materials.in"
[ -f "$work/specimen/dense.data" ] || python3 -m liggghts_sinter generate --out "$work/specimen" --scale "$scale" \
    --seed "$seed" --mass-scale 1e10 --materials "$repo/examples/materials/nial_al2o3.toml" --liggghts "$bin"
for Ts in 1400 1350 1300; do
  run="$work/cycle_$Ts"
  mkdir -p "$run"
  (cd "$repo/examples/hot_press" && "$bin" -in in.cycle -var specimen "$work/specimen/dense.data" -var out "$run" \
      -var matfile "$work/materials.in" -var Ts "$Ts" -var ts 30 -var p 30 -var n_thermo 400 -var time_scale "$time_scale" -log "$run/log.lammps" \
      > "$run/screen.txt")
  python3 - "$run/log.lammps" "$here/cycle_${Ts}C.csv" <<'PY'
import sys
from liggghts_sinter.readers import read_thermo
th = read_thermo(sys.argv[1])
hot = th[th.stage.isin([2, 3])]
t0 = hot.time.iloc[0]
out = hot.assign(time_s=hot.time - t0, temperature_C=hot.T_C, relative_density=hot.rho_rel.clip(upper=1.0),
                 pressure_MPa=30.0)[["time_s", "temperature_C", "relative_density", "pressure_MPa"]]
out = out[out.time_s.diff().fillna(1.0) > 0].iloc[::2]
out.to_csv(sys.argv[2], index=False, float_format="%.6g")
print(f"{sys.argv[2]}: {len(out)} points, rho {out.relative_density.iloc[0]:.3f} -> {out.relative_density.iloc[-1]:.3f}; "
      f"max ke_el while hot {th[th.stage.isin([2, 3]) & (th.T_C > 683)].ke_el.max():.2e}")
PY
done
