#!/usr/bin/env python3
"""The loop's battery of hidden effects (tests/test_loop_battery.py's cases) as a table:
``python3 bench/battery.py`` runs every case and writes bench/results/battery.csv (the verdict,
the truth and the fitted value of each parameter; its first lines name the command and the date),
which docs/loop-battery.md renders."""
from __future__ import annotations

import datetime
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
COMMAND = "python3 bench/battery.py"
sys.path[:0] = [str(REPO / "tests"), str(REPO / "postproc" / "src")]

from hidden_effects import hidden_effect_dataset, isothermal_grain_dataset  # noqa: E402
from test_loop_battery import CASES  # noqa: E402

from liggghts_sinter.loop.dataset import load_dataset  # noqa: E402
from liggghts_sinter.loop.select import run_loop  # noqa: E402


def one(name, folder, make, expected, truth, fit_all=True, **kw) -> list[dict]:
    path, _ = make(folder)
    ds = load_dataset(path)
    t0 = time.time()
    r = run_loop(ds, fit=[c.label for c in ds.curves] if fit_all else None, log=lambda s: None, **kw)
    rows = []
    base = {"case": name, "fitted curves": len(r.fit_labels), "held out": r.gate.kind,
            "expected": " + ".join(expected) or "no effect", "found": " + ".join(r.chosen) or "no effect",
            "right": sorted(r.chosen) == sorted(expected), "s": round(time.time() - t0)}
    for k, x in (truth or {"-": None}).items():
        v = r.final.values.get(k)
        se = (r.final.stderr_widened or {}).get(k)
        rows.append(dict(base, parameter=k, truth=x, fitted=v,
                         sigma="not identifiable" if k in r.final.unidentified else se))
    return rows


def main() -> int:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, (name, (effect, kw, expected, truth)) in enumerate(CASES.items()):
            rows += one(name, Path(tmp) / str(i), lambda f, e=effect, k=kw: hidden_effect_dataset(f, e, **k),
                        expected, truth, max_effects=2)
            print(f"{name}: {rows[-1]['found']}", flush=True)
        # the cases the test file writes out on their own
        rows += one("pressure deficit, one pressure", Path(tmp) / "p1",
                    lambda f: hidden_effect_dataset(f, {"pressure_factor": 0.75}, rates=(5.0, 10.0, 20.0),
                                                    pressures=(30.0,) * 3), [], {}, max_effects=1)
        rows += one("grain growth, one isothermal curve", Path(tmp) / "iso", isothermal_grain_dataset, ["grain_growth"],
                    {"grain_growth__log10_k0": 14.0, "grain_growth__m": 1.0}, fit_all=False, max_effects=1)
    out = REPO / "bench" / "results"
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "battery.csv", "w", newline="") as f:
        f.write(f"# command: {COMMAND}\n# date: {datetime.date.today().isoformat()}\n")
        pd.DataFrame(rows).to_csv(f, index=False)
    cases = list(dict.fromkeys(r["case"] for r in rows))
    right = sum(1 for name in cases if next(x for x in rows if x["case"] == name)["right"])
    print(f"{right} of {len(cases)} verdicts right; bench/results/battery.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
