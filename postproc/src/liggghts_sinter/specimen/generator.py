"""The generator run (Nosewicz et al., Materials 2019, Sec. 3.1): sizes and loose packing as a data
file (:func:`make_loose`), then LIGGGHTS (the package's ``lammps/in.generate``) contracts the
periodic box isotropically to the target packing fraction and relaxes it, and the dense specimen
is checked (:func:`liggghts_sinter.specimen.packing.analyse_specimen`). :func:`generate` runs the
whole procedure (CLI: ``liggghts-sinter generate``). The material table and the LIGGGHTS binary
are passed in (no path of the repository is assumed). ``packer="force-biased"`` makes the jammed
specimen without LIGGGHTS instead (:mod:`.force_biased`).
"""
from __future__ import annotations

import functools
import json
import math
import os
import shutil
import subprocess
import time
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from .. import materials as material_tables
from ..readers import read_data_box
from ..readers.sizes import SIZES_COLUMNS
from .data_file import write_data
from . import box_safety
from .dilution import dilute_specimen
from .force_biased import write_packed_specimen
from .packing import CONTACT_GAP, FABRIC_MIN, analyse_specimen, loose_packing
from .sizes import format_statistics, generate_sizes, size_statistics, table1_phases, with_material_constants

__all__ = ["PACKERS", "DENSE_PACKER", "GENERATE_SCRIPT", "DAMPING_STEPS", "VTOL", "JAM_DPHI", "JAM_PRESSURE", "DENSE_PHI_START", "DENSE_PHI_MAX", "DILUTE_TOLERANCE", "rayleigh_time", "time_step", "make_loose",
           "liggghts_binary", "run_generate", "generate"]

#: the LIGGGHTS input of the compaction, package data of liggghts_sinter
GENERATE_SCRIPT = resources.files("liggghts_sinter") / "lammps" / "in.generate"
DAMPING_STEPS = 200     # m(mean diameter) / gamma in time steps (fix viscous), see in.generate
VTOL = 1e-4             # relaxation: r.m.s. velocity [m/s] at mass_scale 1 (/ sqrt(mass_scale))
# the dense specimen (A32)
JAM_DPHI = 0.005        # step of the packing fraction while densifying to the jam
JAM_PRESSURE = 1e6      # settled virial pressure [Pa] that counts as jammed (1/30 of the cycle's 30 MPa)
DENSE_PHI_START = 0.64  # first contraction: random close packing of equal spheres, below any mixture's jam
DENSE_PHI_MAX = 0.74    # densest it may get (the box is designed for it): above polydisperse jamming
DILUTE_TOLERANCE = 0.005  # a diluted specimen's packing fraction is this close to the target (one particle ~1e-3)
#: how the dense specimen is made: LIGGGHTS' contraction (in.generate) or force_biased_packing
PACKERS = ("liggghts", "force-biased")
DENSE_PACKER = "force-biased"   # the CLI's packer of the dense specimen (A77): seconds, and nearer the paper's start


def _dilute(out, res, checks, phi_target, seed, scale_made, ncell, gap):
    """Dilute the jammed specimen in out to phi_target (A69); (its checks, on target)."""
    res["dilution"] = dilute_specimen(out, phi_target, seed)
    res["dilution"].update(coordination_jammed=checks["coordination"], scale_made=scale_made)
    checks = analyse_specimen(out / "dense.dump", read_data_box(out / "dense.data"), ncell=ncell, gap=gap)
    res.update(checks, phi=phi_target)
    return checks, abs(checks["packing_fraction"] - phi_target) <= DILUTE_TOLERANCE


def _finite(x):
    """``x`` with every NaN or infinite float replaced by None (JSON has no NaN)."""
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def rayleigh_time(diameter: float, density: float, E: float, nu: float) -> float:
    """Rayleigh wave time pi r sqrt(rho/G) / (0.1631 nu + 0.8766) of a sphere [s]."""
    G = E / (2 * (1 + nu))
    return math.pi * diameter / 2 * math.sqrt(density / G) / (0.1631 * nu + 0.8766)


def time_step(df: pd.DataFrame, phases, mass_scale: float = 1.0, fraction: float = 0.15) -> float:
    """``fraction`` of the smallest Rayleigh time over the particles of df (per phase's smallest);
    ``phases`` with their material constants (:func:`~liggghts_sinter.specimen.with_material_constants`)."""
    by_type = {p["type"]: p for p in phases}
    return fraction * min(rayleigh_time(g.diameter_um.min() * 1e-6, by_type[t]["density"] * mass_scale,
                                        by_type[t]["E"], by_type[t]["nu"]) for t, g in df.groupby("type"))


def make_loose(out_dir, phases, scale: float = 1.0, seed: int = 1, phi_loose: float = 0.3,
               mass_scale: float = 1.0, phi: float = 0.60, ntypes: int = 3,
               rho_max: float = box_safety.RHO_MAX) -> dict:
    """Sizes + loose packing: writes out_dir/loose.data (``ntypes`` atom types: those of the
    material table) and out_dir/sizes.csv (id, type, diameter_um). Returns dict(sizes, box,
    positions, dt, gamma, vtol, safety): the time step (0.15 x the smallest Rayleigh time), fix
    viscous coefficient (DAMPING_STEPS rule), relaxation tolerance for in.generate, and
    box_safety.report (box shape, caps). The specimen cannot outgrow its box pressed to
    ``rho_max`` (box_safety.safe_specimen; ValueError naming the smallest safe scale)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    alpha_max = max(p.get("expansion", 0.0) for p in phases)
    safe = box_safety.safe_specimen(lambda ph, s: generate_sizes(ph, scale=s, seed=seed), phases, scale, phi,
                                    rho_max, seed, expansion=box_safety.expansion_factor(alpha_max))
    sizes = safe["sizes"]
    d = sizes.diameter_um.to_numpy() * 1e-6
    rng = np.random.default_rng([seed, 1])          # placement: own stream, still seed-determined
    L, pos = loose_packing(d, phi_loose, rng, aspect=safe["check"]["aspect"])
    rho = {p["type"]: p["density"] for p in phases}
    write_data(out / "loose.data", [(0.0, float(v)) for v in np.broadcast_to(L, 3)], pos, d, sizes.type.to_numpy(),
               rho, ntypes=ntypes, mass_scale=mass_scale)
    sizes[SIZES_COLUMNS].to_csv(out / "sizes.csv", index=False)
    dt = time_step(sizes, phases, mass_scale)
    rho_mean = np.average([rho[t] for t in sizes.type], weights=d ** 3) * mass_scale
    gamma = rho_mean * np.pi / 6 * d.mean() ** 3 / (DAMPING_STEPS * dt)
    return dict(sizes=sizes, box=L, positions=pos, dt=dt, gamma=gamma, vtol=VTOL / math.sqrt(mass_scale),
                safety=box_safety.report(safe))


def liggghts_binary(liggghts=None) -> Path:
    """The LIGGGHTS executable: ``liggghts`` if given, else env LIGGGHTS_BIN, else ``liggghts`` on
    PATH; FileNotFoundError naming what was tried."""
    candidate = liggghts or os.environ.get("LIGGGHTS_BIN") or shutil.which("liggghts")
    if not candidate or not Path(candidate).is_file():
        raise FileNotFoundError(f"no LIGGGHTS binary ({candidate or 'liggghts not on PATH, LIGGGHTS_BIN unset'}): "
                                "give --liggghts PATH (e.g. build/bin/liggghts) or set LIGGGHTS_BIN")
    if not os.access(candidate, os.X_OK):
        raise FileNotFoundError(f"the LIGGGHTS binary {candidate} is not executable")
    return Path(candidate).resolve()         # absolute: the runs start in their own folders


def run_generate(out_dir, matfile, liggghts=None, phi: float = 0.60, nprocs: int = 1,
                 variables: dict | None = None, timeout: float | None = None):
    """Run the package's ``lammps/in.generate`` (:data:`GENERATE_SCRIPT`) on out_dir/loose.data with
    the material include file ``matfile`` (written by ``liggghts-sinter materials TABLE.toml``)
    and the binary :func:`liggghts_binary` (mpirun if nprocs > 1); writes
    out_dir/dense.{restart,data,dump} and out_dir/log.liggghts. ``variables``: further -var
    values (dt, gamma, vtol, ncompact, ...). Returns the subprocess result; RuntimeError if
    the run fails, FileNotFoundError for a missing binary or material file."""
    out = Path(out_dir).resolve()
    binary = liggghts_binary(liggghts)
    matfile = Path(matfile).resolve()
    if not matfile.is_file():
        raise FileNotFoundError(f"no material include {matfile} (liggghts-sinter materials TABLE.toml --out FILE.in)")
    v = {"data": out / "loose.data", "out": out / "dense", "phi": phi, "matfile": matfile}
    v.update(variables or {})
    with resources.as_file(GENERATE_SCRIPT) as script:
        cmd = [str(binary), "-in", str(script), "-log", str(out / "log.liggghts"), "-echo", "none"]
        for k, x in v.items():
            cmd += ["-var", k, str(x)]
        if nprocs > 1:
            cmd = [shutil.which("mpirun") or "mpirun", "-np", str(nprocs)] + cmd
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        proc = subprocess.run(cmd, cwd=out, env=env, capture_output=True, text=True, errors="replace",
                              timeout=timeout)
    text = proc.stdout + proc.stderr
    if proc.returncode != 0 or any(line.startswith("ERROR") for line in text.splitlines()):
        raise RuntimeError(f"LIGGGHTS failed (exit {proc.returncode}) in {out}:\n" + "\n".join(text.splitlines()[-20:]))
    return proc


# the overlapping pairs' own fabric ratio is printed from this many pairs on (over a few it is noise:
# 1 or 2 normals give 0 whatever their directions)
OVERLAP_FABRIC_MIN_PAIRS = 100


def _log_checks(log, checks, gap, ncell) -> None:
    """The isotropy and uniformity lines of the generator's output."""
    n = checks["overlaps"]
    overlapping = f"{n} overlapping pair{'' if n == 1 else 's'}" + (
        f", ratio {checks['fabric_ratio_overlaps']:.3f}" if n >= OVERLAP_FABRIC_MIN_PAIRS else "")
    log(f"isotropy: fabric ratio {checks['fabric_ratio']:.3f} over {checks['contacts']} contacts "
        f"(gap < {gap:g} (ri+rj); coordination {checks['coordination']:.2f}; {overlapping}), "
        f"required >= {FABRIC_MIN}: {checks['isotropic']}")
    log(f"uniformity ({ncell}^3 cells): Al2O3 fraction {checks['ceramic_fraction']:.4f}, cells "
        f"{checks['cell_fraction_min']:.3f} .. {checks['cell_fraction_max']:.3f}, std {checks['cell_fraction_std']:.4f} "
        f"(random mixture {checks['random_mixture_std']:.4f}; band +-{checks['band']:.3f}): {checks['uniform']}")


def generate(out_dir, materials, phases=None, scale: float = 1.0, seed: int = 1, phi_loose: float = 0.3,
             phi: float = 0.60, mass_scale: float = 1.0, compact: bool = True, nprocs: int = 1,
             ncell: int = 3, gap: float = CONTACT_GAP, variables: dict | None = None, log=None,
             liggghts=None, rho_max: float = box_safety.RHO_MAX, jam_pressure: float = 0.0,
             phi_start: float = DENSE_PHI_START, dilute: bool = False, packer: str = "liggghts") -> dict:
    """The procedure of Sec. 3.1 for the material table ``materials`` (a TOML file, e.g.
    examples/materials/nial_al2o3.toml): sizes and loose packing (:func:`make_loose`), then with
    ``compact`` the LIGGGHTS compaction (:func:`run_generate` with the table's include, written to
    out_dir/materials.in, and the binary ``liggghts``) and :func:`analyse_specimen`.
    ``phases``: default the Table 1 phases of the table (:func:`table1_phases`); given phases take
    their type numbers and constants from the table by name. The data file has the table's atom
    types. The box stays larger than its largest particles when pressed to ``rho_max`` (A25-A27).
    ``jam_pressure`` > 0: the dense specimen of Sec. 3.1 (A32): the contraction goes to ``phi_start``,
    then on in steps of JAM_DPHI until the frictionless packing jams (its settled virial pressure
    reaches ``jam_pressure``) or ``phi`` is reached; the jammed structure is dilated back by one
    step and relaxed stress-free. The box is designed for ``phi`` (the densest it may get).
    ``dilute``: a loose specimen at ``phi`` that holds together (A69): the dense specimen of
    DENSE_PHI_MAX / phi x the particles of ``scale``, in a box designed so that the diluted specimen
    is safe pressed to ``rho_max``, then particles removed at random down to ``phi``
    (:func:`~liggghts_sinter.specimen.dilution.dilute_specimen`; the jammed one stays as jammed.*).
    ``packer`` "force-biased": the jammed specimen (as with ``jam_pressure``) by
    :func:`~liggghts_sinter.specimen.force_biased.write_packed_specimen` from the loose packing,
    without LIGGGHTS (nor its relaxation: ``relaxed`` None); ``phi`` is the densest it may get.
    Writes out_dir/checks.json and returns its content (statistics, timings, checks, ``ok``, and
    ``periodic_images``: box shape and caps)."""
    out = Path(out_dir)
    if packer not in PACKERS:
        raise ValueError(f"packer {packer!r}: one of {', '.join(PACKERS)}")
    log = log or functools.partial(print, flush=True)     # flushed: the stages of a long packing show as they come
    force_biased = packer == "force-biased"
    table = material_tables.load(materials)
    phases = table1_phases(table) if phases is None else with_material_constants(phases, table)
    if compact and not force_biased:    # fail before the sizes and the packing are made
        liggghts = liggghts_binary(liggghts)
    t0 = time.perf_counter()
    phi_target, scale_made, phi_box, rho_box = phi, scale, phi, rho_max
    if dilute:
        if not compact:
            raise ValueError("dilute needs the compaction (a jammed specimen to dilute)")
        if not 0 < phi < phi_start:
            raise ValueError(f"dilute: phi {phi} must be in (0, phi_start = {phi_start})")
        # jammed at phi_jam <= DENSE_PHI_MAX in a box of volume V_made / phi_jam: after the dilution
        # its z length pressed to rho_max is L_z phi / rho_max, which the design check at
        # (DENSE_PHI_MAX, rho_max DENSE_PHI_MAX / phi) bounds from below
        scale_made, phi_box = scale * DENSE_PHI_MAX / phi, DENSE_PHI_MAX
        rho_box = rho_max * DENSE_PHI_MAX / phi if rho_max > 0 else rho_max
        jam_pressure = jam_pressure if jam_pressure > 0 else JAM_PRESSURE
        phi = DENSE_PHI_MAX
    if compact and force_biased and not 0 < phi_start < phi:
        raise ValueError(f"phi_start {phi_start} must be in (0, phi = {phi}): force-biased makes the jammed specimen")
    try:
        loose = make_loose(out, phases, scale_made, seed, phi_loose, mass_scale, phi_box, ntypes=table.ntypes, rho_max=rho_box)
    except ValueError as exc:
        if not dilute:
            raise
        raise ValueError(f"{exc} [dilute: the jammed specimen's scale and densest state, {DENSE_PHI_MAX}/phi = "
                         f"{DENSE_PHI_MAX / phi_target:.3g} x the given scale and rho_max]") from None
    stats = size_statistics(loose["sizes"], phases, scale_made)
    res = dict(scale=scale, seed=seed, phi_loose=phi_loose, phi=phi, mass_scale=mass_scale,
               particles=len(loose["sizes"]), dt=loose["dt"], gamma=loose["gamma"], vtol=loose["vtol"],
               statistics=json.loads(stats.to_json(orient="index")), time_loose_s=time.perf_counter() - t0,
               periodic_images=loose["safety"])
    log(f"{out / 'loose.data'}: {len(loose['sizes'])} particles, box "
        f"{' x '.join(f'{v * 1e6:.2f}' for v in np.broadcast_to(loose['box'], 3))} um, phi {phi_loose}")
    log(format_statistics(stats))
    log(box_safety.format_report(loose["safety"]))
    ok = True
    if compact and force_biased:
        material_tables.write_include(materials, out.resolve() / "materials.in")    # for the cycle, as the other route
        t1 = time.perf_counter()
        packed = write_packed_specimen(out, loose["sizes"], loose["box"], loose["positions"],
                                       {p["type"]: p["density"] for p in phases}, ntypes=table.ntypes,
                                       mass_scale=mass_scale, seed=seed, gap=gap,
                                       progress=lambda p: log(f"force-biased packing: stage {p['stage']}, "
                                                              f"{p['iterations']} pushes, packing fraction "
                                                              f"{p['phi_inner']:.4f} (outer {p['phi_outer']:.4f})"))
        res.update(time_pack_s=time.perf_counter() - t1, packer=packer, packing=packed, relaxed=None,
                   jammed_at=packed["packing_fraction"] if packed["jammed"] else None)
        checks = analyse_specimen(out / "dense.dump", read_data_box(out / "dense.data"), ncell=ncell, gap=gap)
        res.update(checks)
        res["atoms_lost"] = len(loose["sizes"]) - checks["atoms"]
        on_target = phi_start - 0.005 <= checks["packing_fraction"] <= phi + 0.005
        log(f"force-biased packing: {res['time_pack_s']:.1f} s, {packed['iterations']} pushes, "
            f"{'jammed' if packed['jammed'] else 'NOT jammed (' + packed['stopped'] + ')'} at packing fraction "
            f"{packed['packing_fraction']:.4f} (box designed for <= {phi}), largest overlap {packed['max_overlap']:.2g} "
            f"of the smaller radius (no overlaps: force-free without a LIGGGHTS relaxation)")
        if dilute:
            checks, on_target = _dilute(out, res, checks, phi_target, seed, scale_made, ncell, gap)
        ok = bool(packed["jammed"] and res["isotropic"] and res["uniform"] and res["atoms_lost"] == 0 and on_target)
        _log_checks(log, checks, gap, ncell)
    elif compact:
        t1 = time.perf_counter()
        matfile = out.resolve() / "materials.in"
        material_tables.write_include(materials, matfile)
        v = dict(dt=loose["dt"], gamma=loose["gamma"], vtol=loose["vtol"])
        phi_compact = phi
        if jam_pressure > 0:
            if not 0 < phi_start < phi:
                raise ValueError(f"phi_start {phi_start} must be in (0, phi = {phi})")
            phi_compact = phi_start
            v.update(pjam=jam_pressure, dphi=JAM_DPHI, nsteps_max=max(1, math.ceil((phi - phi_start) / JAM_DPHI - 1e-9)))
        v.update(variables or {})
        proc = run_generate(out, matfile, liggghts, phi_compact, nprocs, v)
        res["time_compact_s"] = time.perf_counter() - t1
        res["relaxed"] = "WARNING: not relaxed" not in proc.stdout
        checks = analyse_specimen(out / "dense.dump", read_data_box(out / "dense.data"), ncell=ncell, gap=gap)
        res.update(checks)
        res["atoms_lost"] = len(loose["sizes"]) - checks["atoms"]
        if dilute:
            checks, on_target = _dilute(out, res, checks, phi_target, seed, scale_made, ncell, gap)
        elif jam_pressure > 0:
            jam = [ln for ln in proc.stdout.splitlines() if ln.startswith("jammed:")]
            res["jammed_at"] = float(jam[-1].split()[3]) if jam else None
            res["jam_pressure"] = jam_pressure
            on_target = phi_start - 0.005 <= checks["packing_fraction"] <= phi + 0.005
        else:
            on_target = abs(checks["packing_fraction"] - phi) <= 0.02
        ok = (res["relaxed"] and res["isotropic"] and res["uniform"] and res["atoms_lost"] == 0 and on_target)
        if dilute:
            log(f"dilution (A69): jammed at {res['dilution']['jammed_phi']:.4f} (coordination "
                f"{res['dilution']['coordination_jammed']:.2f}), {res['dilution']['removed']} particles removed at random, "
                f"{res['dilution']['kept']} kept")
        log(f"compaction ({nprocs} rank(s)): {res['time_compact_s']:.1f} s, relaxed: {res['relaxed']}, "
            f"packing fraction {checks['packing_fraction']:.4f} (target {phi_target}), atoms lost {res['atoms_lost']}")
        _log_checks(log, checks, gap, ncell)
    res["ok"] = bool(ok)
    res["time_total_s"] = time.perf_counter() - t0
    (out / "checks.json").write_text(json.dumps(_finite(res), indent=1))    # strict JSON: NaN -> null
    return res
