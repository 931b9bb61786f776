"""Report of a cycle run: all single-run figures with their CSVs, the key numbers and ``report.md``
(:func:`write_report`), and the comparison of several runs, Fig. 9 and Fig. 10 (:func:`write_compare`).

Moments used by the key numbers (steps from the thermo output of ``log.lammps``):

* *after loading* = the last thermo row of stage 1 (compaction at room temperature);
  *after sintering* = the last row of stage 3 (hold at Ts); *final* = the last row.
* Micromechanical numbers at a moment use the last dump snapshot at or before that step
  (the report names the snapshot's step and rho_rel).
* *first densification*: the first thermo row after the end of loading whose rho_rel exceeds
  rho_rel at the end of loading by more than 0.002 (:data:`DENSIFICATION_THRESHOLD`).
"""
from __future__ import annotations

import json
import math
import warnings
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from . import cycle
from .compute import micromechanics as mm
from .compute import solid_fraction as sf
from .compute import statistics as stats
from .plotting import cycle_figures as cf
from .plotting.common import write_figure
from .readers.dump import frame_index, read_dump_frame
from .readers.measured import DEFAULT_MEASURED_ERR, read_measured

__all__ = ["CycleRun", "SINGLE_FIGURES", "write_single_figures", "key_numbers", "write_report", "key_summary", "measured_for_runs",
           "write_compare", "DENSIFICATION_THRESHOLD", "NECK_TARGETS",
           "SOLID_FRACTION_SNAPSHOTS"]

CONTACT_RISE = 0.10     # relative rise of a pair type's contact count (activation per pair)
DENSIFICATION_THRESHOLD = 0.002
NECK_TARGETS = (0.75, 0.87, 0.995)
SOLID_FRACTION_SNAPSHOTS = 24   # Fig. 8: at most this many snapshots get a solid fraction (~0.3 s each)


class CycleRun:
    """A cycle run folder with lazily read, cached thermo, snapshot table and snapshots."""

    def __init__(self, run, label: str | None = None, every: int = 1, progress: bool = False,
                 neck_states=None, phase_names=None):
        self.path = Path(run)
        cycle.run_file(self.path, cycle.LOG)        # fail early on a missing folder / log
        self.label = label or self.path.name
        self.every, self.progress, self.neck_states = every, progress, neck_states
        # {type: name} of the phases: given, else the run's material include (cycle.phase_names)
        self.phase_names, self.phase_source = ((phase_names, "given") if phase_names is not None
                                               else cycle.phase_names(self.path))

    @cached_property
    def thermo(self) -> pd.DataFrame:
        return cycle.read_cycle_thermo(self.path)

    @cached_property
    def series(self) -> pd.DataFrame:
        return cycle.thermo_series(self.thermo)

    @cached_property
    def table(self) -> pd.DataFrame:
        return stats.micromechanics_table(self.path, self.every, self.progress, self.phase_names,
                                          self.neck_states, self.thermo)

    @cached_property
    def stage_ends(self) -> dict[int, int]:
        return cycle.stage_end_steps(self.thermo)

    @cached_property
    def _snapshot_cache(self) -> dict:
        return {}

    def snapshots(self, steps) -> dict:
        """{step: (box, atoms, contacts)}; steps read before (see :meth:`prefetch`) are not read again."""
        steps = [int(s) for s in steps]
        self.prefetch(steps)
        return {s: self._snapshot_cache[s] for s in steps}

    def prefetch(self, steps) -> None:
        """Read the snapshots of ``steps`` not cached yet, in one pass over the dumps."""
        missing = sorted({int(s) for s in steps} - set(self._snapshot_cache))
        if missing:
            self._snapshot_cache.update(cycle.read_snapshots(self.path, missing))

    def solid_fractions(self, n_max: int = SOLID_FRACTION_SNAPSHOTS, **kw) -> pd.DataFrame:
        """Solid fraction (:func:`liggghts_sinter.compute.solid_fraction.union_volume_fraction`, ``kw``
        passed on) of at most ``n_max`` particles.dump snapshots, evenly spread over the frames and
        always with the first and the last: columns step, solid_fraction, solid_fraction_err."""
        path = cycle.run_file(self.path, cycle.PARTICLES)
        n = len(frame_index(path))
        ks = np.unique(np.linspace(0, n - 1, min(int(n_max), n)).round().astype(int)) if n and n_max > 0 else []
        rows = []
        for k in ks:
            frame = read_dump_frame(path, int(k))
            if frame is None:           # a frame cut short at the end of a running job
                continue
            step, box, atoms = frame
            est = sf.union_volume_fraction(atoms[["x", "y", "z"]].to_numpy(), atoms.radius.to_numpy(), box, **kw)
            rows.append((int(step), est.fraction, est.stderr))
        return pd.DataFrame(rows, columns=["step", "solid_fraction", "solid_fraction_err"])

    def solid_fraction_at(self, step: int | None) -> tuple[int | None, float, float]:
        """(snapshot step, solid fraction, its standard error) of the last snapshot at or before
        ``step``; (None, NaN, NaN) without one."""
        row = self.snapshot_before(step)
        if row is None:
            return None, math.nan, math.nan
        s = int(row.step)
        box, atoms, _ = self.snapshots([s])[s]
        est = sf.union_volume_fraction(atoms[["x", "y", "z"]].to_numpy(), atoms.radius.to_numpy(), box)
        return s, est.fraction, est.stderr

    def heating_start(self) -> tuple[float, float | None]:
        """(process time [s], T [degC]) of the first thermo row of stage 2; (0, None) without heating."""
        h = self.thermo[self.thermo.stage == 2]       # all rows: the boundary row starts the heating
        return (0.0, None) if h.empty else (float(h.time.iloc[0]), float(h.T_C.iloc[0]))

    def read_measured(self, path, heating_rate=None, default_err=DEFAULT_MEASURED_ERR) -> pd.DataFrame:
        """:func:`liggghts_sinter.readers.read_measured` placed on this run's time axis: a temperature column
        is converted with ``heating_rate`` [degC/min] from this run's start of heating."""
        t0, T0 = self.heating_start()
        return read_measured(path, heating_rate, T0, t0, default_err)

    def snapshot_before(self, step: int | None) -> pd.Series | None:
        """Row of :attr:`table`: the last snapshot at or before ``step`` (None if there is none)."""
        if step is None:
            return None
        t = self.table[self.table.step <= step]
        return None if t.empty else t.iloc[-1]

    def thermo_at(self, step: int | None) -> pd.Series | None:
        """Row of :attr:`series` at ``step`` (None if absent)."""
        if step is None:
            return None
        r = self.series[self.series.step == step]
        return None if r.empty else r.iloc[-1]


# --- single-run figures ---------------------------------------------------------------------------

def _fig08(r: CycleRun, o):
    n = o.get("solid_fraction_snapshots", SOLID_FRACTION_SNAPSHOTS)
    solid = None
    if n:
        try:
            solid = r.solid_fractions(n)
        except ValueError as exc:       # e.g. a triclinic box: the figure without it, and say so
            warnings.warn(f"Fig. 8 without the solid fraction: {exc}", stacklevel=2)
    return (cf.density_table(r.series, o.get("measured"), r.label, o.get("measured_label", "measured"), solid),
            cf.plot_density)


def _specimen_step(r: CycleRun, o):
    return o.get("specimen_step") if o.get("specimen_step") is not None else int(r.table.step.iloc[0])


def _network_step(r: CycleRun, o):
    if o.get("network_step") is not None:
        return o["network_step"]
    row = r.snapshot_before(r.stage_ends.get(3))
    return int(row.step) if row is not None else int(r.table.step.iloc[-1])


def _fig03(r: CycleRun, o):
    step = _specimen_step(r, o)
    box, atoms, _ = r.snapshots([step])[step]
    return cf.specimen_table(atoms, box, r.phase_names), cf.plot_specimen


def _fig11(r: CycleRun, o):
    step = _network_step(r, o)
    box, atoms, contacts = r.snapshots([step])[step]
    return cf.network_table(atoms, contacts, box, r.phase_names), cf.plot_network


def _vs(kind):
    def build(r: CycleRun, o):
        stages = o.get("vs_stages", cf.VS_DENSITY_STAGES)
        return cf.vs_density_table(r.table, kind, r.phase_names, stages), cf.plot_vs_density
    return build


def _fig14(r: CycleRun, o):
    targets = tuple(o.get("neck_targets") or NECK_TARGETS)
    idx = stats.choose_snapshots(r.table.rho_rel.to_numpy(), targets)
    rows = [r.table.iloc[i] for i in idx]
    snaps = r.snapshots([int(x.step) for x in rows])
    items = [(t, int(x.step), int(x.stage), float(x.rho_rel), snaps[int(x.step)][1], snaps[int(x.step)][2])
             for t, x in zip(targets, rows)]
    return cf.neck_histogram_table(items, phase_names=r.phase_names, neck_states=r.neck_states), cf.plot_neck_histograms


def _residual(r: CycleRun, o):
    last = r.table.iloc[-1]
    step = int(last.step)
    _, atoms, _ = r.snapshots([step])[step]
    return cf.residual_stress_table(atoms, r.phase_names, step, int(last.stage)), cf.plot_residual_stress


#: figure -> (file name, builder(run, options) -> (table, plot))
SINGLE_FIGURES = {
    "fig03": ("fig03_specimen", _fig03),
    "fig08": ("fig08_density", _fig08),
    "fig11": ("fig11_network", _fig11),
    "fig12a": ("fig12a_contacts", _vs("contacts")),
    "fig12b": ("fig12b_coordination", _vs("coord")),
    "fig13": ("fig13_neck", _vs("neck")),
    "fig14": ("fig14_neck_histograms", _fig14),
    "fig15": ("fig15_equilibrium", _vs("eq")),
    "stress": ("residual_stress", _residual),
}


def write_single_figures(run: CycleRun, out, names=None, **options) -> dict[str, tuple[Path, Path, pd.DataFrame]]:
    """Write the figures ``names`` (keys of :data:`SINGLE_FIGURES`, default all) of ``run`` to
    ``out``: {name: (csv, png, table)}. ``options``: measured (a :func:`liggghts_sinter.readers.read_measured`
    table for Fig. 8), measured_label, solid_fraction_snapshots (Fig. 8: at most this many snapshots
    get the solid fraction, default :data:`SOLID_FRACTION_SNAPSHOTS`; 0: none), specimen_step (Fig. 3, default the first snapshot),
    network_step (Fig. 11, default the last snapshot of the hold), neck_targets (Fig. 14),
    vs_stages (stages of Fig. 12, 13, 15; default 1-3; None: all)."""
    names = list(SINGLE_FIGURES) if names is None else list(names)
    bad = [n for n in names if n not in SINGLE_FIGURES]
    if bad:
        raise ValueError(f"unknown figure(s) {', '.join(bad)}; choose from {', '.join(SINGLE_FIGURES)}")
    steps = []
    for name in names:      # read every snapshot the figures need in one pass
        if name == "fig03":
            steps.append(_specimen_step(run, options))
        elif name == "fig11":
            steps.append(_network_step(run, options))
        elif name == "fig14":
            idx = stats.choose_snapshots(run.table.rho_rel.to_numpy(), tuple(options.get("neck_targets") or NECK_TARGETS))
            steps += [int(run.table.step.iloc[i]) for i in idx]
        elif name == "stress":
            steps.append(int(run.table.step.iloc[-1]))
    run.prefetch(steps)
    written = {}
    for name in names:
        fname, build = SINGLE_FIGURES[name]
        table, plot = build(run, options)
        csv, png = write_figure(table, out, fname, plot)
        written[name] = (csv, png, table)
    return written


# --- key numbers -----------------------------------------------------------------------------------

def _f(x) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def key_numbers(run: CycleRun) -> dict:
    """The report's numbers (see the module docstring for the moments); NaN where a stage or
    snapshot is missing. Keys are stable (used by tests and JSON)."""
    th, ends = run.series, run.stage_ends
    k: dict = {}
    load_step, sint_step = ends.get(1), ends.get(3)
    load, sint, final = run.thermo_at(load_step), run.thermo_at(sint_step), th.iloc[-1]
    k["step_after_loading"], k["step_after_sintering"], k["step_final"] = load_step, sint_step, int(final.step)
    k["rho_after_loading"] = _f(load.rho_rel) if load is not None else math.nan
    k["rho_after_sintering"] = _f(sint.rho_rel) if sint is not None else math.nan
    k["rho_final"] = _f(final.rho_rel)
    # the union of the spheres (Fig. 8): Eq. (15) counts every overlap twice, the union does not
    for key, step in (("after_loading", load_step), ("after_sintering", sint_step), ("final", int(final.step))):
        k[f"solid_step_{key}"], k[f"solid_{key}"], k[f"solid_err_{key}"] = run.solid_fraction_at(step)
    k["time_total_min"] = _f(final.time_min)

    labels = list(mm.pair_labels(run.phase_names).values())
    phases = list(run.phase_names.values())
    mixed = [lab for (a, b), lab in mm.pair_labels(run.phase_names).items() if a != b]
    sl, ss = run.snapshot_before(load_step), run.snapshot_before(sint_step)
    for key, s in (("loading", sl), ("sintering", ss)):
        k[f"snapshot_step_{key}"] = int(s.step) if s is not None else None
        k[f"snapshot_rho_{key}"] = _f(s.rho_rel) if s is not None else math.nan
    if sl is not None:
        total = sl["contacts_all"]
        k["mixed_share_after_loading"] = _f(sum(sl[stats.column("contacts", m)] for m in mixed) / total) if total else math.nan
        if len(phases) >= 2:
            c0, c1 = sl[stats.column("coord", phases[0])], sl[stats.column("coord", phases[1])]
            k["coord_ratio_after_loading"] = _f(c0 / c1) if c1 else math.nan
        k["neck_mean_after_loading"] = _f(sl["neck_all"])
    for ph in phases:
        k[f"coord_{ph}_start_sintering"] = _f(sl[stats.column("coord", ph)]) if sl is not None else math.nan
        k[f"coord_{ph}_end_sintering"] = _f(ss[stats.column("coord", ph)]) if ss is not None else math.nan
    for lab in labels + ["all"]:
        a = sl[stats.column("contacts", lab)] if sl is not None else math.nan
        b = ss[stats.column("contacts", lab)] if ss is not None else math.nan
        k[f"contacts_{lab}_start_sintering"], k[f"contacts_{lab}_end_sintering"] = _f(a), _f(b)
        k[f"contact_growth_{lab}"] = _f(b / a) if a and not math.isnan(_f(a)) and not math.isnan(_f(b)) else math.nan

    k["first_densification_T_C"] = k["first_densification_time_min"] = math.nan
    k["first_densification_step"] = None
    if load is not None:
        later = th[(th.step > load_step) & (th.rho_rel > load.rho_rel + DENSIFICATION_THRESHOLD)]
        if not later.empty:
            r = later.iloc[0]
            k["first_densification_T_C"], k["first_densification_time_min"] = _f(r.T_C), _f(r.time_min)
            k["first_densification_step"] = int(r.step)
    k["ke_el_max_by_stage"] = {int(s): _f(g.ke_el.max()) for s, g in run.thermo.groupby("stage")}
    k["ke_el_end_by_stage"] = {int(s): _f(g.ke_el.iloc[-1]) for s, g in run.thermo.groupby("stage")}
    # per pair type: temperature at which its contacts first outnumber those after loading by
    # CONTACT_RISE (thermo columns n_11, n_12, n_22), in heating or hold
    if load_step is not None:
        hot = th[(th.step > load_step) & th.stage.isin(list(cycle.SINTERING_STAGES))]
        for col in cycle.contact_count_columns(th.columns):
            n0 = float(load[col])
            rise = hot[hot[col] > (1 + CONTACT_RISE) * n0] if n0 > 0 else hot.iloc[0:0]
            k[f"contacts_rise_T_C_{col[2:]}"] = _f(rise.T_C.iloc[0]) if len(rise) else None
    k.update({f"wall_{a}": b for a, b in cycle.wall_time(run.path).items()})
    return k


def _num(x, fmt="{:.4f}") -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    return fmt.format(x)


def _markdown(run: CycleRun, k: dict, figs: dict, stress: pd.DataFrame | None) -> str:
    p = list(run.phase_names.values())
    labels = list(mm.pair_labels(run.phase_names).values()) + ["all"]
    L = [f"# Hot-pressing cycle report: {run.label}", "",
         f"Run folder: `{run.path}`; {len(run.series)} thermo rows, {len(run.table)} snapshots, "
         f"process time {_num(k['time_total_min'], '{:.1f}')} min.", "",
         "## Key numbers", "", "| quantity | value |", "|---|---|",
         f"| ρ_rel after loading (end of stage 1, step {k['step_after_loading']}) | {_num(k['rho_after_loading'])} |",
         f"| ρ_rel after sintering (end of stage 3, step {k['step_after_sintering']}) | {_num(k['rho_after_sintering'])} |",
         f"| ρ_rel final (step {k['step_final']}) | {_num(k['rho_final'])} |",
         *[f"| solid fraction (union of the spheres) {what} (step {k[f'solid_step_{key}']}) | "
           f"{_num(k[f'solid_{key}'])} ± {_num(k[f'solid_err_{key}'])} |"
           for key, what in (("after_loading", "after loading"), ("after_sintering", "after sintering"), ("final", "final"))],
         f"| share of mixed contacts after loading | {_num(k.get('mixed_share_after_loading'), '{:.3f}')} |",
         f"| coordination ratio {p[0]}/{p[1] if len(p) > 1 else ''} after loading | {_num(k.get('coord_ratio_after_loading'), '{:.2f}')} |"]
    for ph in p:
        L.append(f"| coordination of {ph}: start → end of sintering | {_num(k[f'coord_{ph}_start_sintering'], '{:.2f}')}"
                 f" → {_num(k[f'coord_{ph}_end_sintering'], '{:.2f}')} |")
    for lab in labels:
        L.append(f"| contacts {lab}: start → end of sintering (ratio) | {_num(k[f'contacts_{lab}_start_sintering'], '{:.0f}')}"
                 f" → {_num(k[f'contacts_{lab}_end_sintering'], '{:.0f}')} ({_num(k[f'contact_growth_{lab}'], '{:.2f}')}×) |")
    L += [f"| mean a/r_min after loading (all contacts{'' if run.neck_states is None else f' in states {run.neck_states}'}) | {_num(k.get('neck_mean_after_loading'), '{:.3f}')} |",
          f"| temperature at first densification (step {k['first_densification_step']}, t = {_num(k['first_densification_time_min'], '{:.1f}')} min) | {_num(k['first_densification_T_C'], '{:.0f} °C')} |",
          f"| wall time (sum of run loops, {k['wall_procs']} procs) | {_num(k['wall_loop_s'], '{:.1f} s')} |",
          f"| total wall time (log) | {_num(k['wall_total_s'], '{:.0f} s')} |", ""]
    L += ["Definitions: *start of sintering* = after loading; micromechanical numbers use the last "
          f"snapshot at or before the moment (after loading: step {k['snapshot_step_loading']}, "
          f"ρ_rel {_num(k['snapshot_rho_loading'])}; after sintering: step {k['snapshot_step_sintering']}, "
          f"ρ_rel {_num(k['snapshot_rho_sintering'])}). *First densification*: the first thermo row after the end of "
          f"loading with ρ_rel > ρ_rel(end of loading) + {DENSIFICATION_THRESHOLD}. Coordination numbers: Eq. (17)–(18). "
          "Mixed share: contacts between particles of different phases / all phase contacts. Contact growth: "
          "contacts at the end of sintering / after loading. Phases (atom types): "
          + ", ".join(f"{t} {n}" for t, n in run.phase_names.items()) + f", from {run.phase_source}.", ""]
    rises = {c[len("contacts_rise_T_C_"):]: v for c, v in k.items() if c.startswith("contacts_rise_T_C_")}
    if rises:
        L += [f"### Temperature at which the contacts of a pair type start to multiply (> +{CONTACT_RISE:.0%} "
              "over after loading)", "", "| pair (types) | T |", "|---|---|"]
        L += [f"| {pair} | {_num(v, '{:.0f} °C')} |" for pair, v in rises.items()]
        L.append("")
    L += ["### Kinetic / elastic energy ratio per stage (quasi-static when small)", "",
          "| stage | max ke_el | at the end |", "|---|---|---|"]
    for s, v in k["ke_el_max_by_stage"].items():
        L.append(f"| {s} {cycle.STAGE_NAMES.get(s, '')} | {_num(v, '{:.3g}')} | "
                 f"{_num(k['ke_el_end_by_stage'][s], '{:.3g}')} |")
    L.append("")
    if stress is not None:
        r0 = stress.iloc[0]
        L += [f"### Residual stress per phase (step {r0.step}, stage {cycle.STAGE_NAMES.get(int(r0.stage), r0.stage)}; MPa, tension +)", "",
              "| phase | particles | σxx | σyy | σzz | σxy | σxz | σyz | σm |", "|---|---|---|---|---|---|---|---|---|"]
        for _, r in stress.iterrows():
            L.append(f"| {r.phase} | {int(r['count'])} | " + " | ".join(
                f"{r[c + '_MPa']:.2f}" for c in (*mm.STRESS_COMPONENTS, "hydrostatic")) + " |")
        if int(r0.stage) != 5:
            L.append("")
            L.append(f"Note: the last snapshot is in stage {int(r0.stage)}, not after unloading (stage 5).")
        L.append("")
    L += ["## Figures", ""]
    captions = {"fig03": "Fig. 3: specimen coloured by phase", "fig08": "Fig. 8: relative density and temperature",
                "fig11": "Fig. 11: network of particle connections", "fig12a": "Fig. 12a: number of contacts",
                "fig12b": "Fig. 12b: coordination number", "fig13": "Fig. 13: normalized mean neck radius",
                "fig14": "Fig. 14: histograms of a/r_min", "fig15": "Fig. 15: equilibrium contacts",
                "stress": "Residual stress per phase"}
    for name, (csv, png, _) in figs.items():
        L += [f"### {captions.get(name, name)}", "", f"![{captions.get(name, name)}]({png.name})", "",
              f"Data: [{csv.name}]({csv.name})", ""]
    return "\n".join(L)


def key_summary(k: dict, phase_names=mm.PHASE_NAMES) -> list[str]:
    """The key numbers that compare a run with the paper (and one seed with another), as text lines."""
    p = list(phase_names.values())
    coord = " / ".join(f"{ph} {_num(k[f'coord_{ph}_start_sintering'], '{:.2f}')}" for ph in p)
    lines = [f"rho_rel after loading {_num(k['rho_after_loading'])}, after the hold {_num(k['rho_after_sintering'])}, "
             f"final {_num(k['rho_final'])} (Eq. 15); solid fraction after the hold {_num(k.get('solid_after_sintering', math.nan))}, "
             f"final {_num(k.get('solid_final', math.nan))}",
             f"after loading: mixed contacts {_num(k.get('mixed_share_after_loading', math.nan), '{:.1%}')}, "
             f"coordination {coord} (ratio {_num(k.get('coord_ratio_after_loading', math.nan), '{:.2f}')})"]
    for ph in p:
        lines.append(f"{ph} coordination start -> end of sintering: {_num(k[f'coord_{ph}_start_sintering'], '{:.2f}')}"
                     f" -> {_num(k[f'coord_{ph}_end_sintering'], '{:.2f}')}")
    lines.append(f"contacts start -> end of sintering: {_num(k['contact_growth_all'], '{:.2f}')}x")
    return lines


def _jsonable(x):
    if isinstance(x, dict):
        return {str(a): _jsonable(b) for a, b in x.items()}
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return None if math.isnan(x) else float(x)
    return x


def write_report(run: CycleRun, out, **options) -> Path:
    """All :data:`SINGLE_FIGURES`, thermo.csv, micromechanics.csv, key_numbers.json and
    report.md in ``out``; returns the path of report.md."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figs = write_single_figures(run, out, **options)
    run.thermo.to_csv(out / "thermo.csv", index=False)
    run.table.to_csv(out / "micromechanics.csv", index=False)
    k = key_numbers(run)
    (out / "key_numbers.json").write_text(json.dumps(_jsonable(k), indent=1))
    md = out / "report.md"
    md.write_text(_markdown(run, k, figs, figs["stress"][2] if "stress" in figs else None))
    return md


# --- several runs ----------------------------------------------------------------------------------

def write_compare(runs: list[CycleRun], out, measured: dict[str, pd.DataFrame] | None = None,
                  measured_label: str = "measured", rate_window_s: float = stats.RATE_WINDOW_S,
                  rate_dt: float | None = None) -> dict[str, tuple[Path, Path, pd.DataFrame]]:
    """Fig. 9a (fig09a_density), Fig. 9b (fig09b_rate) and Fig. 10 (fig10_sintering) of several
    runs in ``out``; ``measured``: {run label: read_measured table} for Fig. 10."""
    labels = [r.label for r in runs]
    if len(set(labels)) != len(labels):
        raise ValueError(f"run labels must differ: {labels}")
    series = {r.label: r.series for r in runs}
    out = Path(out)
    written = {}
    for name, table, plot in (
            ("fig09a_density", cf.density_runs_table(series), cf.plot_density_runs),
            ("fig09b_rate", cf.rate_table(series, rate_dt, rate_window_s), cf.plot_rate),
            ("fig10_sintering", cf.sintering_table(series, measured, measured_label=measured_label), cf.plot_sintering)):
        csv, png = write_figure(table, out, name, plot)
        written[name] = (csv, png, table)
    return written


def measured_for_runs(runs: list[CycleRun], items, heating_rates=(), default_err=DEFAULT_MEASURED_ERR) -> dict:
    """{run label: measured table} for :func:`write_compare` from ``items`` ``[RUN_NO=]CSV`` (the
    i-th item goes with the i-th run, or RUN_NO, 1-based, names it) and ``heating_rates`` (none,
    one for all, or one per item) for CSVs with temperature_C. ValueError for a bad pairing."""
    heating_rates = list(heating_rates)
    if len(heating_rates) > 1 and len(heating_rates) != len(items):
        raise ValueError(f"--heating-rate: give one value or one per --measured ({len(items)})")
    measured = {}
    for i, item in enumerate(items):
        no, sep, path = item.partition("=")
        k = i
        if sep and no.isdigit():
            k = int(no) - 1
        else:
            path = item
        if not 0 <= k < len(runs):
            raise ValueError(f"--measured {item}: no run number {k + 1} (have {len(runs)})")
        if runs[k].label in measured:       # a second CSV for one run would replace the first
            raise ValueError(f"--measured {item}: run {k + 1} ({runs[k].label}) already has measured points; "
                             "give one CSV per run")
        rate = heating_rates[i] if len(heating_rates) > 1 else heating_rates[0] if heating_rates else None
        measured[runs[k].label] = runs[k].read_measured(path, rate, default_err)
    return measured
