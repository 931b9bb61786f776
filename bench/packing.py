#!/usr/bin/env python3
"""The two ways to make the dense Table 1 specimen side by side, same seed, in one invocation:
`generate --dense` by LIGGGHTS' contraction (in.generate, A32) and by the force-biased packer
(A77). Printed: the generator's time of each (its checks.json) and their ratio, the packing fraction of the specimen (and at the
jam), coordination per phase, fabric ratio, largest overlap, the pair-distance distribution
(the polydisperse radial distribution function, d_ij / (r_i + r_j)) and, unless --no-loading, the
cycle's rho_rel after its loading to 30 MPa (in.cycle run to the first row of stage 2). With
--large SCALE, also the force-biased packer alone on Table 1's distributions at SCALE (20: about
10^5 particles): its time, packing fraction and whether it jammed.

    python3 bench/packing.py [--np 2] [--seed 1] [--work build/bench_packing] [--no-loading] [--reuse]
                             [--large 20]

Results: bench/results/packing.json (rendered in docs/performance.md).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent
sys.path.insert(0, str(REPO / "postproc" / "src"))
MATERIAL_TABLE = REPO / "examples" / "materials" / "nial_al2o3.toml"
PACKERS = ("liggghts", "force-biased")
RDF_EDGES = np.linspace(0.95, 2.0, 22)      # d / (r_i + r_j): contact shell and the second neighbours
LOADING_TIMEOUT_S = 1800.0


def _env() -> dict:
    return {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
            "PYTHONPATH": str(REPO / "postproc" / "src")}


def generate(folder: Path, packer: str, binary: Path, nprocs: int, seed: int, reuse: bool = False,
             scale: float = 1.0) -> float:
    """The dense specimen as run-example.sh makes it, with ``packer`` (``reuse``: the one in folder
    if there is one); the generator's own wall seconds (checks.json)."""
    checks = folder / "checks.json"
    if reuse and checks.exists() and json.loads(checks.read_text()).get("ok"):
        return json.loads(checks.read_text())["time_total_s"]
    p = subprocess.run([sys.executable, "-m", "liggghts_sinter", "generate", "--out", str(folder), "--scale", f"{scale:g}",
                        "--seed", str(seed), "--mass-scale", "1e10", "--np", str(nprocs), "--materials",
                        str(MATERIAL_TABLE), "--liggghts", str(binary), "--dense", "--packer", packer],
                       env=_env(), capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"ERROR: generate --packer {packer} failed: {p.stdout[-1500:]}{p.stderr[-500:]}")
    return json.loads(checks.read_text())["time_total_s"]


def statistics(folder: Path) -> dict:
    """Packing statistics of folder/dense.{dump,data}."""
    from liggghts_sinter.readers import read_data_box, read_dump_last
    from liggghts_sinter.specimen.packing import CONTACT_GAP, analyse_specimen, contact_pairs
    box = read_data_box(folder / "dense.data")
    checks = analyse_specimen(folder / "dense.dump", box)
    _, _, atoms = read_dump_last(folder / "dense.dump")
    lo = np.array([b[0] for b in box])
    L = np.array([b[1] - b[0] for b in box])
    x, r, t = atoms[["x", "y", "z"]].to_numpy() - lo, atoms.radius.to_numpy(), atoms.type.to_numpy()
    pairs, _ = contact_pairs(x, r, L, gap=CONTACT_GAP)
    z = np.bincount(pairs.ravel(), minlength=len(r)) if len(pairs) else np.zeros(len(r))
    far, _ = contact_pairs(x, r, L, gap=RDF_EDGES[-1] - 1.0)
    d = x[far[:, 1]] - x[far[:, 0]]
    d -= L * np.round(d / L)
    ratio = np.linalg.norm(d, axis=1) / (r[far[:, 0]] + r[far[:, 1]])
    hist, _ = np.histogram(ratio, RDF_EDGES)
    overlap = np.clip(1.0 - ratio, 0.0, None) * (r[far[:, 0]] + r[far[:, 1]]) / np.minimum(r[far[:, 0]], r[far[:, 1]])
    meta = json.loads((folder / "checks.json").read_text())
    return dict(packing_fraction=checks["packing_fraction"], jammed_at=meta.get("jammed_at"),
                coordination=checks["coordination"],
                coordination_by_type={int(k): float(z[t == k].mean()) for k in np.unique(t)},
                fabric_ratio=checks["fabric_ratio"], largest_overlap=float(overlap.max(initial=0.0)),
                pair_distance_histogram=(hist / max(len(r), 1)).tolist())


def rho_after_loading(folder: Path, binary: Path, nprocs: int) -> float:
    """in.cycle from folder/dense.data until its first row of stage 2: rho_rel after the loading."""
    from liggghts_sinter import materials
    from liggghts_sinter.cycle import short_thermo_name
    run = folder / "loading"
    run.mkdir(exist_ok=True)
    materials.write_include(MATERIAL_TABLE, run / "materials.in")
    log = run / "log.lammps"
    log.unlink(missing_ok=True)
    proc = subprocess.Popen(["mpirun", "-np", str(nprocs), str(binary), "-in", str(REPO / "examples" / "hot_press" / "in.cycle"),
                             "-var", "specimen", str(folder / "dense.data"), "-var", "out", str(run), "-var", "matfile",
                             str(run / "materials.in"), "-log", "none", "-echo", "none"],
                            env=_env(), cwd=run, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, start_new_session=True)
    t0, columns = time.monotonic(), None
    try:
        while time.monotonic() - t0 < LOADING_TIMEOUT_S:
            if proc.poll() is not None and not log.exists():
                break
            for line in (log.read_text().splitlines() if log.exists() else []):
                words = line.split()
                if words and words[0] == "Step":
                    columns = [short_thermo_name(w) for w in words]
                elif columns and len(words) == len(columns):
                    try:
                        row = dict(zip(columns, map(float, words)))
                    except ValueError:
                        continue
                    if row.get("stage") == 2:
                        return row["rho_rel"]
            if proc.poll() is not None:
                break
            time.sleep(2.0)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait()
    sys.exit(f"ERROR: the cycle from {folder} gave no row of stage 2 (see {log})")


def compare(work: Path, binary: Path, nprocs: int, seed: int = 1, loading: bool = True,
            reuse: bool = False) -> tuple[dict, list]:
    """Both packers into work/PACKER: their statistics, and the rows of the printed table."""
    res = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="minutes"),
           "command": "python3 bench/packing.py" + (" --reuse" if reuse else "") + ("" if loading else " --no-loading"),
           "seed": seed, "np": nprocs, "packers": {}}
    for packer in PACKERS:
        folder = work / packer
        print(f"packing: generate --dense --packer {packer} ...", flush=True)
        res["packers"][packer] = dict(seconds=generate(folder, packer, binary, nprocs, seed, reuse), **statistics(folder))
        if loading:
            print(f"packing: the cycle's loading from the {packer} specimen ...", flush=True)
            res["packers"][packer]["rho_after_loading"] = rho_after_loading(folder, binary, nprocs)
    a, b = res["packers"]["liggghts"], res["packers"]["force-biased"]
    ha, hb = np.array(a["pair_distance_histogram"]), np.array(b["pair_distance_histogram"])
    res["time_ratio"] = b["seconds"] / a["seconds"]
    res["pair_distance_difference"] = float(np.abs(ha - hb).sum() / max(ha.sum(), 1e-300))
    rows = [["wall time s", a["seconds"], b["seconds"], res["time_ratio"]],
            ["packing fraction (the cycle's start)", a["packing_fraction"], b["packing_fraction"], ""],
            ["packing fraction at the jam", a["jammed_at"], b["jammed_at"], ""],
            ["coordination (gap 1 %)", a["coordination"], b["coordination"], ""]]
    rows += [[f"  type {k}", a["coordination_by_type"][k], b["coordination_by_type"].get(k, ""), ""]
             for k in a["coordination_by_type"]]
    rows += [["fabric ratio (1: isotropic)", a["fabric_ratio"], b["fabric_ratio"], ""],
             ["largest overlap / smaller radius", a["largest_overlap"], b["largest_overlap"], ""],
             ["pair distances d/(ri+rj) 0.95-2: sum |difference| / sum", "", "", res["pair_distance_difference"]]]
    if loading:
        res["rho_after_loading_difference"] = b["rho_after_loading"] - a["rho_after_loading"]
        rows.append(["cycle's rho_rel after the loading", a["rho_after_loading"], b["rho_after_loading"],
                     res["rho_after_loading_difference"]])
    return res, rows


def large(work: Path, binary: Path, seed: int, scale: float) -> dict:
    """The force-biased packer alone at ``scale``: particles, wall seconds, packing fraction, jammed."""
    folder = work / f"force-biased-scale{scale:g}"
    print(f"packing: generate --dense --scale {scale:g} (force-biased) ...", flush=True)
    seconds = generate(folder, "force-biased", binary, 1, seed, scale=scale)
    meta = json.loads((folder / "checks.json").read_text())
    return dict(scale=scale, particles=meta["atoms"], seconds=seconds, packing_seconds=meta["time_pack_s"],
                iterations=meta["packing"]["iterations"], packing_fraction=meta["packing_fraction"],
                jammed=meta["packing"]["jammed"], largest_overlap=meta["packing"]["max_overlap"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--bin", type=Path, default=REPO / "build" / "bin" / "liggghts")
    ap.add_argument("--work", type=Path, default=REPO / "build" / "bench_packing")
    ap.add_argument("--no-loading", action="store_true", help="without the cycle's loading from each specimen")
    ap.add_argument("--reuse", action="store_true", help="the specimens already in WORK (their checks.json times)")
    ap.add_argument("--large", type=float, metavar="SCALE", help="also the force-biased packer alone at this scale")
    a = ap.parse_args()
    if not a.bin.exists():
        sys.exit(f"ERROR: no LIGGGHTS binary at {a.bin} (build with scripts/setup.sh, or --bin)")
    from run import table
    res, rows = compare(a.work, a.bin.resolve(), a.np, a.seed, not a.no_loading, a.reuse)
    print("\n" + table(f"Dense Table 1 specimen, seed {a.seed}, {a.np} ranks: LIGGGHTS contraction vs force-biased",
                       ["", "liggghts", "force-biased", "ratio / difference"], rows))
    if a.large:
        res["large"] = large(a.work, a.bin.resolve(), a.seed, a.large)
        res["command"] += f" --large {a.large:g}"
        g = res["large"]
        print(f"\nforce-biased packer at scale {a.large:g}: {g['particles']} particles in {g['seconds']:.0f} s "
              f"(packing {g['packing_seconds']:.0f} s, {g['iterations']} pushes), "
              f"{'jammed' if g['jammed'] else 'NOT jammed'} at {g['packing_fraction']:.4f}")
    (BENCH / "results").mkdir(exist_ok=True)
    path = BENCH / "results" / "packing.json"
    path.write_text(json.dumps(res, indent=1) + "\n")
    print(f"\nresults: {path}")


if __name__ == "__main__":
    main()
