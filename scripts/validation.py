#!/usr/bin/env python3
"""The default run against the paper: ``python3 scripts/validation.py RUN`` reads a finished
cycle (``./run-example.sh`` writes out/hot_press) with the report's key numbers and writes
docs/results/paper_comparison.csv — each quantity with the paper's value (Sec. 3.3-3.4, Fig. 8,
12-15; typed once here, from the specification) and this run's."""
from __future__ import annotations

import datetime
import math
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "postproc" / "src"))

from liggghts_sinter.report import CycleRun, key_numbers  # noqa: E402

#: (quantity, the paper's value, key(s) of report.key_numbers, format)
ROWS = [
    ("rho_rel after loading (30 MPa, 20 C)", "~0.75", ["rho_after_loading"], "{:.4f}"),
    ("rho_rel after sintering (end of the hold), Eq. (15)", "~0.995", ["rho_after_sintering"], "{:.4f}"),
    ("rho_rel at the end (cooled, ejected), Eq. (15)", "-", ["rho_final"], "{:.4f}"),
    ("solid fraction after sintering (union of the spheres)", "-", ["solid_after_sintering"], "{:.4f}"),
    ("solid fraction at the end (union of the spheres)", "-", ["solid_final"], "{:.4f}"),
    ("share of mixed contacts after loading", "~0.50", ["mixed_share_after_loading"], "{:.3f}"),
    ("NiAl / Al2O3 coordination after loading", "~2.5", ["coord_ratio_after_loading"], "{:.2f}"),
    ("NiAl coordination, start -> end of sintering", "~6 -> 11.5", ["coord_NiAl_start_sintering", "coord_NiAl_end_sintering"],
     "{:.2f}"),
    ("growth of all contacts during sintering", "~2x", ["contact_growth_all"], "{:.2f}"),
    ("mean a/r_min after loading", "~0.02", ["neck_mean_after_loading"], "{:.3f}"),
    ("first densification (+0.002 in rho_rel) [C]", "683 (NiAl T_act)", ["first_densification_T_C"], "{:.0f}"),
]


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1 or not Path(argv[0]).is_dir():
        print("ERROR: usage: python3 scripts/validation.py RUN (a finished cycle's output folder)", file=sys.stderr)
        return 2
    run = CycleRun(Path(argv[0]))
    k = key_numbers(run)
    lines = [f"# command: python3 scripts/validation.py {argv[0]}", f"# date: {datetime.date.today().isoformat()}",
             "quantity,paper,this run"]
    for name, paper, keys, fmt in ROWS:
        vals = [k.get(x) for x in keys]
        ours = " -> ".join("-" if v is None or (isinstance(v, float) and math.isnan(v)) else fmt.format(v) for v in vals)
        lines.append(f'"{name}","{paper}","{ours}"')
    out = REPO / "docs" / "results" / "paper_comparison.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
