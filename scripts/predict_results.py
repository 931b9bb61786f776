#!/usr/bin/env python3
"""The forecast of a held-out curve (docs/predict.md): ``python3 scripts/predict_results.py``
calibrates the reduced model on the alumina 5 and 20 C/min curves (``liggghts-sinter loop --fit
5,20 --validate 10 --dem-confirm 0``, once with the emcee posterior, ``--posterior 300``, once with
the covariance alone), predicts the 10 C/min program (``liggghts-sinter predict --measured``) and
writes the share of the measured 10 C/min points inside each band to
docs/results/predict_alumina.json, and the posterior run's figure to docs/images/predict_alumina.png."""
from __future__ import annotations

import datetime
import json
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "postproc" / "src"))

from liggghts_sinter.__main__ import main as cli  # noqa: E402

DATASET = REPO / "examples" / "measured" / "alumina" / "dataset.toml"
PROGRAM = REPO / "examples" / "programs" / "alumina_10Cpm.toml"
MEASURED = REPO / "examples" / "measured" / "alumina" / "alumina_10Cpm.csv"
COMMAND = "python3 scripts/predict_results.py"
VARIANTS = {"emcee posterior (--posterior 300)": ["--posterior", "300"], "covariance (no --posterior)": []}


def main() -> int:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, (name, extra) in enumerate(VARIANTS.items()):
            loop, pred = Path(tmp) / f"loop{i}", Path(tmp) / f"predict{i}"
            if cli(["loop", str(DATASET), "--fit", "5,20", "--validate", "10", "--dem-confirm", "0", "--out", str(loop),
                    *extra]) != 0:
                return 1
            if cli(["predict", str(loop / "calibration.json"), "--program", str(PROGRAM), "--out", str(pred),
                    "--measured", str(MEASURED)]) != 0:
                return 1
            m = pd.read_csv(pred / "predict_measured.csv")
            rho = m.measured.to_numpy()
            cal = json.loads((loop / "calibration.json").read_text())
            rows.append({"calibration": name, "held-out points": len(rho),
                         "inside predictive band": round(float(np.mean((rho >= m.relative_density_pred_p05)
                                                                       & (rho <= m.relative_density_pred_p95))), 3),
                         "inside parameter band": round(float(np.mean((rho >= m.relative_density_p05)
                                                                      & (rho <= m.relative_density_p95))), 3),
                         "RMSE at the fit's values": round(float(np.sqrt(np.mean((m.relative_density_fit - rho) ** 2))), 4),
                         "residual sigma of the fit": round(cal["residual_sigma"], 4)})
            if i == 0:
                (REPO / "docs" / "images").mkdir(exist_ok=True)
                shutil.copy(pred / "predict.png", REPO / "docs" / "images" / "predict_alumina.png")
    out = REPO / "docs" / "results" / "predict_alumina.json"
    doc = {"command": COMMAND, "date": datetime.date.today().isoformat(), "dataset": str(DATASET.relative_to(REPO)),
           "fitted": "5 C/min, 20 C/min", "held out": "10 C/min", "draws": 200, "seed": 0, "rows": rows}
    out.write_text(json.dumps(doc, indent=1) + "\n")
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
