"""The reduced model: one representative contact per pair of particle types, advanced by the
plugin's own kernel (``src_plugin/unit_cell_model.h`` on ``sinter_contact.h`` /
``sinter_pair_constants.h`` and the effect headers) in ``libsinter_kernel.so``
(:mod:`liggghts_sinter.kernel_library`). Model and its closures: docs (README "Forward models
and candidate effects", A53-A54)."""
from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .. import materials as material_tables
from ..kernel_library import kernel_library
from .effects import resolve
from .params import check_params, pair_constant, pair_diffusion
from .schedule import KELVIN, Schedule

__all__ = ["ReducedSystem", "simulate_reduced", "kernel_library", "with_params", "default_closure_density",
           "GERMAN_Z_SLOPE"]

GERMAN_Z_SLOPE = 11.0          # Z = 2 + 11 rho^2 (German 2014), as unit_cell_model.h
OUT_COLUMNS = ("t", "T_furnace", "T", "rho", "Z", "G")


@dataclass(frozen=True)
class ReducedSystem:
    """The powder as the reduced model sees it: particle types, their mean diameters and volume
    fractions, the shares of contacts per type pair (surface-area fractions, A54), green density
    and coordination."""
    table: object                 # materials.MaterialTable
    types: tuple                  # particle type ids
    diameters_m: tuple
    volume_fractions: tuple
    green_density: float
    green_coordination: float

    @classmethod
    def from_material_table(cls, path, types=(1,), diameters_um=None, volume_fractions=None,
                            green_density: float = 0.60, green_coordination: float | None = None) -> "ReducedSystem":
        """``types``: particle type ids of the table; ``diameters_um``: mean diameter per type
        (default: Table 1's number mean of the type's name); ``volume_fractions``: per type (default
        1 for one type, Table 1's for NiAl/Al2O3); ``green_coordination``: Z at the green density
        (default German's 2 + 11 rho_g^2)."""
        from ..specimen.sizes import TABLE1_SIZES
        table = material_tables.load(path)
        types = tuple(int(t) for t in types)
        if not types or len(set(types)) != len(types):
            raise ValueError(f"types must be distinct particle type ids, got {types!r}")
        for t in types:
            try:
                at = table.type(t)
            except KeyError as exc:
                raise ValueError(str(exc.args[0])) from None
            if at.is_wall:
                raise ValueError(f"{path}: type {t} ({at.name}) is a wall, not a particle type")
        names = [table.type(t).name for t in types]
        if diameters_um is None:
            missing = [n for n in names if n not in TABLE1_SIZES]
            if missing:
                raise ValueError(f"diameters_um needed: no Table 1 size for {', '.join(missing)}")
            diameters_um = [TABLE1_SIZES[n]["mean"] for n in names]
        if volume_fractions is None:
            if len(types) == 1:
                volume_fractions = [1.0]
            elif all(n in TABLE1_SIZES for n in names):
                volume_fractions = [TABLE1_SIZES[n]["volume_fraction"] for n in names]
            else:
                raise ValueError("volume_fractions needed for several types without Table 1 sizes")
        d = np.asarray(diameters_um, dtype=float) * 1e-6
        f = np.asarray(volume_fractions, dtype=float)
        if d.shape != (len(types),) or f.shape != (len(types),):
            raise ValueError(f"diameters_um and volume_fractions need one value per type ({len(types)})")
        if not (np.all(d > 0) and np.all(np.isfinite(d))):
            raise ValueError(f"diameters_um must be > 0, got {list(diameters_um)}")
        if not (np.all(f >= 0) and abs(f.sum() - 1.0) < 1e-9):
            raise ValueError(f"volume_fractions must be >= 0 and sum to 1, got {list(volume_fractions)}")
        if not 0.3 <= green_density < 0.95:
            raise ValueError(f"green_density must be in [0.3, 0.95), got {green_density!r}")
        Zg = 2.0 + GERMAN_Z_SLOPE * green_density ** 2 if green_coordination is None else float(green_coordination)
        if not Zg > 0:
            raise ValueError(f"green_coordination must be > 0, got {green_coordination!r}")
        return cls(table, types, tuple(d), tuple(f), float(green_density), Zg)

    @classmethod
    def from_specimen(cls, path, specimen) -> "ReducedSystem":
        """The system of a generated specimen (folder of ``liggghts-sinter generate``): its types,
        number-mean diameters and volume fractions from dense.data, green density and
        coordination from checks.json (the same powder as the DEM forward model's)."""
        folder = Path(specimen)
        data, checks = folder / "dense.data", folder / "checks.json"
        if not data.is_file() or not checks.is_file():
            raise ValueError(f"specimen {folder}: needs dense.data and checks.json (liggghts-sinter generate)")
        d_by_type: dict[int, list] = {}
        section = ""
        for line in data.read_text().splitlines():
            words = line.split()
            if words and words[0][0].isalpha():
                section = words[0]
            elif section == "Atoms" and len(words) >= 3:
                d_by_type.setdefault(int(words[1]), []).append(float(words[2]))
        import json
        c = json.loads(checks.read_text())
        types = sorted(d_by_type)
        vol = np.array([np.sum(np.asarray(d_by_type[t]) ** 3) for t in types])
        return cls.from_material_table(path, types=types, diameters_um=[np.mean(d_by_type[t]) * 1e6 for t in types],
                                       volume_fractions=list(vol / vol.sum()), green_density=float(c["packing_fraction"]),
                                       green_coordination=float(c["coordination"]))

    def surface_fractions(self) -> np.ndarray:
        x = np.asarray(self.volume_fractions) / np.asarray(self.diameters_m)
        return x / x.sum()

    def pairs(self) -> list[tuple[int, int, float]]:
        """(type i, type j, share of contacts) for i <= j: random mixing of surface (A54)."""
        s = self.surface_fractions()
        out = []
        for a in range(len(self.types)):
            for b in range(a, len(self.types)):
                out.append((self.types[a], self.types[b], s[a] * s[b] * (1.0 if a == b else 2.0)))
        return out

    def particle_volume(self) -> float:
        """Number-mean particle volume [m^3]."""
        v = math.pi / 6.0 * np.asarray(self.diameters_m) ** 3
        f = np.asarray(self.volume_fractions)
        return float(f.sum() / (f / v).sum())


def _constants_row(lib, table, params, i, j) -> list[float]:
    """The pair's constants in the kernel's CONSTANTS order (names asked from the library)."""
    by_property = {prop: key for key, (prop, *_rest) in material_tables.SINTER_KEYS.items()}
    D0, dH = pair_diffusion(table, params, i, j)
    row = []
    for k in range(lib.sinter_kernel_n_constants()):
        prop = lib.sinter_kernel_constant_name(k).decode()
        if prop == "sinterNeckFloor":
            row.append(table.neck_floor)
        elif prop not in by_property:
            raise RuntimeError(f"kernel constant {prop} has no material-table key (materials.SINTER_KEYS)")
        else:
            key = by_property[prop]
            row.append(D0 if key == "D0" else dH if key == "dH" else pair_constant(table, params, key, i, j))
    return row


def default_closure_density() -> float:
    """The final stage's closure density rho_c when ``params`` give none (pore_closure.h, A73)."""
    return float(kernel_library().sinter_kernel_default_closure_density())


def with_params(system: ReducedSystem, params: dict) -> ReducedSystem:
    """``system`` with the powder's parameters of ``params`` applied: ``green_density`` (the
    coordination shifted with it, A54) and ``diameter_um_I``."""
    g = float(params.get("green_density", system.green_density))
    d = tuple(float(params[f"diameter_um_{t}"]) * 1e-6 if f"diameter_um_{t}" in params else dm
              for t, dm in zip(system.types, system.diameters_m))
    if g == system.green_density and d == system.diameters_m:
        return system
    return ReducedSystem(system.table, system.types, d, system.volume_fractions, g,
                         system.green_coordination + GERMAN_Z_SLOPE * (g ** 2 - system.green_density ** 2))


def effect_vector(effects: dict) -> list[float]:
    """The kernel's 8 effect values (grain growth on, n, k0 [m^n/s], Q, G0 [m], m; tau [s]; beta)."""
    fx = resolve(effects)
    g = fx.get("grain_growth")
    out = [0.0, 3.0, 0.0, 0.0, 1e-6, 1.0] if g is None else \
        [1.0, g["n"], 10.0 ** g["log10_k0"] * 1e-6 ** g["n"], g["Q"], g["G0_um"] * 1e-6, g["m"]]
    out.append(fx["thermal_lag"]["tau_s"] if "thermal_lag" in fx else 0.0)
    out.append(fx["die_friction"]["beta"] if "die_friction" in fx else 0.0)
    return out


def simulate_reduced(schedule: Schedule, system: ReducedSystem, params: dict | None = None, effects: dict | None = None,
                     times_s=None, max_step_s: float = 5.0, max_neck_change: float = 0.02,
                     max_strain_step: float = 1e-3) -> pd.DataFrame:
    """Relative density against process time under ``schedule``. Columns: ``time_s``,
    ``temperature_C`` (the schedule's furnace temperature), ``relative_density``, and
    ``specimen_C`` (with thermal lag), ``coordination``, ``grain_size_um``. ``times_s``: sample
    times (default 201 over the schedule). ValueError for bad parameters, effects or input."""
    if not isinstance(schedule, Schedule):
        raise ValueError("schedule must be a liggghts_sinter.loop.schedule.Schedule")
    params = check_params(params, system.types)
    lib = kernel_library()
    system = with_params(system, params)
    closure = float(params.get("closure_density", default_closure_density()))
    times = np.linspace(0.0, schedule.end_s, 201) if times_s is None else np.asarray(times_s, dtype=float).ravel()
    if times.size == 0 or not np.all(np.isfinite(times)) or times.min() < 0 or np.any(np.diff(times) < 0):
        raise ValueError("times_s must be finite, >= 0 and sorted")
    tT, TC = schedule.temperature_points
    tp, pM = schedule.pressure_points
    rows, geo = [], []
    for i, j, share in system.pairs():
        rows += _constants_row(lib, system.table, params, i, j)
        ri = system.diameters_m[system.types.index(i)] / 2
        rj = system.diameters_m[system.types.index(j)] / 2
        geo += [ri, rj, system.table.effective_modulus(i, j), share, 100 * i + j]
    npairs = len(system.pairs())
    dbl = lambda x: (ctypes.c_double * len(x))(*map(float, x))   # noqa: E731
    out = (ctypes.c_double * (6 * times.size))()
    msg = ctypes.create_string_buffer(512)
    rc = lib.sinter_kernel_run(
        ctypes.c_int(tT.size), dbl(tT), dbl(TC + KELVIN), ctypes.c_int(tp.size), dbl(tp), dbl(pM * 1e6),
        ctypes.c_int(npairs), dbl(rows), dbl(geo), ctypes.c_double(system.particle_volume()),
        ctypes.c_double(system.green_density), ctypes.c_double(system.green_coordination), ctypes.c_double(closure),
        dbl(effect_vector(effects)), dbl([max_step_s, max_neck_change, max_strain_step]),
        ctypes.c_int(times.size), dbl(times), out, msg, ctypes.c_int(len(msg)))
    if rc != 0:
        raise ValueError(f"reduced model: {msg.value.decode()}")
    a = np.frombuffer(out, dtype=float).reshape(times.size, 6)
    return pd.DataFrame({"time_s": a[:, 0], "temperature_C": a[:, 1] - KELVIN, "relative_density": a[:, 3],
                         "specimen_C": a[:, 2] - KELVIN, "coordination": a[:, 4], "grain_size_um": a[:, 5] * 1e6})
