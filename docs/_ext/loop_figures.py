"""Sphinx extension: ``{loop-figure} FOLDER curves|residuals`` draws a loop report's figure from
the CSVs of the report in FOLDER (points.csv, fig_curves.csv; written by
``python3 scripts/loop_results.py``) with the package's own plot functions, at build time."""
from __future__ import annotations

from pathlib import Path

import pandas as pd
from docutils import nodes
from docutils.parsers.rst import Directive, directives

REPO = Path(__file__).resolve().parents[2]


class LoopFigure(Directive):
    required_arguments = 2
    option_spec = {"caption": directives.unchanged, "sigma": float}

    def run(self):
        from liggghts_sinter.loop.report import plot_curves, plot_residuals
        folder, which = REPO / self.arguments[0], self.arguments[1]
        if which not in ("curves", "residuals"):
            raise self.error(f"loop-figure: {which!r} is not curves or residuals")
        points = folder / "points.csv"
        dense = folder / "fig_curves.csv"
        for f in (points, dense):
            if not f.is_file():
                raise self.error(f"loop-figure: no {f.relative_to(REPO)} (python3 scripts/loop_results.py makes it)")
        env = self.state.document.settings.env
        out = Path(env.app.srcdir) / "_generated"
        out.mkdir(exist_ok=True)
        png = out / f"{folder.name}_{which}.png"
        pts = pd.read_csv(points)
        if which == "curves":
            plot_curves(pts, pd.read_csv(dense), png)
        else:
            plot_residuals(pts, self.options.get("sigma", 0.005), png)
        env.note_dependency(str(points))
        uri = "/" + str(png.relative_to(env.app.srcdir))
        fig = nodes.figure()
        fig += nodes.image(uri=uri, candidates={"*": str(png.relative_to(env.app.srcdir))})
        if "caption" in self.options:
            fig += nodes.caption(text=self.options["caption"])
        return [fig]


def setup(app):
    app.add_directive("loop-figure", LoopFigure)
    return {"version": "1", "parallel_read_safe": True}
