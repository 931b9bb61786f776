#!/usr/bin/env python3
"""The design page's worked example: ``python3 scripts/design_results.py`` calibrates the reduced
model on the bundled alumina data (``liggghts-sinter loop --dem-confirm 0``, its calibration.json
in a temporary folder), then designs with ``liggghts-sinter design`` the schedule to relative density
0.98 in the least time at <= 1500 degC, and the same at <= 1300 degC and with grains <= 3 um (the
failures), the first with its DEM check (``--dem-check 0.05``), and writes
docs/results/design_alumina.csv (one row per case) and the first case's figure as
docs/images/design_alumina.png."""
from __future__ import annotations

import datetime
import json
import shutil
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "postproc" / "src"))

from liggghts_sinter.__main__ import main as cli  # noqa: E402

DATASET = "examples/measured/alumina/dataset.toml"
CASES = {"least time, T <= 1500 C": ["--max-temperature", "1500", "--dem-check", "0.05"],
         "least time, T <= 1300 C": ["--max-temperature", "1300"],
         "least time, T <= 1500 C, grains <= 3 um": ["--max-temperature", "1500", "--max-grain-size", "3"]}
COLUMNS = ("case", "feasible", "converged", "rate_K_per_min", "top_C", "hold_min", "total_min", "density_end",
           "density_end_p05", "density_end_p95", "grain_end_um", "best_density", "active", "dem_density_end",
           "dem_reaches_target")


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        loop = Path(tmp) / "loop"
        if cli(["loop", str(REPO / DATASET), "--dem-confirm", "0", "--out", str(loop)]) != 0:
            return 1
        rows = []
        for n, (case, options) in enumerate(CASES.items()):
            out = Path(tmp) / f"design{n}"
            rc = cli(["design", str(loop / "calibration.json"), "--target-density", "0.98", "--objective", "time",
                      *options, "--out", str(out)])
            if rc not in (0, 1):          # 1: no schedule reaches the target, the case's answer
                return rc
            s = json.loads((out / "design.json").read_text())
            s["active"] = "; ".join(k for k in s["active"] if k != "target density") or "-"
            dem = s.get("dem_check") or {}
            s["dem_density_end"], s["dem_reaches_target"] = dem.get("density_end_dem", "-"), dem.get("reaches_target", "-")
            rows.append([case] + [_cell(s.get(k, "-")) for k in COLUMNS[1:]])
            if n == 0:
                (REPO / "docs" / "images").mkdir(exist_ok=True)
                shutil.copy(out / "curve.png", REPO / "docs" / "images" / "design_alumina.png")
    path = REPO / "docs" / "results" / "design_alumina.csv"
    lines = ["# command: python3 scripts/design_results.py", f"# date: {datetime.date.today().isoformat()}",
             ",".join(COLUMNS)] + [",".join(f'"{c}"' if "," in c else c for c in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    print(path)
    return 0


def _cell(v) -> str:
    if isinstance(v, bool) or not isinstance(v, float):
        return str(v)
    return "-" if v != v else f"{v:.4g}"


if __name__ == "__main__":
    sys.exit(main())
