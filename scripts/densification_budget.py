#!/usr/bin/env python3
"""Where a cycle's densification goes: ``python3 scripts/densification_budget.py [LABEL=]RUN ...
[--out CSV]`` reads finished cycles (LABEL names a run in the table, default its folder's name) (thermo log, particle and contact snapshots) and writes, at the
end of every stage: Eq. (15)'s rho_rel, the solid fraction (the union of the spheres), the overlap
volume Eq. (15) counts twice (their difference), the share of bonded contacts; and over the stage:
the contacts kept, made and lost, the particles' median displacement beyond the box's affine
deformation (in radii), and in heating and hold how much of the affine approach the kept sintering
and bonded contacts took up as overlap. Default CSV: docs/results/densification_budget.csv."""
from __future__ import annotations

import argparse
import datetime
import shlex
import sys
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "postproc" / "src"))

from liggghts_sinter import cycle  # noqa: E402
from liggghts_sinter.contact_layout import STATE_CODES  # noqa: E402
from liggghts_sinter.compute.rearrangement import contact_turnover, non_affine_displacement  # noqa: E402
from liggghts_sinter.compute.solid_fraction import box_lengths, union_volume_fraction  # noqa: E402
from liggghts_sinter.readers.dump import read_dump_local_step, read_dump_step  # noqa: E402
from liggghts_sinter.readers.log import read_thermo  # noqa: E402

BOND = STATE_CODES["BOND"]   # contact state code of a bond (data/contact_layout.json)


def _snapshot(run: Path, step: int):
    _, box, p = read_dump_step(run / cycle.PARTICLES, step)
    _, _, c = read_dump_local_step(run / cycle.CONTACTS, step, columns=cycle.CYCLE_CONTACT_COLUMNS,
                                   int_columns=("id1", "id2"))
    ids = np.sort(c[["id1", "id2"]].to_numpy(), axis=1)        # a pair in either order is one contact
    c = c.assign(id1=ids[:, 0], id2=ids[:, 1])
    return box, p.set_index("id").sort_index(), c


def _overlap_take_up(s0, s1, pairs: np.ndarray) -> float:
    """Sum of the pairs' overlap growth over the sum of the growth an affine deformation gives."""
    (box0, p0, _), (box1, p1, _) = s0, s1
    _, L0 = box_lengths(box0)
    _, L1 = box_lengths(box1)
    if not len(pairs):
        return float("nan")
    i, j = pairs[:, 0], pairs[:, 1]
    R = p0.radius.loc[i].to_numpy() + p0.radius.loc[j].to_numpy()     # radii at the stage's start

    def centre_vectors(p, L):
        d = p.loc[i, ["x", "y", "z"]].to_numpy() - p.loc[j, ["x", "y", "z"]].to_numpy()
        return d - L * np.round(d / L)
    d0, d1 = centre_vectors(p0, L0), centre_vectors(p1, L1)
    scale = (p1.radius.loc[i].to_numpy() + p1.radius.loc[j].to_numpy()) / R   # the radii's thermal change
    actual = (scale * R - np.linalg.norm(d1, axis=1)) - (R - np.linalg.norm(d0, axis=1))
    affine = (scale * R - np.linalg.norm(d0 * (L1 / L0), axis=1)) - (R - np.linalg.norm(d0, axis=1))
    return float(actual.sum() / affine.sum()) if affine.sum() else float("nan")


def budget(run: Path, label: str) -> list[dict]:
    th = read_thermo(run / cycle.LOG)
    th = th[~th.Step.duplicated(keep="last")].set_index("Step")
    ends = {int(s): int(g.Step.max()) for s, g in read_thermo(run / cycle.LOG).groupby("stage")}
    rows, prev = [], None
    for stage in sorted(ends):
        step = ends[stage]
        snap = _snapshot(run, step)
        box, p, c = snap
        sf = union_volume_fraction(p[["x", "y", "z"]].to_numpy(), p.radius.to_numpy(), box)
        t = th.loc[step]
        n = cycle.contact_count_columns(th.columns)
        eq = cycle.bond_count_columns(th.columns)
        row = dict(run=label, stage=cycle.STAGE_NAMES.get(stage, stage), step=step, T_C=float(t.T_C),
                   rho_rel_eq15=float(t.rho_rel), solid_fraction=sf.fraction, solid_fraction_err=sf.stderr,
                   counted_twice=float(t.rho_rel) - sf.fraction,
                   bonded_share=float(t[eq].sum() / t[n].sum()) if t[n].sum() else float("nan"))
        if prev is not None:
            c0, c1 = prev[2], c
            pairs0, pairs1 = c0[["id1", "id2"]].to_numpy(), c1[["id1", "id2"]].to_numpy()
            turn = contact_turnover(pairs0, pairs1)
            d = non_affine_displacement(prev[1][["x", "y", "z"]].to_numpy(), p[["x", "y", "z"]].to_numpy(), prev[0], box)
            kept = c0.merge(c1[["id1", "id2"]], on=["id1", "id2"])
            row.update(contacts_kept=turn.kept, contacts_made=turn.made, contacts_lost=turn.lost,
                       non_affine_median_r=float(np.median(np.linalg.norm(d, axis=1) / prev[1].radius.to_numpy())))
            for kind, sel in (("sintering", kept.state != BOND), ("bonded", kept.state == BOND)):
                if stage not in cycle.SINTERING_STAGES:     # no creep outside heating and hold: nothing to share out
                    continue
                row[f"take_up_{kind}"] = _overlap_take_up(prev, snap, kept.loc[sel, ["id1", "id2"]].to_numpy())
        rows.append(row)
        prev = snap
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", metavar="[LABEL=]RUN")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "results" / "densification_budget.csv")
    args = ap.parse_args(argv)
    runs = [(a.partition("=")[0], Path(a.partition("=")[2])) if "=" in a else (Path(a).name, Path(a)) for a in args.runs]
    for _, run in runs:
        if not (run / cycle.LOG).is_file():
            print(f"ERROR: {run}: no {cycle.LOG} (a finished cycle's output folder)", file=sys.stderr)
            return 2
    df = pd.DataFrame([r for label, run in runs for r in budget(run, label)])
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w") as f:
        f.write(f"# command: python3 scripts/densification_budget.py {shlex.join(args.runs)}\n"
                f"# date: {datetime.date.today().isoformat()}\n")
        df.to_csv(f, index=False, float_format="%.5g")
    print(df.to_string(index=False))
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
