"""Sphinx extension: the gallery of the figures of ``liggghts-sinter report``, drawn at build time.

``{gallery-figure} NAME`` (a MyST directive; NAME a figure's file name of
:data:`liggghts_sinter.report.SINGLE_FIGURES`, e.g. ``fig08_density``) reads the figure's table
from ``docs/gallery/NAME.csv.gz`` -- the CSV that ``liggghts-sinter report RUN --out DIR`` writes
beside each figure, gzipped -- draws it with the package's own plot function for that
figure into ``docs/_generated/gallery/NAME.png`` (git-ignored) and inserts the image as a figure.
The directive's content is the caption (its first paragraph) and the legend (the rest); a link
to the CSV follows.

A missing CSV stops the build (:class:`GalleryError` naming the file), unless the environment
variable ``LIGGGHTS_SINTER_DOCS_ALLOW_MISSING=1`` is set: then the page shows a warning box
"figure not generated" with the command that makes the file. A figure of ``SINGLE_FIGURES``
that no page shows is a build warning.

The report's CSVs hold the plotted numbers, not a figure's decorations (the plot tables'
``attrs``); they are rebuilt here from the columns (:data:`FIGURES`). Two are not in the CSVs:
the periodic box of Fig. 3 and Fig. 11, taken as the extent of the particle centres (Fig. 3: in z
centred on the section plane, which the cut circles give; Fig. 11: the segments' ends), and the
snapshot's step, left out of those two titles.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd
from docutils import nodes
from docutils.parsers.rst import Directive
from sphinx import addnodes
from sphinx.errors import SphinxError
from sphinx.util import logging

from liggghts_sinter.compute import micromechanics as mm
from liggghts_sinter.plotting import cycle_figures as cf
from liggghts_sinter.readers import require_columns
from liggghts_sinter.report import SINGLE_FIGURES

logger = logging.getLogger(__name__)


class GalleryError(SphinxError):
    """A gallery figure that cannot be made: the build stops with this message."""
    category = "Gallery error"


HERE = Path(__file__).resolve().parent
DOCS = HERE.parent
GALLERY = DOCS / "gallery"                   # the CSVs (committed)
GENERATED = DOCS / "_generated" / "gallery"  # the PNGs (made by the build, git-ignored)
ALLOW_MISSING = "LIGGGHTS_SINTER_DOCS_ALLOW_MISSING"
COMMAND = "liggghts-sinter report out/hot_press --out DIR, then gzip -9 -c DIR/{name}.csv > docs/gallery/{name}.csv.gz"


# --- the decorations of each figure, from its CSV -------------------------------------------------

def _box_of(lo: dict[str, np.ndarray], hi: dict[str, np.ndarray]) -> dict[str, float]:
    """{xlo, xhi, ...}: the least and largest of ``lo`` and ``hi`` per axis; an axis of no extent
    (all on one plane) gets that of the largest axis, so that the 3D view stays drawable."""
    box = {a: [float(np.min(lo[a])), float(np.max(hi[a]))] for a in lo}
    size = max(h - l for l, h in box.values()) or 1.0
    for a, (l, h) in box.items():
        if h - l <= 1e-9 * size:
            box[a] = [0.5 * (l + h) - 0.5 * size, 0.5 * (l + h) + 0.5 * size]
    return {f"{a}{end}": v for a, (l, h) in box.items() for end, v in (("lo", l), ("hi", h))}


def _specimen_attrs(t: pd.DataFrame) -> dict:
    """Fig. 3: the section plane (z, as the report cuts) from the cut circles: a cut particle's
    centre lies sqrt(r^2 - s^2) from the plane (s its circle's radius). The box: the extent of
    the centres (which fill the periodic box of a specimen), in z centred on the plane."""
    z = t.z_um.to_numpy()
    cut = t[t.in_section.astype(bool)]
    if cut.empty:
        plane = 0.5 * (z.min() + z.max())
    else:
        d = np.sqrt(np.clip(cut.radius_um ** 2 - cut.section_radius_um ** 2, 0, None)).to_numpy()
        zc = cut.z_um.to_numpy()
        candidates = (zc[0] - d[0], zc[0] + d[0])
        plane = min(candidates, key=lambda c: float(np.max(np.abs(np.abs(zc - c) - d))))
    half = float(np.max(np.abs(z - plane)))
    centres = {"x": t.x_um.to_numpy(), "y": t.y_um.to_numpy(), "z": np.array([plane - half, plane + half])}
    box = _box_of(centres, centres)
    return {"box_um": box, "section_axis": "z", "section_um": plane, "step": None}


def _network_attrs(t: pd.DataFrame) -> dict:
    """Fig. 11: the box from the segments' ends; the contacts across the periodic boundary are
    not in the CSV (they are not drawn), so the title names them without a count."""
    ends = {a: np.r_[t[f"{a}1_um"].to_numpy(), t[f"{a}2_um"].to_numpy()] for a in "xyz"}
    box = _box_of(ends, ends)
    known = list(mm.pair_labels().values())
    present = list(pd.unique(t.pair_type))
    labels = [lab for lab in known if lab in present] + [lab for lab in present if lab not in known]
    return {"box_um": box, "labels": labels, "skipped_periodic": "the", "step": None}


def _density_attrs(t: pd.DataFrame) -> dict:
    """Fig. 8: the simulated series (stage >= 1) and, if present, the measured one (stage -1)."""
    sim = t[t.stage != -1].series
    meas = t[t.stage == -1].series
    return {"simulation": str(sim.iloc[0]) if len(sim) else str(t.series.iloc[0]),
            "measured": str(meas.iloc[0]) if len(meas) else None}


def _vs_density_attrs(name: str):
    kind = cf._VS_DENSITY[name][0]

    def attrs(t: pd.DataFrame) -> dict:
        """Fig. 12a/12b/13/15: the kind from the figure, the lines from the columns KIND_LABEL."""
        labels = [c[len(kind) + 1:] for c in t.columns if c.startswith(kind + "_")]
        return {"kind": kind, "labels": labels, "stages": tuple(int(s) for s in sorted(pd.unique(t.stage)))}
    return attrs


_HISTOGRAM_FIXED = ("moment", "target_rho", "step", "stage", "rho_rel", "bin_lo", "bin_hi", "outside_all")


def _histogram_attrs(t: pd.DataFrame) -> dict:
    """Fig. 14: one step line per pair-type column."""
    return {"labels": [c for c in t.columns if c not in _HISTOGRAM_FIXED]}


#: figure file name -> (plot function of the package, columns the CSV must have, attrs from the table)
FIGURES = {
    "fig03_specimen": (cf.plot_specimen, ["id", "type", "phase", "x_um", "y_um", "z_um", "radius_um", "in_section",
                                          "section_radius_um"], _specimen_attrs),
    # the solid fraction is optional: a CSV written before it was computed still draws
    "fig08_density": (cf.plot_density, [c for c in cf.DENSITY_COLUMNS if not c.startswith("solid_fraction")],
                      _density_attrs),
    "fig11_network": (cf.plot_network, ["id1", "id2", "pair_type", "state", "x1_um", "y1_um", "z1_um", "x2_um", "y2_um",
                                        "z2_um"], _network_attrs),
    "fig12a_contacts": (cf.plot_vs_density, ["step", "stage", "time_min", "rho_rel", "contacts_all"],
                        _vs_density_attrs("fig12a_contacts")),
    "fig12b_coordination": (cf.plot_vs_density, ["step", "stage", "time_min", "rho_rel", "coord_all"],
                            _vs_density_attrs("fig12b_coordination")),
    "fig13_neck": (cf.plot_vs_density, ["step", "stage", "time_min", "rho_rel", "neck_all"], _vs_density_attrs("fig13_neck")),
    "fig14_neck_histograms": (cf.plot_neck_histograms, ["moment", "target_rho", "step", "stage", "rho_rel", "bin_lo",
                                                        "bin_hi", "all"], _histogram_attrs),
    "fig15_equilibrium": (cf.plot_vs_density, ["step", "stage", "time_min", "rho_rel", "eq_all"],
                          _vs_density_attrs("fig15_equilibrium")),
    "residual_stress": (cf.plot_residual_stress, ["phase", "xx_MPa", "yy_MPa", "zz_MPa", "xy_MPa", "xz_MPa", "yz_MPa",
                                                  "hydrostatic_MPa", "count", "step", "stage"], lambda t: {}),
}


def expected_names() -> list[str]:
    """The CSV names the gallery expects in docs/gallery (without .csv), in the report's order."""
    return [fname for fname, _ in SINGLE_FIGURES.values()]


def draw(name: str, csv: Path, png: Path) -> pd.DataFrame:
    """Draw the figure ``name`` from ``csv`` into ``png`` with the package's plot function."""
    plot, columns, attrs = FIGURES[name]
    try:
        table = pd.read_csv(csv)
        require_columns(table, columns, str(csv))
        table.attrs.update(attrs(table))
    except Exception as exc:            # noqa: BLE001 - any unreadable table is the same build error
        raise GalleryError(f"gallery-figure {name}: {csv} cannot be drawn: {exc}") from exc
    png.parent.mkdir(parents=True, exist_ok=True)
    try:
        plot(table, png)
    except Exception as exc:            # noqa: BLE001
        raise GalleryError(f"gallery-figure {name}: the plot of {csv} failed: {exc!r}") from exc
    # the image carries its table's time, so that Sphinx (which takes it as a dependency of the
    # page) re-reads the page when the image is gone, not on every build
    stat = csv.stat()
    os.utime(png, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    return table


# --- the directive --------------------------------------------------------------------------------

class GalleryFigure(Directive):
    required_arguments = 1
    has_content = True

    def run(self):
        name = self.arguments[0]
        if name not in FIGURES:
            raise GalleryError(f"gallery-figure: unknown figure {name!r} (known: {', '.join(FIGURES)})")
        env = self.state.document.settings.env
        env.gallery_figures.setdefault(env.docname, set()).add(name)
        csv = GALLERY / f"{name}.csv.gz"
        rel_csv = csv.relative_to(DOCS.parent).as_posix()
        env.note_dependency(str(csv))       # a missing dependency makes Sphinx read the page again
        if not csv.is_file():
            if os.environ.get(ALLOW_MISSING) == "1":
                # a dependency that never exists: the page is read again at every build until the
                # CSV is there (even one copied with an old time stamp)
                env.note_dependency(str(csv) + ".missing")
                return [self._missing(name, rel_csv)]
            raise GalleryError(f"gallery-figure {name}: {rel_csv} is missing (make it with: "
                               f"{COMMAND.format(name=name)}; or set {ALLOW_MISSING}=1 to build without it)")
        png = GENERATED / f"{name}.png"
        table = draw(name, csv, png)
        env.note_dependency(str(png))

        figure = nodes.figure(classes=["gallery-figure"])
        figure += nodes.image(uri="/" + png.relative_to(DOCS).as_posix(), alt=name)
        body = nodes.Element()
        self.state.nested_parse(self.content, self.content_offset, body)
        paragraphs = [n for n in body.children if isinstance(n, nodes.paragraph)]
        if paragraphs:
            first = paragraphs[0]
            figure += nodes.caption(first.rawsource, "", *first.children)
            rest = [n for n in body.children if n is not first]
            if rest:
                figure += nodes.legend("", *rest)
        data = nodes.paragraph()
        data += nodes.Text("Data: ")
        data += addnodes.download_reference("", "", nodes.literal(text=f"{name}.csv.gz"),
                                            reftarget="/" + csv.relative_to(DOCS).as_posix(),
                                            refdoc=env.docname, refexplicit=True)
        data += nodes.Text(f", {len(table)} rows: the figure's table as ")
        data += nodes.literal(text="liggghts-sinter report")
        data += nodes.Text(" writes it.")
        return [figure, data]

    @staticmethod
    def _missing(name: str, rel_csv: str) -> nodes.Node:
        box = nodes.admonition(classes=["warning", "gallery-missing"])
        box += nodes.title(text=f"Figure not generated: {name}")
        text = nodes.paragraph()
        text += nodes.Text(f"figure not generated: {rel_csv} missing — run ")
        text += nodes.literal(text=COMMAND.format(name=name))
        text += nodes.Text(".")
        box += text
        return box


# --- bookkeeping: which page shows which figure ---------------------------------------------------

def _init(app, env, docnames):
    if not hasattr(env, "gallery_figures"):
        env.gallery_figures = {}


def _purge(app, env, docname):
    getattr(env, "gallery_figures", {}).pop(docname, None)


def _merge(app, env, docnames, other):
    env.gallery_figures = getattr(env, "gallery_figures", {})
    for doc, names in getattr(other, "gallery_figures", {}).items():
        if doc in docnames:
            env.gallery_figures[doc] = names


def _check(app, env):
    shown = set().union(*getattr(env, "gallery_figures", {}).values())
    left = [n for n in expected_names() if n not in shown]
    if left:
        logger.warning("gallery: figures of liggghts-sinter report on no page: %s", ", ".join(left))


def setup(app):
    names = expected_names()
    if sorted(names) != sorted(FIGURES):
        raise GalleryError("gallery: docs/_ext/gallery.py knows the figures " + ", ".join(sorted(FIGURES))
                             + "; liggghts_sinter.report.SINGLE_FIGURES has " + ", ".join(sorted(names)))
    app.add_directive("gallery-figure", GalleryFigure)
    app.connect("env-before-read-docs", _init)
    app.connect("env-purge-doc", _purge)
    app.connect("env-merge-info", _merge)
    app.connect("env-check-consistency", _check)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True, "env_version": 1}
