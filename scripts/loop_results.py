#!/usr/bin/env python3
"""The loop on the bundled measured data (the search on the reduced model, the defaults of
``liggghts-sinter loop``): ``python3 scripts/loop_results.py`` writes docs/results/loop_measured.csv
(per dataset and curve: role, RMSE and max |drho| before and after, the effect found, the held-out
ratio of the gate) for the validation page, the alumina run's report into docs/results/loop_alumina/
(the tutorial's figures are drawn from its CSVs by the docs build) and its figure as the README's
image, docs/images/loop_alumina.png."""
from __future__ import annotations

import datetime
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "postproc" / "src"))

from liggghts_sinter.loop.dataset import load_dataset  # noqa: E402
from liggghts_sinter.loop.report import before_after_table, write_report  # noqa: E402
from liggghts_sinter.loop.select import run_loop  # noqa: E402

DATASETS = {"alumina": "examples/measured/alumina/dataset.toml", "3Y-TZP": "examples/measured/3ytzp/dataset.toml",
            "NiAl-Al2O3 (the paper's case, cycle-made curves)": "examples/measured/nial_al2o3_paper/dataset.toml"}
COLUMNS = ("dataset", "curve", "role", "n", "rmse_before", "rmse_after", "max_abs_before", "max_abs_after",
           "effect_found", "heldout_ratio", "gate")


def main() -> int:
    import os
    os.chdir(REPO)                      # the reports name the datasets relative to the repository
    rows = []
    for name, path in DATASETS.items():
        r = run_loop(load_dataset(path), log=lambda s: None)
        if name == "alumina":
            report = write_report(r, Path("docs") / "results" / "loop_alumina")
            for png in report.parent.glob("*.png"):        # the docs build draws them from the CSVs
                if png.name == "fig_curves.png":
                    (REPO / "docs" / "images").mkdir(exist_ok=True)
                    png.replace(REPO / "docs" / "images" / "loop_alumina.png")
                else:
                    png.unlink()
        H = r.heldout_rmse
        b, a = H.get(r.baseline.model.label), H.get(r.final.model.label)
        ratio = f"{a / b:.3f}" if b and a is not None else "-"
        for t in before_after_table(r.points).itertuples():
            rows.append([name, t.curve, t.role, t.n, f"{t.rmse_before:.4f}", f"{t.rmse_after:.4f}",
                         f"{t.max_abs_before:.4f}", f"{t.max_abs_after:.4f}", " + ".join(r.chosen) or "none",
                         ratio, r.gate.kind])
        print(f"{name}: {' + '.join(r.chosen) or 'no effect found'}", flush=True)
    out = REPO / "docs" / "results" / "loop_measured.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    lines = ["# command: python3 scripts/loop_results.py", f"# date: {datetime.date.today().isoformat()}",
             ",".join(COLUMNS)] + [",".join(f'"{c}"' if "," in str(c) else str(c) for c in row) for row in rows]
    out.write_text("\n".join(lines) + "\n")
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
