"""What every figure shares: pyplot with the backend set (here, and nowhere else), saving, and
:func:`write_figure` (the table as CSV next to the plot drawn from it)."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

__all__ = ["pyplot", "save_figure", "write_figure"]


def pyplot():
    """matplotlib.pyplot on the Agg backend: figures are files, never windows (headless runs, CI).
    The only place of the package that chooses a backend."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, path_png, dpi: int = 150, tight: bool = True) -> None:
    """Save and close ``fig`` (``tight``: tight_layout first; False for a constrained layout)."""
    if tight:
        fig.tight_layout()
    fig.savefig(path_png, dpi=dpi)
    pyplot().close(fig)


def write_figure(table: pd.DataFrame, out_dir, name: str, plot) -> tuple[Path, Path]:
    """Write ``out_dir/name.csv`` (the table: exactly the plotted numbers) and ``out_dir/name.png``
    drawn by ``plot(table, path_png)``. Returns the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv, png = out / f"{name}.csv", out / f"{name}.png"
    table.to_csv(csv, index=False)
    plot(table, png)
    return csv, png
