"""Command line of postproc: ``python -m postproc SUBCOMMAND ...``.

Each subcommand registers itself in :data:`SUBCOMMANDS` as ``name: (add_arguments, run)``;
``run(args)`` returns the exit code.
"""
from __future__ import annotations

import argparse
import sys


def _generate_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, help="output folder (loose.data, sizes.csv, dense.*, checks.json)")
    p.add_argument("--scale", type=float, default=1.0, help="fraction of the Table 1 particle counts (default 1)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--phi-loose", type=float, default=0.3, help="packing fraction of the loose packing")
    p.add_argument("--phi", type=float, default=0.60, help="target packing fraction of the compaction")
    p.add_argument("--mass-scale", type=float, default=1.0, help="density factor (time/mass scaling)")
    p.add_argument("--compact", action=argparse.BooleanOptionalAction, default=True,
                   help="run LIGGGHTS (examples/specimen/in.generate) and check the dense specimen")
    p.add_argument("--np", type=int, default=1, help="MPI ranks for LIGGGHTS")
    p.add_argument("--ncell", type=int, default=3, help="sub-cells per edge for the uniformity check")
    p.add_argument("--contact-gap", type=float, default=0.01,
                   help="contacts for the fabric: gap < this x (ri + rj) (0: overlapping pairs only)")
    p.add_argument("--size-file", action="append", default=[], metavar="TYPE=PATH",
                   help="measured diameters [um] for a phase (1 NiAl, 2 Al2O3) instead of Table 1")


def _generate(args) -> int:
    from . import specimen
    phases = [dict(p) for p in specimen.TABLE1_PHASES]
    for item in args.size_file:
        t, _, path = item.partition("=")
        phase = next(p for p in phases if p["type"] == int(t))
        for k in ("mean", "std", "min", "max", "count"):
            phase.pop(k)
        phase["file"] = path
    try:
        res = specimen.generate(args.out, phases, scale=args.scale, seed=args.seed, phi_loose=args.phi_loose,
                                phi=args.phi, mass_scale=args.mass_scale, compact=args.compact,
                                nprocs=args.np, ncell=args.ncell, gap=args.contact_gap)
    except (ValueError, RuntimeError, OSError) as exc:
        print(f"ERROR: {exc}", file=sys.stderr)
        return 2
    verdict = ("all checks passed" if res["ok"] else "CHECKS FAILED") if args.compact else "sizes and loose packing only"
    print(f"{args.out}/checks.json: {verdict} ({res['time_total_s']:.1f} s)")
    return 0 if res["ok"] else 1


def _pair_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("run", help="folder of a two-particle run (particles.dump, contacts.dump, log.liggghts)")
    p.add_argument("--out", help="output folder for pair_history.csv / .png (default: the run folder)")


def _pair(args) -> int:
    from pathlib import Path
    from .pair_history import plot_pair_history, read_pair_history, with_temperature
    from .readers import ReadError
    run, out = Path(args.run), Path(args.out or args.run)
    try:
        df = with_temperature(read_pair_history(run), run / "log.liggghts")
    except (ReadError, ValueError, OSError) as exc:
        print(f"ERROR: {exc}", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    df.to_csv(out / "pair_history.csv", index=False)
    plot_pair_history(df, out / "pair_history.png")
    last = df.iloc[-1]
    print(f"{out}/pair_history.csv, .png: {len(df)} frames; final state {last.state:.0f}, "
          f"a/r_min {last.neck_over_rmin:.3f}")
    return 0


def _sizes_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("sizes_csv", metavar="SIZES_CSV", help="particle sizes (columns type, diameter_um; e.g. sizes.csv)")
    p.add_argument("--out", help="output folder for fig04_05_size_distribution.csv / .png (default: the CSV's folder)")
    p.add_argument("--scale", type=float, default=1.0, help="specimen scale for the Table 1 count targets (default 1)")


def _sizes(args) -> int:
    from pathlib import Path
    import pandas as pd
    from .figures import size_distribution, write_figure
    from .readers import require_columns
    from .specimen import TABLE1_PHASES, format_statistics, size_statistics
    path = Path(args.sizes_csv)
    try:
        sizes = pd.read_csv(path)
        require_columns(sizes, ["type", "diameter_um"], path)
        table = size_distribution(sizes, phase_names={p["type"]: p["name"] for p in TABLE1_PHASES})
    except (ValueError, OSError) as exc:
        print(f"ERROR: {exc}", file=sys.stderr)
        return 2
    csv, png = write_figure(table, Path(args.out) if args.out else path.parent, "fig04_05_size_distribution")
    print(format_statistics(size_statistics(sizes, TABLE1_PHASES, args.scale)))
    print(f"{csv}, {png.name}: {len(table)} bins of {len(sizes)} particles")
    return 0


SUBCOMMANDS = {"generate": (_generate_arguments, _generate), "pair": (_pair_arguments, _pair),
               "sizes": (_sizes_arguments, _sizes)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m postproc", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (add_arguments, _) in SUBCOMMANDS.items():
        add_arguments(sub.add_parser(name, help=f"{name} (see --help)"))
    args = parser.parse_args(argv)
    return SUBCOMMANDS[args.command][1](args)


if __name__ == "__main__":
    sys.exit(main())
