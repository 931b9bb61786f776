#!/usr/bin/env python3
"""Speed benchmark of liggghts-sinter: the four goals of the speed issue, measured side by side in
one invocation (every timing a median of --repeats runs, interleaved, so that ratios hold on a
noisy shared machine), printed as tables with each goal beside the measured value and written to
bench/results/latest.json.

    python3 bench/run.py [--quick] [--np 2] [--cycle RUN [--cycle-ref RUN] [--cycle-half RUN] [--cycle-1rank RUN]]
                         [--run-cycle] [--main-bin /work/stable/bin/liggghts]

  1. law cost per particle-step on the pressed full specimen (4952 particles, Table 1), in the
     compaction, sintering and bond states, against stock `model hertz tangential history`
     (goal <= 1.25x in every state); with --main-bin also main's binary (the previous law code).
  2. the full default cycle: --run-cycle runs it now (np ranks), --cycle RUN reads a finished run
     (wall time, per-stage loop times, steps, final rho_rel); --cycle-ref RUN (another path) and
     --cycle-half RUN (the target rate halved: a 2x tighter tolerance) give the convergence checks.
  3. MPI: 1 vs 2 ranks in the sintering state on the full and on a 2x2x1 replicated specimen
     (19 808 particles), with the atom imbalance max/mean (goal >= 1.7x); with --cycle-1rank RUN
     also the whole default cycle, its 1-rank run against --cycle's.
  4. size: 1, 4, 20 replicas of the full specimen (4952, 19 808, 99 040 particles) on np ranks:
     cost per particle-step against the smallest (goal <= 1.2x), memory per particle (peak RSS).
The specimen (generate --scale 1 --seed 1, then bench/in.press) is built once into --work.
The two packers of the dense specimen side by side: bench/packing.py.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent
RESULTS = BENCH / "results"
STATES = ("compaction", "sintering", "bond")
GOALS = {"law_cost": 1.25, "cycle_wall_s": 180.0, "halving_drho": 0.002, "ref_drho": 0.002,
         "mpi_speedup": 1.7, "size_ratio": 1.2}


def env() -> dict:
    e = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
             OMPI_MCA_rmaps_base_oversubscribe="1")
    e["PYTHONPATH"] = str(REPO / "postproc" / "src") + os.pathsep + e.get("PYTHONPATH", "")
    return e


def command(binary: Path, nprocs: int) -> list[str]:
    return [str(binary)] if nprocs == 1 else ["mpirun", "-np", str(nprocs), str(binary)]


def run_measured(cmd: list[str], cwd: Path) -> tuple[str, float, int]:
    """Runs cmd in a fresh child process that reports the peak RSS of its children [kB]
    (the largest rank's), returns (stdout, wall seconds, peak RSS kB)."""
    probe = ("import resource, subprocess, sys; p = subprocess.run(sys.argv[1:]); "
             "print('PEAK_RSS_KB', resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss); sys.exit(p.returncode)")
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", probe, *cmd], cwd=cwd, env=env(), capture_output=True, text=True,
                       errors="replace")
    wall = time.perf_counter() - t0
    errors = [line for line in p.stdout.splitlines() if line.startswith("ERROR")]
    if p.returncode != 0 or errors:
        sys.exit(f"ERROR: benchmark run failed ({' '.join(cmd[-12:])}): {errors or p.stdout[-2000:] + p.stderr[-1000:]}")
    rss = int(re.search(r"PEAK_RSS_KB (\d+)", p.stdout).group(1))
    return p.stdout, wall, rss


LOOP = re.compile(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def loops(stdout: str) -> list[dict]:
    """Every run's loop time, steps, atoms, the timing breakdown and the atom balance."""
    out = []
    for m in LOOP.finditer(stdout):
        block = stdout[m.end():m.end() + 3000]
        row = {"seconds": float(m.group(1)), "procs": int(m.group(2)), "steps": int(m.group(3)),
               "atoms": int(m.group(4))}
        for part in ("Pair", "Neigh", "Comm", "Outpt", "Other"):
            b = re.search(part + r"\s+time \(%\) = \S+ \((\S+)\)", block)
            if b:
                row[part.lower() + "_pct"] = float(b.group(1))
        n = re.search(r"Nlocal:\s+(\S+) ave (\S+) max (\S+) min", block)
        if n:
            row["imbalance"] = float(n.group(2)) / float(n.group(1))
        b = re.search(r"Neighbor list builds = (\d+)", block)
        if b:
            row["neighbor_builds"] = int(b.group(1))
        out.append(row)
    return out


MATERIAL_TABLE = REPO / "examples" / "materials" / "nial_al2o3.toml"


def generate_full_specimen(spec: Path, binary: Path, nprocs: int, *extra: str) -> None:
    """liggghts-sinter generate of the Table 1 specimen (scale 1, seed 1) into spec; extra arguments
    pass through (the cycle's: --mass-scale 1e10 --dense)."""
    p = subprocess.run([sys.executable, "-m", "liggghts_sinter", "generate", "--out", str(spec), "--scale", "1",
                        "--seed", "1", "--materials", str(MATERIAL_TABLE), "--liggghts", str(binary), "--np", str(nprocs),
                        *extra], env=env(), capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"ERROR: specimen generation failed: {p.stdout[-1500:]}{p.stderr[-500:]}")


def prepare(work: Path, binary: Path, nprocs: int) -> tuple[Path, Path]:
    """The material include and the pressed full specimen, built once into work."""
    work.mkdir(parents=True, exist_ok=True)
    matfile = work / "materials.in"
    subprocess.run([sys.executable, "-m", "liggghts_sinter", "materials", str(MATERIAL_TABLE), "--out", str(matfile)],
                   check=True, env=env(), capture_output=True)
    pressed = work / "pressed.data"
    if pressed.exists():
        return matfile, pressed
    spec = work / "specimen"
    if not (spec / "dense.data").exists():
        print("building the full specimen (generate --scale 1 --seed 1) ...", flush=True)
        generate_full_specimen(spec, binary, nprocs)
    print("pressing it to 30 MPa (bench/in.press) ...", flush=True)
    run_measured(command(binary, nprocs) + ["-in", str(BENCH / "in.press"), "-var", "data", str(spec / "dense.data"),
                                            "-var", "matfile", str(matfile), "-var", "out", str(pressed),
                                            "-echo", "none", "-log", "none"], work)
    return matfile, pressed


def replicate(data: Path, counts: tuple[int, int, int]) -> Path:
    """The periodic specimen data file repeated nx x ny x nz times (LIGGGHTS' replicate needs
    one rank); ids renumbered copy by copy, velocities copied."""
    if counts == (1, 1, 1):
        return data
    out = data.with_name(f"{data.stem}_{'x'.join(map(str, counts))}.data")
    if out.exists():
        return out
    lines = data.read_text().splitlines()
    natoms = int(next(l.split()[0] for l in lines if l.endswith(" atoms")))
    lo, length = [], []
    for axis in "xyz":
        a, b = next(l.split()[:2] for l in lines if l.endswith(f"{axis}lo {axis}hi"))
        lo.append(float(a)); length.append(float(b) - float(a))
    atoms_at = lines.index("Atoms") + 2
    vel_at = lines.index("Velocities") + 2
    atoms, vels = lines[atoms_at:atoms_at + natoms], lines[vel_at:vel_at + natoms]
    maxid = max(int(l.split()[0]) for l in atoms)
    head = []
    for l in lines[:atoms_at - 2]:
        m = re.match(r"(\S+) (\S+) ([xyz])lo \3hi", l)
        if l.endswith(" atoms"):
            l = f"{natoms * counts[0] * counts[1] * counts[2]} atoms"
        elif m:
            k = "xyz".index(m.group(3))
            l = f"{lo[k]!r} {lo[k] + counts[k] * length[k]!r} {m.group(3)}lo {m.group(3)}hi"
        head.append(l)
    new_atoms, new_vels = [], []
    copy = 0
    for i in range(counts[0]):
        for j in range(counts[1]):
            for k in range(counts[2]):
                shift = (i * length[0], j * length[1], k * length[2])
                for l in atoms:   # id type diameter density x y z ix iy iz
                    f = l.split()
                    f[0] = str(int(f[0]) + copy * maxid)
                    for d in range(3):
                        f[4 + d] = repr(float(f[4 + d]) + shift[d])
                    new_atoms.append(" ".join(f))
                for l in vels:
                    f = l.split()
                    f[0] = str(int(f[0]) + copy * maxid)
                    new_vels.append(" ".join(f))
                copy += 1
    out.write_text("\n".join(head + ["Atoms", ""] + new_atoms + ["", "Velocities", ""] + new_vels) + "\n")
    return out


def cost_run(binary: Path, nprocs: int, work: Path, pressed: Path, matfile: Path, model: str, state: str, n: int,
             warm: int, rep: tuple[int, int, int] = (1, 1, 1)) -> dict:
    """The measured (second) run of bench/in.contact_cost: seconds, per particle-step, peak RSS."""
    pressed = replicate(pressed, rep)
    cmd = command(binary, nprocs) + ["-in", str(BENCH / "in.contact_cost"), "-var", "data", str(pressed),
                                     "-var", "matfile", str(matfile), "-var", "model", model, "-var", "state", state,
                                     "-var", "n", str(n), "-var", "warm", str(warm),
                                     "-echo", "none", "-log", "none"]
    stdout, wall, rss = run_measured(cmd, work)
    measured = loops(stdout)[1]          # [0] the warm-up, [2] the census of the state reached
    per = 1e6 / (measured["steps"] * measured["atoms"])
    measured["us_per_particle_step"] = per * measured["seconds"]
    measured["pair_us_per_particle_step"] = per * measured["seconds"] * measured.get("pair_pct", 0.0) / 100
    measured["peak_rss_kb"] = rss
    census = re.search(r"contacts (\S+) sintering (\S+) bonds (\S+)", stdout)
    if census:
        measured.update(contacts=float(census.group(1)), sintering=float(census.group(2)), bonds=float(census.group(3)))
        # per contact-step: the states differ in their contacts (sintered necks pull neighbours within
        # the bond range), the law's cost is per contact; the count is the one at the end of the run
        measured["pair_ns_per_contact_step"] = (1e9 * measured["seconds"] * measured.get("pair_pct", 0.0) / 100 /
                                                (measured["steps"] * max(measured["contacts"], 1.0)))
    return measured


def median_runs(runs: list[dict]) -> dict:
    keys = [k for k in runs[0] if isinstance(runs[0][k], (int, float))]
    med = {k: statistics.median(r[k] for r in runs) for k in keys}
    med["repeats"] = len(runs)
    return med


def interleaved(cases: dict, repeats: int) -> dict:
    """cases: name -> zero-argument function returning one measured dict; repeated round-robin."""
    samples = {name: [] for name in cases}
    for _ in range(repeats):
        for name, fn in cases.items():
            samples[name].append(fn())
    return {name: median_runs(s) for name, s in samples.items()}


def verdict(value: float | None, goal: float, at_most: bool = True) -> str:
    if value is None or value != value:
        return "not measured"
    return "met" if (value <= goal if at_most else value >= goal) else "NOT met"


def table(title: str, header: list[str], rows: list[list]) -> str:
    cells = [header] + [[f"{c:.3g}" if isinstance(c, float) else str(c) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = [title, "| " + " | ".join(h.ljust(w) for h, w in zip(header, widths)) + " |",
             "|" + "|".join("-" * (w + 2) for w in widths) + "|"]
    lines += ["| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |" for r in cells[1:]]
    return "\n".join(lines)


# --- goal 2: the cycle ----------------------------------------------------------------------

STAGES = {1: "loading", 2: "heating", 3: "hold", 4: "cooling", 5: "unloading"}


def stage_loops(log: str) -> dict:
    """Steps and loop seconds per stage of a cycle log: each run's loop time goes to the stage of
    the thermo row before it (a stage runs as one run, or in chunks with time_scale_adapt)."""
    stages, stage_col, stage, procs = {}, None, None, None
    for line in log.splitlines():
        words = line.split()
        if words[:1] == ["Step"]:
            stage_col = words.index("stage") if "stage" in words else None
        elif stage_col is not None and words and words[0].isdigit() and len(words) > stage_col:
            try:
                stage = int(float(words[stage_col]))
            except ValueError:    # not a thermo row ("4952 atoms")
                pass
        m = LOOP.match(line)
        if m and stage in STAGES and int(m.group(3)) > 0:
            st = stages.setdefault(STAGES[stage], {"steps": 0, "seconds": 0.0, "runs": 0})
            st["steps"] += int(m.group(3))
            st["seconds"] += float(m.group(1))
            st["runs"] += 1
            procs = int(m.group(2))
    return {"stages": stages, "procs": procs}


def cycle_summary(run: Path) -> dict:
    """Loop times per stage, steps, final rho_rel and wall time of a finished cycle folder."""
    log = (run / "log.lammps").read_text(errors="replace")
    per_stage = stage_loops(log)
    finished = re.findall(r"cycle finished: rho_rel (\S+)", log)
    if len(per_stage["stages"]) < 5 or not finished:
        sys.exit(f"ERROR: {run}/log.lammps is not a finished cycle (runs of 5 stages and 'cycle finished')")
    stages = per_stage["stages"]
    wall = run / "wall_seconds.txt"
    return {"run": str(run), "stages": stages,
            "steps": sum(st["steps"] for st in stages.values()), "loop_seconds": sum(st["seconds"] for st in stages.values()),
            "procs": per_stage["procs"], "rho_rel_final": float(finished[-1]),
            "wall_seconds": float(wall.read_text()) if wall.exists() else None}


def cycle_specimen(work: Path, binary: Path, nprocs: int, given: Path | None) -> Path:
    """The default cycle's specimen, as run-example.sh makes it: generate --scale 1 --seed 1 --dense
    (the paper's densely packed start, A32), built once into work (or a given specimen folder)."""
    spec = given if given else work / "specimen_dense"
    if (spec / "dense.data").is_file():
        return spec / "dense.data"
    if given:
        sys.exit(f"ERROR: --cycle-specimen {given}: no dense.data (a folder of liggghts-sinter generate)")
    print("building the default cycle's specimen (generate --scale 1 --seed 1 --dense, ~20 s) ...", flush=True)
    generate_full_specimen(spec, binary, nprocs, "--mass-scale", "1e10", "--dense")
    return spec / "dense.data"


def run_cycle(binary: Path, nprocs: int, work: Path, matfile: Path, extra: list[str], spec: Path) -> Path:
    """The default cycle into WORK/cycle, laid out as run-example.sh's folder (its in.cycle,
    materials.in and specimen/ beside the outputs; bench/profile_cycle.py reads them)."""
    out = work / "cycle"
    if out.exists():
        shutil.rmtree(out)           # in.cycle appends to its log and dumps
    out.mkdir(parents=True)
    shutil.copy(REPO / "examples" / "hot_press" / "in.cycle", out / "in.cycle")
    shutil.copy(matfile, out / "materials.in")
    (out / "specimen").symlink_to(spec.parent.resolve())
    cmd = command(binary, nprocs) + ["-in", str(out / "in.cycle"), "-var", "specimen", str(out / "specimen" / "dense.data"),
                                     "-var", "out", str(out), "-var", "matfile", str(out / "materials.in"),
                                     "-echo", "none", "-log", "none"] + extra
    print(f"running the default cycle on {nprocs} ranks ...", flush=True)
    _, wall, _ = run_measured(cmd, work)
    (out / "wall_seconds.txt").write_text(f"{wall:.1f}\n")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="300 measured steps instead of 1000 (10^5 specimen: 50)")
    ap.add_argument("--np", type=int, default=2, help="MPI ranks of goals 1, 2, 4 (default 2)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--bin", type=Path, default=REPO / "build" / "bin" / "liggghts")
    ap.add_argument("--main-bin", type=Path, help="a second binary (e.g. main's) measured beside ours in goal 1")
    ap.add_argument("--work", type=Path, default=REPO / "build" / "bench")
    ap.add_argument("--run-cycle", action="store_true", help="run the full default cycle now (goal 2)")
    ap.add_argument("--cycle-vars", default="", help="extra -var pairs for --run-cycle, e.g. '-var time_scale 2000'")
    ap.add_argument("--cycle-specimen", type=Path, help="the specimen folder for --run-cycle (default: generated "
                    "once into WORK/specimen_dense with --dense, as run-example.sh)")
    ap.add_argument("--cycle", type=Path, help="a finished default-cycle folder to report (goal 2)")
    ap.add_argument("--cycle-ref", type=Path, help="the same cycle on another path, e.g. the fixed scales (final rho_rel within 0.002)")
    ap.add_argument("--cycle-half", type=Path, help="the same cycle with the adaptive target rate halved (final rho_rel within 0.002)")
    ap.add_argument("--cycle-1rank", type=Path, help="the same cycle on 1 rank (goal 3 on the full cycle: "
                    "its loop time against --cycle's)")
    a = ap.parse_args()
    if not a.bin.exists():
        sys.exit(f"ERROR: no LIGGGHTS binary at {a.bin} (build with scripts/setup.sh, or --bin)")
    n, warm = (300, 100) if a.quick else (1000, 300)
    matfile, pressed = prepare(a.work, a.bin, a.np)
    res = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="minutes"),
           "machine": f"{platform.node()} {platform.processor() or platform.machine()}, {os.cpu_count()} cores",
           "cpu": next((l.split(":", 1)[1].strip() for l in Path("/proc/cpuinfo").read_text().splitlines()
                        if l.startswith("model name")), "?"),
           "quick": a.quick, "np": a.np, "repeats": a.repeats, "steps": n, "goals": GOALS,
           "load_average_start": os.getloadavg()[0]}
    out = []

    # 1. law cost per state against stock Hertz
    print("goal 1: law cost ...", flush=True)
    cases = {"hertz": lambda: cost_run(a.bin, a.np, a.work, pressed, matfile, "hertz", "compaction", n, warm)}
    for s in STATES:
        cases[f"sinter {s}"] = lambda s=s: cost_run(a.bin, a.np, a.work, pressed, matfile, "sinter", s, n, warm)
    if a.main_bin:
        for s in STATES:
            cases[f"main {s}"] = lambda s=s: cost_run(a.main_bin, a.np, a.work, pressed, matfile, "sinter", s, n, warm)
    g1 = interleaved(cases, a.repeats)
    h, hp = g1["hertz"]["us_per_particle_step"], g1["hertz"]["pair_us_per_particle_step"]
    hc = g1["hertz"].get("pair_ns_per_contact_step")
    rows = []
    for name, m in g1.items():
        ratio, pair_ratio = m["us_per_particle_step"] / h, m["pair_us_per_particle_step"] / hp
        contact_ratio = m["pair_ns_per_contact_step"] / hc if hc and "pair_ns_per_contact_step" in m else float("nan")
        goal = f"<= {GOALS['law_cost']}" if name.startswith("sinter") else ""
        rows.append([name, m["pair_us_per_particle_step"], pair_ratio, goal,
                     verdict(pair_ratio, GOALS["law_cost"]) if goal else "",
                     m.get("pair_ns_per_contact_step", ""), contact_ratio,
                     verdict(contact_ratio, GOALS["law_cost"]) if goal else "", m["us_per_particle_step"], ratio,
                     m.get("neighbor_builds", ""), m.get("contacts", ""), m.get("bonds", "")])
        m["ratio_to_hertz"], m["pair_ratio_to_hertz"], m["contact_ratio_to_hertz"] = ratio, pair_ratio, contact_ratio
    res["law_cost"] = g1
    out.append(table(f"1. Law cost, {g1['hertz']['atoms']:.0f} particles, {n} steps, {a.np} ranks "
                     f"(median of {a.repeats}); per contact-step with the contacts at the end of the run",
                     ["case", "pair us/particle-step", "x hertz", "goal", "", "pair ns/contact-step", "x hertz", "",
                      "loop us/particle-step", "x hertz", "neighbour builds", "contacts", "bonds"], rows))

    # 2. the full cycle
    cyc = None
    if a.run_cycle:
        a.cycle = run_cycle(a.bin, a.np, a.work, matfile, a.cycle_vars.split(),
                            cycle_specimen(a.work, a.bin, a.np, a.cycle_specimen))
    if a.cycle:
        cyc = cycle_summary(a.cycle)
        for key, other in (("ref", a.cycle_ref), ("half", a.cycle_half)):
            if other:
                o = cycle_summary(other)
                cyc[f"{key}_rho_rel_final"] = o["rho_rel_final"]
                cyc[f"{key}_drho"] = abs(o["rho_rel_final"] - cyc["rho_rel_final"])
    res["cycle"] = cyc
    if cyc:
        wall = cyc["wall_seconds"] or cyc["loop_seconds"]
        rows = [[f"wall time ({cyc['procs']} ranks{'' if cyc['wall_seconds'] else ', loop time only'})", wall,
                 f"<= {GOALS['cycle_wall_s']:.0f} s", verdict(wall, GOALS["cycle_wall_s"])]]
        rows += [[f"  stage {k}: {st['steps']} steps", st["seconds"], "", ""] for k, st in cyc["stages"].items()]
        rows.append(["steps", cyc["steps"], "", ""])
        rows.append(["final rho_rel", f"{cyc['rho_rel_final']:.5f}", "", ""])
        rows.append(["|d rho| to the halved target rate", cyc.get("half_drho"), f"< {GOALS['halving_drho']}",
                     verdict(cyc.get("half_drho"), GOALS["halving_drho"])])
        rows.append(["|d rho| to the reference path", cyc.get("ref_drho"), f"< {GOALS['ref_drho']}",
                     verdict(cyc.get("ref_drho"), GOALS["ref_drho"])])
        out.append(table(f"2. Full default cycle ({cyc['run']})", ["", "measured", "goal", ""], rows))
    else:
        out.append("2. Full default cycle: not measured (give --run-cycle, or --cycle RUN of a finished run)")

    # 3. MPI 1 vs 2 ranks: the full cycle (two finished runs), then the sintering state
    if cyc and a.cycle_1rank:
        one = cycle_summary(a.cycle_1rank)
        if one["procs"] != 1 or cyc["procs"] < 2:
            sys.exit(f"ERROR: --cycle-1rank {a.cycle_1rank} ran on {one['procs']} rank(s) and --cycle on {cyc['procs']}: "
                     "give a 1-rank run and a run on more ranks")
        speedup = one["loop_seconds"] / cyc["loop_seconds"]
        cyc["one_rank"] = {**one, "speedup": speedup}
        rows = [[f"whole cycle ({one['steps']} / {cyc['steps']} steps)", one["loop_seconds"], cyc["loop_seconds"],
                 speedup, f">= {GOALS['mpi_speedup']}", verdict(speedup, GOALS["mpi_speedup"], at_most=False)]]
        for k, st in cyc["stages"].items():
            o = one["stages"].get(k)
            if o:
                rows.append([f"  {k}", o["seconds"], st["seconds"], o["seconds"] / st["seconds"], "", ""])
        out.append(table(f"3. MPI, the full default cycle (loop seconds; {a.cycle_1rank} against {a.cycle}; the "
                         "adaptive scale makes the step counts differ a little)",
                         ["", "1 rank s", f"{cyc['procs']} ranks s", "speed-up", "goal", ""], rows))
    print("goal 3: 1 vs 2 ranks ...", flush=True)
    specimens = {"full": (1, 1, 1), "x4": (2, 2, 1)}
    cases = {}
    for name, rep in specimens.items():
        for p in (1, 2):
            cases[f"{name} {p}"] = lambda rep=rep, p=p: cost_run(a.bin, p, a.work, pressed, matfile, "sinter",
                                                                 "sintering", n if rep == (1, 1, 1) else n // 4, warm // 2, rep)
    g3 = interleaved(cases, a.repeats)
    rows = []
    res["mpi"] = {}
    for name in specimens:
        one, two = g3[f"{name} 1"], g3[f"{name} 2"]
        speedup = one["us_per_particle_step"] / two["us_per_particle_step"]
        res["mpi"][name] = {"1": one, "2": two, "speedup": speedup}
        rows.append([f"{two['atoms']:.0f} particles", one["seconds"], two["seconds"], speedup,
                     f">= {GOALS['mpi_speedup']}", verdict(speedup, GOALS["mpi_speedup"], at_most=False),
                     two.get("imbalance", ""), two.get("comm_pct", "")])
    out.append(table("3. MPI, sintering state (loop seconds, median)",
                     ["specimen", "1 rank s", "2 ranks s", "speed-up", "goal", "", "atoms max/mean", "comm %"], rows))

    # 4. size
    print("goal 4: size ...", flush=True)
    reps = {"x1": (1, 1, 1), "x4": (2, 2, 1), "x20": (5, 2, 2)}
    steps = {"x1": n, "x4": n // 4, "x20": max(n // 10, 50)}
    cases = {k: (lambda k=k: cost_run(a.bin, a.np, a.work, pressed, matfile, "sinter", "sintering", steps[k],
                                      warm // 3, reps[k])) for k in reps}
    g4 = interleaved(cases, a.repeats)
    small = g4["x1"]
    rows = []
    for k, m in g4.items():
        ratio = m["us_per_particle_step"] / small["us_per_particle_step"]
        # peak RSS of the largest rank x ranks / particles; the increment over the smallest specimen
        # is the memory a particle adds (the binary and MPI buffers excluded)
        per_particle = m["peak_rss_kb"] * a.np / m["atoms"]
        marginal = ((m["peak_rss_kb"] - small["peak_rss_kb"]) * a.np / (m["atoms"] - small["atoms"])
                    if m["atoms"] > small["atoms"] else None)
        m.update(ratio_to_smallest=ratio, rss_kb_per_particle=per_particle, marginal_kb_per_particle=marginal)
        rows.append([f"{m['atoms']:.0f}", m["us_per_particle_step"], ratio, f"<= {GOALS['size_ratio']}",
                     verdict(ratio, GOALS["size_ratio"]), m["peak_rss_kb"] / 1024, per_particle,
                     marginal if marginal is not None else ""])
    res["size"] = g4
    out.append(table(f"4. Size, sintering state, {a.np} ranks (median)",
                     ["particles", "us/particle-step", "x smallest", "goal", "", "peak RSS/rank MB",
                      "kB/particle", "kB/particle added"], rows))

    res["load_average_end"] = os.getloadavg()[0]
    out.append(f"machine load (1-min average) at start {res['load_average_start']:.1f}, at end "
               f"{res['load_average_end']:.1f} on {os.cpu_count()} cores: above the core count, the timings "
               "(goal 3 most) include waiting for other processes")
    print("\n" + "\n\n".join(out))
    RESULTS.mkdir(exist_ok=True)
    path = RESULTS / ("latest_quick.json" if a.quick else "latest.json")
    path.write_text(json.dumps(res, indent=1, default=str) + "\n")
    print(f"\nresults: {path}  ({res['date']}, {res['cpu']}, {os.cpu_count()} cores)")


if __name__ == "__main__":
    main()
