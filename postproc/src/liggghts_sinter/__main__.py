"""Command line of liggghts_sinter: ``liggghts-sinter SUBCOMMAND ...``.

Each subcommand registers itself in :data:`SUBCOMMANDS` as ``name: (add_arguments, run)``;
``run(args)`` returns the exit code.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .bounds import MAX_PRESSURE_PA
from .schema import Num


def _fail(exc) -> int:
    print(f"ERROR: {exc}", file=sys.stderr)
    return 2


# --- values checked at parse time: a number's range, a path's kind, before any work ---------------

class _Range(Num):
    """An argparse type: a number (an integer with ``integer``) of a :class:`~.schema.Num` range;
    the message says the value and the range."""

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self.__name__ = "integer" if self.integer else "number"     # argparse names the type in its messages

    def __call__(self, text: str):
        try:
            x = int(text) if self.integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if self.integer else 'a number'}: "
                                             f"must be {self.expected}") from None
        if not self.ok(x):
            raise argparse.ArgumentTypeError(f"{text} {self.problem(x)}")
        return x


def _list(item: _Range):
    """An argparse type: comma-separated values, each of ``item``."""
    def parse(text: str) -> list:
        values = [item(x.strip()) for x in text.split(",") if x.strip()]
        if not values:
            raise argparse.ArgumentTypeError(f"expected comma-separated values ({item.expected}), got {text!r}")
        return values
    parse.__name__ = "list"
    return parse


_COUNT = _Range(1, integer=True)            # counts >= 1
_STEP = _Range(0, integer=True)             # dump steps


def _named(text: str, path: Path) -> str:
    """The path as typed, and where it resolves when that differs."""
    return text if text == str(path) else f"{text} ({path})"


def _path_text(text: str, what: str) -> Path:
    if not text.strip() or "\x00" in text:
        raise argparse.ArgumentTypeError(f"{text!r} is not a path of {what}")
    return Path(text).expanduser().resolve()


def _in_file(what: str):
    """An argparse type: an existing file (not a folder), as an absolute path."""
    def parse(text: str) -> str:
        path = _path_text(text, what)
        if path.is_dir():
            raise argparse.ArgumentTypeError(f"{_named(text, path)} is a folder: give the {what}")
        if not path.is_file():
            raise argparse.ArgumentTypeError(f"{_named(text, path)}: no such file; expected the {what}")
        if not os.access(path, os.R_OK):
            raise argparse.ArgumentTypeError(f"{_named(text, path)}: cannot be read")
        return str(path)
    parse.__name__ = "file"
    return parse


def _in_dir(what: str):
    """An argparse type: an existing folder, as an absolute path."""
    def parse(text: str) -> str:
        path = _path_text(text, what)
        if path.is_file():
            raise argparse.ArgumentTypeError(f"{_named(text, path)} is a file: give the {what} (a folder)")
        if not path.is_dir():
            raise argparse.ArgumentTypeError(f"{_named(text, path)}: no such folder; expected the {what}")
        return str(path)
    parse.__name__ = "folder"
    return parse


def _writable_parent(text: str, path: Path) -> None:
    """The nearest existing ancestor of path is a folder one may write in."""
    parent = path.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: {parent} is a file, so no folder can be made in it")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise argparse.ArgumentTypeError(f"{text}: {parent} is not writable")


def _out_dir(text: str) -> str:
    """An argparse type: an output folder (existing, or to be made where one may write), absolute."""
    path = _path_text(text, "an output folder")
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"{_named(text, path)} exists and is not a folder: give an output folder")
    if path.is_dir():
        if not os.access(path, os.W_OK | os.X_OK):
            raise argparse.ArgumentTypeError(f"{text}: the folder {path} is not writable")
    else:
        _writable_parent(text, path)
    return str(path)


def _out_file(text: str) -> str:
    """An argparse type: a file to write (not a folder; its folder writable or makeable), absolute."""
    path = _path_text(text, "an output file")
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{_named(text, path)} is a folder: give the file to write")
    _writable_parent(text, path)
    return str(path)


def _binary_for(use: str = ""):
    """An argparse type: an executable file, absolute (the runs start in their own folders)."""
    def parse(text: str) -> str:
        try:
            path = _in_file("LIGGGHTS binary")(text)
            if not os.access(path, os.X_OK):
                raise argparse.ArgumentTypeError(f"{_named(text, Path(path))} is not executable")
        except argparse.ArgumentTypeError as exc:
            raise argparse.ArgumentTypeError(f"{exc}{f' ({use})' if use else ''}") from None
        return path
    parse.__name__ = "binary"
    return parse


_binary = _binary_for()


def _size_file(text: str) -> tuple[int, str]:
    t, sep, path = text.partition("=")
    if not sep or not t.isdigit() or int(t) < 1 or not path:
        raise argparse.ArgumentTypeError(f"expected TYPE=PATH (a type >= 1 and a file of diameters), got {text!r}")
    return int(t), _in_file("file of diameters [um]")(path)


SCALE = _Range(0, 100, lo_open=True)     # fraction of Table 1's counts: 100 = ~5e5 particles
PHI = _Range(0, 0.9, lo_open=True)       # packing fractions: no sphere packing is denser than 0.9
NCELL = 3                                # sub-cells per edge of the uniformity check


def _generate_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", type=_out_dir, required=True, help="output folder (loose.data, sizes.csv, dense.*, checks.json)")
    p.add_argument("--scale", type=SCALE, default=1.0, help="fraction of the Table 1 particle counts (default 1; at most 100)")
    p.add_argument("--seed", type=_Range(integer=True), default=1)
    p.add_argument("--phi-loose", type=_Range(0.01, 0.35), default=0.3,
                   help="packing fraction of the loose packing (default 0.3; random addition jams near 0.38)")
    p.add_argument("--phi", type=PHI, default=None,
                   help="target packing fraction of the compaction (default 0.60); with --dense the densest it "
                        "may get, which the box is designed for (default 0.74)")
    p.add_argument("--dense", action="store_true",
                   help="the densely packed specimen of Sec. 3.1: a jammed random packing, by the force-biased packer "
                        "(A77) unless --packer liggghts (A32: contract to --phi-start, then on in steps of 0.005 until "
                        "the frictionless packing jams, settled pressure >= --jam-pressure, one step back, relax)")
    p.add_argument("--dilute", action="store_true",
                   help="a loose specimen that holds together (A69): the dense specimen of more particles, then "
                        "particles removed at random down to --phi (required, below --phi-start)")
    from .specimen.generator import DENSE_PACKER, DENSE_PHI_START, JAM_PRESSURE, PACKERS
    p.add_argument("--packer", choices=PACKERS, default=None,
                   help=f"how the specimen is compacted: force-biased (the jammed specimen by the force-biased "
                        f"algorithm of the kernel library, in this process, seconds, A77) or liggghts (the "
                        f"package's lammps/in.generate); default {DENSE_PACKER} with --dense, liggghts for the "
                        f"contraction to --phi and for --dilute")
    p.add_argument("--phi-start", type=PHI, default=None,
                   help=f"with --dense: packing fraction of the first contraction (default {DENSE_PHI_START}, random "
                        "close packing of equal spheres, below the jamming point of any size mixture)")
    p.add_argument("--jam-pressure", type=_Range(0, MAX_PRESSURE_PA, lo_open=True, unit="Pa"), default=None, metavar="PA",
                   help=f"with --dense: settled virial pressure [Pa] that counts as jammed (default {JAM_PRESSURE:g})")
    from .specimen.box_safety import RHO_MAX
    p.add_argument("--rho-max", type=_Range(0, 1.2), default=RHO_MAX,
                   help=f"densest relative density the specimen will be pressed to (default {RHO_MAX}: a hot-press "
                        "cycle); the box must stay larger than its two largest particles there (A25; 0: the box at --phi)")
    p.add_argument("--mass-scale", type=_Range(0, 1e15, lo_open=True), default=1.0,
                   help="density factor (time/mass scaling, default 1)")
    p.add_argument("--compact", action=argparse.BooleanOptionalAction, default=True,
                   help="run LIGGGHTS (the package's lammps/in.generate) and check the dense specimen")
    p.add_argument("--materials", type=_in_file("material table"), default="examples/materials/nial_al2o3.toml",
                   metavar="FILE.toml",
                   help="material table (default: examples/materials/nial_al2o3.toml, relative to the current "
                        "folder, i.e. the repository root); its particle types named like a Table 1 phase "
                        "(NiAl, Al2O3) are the phases")
    p.add_argument("--liggghts", type=_binary, metavar="PATH",
                   help="LIGGGHTS binary (default: env LIGGGHTS_BIN, else liggghts on PATH)")
    p.add_argument("--np", type=_Range(1, 1024, integer=True), default=1, help="MPI ranks for LIGGGHTS")
    p.add_argument("--ncell", type=_Range(1, 20, integer=True), default=NCELL,
                   help=f"sub-cells per edge for the uniformity check (default {NCELL})")
    from .specimen.packing import CONTACT_GAP
    p.add_argument("--contact-gap", type=_Range(0, 1), default=CONTACT_GAP,
                   help="contacts for the fabric: gap < this x (ri + rj) (0: overlapping pairs only)")
    p.add_argument("--phases", type=_list(_Range(1, 9, integer=True)), metavar="TYPES",
                   help="phases to include, by type of the table, e.g. 1,2 (default: every Table 1 phase of the "
                        "table, for nial_al2o3.toml 1 NiAl, 2 Al2O3 = the composite; one type = a pure powder with "
                        "that phase's Table 1 statistics and count)")
    p.add_argument("--size-file", type=_size_file, action="append", default=[], metavar="TYPE=PATH",
                   help="measured diameters [um] for a phase (1 NiAl, 2 Al2O3) instead of Table 1")


def _generate(args) -> int:
    from . import materials, specimen
    from .specimen.generator import DENSE_PACKER, DENSE_PHI_START, JAM_PRESSURE
    try:
        dense_like = args.dense or args.dilute or args.packer == "force-biased"
        if args.phi_start is not None and not dense_like:
            raise ValueError("--phi-start applies with --dense, --dilute or --packer force-biased only")
        packer_given = args.packer is not None
        if args.packer is None:
            args.packer = DENSE_PACKER if args.dense else "liggghts"
        if args.jam_pressure is not None and not (args.dense and args.packer == "liggghts"):
            raise ValueError("--jam-pressure applies with --dense --packer liggghts only (the force-biased packer "
                             "jams without a pressure)")
        if not args.compact:
            from .specimen.packing import CONTACT_GAP
            given = [opt for opt, on in (("--dense", args.dense), ("--dilute", args.dilute), ("--liggghts", args.liggghts),
                                         ("--np", args.np != 1), ("--ncell", args.ncell != NCELL),
                                         ("--contact-gap", args.contact_gap != CONTACT_GAP),
                                         ("--packer", packer_given)) if on]
            if given:
                raise ValueError(f"--no-compact makes the loose packing only: {', '.join(given)} need the compaction")
        elif args.packer == "force-biased":
            given = [opt for opt, on in (("--liggghts", args.liggghts), ("--np", args.np != 1)) if on]
            if given:
                raise ValueError(f"{', '.join(given)} appl{'y' if len(given) > 1 else 'ies'} to --packer liggghts "
                                 "only: the force-biased packer runs in this process, without LIGGGHTS")
        args.phi_start = DENSE_PHI_START if args.phi_start is None else args.phi_start
        args.jam_pressure = JAM_PRESSURE if args.jam_pressure is None else args.jam_pressure
        table1 = specimen.table1_phases(materials.load(args.materials))
        phases = specimen.select_phases(args.phases or [p["type"] for p in table1], dict(args.size_file), table1)
        if args.dilute and (args.dense or args.phi is None):
            raise ValueError("--dilute needs --phi (the packing fraction to dilute to) and excludes --dense")
        dense = args.dense or (args.packer == "force-biased" and not args.dilute)   # force-biased: the jammed one
        res = specimen.generate(args.out, args.materials, phases, scale=args.scale, seed=args.seed,
                                phi_loose=args.phi_loose, mass_scale=args.mass_scale,
                                phi=args.phi if args.phi is not None else (specimen.DENSE_PHI_MAX if dense else 0.60),
                                jam_pressure=args.jam_pressure if args.dense and args.packer == "liggghts" else 0.0,
                                phi_start=args.phi_start,
                                compact=args.compact, nprocs=args.np, ncell=args.ncell, gap=args.contact_gap,
                                liggghts=args.liggghts, rho_max=args.rho_max, dilute=args.dilute, packer=args.packer)
    except (ValueError, RuntimeError, OSError) as exc:
        return _fail(exc)
    verdict = ("all checks passed" if res["ok"] else "CHECKS FAILED") if args.compact else "sizes and loose packing only"
    print(f"{args.out}/checks.json: {verdict} ({res['time_total_s']:.1f} s)")
    return 0 if res["ok"] else 1


def _pair_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("run", type=_in_dir("two-particle run"),
                   help="folder of a two-particle run (particles.dump, contacts.dump, log.liggghts)")
    p.add_argument("--out", type=_out_dir, help="output folder for pair_history.csv / .png (default: the run folder)")


def _pair(args) -> int:
    from pathlib import Path
    from .pair_history import read_pair_history, with_temperature
    from .plotting.common import write_figure
    from .plotting.pair_figure import plot_pair_history
    from .readers import ReadError
    run = Path(args.run)
    try:
        df = with_temperature(read_pair_history(run), run / "log.liggghts")
    except (ReadError, ValueError, OSError) as exc:
        return _fail(exc)
    csv, _ = write_figure(df, args.out or run, "pair_history", plot_pair_history)
    last = df.iloc[-1]
    print(f"{csv}, .png: {len(df)} frames; final state {last.state:.0f}, "
          f"a/r_min {last.neck_over_rmin:.3f}")
    return 0


def _sizes_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("sizes_csv", type=_in_file("sizes CSV"), metavar="SIZES_CSV",
                   help="particle sizes (columns type, diameter_um; e.g. sizes.csv)")
    p.add_argument("--out", type=_out_dir,
                   help="output folder for fig04_05_size_distribution.csv / .png (default: the CSV's folder)")
    p.add_argument("--scale", type=SCALE, default=1.0, help="specimen scale for the Table 1 count targets (default 1)")


def _sizes(args) -> int:
    from pathlib import Path
    from .plotting.common import write_figure
    from .plotting.size_figures import plot_size_distribution, size_distribution
    from .readers import read_sizes_csv
    from .specimen import TABLE1_PHASES, format_statistics, size_statistics
    path = Path(args.sizes_csv)
    try:
        sizes = read_sizes_csv(path)
        table = size_distribution(sizes, phase_names={p["type"]: p["name"] for p in TABLE1_PHASES})
    except (ValueError, OSError) as exc:
        return _fail(exc)
    csv, png = write_figure(table, Path(args.out) if args.out else path.parent, "fig04_05_size_distribution",
                            plot_size_distribution)
    print(format_statistics(size_statistics(sizes, TABLE1_PHASES, args.scale)))
    print(f"{csv}, {png.name}: {len(table)} bins of {len(sizes)} particles")
    return 0


def _materials_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("table", type=_in_file("material table"), metavar="FILE.toml",
                   help="material table (e.g. examples/materials/nial_al2o3.toml)")
    p.add_argument("--out", type=_out_file, required=True, metavar="FILE.in", help="LIGGGHTS include to write")


def _materials(args) -> int:
    from .materials import write_include
    try:
        table = write_include(args.table, args.out)
    except (ValueError, OSError) as exc:
        return _fail(exc)
    print(f"{args.out}: {table.ntypes} atom types ({', '.join(t.name for t in table.types)}) from {args.table}")
    return 0


# --- cycle runs: report, fig, compare, vtk ------------------------------------------------------

def _run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--label", help="name of the run in legends (default: the folder name)")
    p.add_argument("--every", type=_COUNT, default=1, help="use every k-th dump snapshot (default 1)")
    p.add_argument("--progress", action="store_true", help="progress bars while reading the dumps")
    p.add_argument("--neck-states", type=_list(_Range(0, 9, integer=True)), metavar="S,S",
                   help="a/r_min statistics (Fig. 13, 14) over contacts in these states only, e.g. 1,2 "
                        "(default: all contacts, whatever their state)")
    p.add_argument("--neck-targets", type=_list(_Range(0, 1, lo_open=True)), metavar="R,R,R",
                   help="rho_rel of the Fig. 14 moments (default 0.75,0.87,0.995; first snapshot reaching "
                        "each, else the densest)")
    p.add_argument("--vs-stages", type=_list(_Range(1, 5, integer=True)), metavar="S,S", default=[1, 2, 3],
                   help="stages shown in Fig. 12, 13, 15 (default 1,2,3: loading and sintering; 1,2,3,4,5: all)")
    p.add_argument("--specimen-step", type=_STEP, help="snapshot of Fig. 3 (default the first)")
    p.add_argument("--network-step", type=_STEP, help="snapshot of Fig. 11 (default the last of the hold)")
    p.add_argument("--measured", type=_in_file("measured CSV"), metavar="CSV", help="measured relative density for Fig. 8 (relative_density and "
                   "time_min/time_s [process time] or temperature_C with --heating-rate)")
    p.add_argument("--heating-rate", type=RATE, metavar="DEGC_PER_MIN",
                   help="heating rate to place temperature_C measurements on the run's time axis")
    p.add_argument("--measured-err", type=ERR, default=None, help="error bar when the CSV has no "
                   "relative_density_err column (default 0.005)")
    p.add_argument("--measured-label", default="measured", help="legend of the measured points")


RATE = _Range(0, 1e4, lo_open=True, unit="degC/min")
ERR = _Range(0, 1, unit="(relative density)")


def _measured_err(args) -> float:
    from .readers.measured import DEFAULT_MEASURED_ERR
    return DEFAULT_MEASURED_ERR if args.measured_err is None else args.measured_err


def _cycle_run(args, path, label=None):
    from .report import CycleRun
    return CycleRun(path, label or getattr(args, "label", None), every=args.every, progress=args.progress,
                    neck_states=tuple(args.neck_states) if args.neck_states else None)


def _figure_options(args, run) -> dict:
    if not args.measured and (args.heating_rate is not None or args.measured_err is not None):
        raise ValueError("--heating-rate and --measured-err apply to --measured points: give --measured CSV")
    o = {"specimen_step": args.specimen_step, "network_step": args.network_step,
         "neck_targets": args.neck_targets, "measured_label": args.measured_label,
         "vs_stages": tuple(args.vs_stages) if args.vs_stages else None}
    if args.measured:
        o["measured"] = run.read_measured(args.measured, args.heating_rate,
                                          _measured_err(args))
    return o


def _cycle_errors():
    from .readers import ReadError
    return (ReadError, ValueError, OSError)


def _report_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("run", type=_in_dir("cycle run"), metavar="RUN",
                   help="cycle run folder (log.lammps, particles.dump, contacts.dump)")
    p.add_argument("--out", type=_out_dir, required=True, help="output folder (report.md, figures, CSVs)")
    _run_options(p)


def _report(args) -> int:
    from .report import key_numbers, key_summary, write_report
    try:
        run = _cycle_run(args, args.run)
        md = write_report(run, args.out, **_figure_options(args, run))
        summary = key_summary(key_numbers(run), run.phase_names)
    except _cycle_errors() as exc:
        return _fail(exc)
    print("\n".join(summary))
    print(f"{md}: {len(run.series)} thermo rows, {len(run.table)} snapshots")
    return 0


def _fig_arguments(p: argparse.ArgumentParser) -> None:
    from .report import SINGLE_FIGURES
    p.add_argument("run", type=_in_dir("cycle run"), metavar="RUN", help="cycle run folder")
    p.add_argument("figures", nargs="+", metavar="FIG", choices=list(SINGLE_FIGURES),
                   help=f"figures to write: {', '.join(SINGLE_FIGURES)}")
    p.add_argument("--out", type=_out_dir, required=True, help="output folder (NAME.png, NAME.csv)")
    _run_options(p)


def _print_written(written: dict) -> int:
    for csv, png, table in written.values():
        print(f"{png}, {csv.name}: {len(table)} rows")
    return 0


def _fig(args) -> int:
    from .report import write_single_figures
    try:
        run = _cycle_run(args, args.run)
        written = write_single_figures(run, args.out, args.figures, **_figure_options(args, run))
    except _cycle_errors() as exc:
        return _fail(exc)
    return _print_written(written)


def _measured_item(text: str) -> str:
    """An argparse type: ``[RUN_NO=]CSV`` with the CSV an existing file (absolute)."""
    no, sep, path = text.partition("=")
    if sep and no.isdigit():
        return f"{no}={_in_file('measured CSV')(path)}"
    return _in_file("measured CSV")(text)


def _compare_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("runs", type=_in_dir("cycle run"), nargs="+", metavar="RUN", help="cycle run folders")
    p.add_argument("--labels", nargs="+", help="legend label of each run (default: folder names)")
    p.add_argument("--out", type=_out_dir, required=True, help="output folder (fig09a_density, fig09b_rate, fig10_sintering)")
    p.add_argument("--measured", type=_measured_item, action="append", default=[], metavar="[RUN_NO=]CSV",
                   help="measured points for Fig. 10: the i-th option goes with the i-th run, or "
                        "RUN_NO=CSV (1-based) names the run; repeatable")
    p.add_argument("--heating-rate", type=RATE, action="append", default=[], metavar="DEGC_PER_MIN",
                   help="heating rate of the measurements with temperature_C (one for all, or one per --measured)")
    p.add_argument("--measured-err", type=ERR, default=None, help="error bar without relative_density_err (0.005)")
    p.add_argument("--measured-label", default="measured", help="legend of the measured points")
    p.add_argument("--rate-window", type=_Range(0, 1e9, lo_open=True, unit="s"), default=60.0,
                   help="Savitzky-Golay window [s] of Fig. 9b (60)")
    p.add_argument("--rate-dt", type=_Range(0, 1e9, lo_open=True, unit="s"),
                   help="resampling step [s] of Fig. 9b (default the median thermo spacing)")
    p.add_argument("--progress", action="store_true")


def _compare(args) -> int:
    from .report import CycleRun, measured_for_runs, write_compare
    try:
        if args.labels and len(args.labels) != len(args.runs):
            raise ValueError(f"--labels: {len(args.labels)} label(s) for {len(args.runs)} run(s)")
        twice = sorted({x for x in args.labels or [] if args.labels.count(x) > 1})
        if twice:
            raise ValueError(f"--labels: {', '.join(twice)} given to more than one run (the legends would not tell them apart)")
        if not args.measured and (args.heating_rate or args.measured_err is not None):
            raise ValueError("--heating-rate and --measured-err apply to --measured points: give --measured CSV")
        labels = args.labels or [None] * len(args.runs)
        runs = [CycleRun(path, label, progress=args.progress) for path, label in zip(args.runs, labels)]
        measured = measured_for_runs(runs, args.measured, args.heating_rate,
                                     _measured_err(args))
        written = write_compare(runs, args.out, measured, args.measured_label, args.rate_window, args.rate_dt)
    except _cycle_errors() as exc:
        return _fail(exc)
    return _print_written(written)


def _vtk_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("run", type=_in_dir("cycle run"), metavar="RUN", help="cycle run folder")
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--step", type=_STEP, action="append", metavar="N", help="dump step (repeatable)")
    which.add_argument("--last", action="store_true", help="the last complete snapshot")
    which.add_argument("--all", action="store_true", help="every snapshot (a file series for ParaView)")
    p.add_argument("--out", type=_out_dir, required=True, help="output folder (particles_STEP.vtk, contacts_STEP.vtk)")
    p.add_argument("--progress", action="store_true")


def _vtk(args) -> int:
    from tqdm import tqdm
    from . import cycle
    from .vtk_export import export_snapshot
    try:
        steps = [None] if args.last else cycle.snapshot_steps(args.run) if args.all else args.step
        for step in tqdm(steps, desc="snapshots", disable=not args.progress):
            step, box, atoms, contacts = cycle.read_snapshot(args.run, step)
            r = export_snapshot(args.out, step, box, atoms, contacts)
            print(f"{r['particles']}: {r['n_particles']} particles; {r['contacts']}: {r['n_lines']} contacts "
                  f"({r['n_periodic']} across the periodic boundary left out)")
    except _cycle_errors() as exc:
        return _fail(exc)
    return 0


def _log_path(text: str) -> str:
    """An argparse type: a log file (it may not exist yet: the watch waits for it), not a folder."""
    path = _path_text(text, "a log")
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{_named(text, path)} is a folder: give its log.lammps")
    return str(path)


def _watch_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("log", type=_log_path, metavar="LOG", help="log.lammps of a running (or finished) cycle")
    p.add_argument("--pid", type=_COUNT, help="process of the run (e.g. mpirun): the watch ends when it ends")
    p.add_argument("--interval", type=_Range(0, 86400, lo_open=True, unit="s"), default=30.0,
                   help="seconds between lines when the output is not a terminal (default 30)")
    p.add_argument("--poll", type=_Range(0, 3600, lo_open=True, unit="s"), default=1.0,
                   help="seconds between looks at the log (default 1)")
    p.add_argument("--wait", type=_Range(0, 86400, unit="s"), default=60.0,
                   help="seconds to wait for the log to appear and to show it is a LIGGGHTS log with thermo rows "
                        "(default 60; with --pid the log may take as long as the run starts)")


def _watch(args) -> int:
    from .watch import watch
    return watch(args.log, args.pid, args.interval, args.poll, args.wait)


# --- the closed loop with measured data ---------------------------------------------------------

def _names(text: str) -> list[str]:
    return [x.strip() for x in text.split(",") if x.strip()]


def _loop_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("dataset", type=_in_file("dataset description"), metavar="DATASET.toml",
                   help="dataset description (e.g. examples/measured/alumina/dataset.toml)")
    p.add_argument("--out", type=_out_dir, required=True, help="output folder (report.md, calibration.json, figures, CSVs)")
    p.add_argument("--fit", type=_names, metavar="CURVES",
                   help="curves to calibrate on, by label or (where unique) heating rate, e.g. 5,20 (default: all but "
                        "the middle rate of three or more curves, else all)")
    p.add_argument("--validate", type=_names, metavar="CURVES", help="held-out curves (default: the others)")
    p.add_argument("--validate-blocks", type=_Range(0, 100, integer=True), default=None, metavar="N",
                   help="with fewer than three fitted curves, the held-out gate leaves out each of N blocks (in time) of "
                        "every fitted curve in turn (default 3; 0: none, then only --validate curves are held out)")
    p.add_argument("--params", type=_names, metavar="NAMES",
                   help="parameters to calibrate (default dH_gb,log10_dD0_ref,green_density; also T_act, psi, "
                        "diameter_um, closure_density, EFFECT__PARAM; the pair suffix is added)")
    p.add_argument("--effects", type=_names, default=["all"], metavar="all|NAMES",
                   help="candidate effects to try (default: all of data/effects.toml that apply)")
    p.add_argument("--max-effects", type=_Range(0, 20, integer=True), default=2,
                   help="at most this many effects switched on (default 2)")
    p.add_argument("--max-nfev", type=_Range(10, 1e7, integer=True), default=400,
                   help="model evaluations per fit (default 400; fewer than 10 cannot move a fit)")
    p.add_argument("--posterior", type=_Range(0, 1e7, integer=True), default=0, metavar="STEPS",
                   help="also sample the final fit's posterior with emcee, STEPS steps (default 0: no)")
    p.add_argument("--dem-confirm", type=_Range(0, 100), default=0.1, metavar="SCALE",
                   help="the DEM stage: the before/after numbers from DEM runs on a reduced specimen of this scale "
                        "(fraction of Table 1's counts; default 0.1), the reduced model's values carried over by space "
                        "mapping (A68); 0: no DEM stage, the report's numbers are then the reduced model's (minutes "
                        "instead of seconds: the DEM stage takes about 15 min for three alumina curves on 2 cores)")
    p.add_argument("--dem-jobs", type=_Range(1, 256, integer=True), default=2,
                   help="DEM runs at a time (default 2, one core each)")
    from .loop.confirm import DEM_ADAPT_RATE, DEM_ITERATIONS, DEM_REFITS, DEM_SEEDS, DEM_TIME_SCALE
    p.add_argument("--dem-time-scale", type=_Range(0, 1e12, lo_open=True), default=DEM_TIME_SCALE,
                   help=f"least hot time scale of the DEM runs (default {DEM_TIME_SCALE:g}; cold 10x; adapting up to 15x / 100x; "
                        "with --dem-adapt 0 the fixed hot scale)")
    p.add_argument("--dem-adapt", type=_Range(0, 1e6, unit="1/s"), default=DEM_ADAPT_RATE, metavar="RATE",
                   help=f"the DEM runs' adaptive time scale: the specimen's strain rate in simulated time [1/s] "
                        f"(default {DEM_ADAPT_RATE:g}, as in.cycle; 0: fixed scales, A70)")
    p.add_argument("--dem-iterations", type=_Range(1, 100, integer=True), default=DEM_ITERATIONS, metavar="N",
                   help=f"space-mapping extractions (default {DEM_ITERATIONS}; each further one re-extracts the shift from DEM runs "
                        "at the mapped values on the fitted curves, A68)")
    p.add_argument("--dem-refit", type=_Range(0, 100, integer=True), default=DEM_REFITS, metavar="N",
                   help=f"defect-correction steps after the mapping (default {DEM_REFITS}; each runs the DEM on the fitted curves, "
                        "corrects the reduced model by the DEM curve and calibrates it again on the data, A71)")
    p.add_argument("--dem-seeds", type=_Range(1, 100, integer=True), default=DEM_SEEDS, metavar="N",
                   help=f"specimens of the DEM stage's final runs (default {DEM_SEEDS}: the refit's and N-1 fresh ones; the "
                        "report's DEM curves are the fresh ones' mean and its verdict needs each of them to agree, A72)")
    p.add_argument("--liggghts", type=_binary_for("the loop's DEM stage; --dem-confirm 0 skips it"), metavar="PATH",
                   help="LIGGGHTS binary of the DEM stage (default: env LIGGGHTS_BIN, "
                                                      "else liggghts on PATH)")
    p.add_argument("--dask", type=_dask_target, metavar="local|ADDRESS|CLUSTER.toml",
                   help="run the DEM stage's runs on Dask: local (a LocalCluster of --dem-jobs workers), a running "
                        "scheduler (tcp://HOST:8786) or a Slurm / PBS cluster of dask-jobqueue from a config file "
                        "(docs/cluster.md); default: --dem-jobs threads on this machine")
    p.add_argument("--dem-timeout", type=_Range(0, 1e9, lo_open=True, unit="s"), default=None, metavar="SECONDS",
                   help="a DEM run taking longer fails (default: no limit); the stage fails once its batch finished")


def _dask_target(text: str):
    """An argparse type: "local", a scheduler address or a checked cluster config (no Dask import)."""
    from .loop.runner import parse_target
    try:
        return parse_target(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _loop(args) -> int:
    from .loop.calibration import write_calibration
    from .loop.dataset import load_dataset
    from .loop.report import write_report
    from .loop.select import run_loop
    try:
        for opt, names in (("--fit", args.fit), ("--validate", args.validate)):
            twice = sorted({n for n in names or [] if names.count(n) > 1})
            if twice:
                raise ValueError(f"{opt} names {', '.join(twice)} more than once")
        if args.dem_confirm == 0:
            from .loop.confirm import DEM_ADAPT_RATE, DEM_ITERATIONS, DEM_REFITS, DEM_SEEDS, DEM_TIME_SCALE
            given = [opt for opt, value, default in (
                ("--liggghts", args.liggghts, None), ("--dem-jobs", args.dem_jobs, 2),
                ("--dem-time-scale", args.dem_time_scale, DEM_TIME_SCALE), ("--dem-adapt", args.dem_adapt, DEM_ADAPT_RATE),
                ("--dem-iterations", args.dem_iterations, DEM_ITERATIONS), ("--dem-refit", args.dem_refit, DEM_REFITS),
                ("--dem-seeds", args.dem_seeds, DEM_SEEDS), ("--dask", args.dask, None),
                ("--dem-timeout", args.dem_timeout, None)) if value != default]
            if given:
                raise ValueError(f"{', '.join(given)} {'applies' if len(given) == 1 else 'apply'} to the DEM stage, which "
                                 "--dem-confirm 0 leaves out")
        if args.dask not in (None, "local") and args.dem_jobs != 2:
            raise ValueError(f"--dem-jobs does not apply with --dask {args.dask}: the cluster's workers set how many "
                             "DEM runs go at a time (docs/cluster.md)")
        Path(args.out).mkdir(parents=True, exist_ok=True)    # checked writable at parse time
        ds = load_dataset(args.dataset)
        if args.dem_confirm > 0:                     # before the search: the DEM stage needs the binary
            from .specimen.generator import liggghts_binary
            try:
                liggghts_binary(args.liggghts)
            except FileNotFoundError as exc:
                raise FileNotFoundError(f"{exc} (the loop's DEM stage; --dem-confirm 0 skips it)") from None
            from .loop.runner import check_target
            check_target(args.dask)                  # Dask installed, the scheduler answers (bounded)
        res = run_loop(ds, fit=args.fit, validate=args.validate, params=args.params,
                       effects="all" if args.effects == ["all"] else args.effects, max_effects=args.max_effects,
                       max_nfev=args.max_nfev, blocks=args.validate_blocks,
                       posterior={"steps": args.posterior} if args.posterior > 0 else None)
        write_calibration(res, Path(args.out) / "calibration.json")     # a failed fit's marked failed
        failed = [p for p in res.final.problems if p.startswith("not converged")]
        if failed:                  # a fit that did not converge is no result: marked, no DEM stage on it
            path = write_report(res, args.out, ["## The fit failed", "", f"{failed[0]}: the numbers of this report "
                                                "are not results (more --max-nfev, or fewer --params)."])
            print(f"ERROR: the final fit did not converge ({failed[0]}): {path} is marked failed, no result",
                  file=sys.stderr)
            return 1
        stage = None
        if args.dem_confirm > 0:
            from .loop.confirm import dem_confirm
            try:
                stage = dem_confirm(res, args.dem_confirm, args.out, jobs=args.dem_jobs, liggghts=args.liggghts,
                                    time_scale=args.dem_time_scale, adapt_rate=args.dem_adapt, iterations=args.dem_iterations,
                                    refits=args.dem_refit, seeds=args.dem_seeds, dask=args.dask, timeout=args.dem_timeout)
            except (ValueError, RuntimeError) as exc:    # the search's report stays, marked, then the error
                from .loop.confirm import DemRunsFailed
                said = ([f"{len(exc.failed)} DEM run(s) failed; the stage stopped after their batch:", ""]
                        + [f"- {o.task.model} {o.task.step} {o.task.curve.label!r} (`{o.task.out}`): `{o.error}`"
                           for o in exc.failed] if isinstance(exc, DemRunsFailed) else [f"`{exc}`"])
                write_report(res, args.out, ["## DEM stage failed", ""] + said + [
                                             "", "The numbers of this report are the reduced model's."])
                raise RuntimeError(f"the loop's DEM stage failed (the search's report: {args.out}/report.md): {exc}") from None
        path = write_report(res, args.out, dem=stage)
    except (ValueError, RuntimeError, OSError) as exc:
        return _fail(exc)
    print(f"{path}: {', '.join(res.chosen) or 'no effect found'}; " + "; ".join(res.confidence))
    if stage is not None:
        from .loop.confirm import dem_tables, dem_verdict
        table, _ = dem_tables(res, stage)
        for row in table[table.curve.str.startswith("all ")].itertuples():
            print(f"DEM {row.curve}: RMSE {row.rmse_before:.4f} -> {row.rmse_after:.4f}, max |d rho| "
                  f"{row.max_abs_before:.4f} -> {row.max_abs_after:.4f}")
        verdict = dem_verdict(res, stage)
        if verdict:
            print(verdict)
    return 0


def _predict_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("calibration", type=_in_file("calibration file (calibration.json of liggghts-sinter loop --out)"),
                   metavar="CALIBRATION", help="calibration.json written by liggghts-sinter loop")
    p.add_argument("--program", type=_in_file("furnace program (PROGRAM.toml)"), required=True, metavar="PROGRAM.toml",
                   help="the furnace program to predict: a dataset curve's program keys (docs/predict.md)")
    p.add_argument("--out", type=_out_dir, required=True, help="output folder (predict.csv, predict.png)")
    p.add_argument("--draws", type=_Range(20, 100000, integer=True), default=200,
                   help="parameter draws of the bands (default 200; at least 20 for 5-95 %% percentiles)")
    p.add_argument("--seed", type=_Range(0, 2 ** 32 - 1, integer=True), default=0, help="seed of the draws (default 0)")
    p.add_argument("--measured", type=_in_file("measured curve CSV (temperature_C, relative_density[, time_s])"),
                   metavar="CSV", help="a measured curve of this program: drawn, and the share of its points in the "
                                       "bands reported (predict_measured.csv)")
    p.add_argument("--dem", type=SCALE, metavar="SCALE",
                   help="also DEM runs of the program on a reduced specimen of the calibration's powder (SCALE: fraction of "
                        "Table 1's counts, e.g. 0.05), at the fit's values and at --dem-draws parameter draws: "
                        "predict_dem.csv, dem/ (docs/predict.md)")
    from .loop.dem_check import DEM_DRAWS
    p.add_argument("--dem-draws", type=_Range(0, 100, integer=True), metavar="K",
                   help=f"with --dem: DEM runs at K parameter draws besides the fit's values (default {DEM_DRAWS})")
    _dem_program_arguments(p, "--dem")


def _predict(args) -> int:
    from .loop.calibration import coverage, load_calibration, measured_on_program, read_program
    from .plotting.common import write_figure
    from .plotting.predict_figure import plot_forecast
    try:
        if args.dem_draws is not None and args.dem is None:
            raise ValueError("--dem-draws applies to the DEM runs of --dem, which is not given")
        dem = _dem_program_options(args, args.dem, "--dem")
        cal = load_calibration(args.calibration)
        schedule = read_program(args.program)
        Path(args.out).mkdir(parents=True, exist_ok=True)        # checked writable at parse time
        measured = measured_on_program(args.measured, args.program, schedule) if args.measured else None
        table = cal.forecast(schedule, draws=args.draws, seed=args.seed)
        cover = None
        if measured is not None:
            at = cal.forecast(schedule, draws=args.draws, seed=args.seed, times_s=measured.time_s.to_numpy())
            cover = coverage(at, measured.relative_density)
            at.insert(3, "measured", measured.relative_density.to_numpy())
            at.to_csv(Path(args.out) / "predict_measured.csv", index=False)
        csv, _ = write_figure(table, args.out, "predict", lambda t, png: plot_forecast(t, png, measured))
        runs = None
        if dem is not None:
            runs, dem_table = _predict_dem(args, cal, schedule, table, dem)
            write_figure(table, args.out, "predict", lambda t, png: plot_forecast(t, png, measured, dem_table))
    except (ValueError, OSError) as exc:
        return _fail(exc)
    end = table.iloc[-1]
    print(f"{csv}, .png: {table.attrs['draws']} draws ({table.attrs['source']}); at the end relative density "
          f"{end.relative_density_fit:.4f} (band {end.relative_density_pred_p05:.4f} .. {end.relative_density_pred_p95:.4f}), "
          f"grain size {end.grain_size_um_fit:.3g} um")
    for note in cal.outside(schedule):
        print(f"note: {note}: the forecast extrapolates there")
    if cover is not None:
        print(f"measured {args.measured}: {cover['predictive']:.0%} of its {cover['n']} points inside the 5-95 % "
              f"predictive band, {cover['parameter']:.0%} inside the parameter band; RMSE of the fit's curve "
              f"{cover['rmse_fit']:.4f}")
    if runs is not None:
        lo, hi = end.relative_density_pred_p05, end.relative_density_pred_p95
        for r in runs.runs:
            if r.ok:
                print(f"DEM {r.name} (scale {runs.scale:g}, raw DEM): relative density at the end {r.dem[-1]:.4f}, the "
                      f"reduced model at the same values {r.reduced[-1]:.4f} (DEM - reduced {r.dem[-1] - r.reduced[-1]:+.4f}); "
                      f"{'inside' if lo <= r.dem[-1] <= hi else 'OUTSIDE'} the predictive band")
        if runs.failed:
            print(f"ERROR: {runs.failure()} (the forecast and the finished runs are written: "
                  f"{Path(args.out) / 'predict_dem.csv'}, {Path(args.out) / 'dem' / 'runs.csv'})", file=sys.stderr)
            return 2
    return 0


def _predict_dem(args, cal, schedule, table, dem: dict):
    """The DEM runs of ``predict --dem`` at the fit's values and ``--dem-draws`` parameter draws
    (loop/dem_check.py): predict_dem.csv, dem/runs.csv; (the runs, the table)."""
    from .loop.dem_check import DEM_DRAWS, RUNS_FILE, run_program
    k = DEM_DRAWS if args.dem_draws is None else args.dem_draws
    values = {"fit": cal.values}
    values.update({f"draw{i}": v for i, v in enumerate(cal.parameter_draws(k, args.seed) if k else [], 1)})
    out = Path(args.out)
    runs = run_program(cal, schedule, table.time_s.to_numpy(), values, out_dir=out / "dem", **dem)
    dem_table = runs.table()
    dem_table.insert(1, "temperature_C", table.temperature_C.to_numpy())
    dem_table.to_csv(out / "predict_dem.csv", index=False)
    (out / "dem").mkdir(parents=True, exist_ok=True)
    runs.runs_table(cal.names).to_csv(out / "dem" / RUNS_FILE, index=False)
    return runs, dem_table


def _design_arguments(p: argparse.ArgumentParser) -> None:
    from .loop.design import MAX_HOLD_MIN, MAX_RATE_K_PER_MIN, MIN_RATE_K_PER_MIN, OBJECTIVES, ROOM_C
    p.add_argument("calibration", type=_in_file("calibration file (calibration.json of liggghts-sinter loop --out)"),
                   metavar="CALIBRATION", help="calibration.json written by liggghts-sinter loop")
    p.add_argument("--target-density", type=_Range(0, 1, lo_open=True, hi_open=True), required=True, metavar="RHO",
                   help="relative density the schedule must reach, in (0, 1)")
    p.add_argument("--objective", choices=list(OBJECTIVES), default="time",
                   help="what is minimised: " + "; ".join(f"{k}: {v}" for k, v in OBJECTIVES.items()) + " (default time)")
    p.add_argument("--max-temperature", type=_Range(-273.15, 1e4, lo_open=True), metavar="C",
                   help="highest furnace temperature [degC] (default: the hottest of the calibration's curves; the model "
                        "is not calibrated beyond)")
    p.add_argument("--max-grain-size", type=_Range(0, 1e4, lo_open=True), metavar="UM",
                   help="largest grain size [um] at the end (default: no limit)")
    p.add_argument("--pressure", type=_Range(0, MAX_PRESSURE_PA / 1e6), default=0.0, metavar="MPA",
                   help="the press's largest punch pressure [MPa]: the pressure is searched in [0, MPA], held over the "
                        "schedule (default 0: pressureless)")
    p.add_argument("--start-temperature", type=_Range(-273.15, 1e4, lo_open=True), default=ROOM_C, metavar="C",
                   help=f"furnace temperature at the start [degC] (default {ROOM_C:g})")
    p.add_argument("--max-rate", type=_Range(MIN_RATE_K_PER_MIN, 1e4), default=MAX_RATE_K_PER_MIN, metavar="K_PER_MIN",
                   help=f"fastest heating rate of the furnace [K/min] (default {MAX_RATE_K_PER_MIN:g}; the search's "
                        f"slowest is {MIN_RATE_K_PER_MIN:g})")
    p.add_argument("--max-hold", type=_Range(0, 1e5, lo_open=True), default=MAX_HOLD_MIN, metavar="MIN",
                   help=f"longest hold [min] (default {MAX_HOLD_MIN:g})")
    p.add_argument("--draws", type=_Range(20, 100000, integer=True), default=200,
                   help="parameter draws of the predicted curve's band (default 200)")
    p.add_argument("--seed", type=_Range(0, 2 ** 32 - 1, integer=True), default=1,
                   help="seed of the optimiser and the draws (default 1)")
    p.add_argument("--out", type=_out_dir, required=True,
                   help="output folder (PROGRAM.toml, curve.csv, curve.png, design.json, design.md)")
    p.add_argument("--dem-check", type=SCALE, metavar="SCALE",
                   help="run the chosen schedule once by DEM on a reduced specimen of the calibration's powder (SCALE: "
                        "fraction of Table 1's counts, e.g. 0.05) and report its density at the end against the "
                        "prediction and the target (docs/design.md)")
    _dem_program_arguments(p, "--dem-check")


def _dem_program_arguments(p: argparse.ArgumentParser, switch: str) -> None:
    """The options of the DEM runs of design --dem-check and predict --dem (the loop's DEM stage's runs)."""
    from .loop.confirm import DEM_ADAPT_RATE, DEM_TIME_SCALE
    from .loop.dem_check import DEM_SEED
    p.add_argument("--dem-seed", type=_Range(0, 2 ** 31 - 1, integer=True), metavar="SEED",
                   help=f"with {switch}: seed of the DEM specimen (default {DEM_SEED})")
    p.add_argument("--dem-jobs", type=_Range(1, 256, integer=True),
                   help=f"with {switch}: DEM runs at a time (default {DEM_JOBS}, one core each)")
    p.add_argument("--dem-time-scale", type=_Range(0, 1e12, lo_open=True),
                   help=f"with {switch}: least hot time scale of the DEM runs (default {DEM_TIME_SCALE:g}, the loop's)")
    p.add_argument("--dem-adapt", type=_Range(0, 1e6, unit="1/s"), metavar="RATE",
                   help=f"with {switch}: the adaptive time scale's strain rate [1/s] (default {DEM_ADAPT_RATE:g}; 0: fixed)")
    p.add_argument("--dem-timeout", type=_Range(0, 1e9, lo_open=True, unit="s"), metavar="SECONDS",
                   help=f"with {switch}: a DEM run taking longer fails (default: no limit)")
    p.add_argument("--liggghts", type=_binary_for(f"the DEM runs of {switch}"), metavar="PATH",
                   help=f"with {switch}: LIGGGHTS binary (default: env LIGGGHTS_BIN, else liggghts on PATH)")
    p.add_argument("--dask", type=_dask_target, metavar="local|ADDRESS|CLUSTER.toml",
                   help=f"with {switch}: run the DEM runs on Dask, as the loop's (docs/cluster.md)")


DEM_JOBS = 2       # DEM runs at a time of design --dem-check / predict --dem (the loop's --dem-jobs default)


def _dem_program_options(args, scale, switch: str) -> dict | None:
    """run_program's keywords of the DEM options, checked before any work (the binary found, a
    Dask target answering); None without ``switch``. ValueError for an option without it."""
    from .loop.confirm import DEM_ADAPT_RATE, DEM_TIME_SCALE
    from .loop.dem_check import DEM_SEED
    given = {"--dem-seed": args.dem_seed, "--dem-jobs": args.dem_jobs, "--dem-time-scale": args.dem_time_scale,
             "--dem-adapt": args.dem_adapt, "--dem-timeout": args.dem_timeout, "--liggghts": args.liggghts,
             "--dask": args.dask}
    named = [k for k, v in given.items() if v is not None]
    if scale is None:
        if named:
            raise ValueError(f"{', '.join(named)} {'applies' if len(named) == 1 else 'apply'} to the DEM runs of "
                             f"{switch}, which is not given")
        return None
    if args.dask not in (None, "local") and args.dem_jobs is not None:
        raise ValueError(f"--dem-jobs does not apply with --dask {args.dask}: the cluster's workers set how many "
                         "DEM runs go at a time (docs/cluster.md)")
    from .specimen.generator import liggghts_binary
    from .loop.runner import check_target
    try:
        liggghts_binary(args.liggghts)
    except FileNotFoundError as exc:
        raise FileNotFoundError(f"{exc} (the DEM runs of {switch})") from None
    check_target(args.dask)
    pick = lambda v, default: default if v is None else v   # noqa: E731
    return dict(scale=scale, seed=pick(args.dem_seed, DEM_SEED), liggghts=args.liggghts,
                jobs=pick(args.dem_jobs, DEM_JOBS), dask=args.dask, time_scale=pick(args.dem_time_scale, DEM_TIME_SCALE),
                adapt_rate=pick(args.dem_adapt, DEM_ADAPT_RATE), timeout=args.dem_timeout)


def _design(args) -> int:
    from .loop.design import MIN_SPAN_K
    try:
        if args.max_temperature is not None and args.max_temperature < args.start_temperature + MIN_SPAN_K:
            raise ValueError(f"--max-temperature {args.max_temperature:g} degC must be at least {MIN_SPAN_K:g} K above the "
                             f"start temperature {args.start_temperature:g} degC (--start-temperature)")
        dem = _dem_program_options(args, args.dem_check, "--dem-check")
        d, paths, check = _design_with_calibration(args, dem)
    except (ValueError, RuntimeError, OSError) as exc:
        return _fail(exc)
    if not d.feasible:
        print(f"ERROR: {d.problems[0]}; {paths['report']} holds the search's best attempt, not a result"
              + ("; no DEM check (no schedule to check)" if dem else ""), file=sys.stderr)
        return 1
    print(f"{paths['program']}: ramp {d.constraints.T_start_C:g} -> {d.top_C:.1f} degC at {d.rate_K_per_min:.3g} K/min, "
          f"hold {d.hold_min:.1f} min, {d.pressure_MPa:.3g} MPa: density {d.density_end:.4f}, grain {d.grain_end_um:.3g} um, "
          f"total {d.total_min:.1f} min ({d.objective} = {d.objective_value:.4g})")
    for p in d.problems:
        print(f"WARNING: {p}", file=sys.stderr)
    if check is not None:
        from .loop.design import dem_check_line
        if not check["ok"]:
            print(f"ERROR: {dem_check_line(check)}; {paths['report']} and design.json are marked", file=sys.stderr)
            return 2
        print(f"{dem_check_line(check)} ({check['folder']})")
    return 0


def _design_with_calibration(args, dem: dict | None = None):
    """The design on a loop's calibration (loop/calibration.py): the fit's curve as the model, its
    parameter draws as the band."""
    import numpy as np
    from .loop.calibration import load_calibration
    from .loop.design import CURVE_POINTS, Constraints, design, write_design
    cal = load_calibration(args.calibration)
    hottest = max(float(np.max(c.schedule.temperature_points[1])) for c in cal.dataset.curves)
    c = Constraints(args.target_density, hottest if args.max_temperature is None else args.max_temperature,
                    args.start_temperature, args.max_grain_size, args.pressure, args.max_rate, args.max_hold)
    d = design(lambda s: cal.simulate(s, times_s=np.linspace(0.0, s.end_s, CURVE_POINTS)), c, args.objective,
               seed=args.seed)
    Path(args.out).mkdir(parents=True, exist_ok=True)        # checked writable at parse time
    band = cal.forecast(d.schedule, draws=args.draws, seed=args.seed) if d.feasible else None
    paths = write_design(d, args.out, band)
    if dem is None or not d.feasible:
        return d, paths, None
    from .loop.dem_check import run_program
    from .loop.design import dem_check
    runs = run_program(cal, d.schedule, d.curve["time_s"].to_numpy(), {"check": cal.values},
                       out_dir=Path(args.out) / "dem", **dem)
    check = dem_check(d, runs, band)
    return d, write_design(d, args.out, band, check, runs), check


SUBCOMMANDS = {"generate": (_generate_arguments, _generate), "pair": (_pair_arguments, _pair),
               "sizes": (_sizes_arguments, _sizes), "report": (_report_arguments, _report),
               "fig": (_fig_arguments, _fig), "compare": (_compare_arguments, _compare),
               "vtk": (_vtk_arguments, _vtk), "watch": (_watch_arguments, _watch),
               "materials": (_materials_arguments, _materials), "loop": (_loop_arguments, _loop),
               "predict": (_predict_arguments, _predict), "design": (_design_arguments, _design)}


class _Parser(argparse.ArgumentParser):
    """Usage errors as one ``ERROR:`` line, exit code 2 (as every other bad input)."""

    def error(self, message):
        self.exit(2, f"ERROR: {self.prog}: {message}\n")


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    # only the named subcommand's options are built: their defaults import the modules behind them
    # (lmfit, scipy), seconds that a usage error or another subcommand need not wait for
    chosen = next((a for a in argv if not a.startswith("-")), None)
    parser = _Parser(prog="liggghts-sinter", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (add_arguments, _) in SUBCOMMANDS.items():
        p = sub.add_parser(name, help=f"{name} (see --help)")
        if name == chosen:
            add_arguments(p)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:          # usage error (ERROR line printed) or --help: the exit code
        return exc.code
    return SUBCOMMANDS[args.command][1](args)


if __name__ == "__main__":
    sys.exit(main())
