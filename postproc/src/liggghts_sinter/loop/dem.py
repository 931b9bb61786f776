"""The DEM forward model: one LIGGGHTS run of ``lammps/in.schedule`` on a reduced specimen under a
:class:`~liggghts_sinter.loop.schedule.Schedule`, with the parameters as ``-var`` overrides of the
material include and the candidate effects as keywords of fix sinter/temperature / sinter/press.
Returns the curve (time_s, temperature_C, relative_density) with the quasi-static check in
``attrs``: ``max_ke_el`` (kinetic / elastic energy over the run after its first 5 %) and, with ``check_halving``, the
change of the final rho_rel when the time scale is halved (with ``adapt``: its bounds and rate; the cycle's check: < 0.005).
``adapt`` (A70): a dict of in.schedule's adaptive time scale, rate [1/s of simulated time] and optionally max,
max_cold, servo_band (None or rate 0: the fixed scales)."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import time
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from .. import materials as material_tables
from ..readers.log import read_thermo
from ..specimen.dilution import DILUTE_BELOW_PHI
from ..specimen.generator import generate, liggghts_binary
from .effects import resolve
from .params import TABLE_KEY, check_params, pair_constant, pair_diffusion, pair_keys
from .schedule import Schedule

__all__ = ["simulate_dem", "adapt_variables", "effect_keywords", "QUASI_STATIC_KE_EL", "HALVING_TOLERANCE"]

SCRIPT = resources.files("liggghts_sinter").joinpath("lammps/in.schedule")
QUASI_STATIC_KE_EL = 0.05      # largest kinetic / elastic energy of a quasi-static run (A19)
HALVING_TOLERANCE = 0.005      # halving the time scale may move the final rho_rel by less (A19)
# The servo as in the cycle: pressure scale P = the largest pressure, PI. Pressureless: no
# integral term (with a target of 0 it winds up on the thermal expansion and then dilates the
# specimen, measured: rho 0.60 -> 0.19) and P = 1 MPa: the P-servo lags a shrinking specimen by
# g P strain_rate / rate_max, a tensile stress against the sintering stress; with the cycle's 30 MPa
# it was 1-3.5 MPa at time scale 4000 (0.3 um alumina at 20 C/min ended at 0.71 instead of 0.90),
# with 1 MPa 0.1 MPa; 0.3 MPa rings (A55)
SERVO_PRESSURELESS_SCALE_MPA = 1.0
# ke_el is undefined while nothing is loaded: the quasi-static check skips this first share of the run
KE_EL_SKIP = 0.05
# the specimen's radii are at room temperature (its data file, fix sinter/temperature reference
# 20 degC); a schedule must start near it, or the first step expands every particle at once
START_MAX_C = 50.0
# in.schedule's scales as multiples of time_scale (its defaults, as in.cycle's): the cold pieces and
# the adaptive ceilings where contacts sinter / where none does (A70)
COLD_FACTOR, ADAPT_MAX_FACTOR, ADAPT_MAX_COLD_FACTOR = 10.0, 15.0, 100.0
GREEN_TOLERANCE = 0.01         # a given green_density must match an existing specimen's this well


def effect_keywords(effects: dict | None) -> dict:
    """The plugin keywords of the effects: {"temp": "...", "press": "..."} (SI, docs/styles/fix_sinter_temperature.md, fix_sinter_press.md)."""
    fx = resolve(effects)
    temp, press = [], []
    if "thermal_lag" in fx:
        temp.append(f"thermal_lag {fx['thermal_lag']['tau_s']:.17g}")
    if "grain_growth" in fx:
        g = fx["grain_growth"]
        k0 = 10.0 ** g["log10_k0"] * 1e-6 ** g["n"]          # um^n/s -> m^n/s
        temp.append(f"grain_growth {g['n']:.17g} {k0:.17g} {g['Q']:.17g} {g['G0_um'] * 1e-6:.17g} {g['m']:.17g}")
    if "die_friction" in fx:
        press.append(f"die_friction {fx['die_friction']['beta']:.17g}")
    return {"temp": " ".join(temp), "press": " ".join(press)}


def _specimen(specimen, material_toml, out: Path, params: dict, ranks: int, liggghts,
              mass_scale: float) -> tuple[Path, float]:
    """(dense.data, green density) of an existing specimen folder or one generated from kwargs
    (with the run's mass scale, as the cycle's specimens; diluted below DILUTE_BELOW_PHI)."""
    if isinstance(specimen, dict):
        kw = dict(specimen)
        kw.setdefault("mass_scale", mass_scale)
        if "green_density" in params:
            kw["phi"] = params["green_density"]
        kw.setdefault("dilute", kw.get("phi", 0.60) < DILUTE_BELOW_PHI)     # a loose one that holds together (A69)
        folder = out / "specimen"
        res = generate(folder, material_toml, log=lambda *a: None, nprocs=ranks, liggghts=liggghts, **kw)
        if not res["ok"]:
            raise RuntimeError(f"the generated specimen {folder} failed its checks (checks.json)")
        return folder / "dense.data", float(res["packing_fraction"])
    folder = Path(specimen)
    data = folder / "dense.data" if folder.is_dir() else folder
    if not data.is_file():
        raise ValueError(f"specimen {specimen}: no dense.data (give a `liggghts-sinter generate` folder or generate() kwargs)")
    checks = data.parent / "checks.json"
    phi = float(json.loads(checks.read_text())["packing_fraction"]) if checks.is_file() else float("nan")
    if "green_density" in params and not abs(params["green_density"] - phi) <= GREEN_TOLERANCE:
        raise ValueError(f"green_density {params['green_density']} differs from the specimen's packing fraction {phi:.4f} "
                         f"({checks}); pass generate() kwargs as specimen to make one at that density")
    return data, phi


def _types_of(data: Path) -> list[int]:
    """Atom types present in the Atoms section of a data file (id type ...)."""
    types, atoms = set(), False
    for line in data.read_text().splitlines():
        words = line.split()
        if words and words[0][0].isalpha():       # a section header (Atoms, Velocities, ...)
            atoms = words[0] == "Atoms"
        elif atoms and len(words) >= 2:
            types.add(int(words[1]))
    return sorted(types)


def _run(binary, out: Path, variables: dict, ranks: int, timeout):
    with resources.as_file(SCRIPT) as script:
        cmd = [str(binary), "-in", str(script), "-echo", "none", "-log", "none"]
        for k, v in variables.items():
            cmd += ["-var", k, str(v)]
        if ranks > 1:
            cmd = [shutil.which("mpirun") or "mpirun", "-np", str(ranks), "--oversubscribe"] + cmd
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=out, env=env, capture_output=True, text=True, errors="replace", timeout=timeout)
    text = proc.stdout + proc.stderr
    errors = [line for line in text.splitlines() if line.startswith("ERROR")]
    if proc.returncode != 0 or errors:
        raise RuntimeError(f"LIGGGHTS failed (exit {proc.returncode}) in {out}: " +
                           (errors[0] if errors else "\n".join(text.splitlines()[-15:])))
    return time.perf_counter() - t0


def simulate_dem(schedule: Schedule, material, specimen, params: dict | None = None, effects: dict | None = None,
                 out_dir="dem_run", ranks: int = 1, liggghts=None, time_scale: float = 1000.0,
                 mass_scale: float = 1e10, dt_real: float = 5e-11, n_thermo: int = 200,
                 check_halving: bool = False, timeout: float | None = None, servo: dict | None = None,
                 skin: float = 5e-7, adapt: dict | None = None) -> pd.DataFrame:
    """The DEM curve under ``schedule`` (columns time_s, temperature_C (the furnace program, as
    the reduced model), relative_density, specimen_C, ke_el, p_set_MPa, p_zz_MPa, grain_size_um). ``material``: a
    material table (TOML) or its loaded :class:`~liggghts_sinter.materials.MaterialTable`. ``specimen``: a generated folder (or its dense.data) or
    a dict of :func:`liggghts_sinter.specimen.generate` kwargs (e.g. ``dict(scale=0.2, seed=1)``;
    its ``phi`` = params["green_density"] when given). ``attrs``: max_ke_el, quasi_static,
    green_density, wall_s, steps, and with ``check_halving`` halving_change (a second run at
    time_scale / 2, with ``adapt`` every bound and the rate / 2)."""
    if not isinstance(schedule, Schedule):
        raise ValueError("schedule must be a liggghts_sinter.loop.schedule.Schedule")
    if not (isinstance(ranks, int) and ranks >= 1):
        raise ValueError(f"ranks must be an integer >= 1, got {ranks!r}")
    T_first = float(schedule.temperature_points[1][0])
    if T_first > START_MAX_C:
        raise ValueError(f"the schedule starts at {T_first:g} degC: the DEM specimen is at room temperature and would "
                         f"be heated in one step (thermal shock: every radius expands at once); start it at or below "
                         f"{START_MAX_C:g} degC, e.g. Schedule.constant_rate(20, T_end, rate)")
    adapt_vars = adapt_variables(adapt, time_scale)
    table = material if isinstance(material, material_tables.MaterialTable) else material_tables.load(material)
    keywords = effect_keywords(effects)
    binary = liggghts_binary(liggghts)
    out = Path(out_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    params = dict(params or {})
    data, phi = _specimen(specimen, table.path, out, check_params(params, [t.id for t in table.particle_types]),
                          ranks, binary, mass_scale)
    types = _types_of(data)
    params = check_params(params, types)
    matfile = out / "materials.in"
    matfile.write_text(material_tables.include_text(table))
    programs = schedule.write_liggghts_programs(out)
    (out / "effects.in").write_text(f'variable temp_effects string "{keywords["temp"]}"\n'
                                    f'variable press_effects string "{keywords["press"]}"\n')
    variables = dict(specimen=data, out=out, matfile=matfile, T_program=programs["temperature"],
                     p_program=programs["pressure"], effects=out / "effects.in", time_scale=time_scale,
                     mass_scale=mass_scale, dt_real=dt_real, n_thermo=n_thermo, skin=skin,
                     pscale=(SERVO_PRESSURELESS_SCALE_MPA if schedule.pressureless else
                             float(np.max(schedule.pressure_points[1]))) * 1e6,
                     servo_integral=0 if schedule.pressureless else 1,
                     lateral="free" if schedule.pressureless else "open")
    for key in pair_keys(types):
        i, j = int(key[0]), int(key[1])
        D0, dH = pair_diffusion(table, params, i, j)
        variables[f"D0_{key}"] = f"{D0:.17g}"
        variables[f"dH_{key}"] = f"{dH:.17g}"
        for name, table_key in TABLE_KEY.items():           # T_act, psi of the calibration (the table's else)
            if name != "dH_gb" and f"{name}_{key}" in params:
                variables[f"{table_key}_{key}"] = f"{pair_constant(table, params, table_key, i, j):.17g}"
    variables.update(adapt_vars)
    variables.update(servo or {})
    wall = _run(binary, out, variables, ranks, timeout)
    curve = _curve(out / "log.lammps")
    settled = curve["time_s"] >= KE_EL_SKIP * schedule.end_s
    curve.attrs.update(max_ke_el=float(curve["ke_el"][settled].max()), green_density=phi, wall_s=wall)
    curve.attrs["quasi_static"] = bool(curve.attrs["max_ke_el"] < QUASI_STATIC_KE_EL)
    if check_halving:
        half = out / "half_time_scale"
        half.mkdir(exist_ok=True)
        halved = {k: adapt_vars[k] / 2 for k in ("time_scale_adapt", "time_scale_max", "time_scale_max_cold") if k in adapt_vars}
        _run(binary, half, dict(variables, out=half, time_scale=time_scale / 2, **halved), ranks, timeout)
        other = _curve(half / "log.lammps")
        change = float(abs(other["relative_density"].iloc[-1] - curve["relative_density"].iloc[-1]))
        curve.attrs.update(halving_change=change, halving_ok=change < HALVING_TOLERANCE)
    return curve


def adapt_variables(adapt: dict | None, time_scale: float) -> dict:
    """in.schedule's -var overrides of an ``adapt`` dict (A70): rate [1/s], max (default 15 x
    time_scale), max_cold (default 100 x time_scale), servo_band (default 0.05); {} when off."""
    adapt = dict(adapt or {})
    unknown = set(adapt) - {"rate", "max", "max_cold", "servo_band"}
    if unknown:
        raise ValueError(f"adapt: unknown keys {sorted(unknown)} (rate, max, max_cold, servo_band)")
    rate = float(adapt.get("rate", 0.0))
    if not rate >= 0.0:
        raise ValueError(f"adapt rate must be >= 0 [1/s], got {adapt.get('rate')!r}")
    if rate == 0.0:
        return {}
    smax = float(adapt.get("max", ADAPT_MAX_FACTOR * time_scale))
    smax_cold = float(adapt.get("max_cold", max(ADAPT_MAX_COLD_FACTOR * time_scale, smax)))
    band = float(adapt.get("servo_band", 0.05))
    if not smax >= COLD_FACTOR * time_scale:     # fix sinter/temperature: at least every piece's built scale
        raise ValueError(f"adapt max {smax:g} must be >= the cold time scale {COLD_FACTOR * time_scale:g} "
                         f"({COLD_FACTOR:g} x time_scale)")
    if not smax_cold >= smax:
        raise ValueError(f"adapt max_cold {smax_cold:g} must be >= max {smax:g}")
    if not 0.0 < band <= 1.0:
        raise ValueError(f"adapt servo_band must be in (0, 1], got {band:g}")
    return dict(time_scale_adapt=rate, time_scale_max=smax, time_scale_max_cold=smax_cold, time_scale_servo_band=band)


def _curve(log: Path) -> pd.DataFrame:
    th = read_thermo(log).drop_duplicates("Step", keep="last")
    col = lambda name: th[name].to_numpy()   # noqa: E731
    curve = pd.DataFrame({"time_s": col("time"), "temperature_C": col("Tf_C"), "relative_density": col("rho_rel"),
                         "specimen_C": col("T_C"), "ke_el": col("ke_el"), "p_set_MPa": col("p_set") / 1e6,
                         "p_zz_MPa": col("p_zz") / 1e6, "grain_size_um": col("G_um")})
    curve.attrs["steps"] = int(th["Step"].iloc[-1])
    return curve
