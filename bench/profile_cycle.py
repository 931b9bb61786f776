#!/usr/bin/env python3
"""Where the time of the default cycle goes: each stage's first --steps steps, resumed from a
finished cycle's stage restarts, under `perf record` (sampling, self time per function), with
LIGGGHTS' own timing breakdown (Pair / Neigh / Comm / Output / Other) beside it.

    python3 bench/profile_cycle.py --cycle RUN [--steps 10000] [--np 2] [--stages 1,3,4,5] [--no-perf]
    python3 bench/profile_cycle.py --cycle RUN --compare-bin OTHER [OTHER ...] [--repeats 3] [--steps 5000]

RUN is a finished default-cycle folder (run-example.sh OUT, or bench/run.py --run-cycle): its
in.cycle, materials.in, specimen/dense.data and stage_K.restart. Stage K starts from
stage_{K-1}.restart (stage 1 from the specimen), runs --steps steps of in.cycle's own stage K
(its fixes, computes and outputs, time scale included), and stops. Stage 2 starts cold: its first
steps are the cold heating below T_on; the hot heating is the sintering state of stage 3.
Functions are grouped by what they are (the law, LIGGGHTS' contact loop, communication, ...).
Prints a markdown table and writes bench/results/profile.json. Without perf, only the LIGGGHTS
breakdown is printed.

--compare-bin OTHER [OTHER ...]: builds side by side instead (no perf): each stage runs with --bin
and every OTHER in turn, --repeats times; prints the median and the best ms/step of each and the
ratios to --bin, stage by stage and weighted by RUN's own steps per stage (stage 2's counted as
stage 3's), and writes bench/results/profile_compare.json.
"""
from __future__ import annotations

import argparse
import datetime
import json
import platform
import re
import shutil
import statistics
import subprocess
import sys
from pathlib import Path

from run import REPO, RESULTS, STAGES as STAGE_NAMES, command, env, loops, stage_loops, table

# (group, pattern on the symbol): the first match names a function's group
GROUPS = (
    ("sinter law (our kernel + adapter)", r"SinterLaw::|NormalModel<6>|sinter_|Sinter(Law|Contact|Pair)"),
    ("our fixes and computes", r"FixSinter|ComputeSinter|FixRestartForces"),
    ("LIGGGHTS contact loop (Granular::compute_force)", r"Granular<.*>::compute_force|surfacesClose"),
    ("stock tangential model (history)", r"TangentialModel<"),
    ("stock surface model (geometry)", r"SurfaceModel<"),
    ("virial tally", r"ev_tally"),
    # MPI's shared-memory transport: its libraries (symbols often stripped) and the kernel's
    # cross-process copies (process_vm_rw, page pinning) it calls
    ("ghost communication", r"pack_|unpack_|Comm::|^(libopen|libmpi|mca_)|_copy_to_iter|_copy_from_iter|"
                            r"process_vm|follow_page|get_user_pages|pte_offset"),
    ("neighbour lists", r"Neighbor::|NPair|granular_bin|check_distance|bin_atoms"),
    ("time integration", r"FixNVE|FixNVESphere"),
    ("box remap (press)", r"Domain::(x2lamda|lamda2x|remap|pbc)"),
)
PERF_LINE = re.compile(r"^\s*([\d.]+)%\s+\S+\s+(\S+)\s+\[[.k]\]\s+(.+?)\s*$")


STAGE_RUN = "run ${next_run}\n"      # the first run of each of in.cycle's stages


def stage_input(cycle_text: str, stage: int, steps: int) -> str:
    """in.cycle cut to stage K's first `steps` steps: everything up to the stage's first run (its
    label and its own set-up lines), that run of `steps` steps, the end."""
    label = f"label after_stage_{stage - 1}\n"
    start = cycle_text.find(label)
    first_run = cycle_text.find(STAGE_RUN, start)
    if start < 0 or first_run < 0:
        sys.exit(f"ERROR: in.cycle has no '{label.strip()}' followed by '{STAGE_RUN.strip()}' "
                 "(not in.cycle of this repository?)")
    return cycle_text[:first_run] + f"run {steps}\n"


def group_of(symbol: str) -> str:
    for name, pattern in GROUPS:
        if re.search(pattern, symbol):
            return name
    return "other"


def perf_line(line: str) -> tuple[float, str] | None:
    """(self %, "dso symbol") of one `perf report --sort comm,dso,symbol` row; None for the rest."""
    m = PERF_LINE.match(line)
    return (float(m.group(1)), m.group(2) + " " + re.sub(r"(\s+-)+$", "", m.group(3))) if m else None


def perf_self(data: Path) -> list[tuple[float, str]]:
    """(self %, "dso symbol") from `perf report` of one recording, all processes together."""
    p = subprocess.run(["perf", "report", "-i", str(data), "--no-children", "--sort", "comm,dso,symbol", "--stdio",
                        "-g", "none"], capture_output=True, text=True, errors="replace")
    return [row for row in map(perf_line, p.stdout.splitlines()) if row]


def profile_stage(run: Path, stage: int, steps: int, nprocs: int, work: Path, binary: Path, use_perf: bool) -> dict:
    src = work / f"in.stage{stage}"
    src.write_text(stage_input((run / "in.cycle").read_text(), stage, steps))
    out = work / f"stage{stage}"
    if out.exists():
        shutil.rmtree(out)
    out.mkdir()
    if stage > 1:
        restart = run / f"stage_{stage - 1}.restart"
        if not restart.is_file():
            sys.exit(f"ERROR: {restart} missing (a finished default cycle writes stage_1..5.restart)")
        shutil.copy(restart, out / restart.name)
    cmd = command(binary, nprocs) + ["-in", str(src), "-var", "specimen", str(run / "specimen" / "dense.data"),
                                     "-var", "out", str(out), "-var", "matfile", str(run / "materials.in"),
                                     "-var", "resume", str(stage - 1), "-echo", "none", "-log", "none"]
    data = work / f"stage{stage}.perf"
    if use_perf:
        cmd = ["perf", "record", "-F", "499", "-o", str(data), "--"] + cmd
    p = subprocess.run(cmd, cwd=work, env=env(), capture_output=True, text=True, errors="replace")
    errors = [line for line in p.stdout.splitlines() if line.startswith("ERROR")]
    runs = [r for r in loops(p.stdout) if r["steps"] > 0]
    if p.returncode != 0 or errors or not runs:
        sys.exit(f"ERROR: stage {stage} run failed: {errors or p.stdout[-1500:] + p.stderr[-800:]}")
    row = {"stage": stage, "name": STAGE_NAMES[stage], **runs[-1]}
    row["ms_per_step"] = 1e3 * row["seconds"] / row["steps"]
    if use_perf:
        groups: dict[str, float] = {}
        symbols = perf_self(data)
        for pct, sym in symbols:
            g = group_of(sym)
            groups[g] = groups.get(g, 0.0) + pct
        row["groups_pct"] = dict(sorted(groups.items(), key=lambda kv: -kv[1]))
        row["top"] = symbols[:8]
    return row


def cycle_stage_steps(run: Path, stages: list[int]) -> dict[int, int]:
    """Steps per stage of the finished run; stage 2 (heating) is folded into the measured stage it
    resembles most: its steps count as stage 3's (sintering) when 2 is not measured."""
    by_name = stage_loops((run / "log.lammps").read_text(errors="replace"))["stages"]
    per = {k: by_name[name]["steps"] for k, name in STAGE_NAMES.items() if name in by_name}
    if 2 not in stages and 3 in stages:
        per[3] = per.get(3, 0) + per.pop(2, 0)
    return {s: per.get(s, 0) for s in stages}


def build_flags(binary: Path) -> str:
    """The optimisation flags of the CMake build a binary sits in (BUILD/bin/liggghts), "" if unknown."""
    cache = binary.parent.parent / "CMakeCache.txt"
    if not cache.is_file():
        return ""
    m = re.search(r"^CMAKE_CXX_FLAGS_RELEASE:STRING=(.*)$", cache.read_text(errors="replace"), re.M)
    return m.group(1).strip() if m else ""


def compare(run: Path, stages: list[int], a, others: list[Path]) -> None:
    """Median and best ms/step of --bin and each OTHER per stage, runs interleaved; the ratios to
    --bin, stage by stage and weighted by the run's steps per stage."""
    binaries = {"bin": a.bin.resolve()}
    binaries.update({f"other{k + 1}": o.resolve() for k, o in enumerate(others)})
    rows = []
    for s in stages:
        samples = {name: [] for name in binaries}
        for r in range(a.repeats):
            for name, binary in binaries.items():
                row = profile_stage(run, s, a.steps, a.np, a.work, binary, False)
                samples[name].append(row["ms_per_step"])
                print(f"stage {s} repeat {r + 1} {name}: {row['ms_per_step']:.3f} ms/step", flush=True)
        med = {n: statistics.median(v) for n, v in samples.items()}
        best = {n: min(v) for n, v in samples.items()}
        rows.append({"stage": s, "name": STAGE_NAMES[s], "samples": samples, "median": med, "best": best,
                     "ratio_median": {n: med[n] / med["bin"] for n in samples if n != "bin"},
                     "ratio_best": {n: best[n] / best["bin"] for n in samples if n != "bin"}})
    weights = cycle_stage_steps(run, stages)
    names = list(binaries)
    header = ["stage", "cycle steps"] + [f"{n} ms/step" for n in names] + [f"{n}/bin" for n in names[1:]]
    body, totals = [], {}
    for est in ("median", "best"):
        for r in rows:
            m = r[est]
            body.append([f"{r['stage']} {r['name']} ({est})", weights[r["stage"]]] + [f"{m[n]:.3g}" for n in names] +
                        [f"{m[n] / m['bin']:.3f}" for n in names[1:]])
        totals[est] = {n: sum(weights[r["stage"]] * r[est][n] for r in rows) / 1e3 for n in names}
        t = totals[est]
        body.append([f"cycle, weighted ({est})", sum(weights.values())] + [f"{t[n]:.1f} s" for n in names] +
                    [f"{t[n] / t['bin']:.3f}" for n in names[1:]])
    flags = {n: build_flags(b) for n, b in binaries.items()}
    legend = "\n".join(f"  {n}: {b}" + (f" ({flags[n]})" if flags[n] else "") for n, b in binaries.items())
    print(table(f"builds side by side, {a.steps} steps per stage, {a.np} rank(s), {a.repeats} interleaved runs "
                f"each (median and best)\n{legend}", header, body))
    RESULTS.mkdir(exist_ok=True)
    doc = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
           "machine": platform.processor() or platform.machine(), "cycle": str(a.cycle), "steps": a.steps,
           "np": a.np, "repeats": a.repeats, "binaries": {n: str(b) for n, b in binaries.items()}, "flags": flags,
           "stages": rows, "cycle_steps": weights, "cycle_seconds": totals,
           "cycle_ratio": {est: {n: t[n] / t["bin"] for n in names[1:]} for est, t in totals.items()}}
    (RESULTS / "profile_compare.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(f"written {RESULTS / 'profile_compare.json'}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycle", type=Path, required=True, help="a finished default-cycle folder")
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--stages", default="1,3,4,5", help="stages to profile (1-5; default 1,3,4,5)")
    ap.add_argument("--bin", type=Path, default=REPO / "build" / "bin" / "liggghts")
    ap.add_argument("--work", type=Path, default=REPO / "build" / "bench" / "profile")
    ap.add_argument("--no-perf", action="store_true", help="LIGGGHTS' timing breakdown only (no sampling)")
    ap.add_argument("--compare-bin", type=Path, nargs="+", help="other binaries measured beside --bin (no perf)")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved runs per binary with --compare-bin")
    a = ap.parse_args()
    try:
        stages = sorted({int(s) for s in a.stages.split(",")})
    except ValueError:
        sys.exit(f"ERROR: --stages must be stage numbers 1-5 separated by commas, got {a.stages!r}")
    if not stages or not all(1 <= s <= 5 for s in stages):
        sys.exit(f"ERROR: --stages must be stage numbers 1-5, got {a.stages!r}")
    if a.steps < 100:
        sys.exit(f"ERROR: --steps must be >= 100, got {a.steps}")
    for f in ("in.cycle", "materials.in", "specimen/dense.data"):
        if not (a.cycle / f).is_file():
            sys.exit(f"ERROR: {a.cycle / f} missing (--cycle needs a finished default-cycle folder)")
    if not a.bin.is_file():
        sys.exit(f"ERROR: no liggghts binary {a.bin} (bash scripts/setup.sh)")
    if a.compare_bin is not None:
        for other in a.compare_bin:
            if not other.is_file():
                sys.exit(f"ERROR: no binary {other} (--compare-bin)")
        if a.repeats < 1:
            sys.exit(f"ERROR: --repeats must be >= 1, got {a.repeats}")
        if not (a.cycle / "log.lammps").is_file():
            sys.exit(f"ERROR: {a.cycle / 'log.lammps'} missing (--compare-bin weights the stages by its steps)")
        a.work.mkdir(parents=True, exist_ok=True)
        compare(a.cycle.resolve(), stages, a, a.compare_bin)
        return
    use_perf = shutil.which("perf") is not None and not a.no_perf
    if not use_perf and not a.no_perf:
        print("perf not found: LIGGGHTS' timing breakdown only", flush=True)
    a.work.mkdir(parents=True, exist_ok=True)
    rows = []
    for s in stages:
        print(f"stage {s} ({STAGE_NAMES[s]}): {a.steps} steps on {a.np} rank(s) ...", flush=True)
        rows.append(profile_stage(a.cycle.resolve(), s, a.steps, a.np, a.work, a.bin.resolve(), use_perf))
    header = ["stage", "ms/step", "Pair %", "Comm %", "Other %", "Neigh %"]
    body = [[f"{r['stage']} {r['name']}", f"{r['ms_per_step']:.3g}", r.get("pair_pct"), r.get("comm_pct"),
             r.get("other_pct"), r.get("neigh_pct")] for r in rows]
    print(table(f"LIGGGHTS timing breakdown, {a.steps} steps per stage, {a.np} rank(s)", header, body))
    if use_perf:
        names = [g for g, _ in GROUPS] + ["other"]
        body = [[g] + [f"{r['groups_pct'].get(g, 0.0):.1f}" for r in rows] for g in names]
        print(table("perf self time by group, % of all samples (both ranks; MPI waiting included)",
                    ["group"] + [f"{r['stage']} {r['name']}" for r in rows], body))
        for r in rows:
            print(f"stage {r['stage']} top functions: " + "; ".join(f"{p:.1f}% {s.split(' ', 1)[1][:70]}" for p, s in r["top"]))
    RESULTS.mkdir(exist_ok=True)
    doc = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
           "machine": platform.processor() or platform.machine(), "cycle": str(a.cycle), "steps": a.steps,
           "np": a.np, "perf": use_perf, "stages": rows}
    (RESULTS / "profile.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(f"written {RESULTS / 'profile.json'}")


if __name__ == "__main__":
    main()
